// The WebSocket server on the loopback interface, driven by raw socket clients on the same thread:
// handshake, echo, ping, close, and what a hostile client may not do.
#include "test_bytes.hpp"

#include "singularis/websocket/frame.hpp"
#include "singularis/websocket/server.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

namespace ws = singularis::websocket;
using wstest::Bytes;

using wstest::bytes;
using wstest::text;

namespace {

// A raw TCP client on the loopback interface.
class RawClient {
 public:
  // `source`: the loopback address to connect from (another "host" to the server).
  explicit RawClient(int port, int receive_buffer = 0, const char* source = nullptr) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    if (receive_buffer > 0) setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &receive_buffer, sizeof receive_buffer);
    if (source != nullptr) {
      sockaddr_in from{};
      from.sin_family = AF_INET;
      inet_pton(AF_INET, source, &from.sin_addr);
      ok_ = ::bind(fd_, reinterpret_cast<sockaddr*>(&from), sizeof from) == 0;
      if (!ok_) return;
    }
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
    ok_ = ::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
    timeval tv{0, 20000};
    setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  }
  ~RawClient() { ::close(fd_); }
  bool ok() const { return ok_; }
  void write(const std::string& s) { ASSERT_EQ(::send(fd_, s.data(), s.size(), 0), static_cast<ssize_t>(s.size())); }
  void write(const Bytes& b) { ASSERT_EQ(::send(fd_, b.data(), b.size(), 0), static_cast<ssize_t>(b.size())); }
  // Sends what the socket takes now (the server runs on this thread: never block on it).
  void tryWrite(const Bytes& b) { [[maybe_unused]] const ssize_t n = ::send(fd_, b.data(), b.size(), MSG_DONTWAIT); }
  // Reads what is there (after the server had a chance to run).
  Bytes read() {
    Bytes out;
    std::uint8_t buf[65536];
    while (true) {
      const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
      if (n <= 0) break;
      out.insert(out.end(), buf, buf + n);
    }
    return out;
  }
  // The server closed the connection (an orderly close, or a reset when it left bytes unread).
  bool closedByPeer() {
    std::uint8_t b;
    const ssize_t n = ::recv(fd_, &b, 1, 0);
    return n == 0 || (n < 0 && errno == ECONNRESET);
  }

 private:
  int fd_ = -1;
  bool ok_ = false;
};

struct Echo : ws::Handler {
  ws::Server* server = nullptr;
  std::vector<ws::ClientId> opened, closed;
  void onOpen(ws::ClientId c) override { opened.push_back(c); }
  void onText(ws::ClientId c, const std::string& t) override { server->sendText(c, "echo:" + t); }
  void onBinary(ws::ClientId c, const std::vector<std::uint8_t>& b) override {
    server->send(c, ws::Opcode::kBinary, b.data(), b.size());
  }
  void onClose(ws::ClientId c) override { closed.push_back(c); }
};

void pump(ws::Server& s, ws::Handler& h, int rounds = 10) {
  for (int i = 0; i < rounds; ++i) s.poll(h, 5);
}

// Pumps until `done` (generously bounded: a loaded machine is slow, never wrong).
template <typename F>
bool pumpUntil(ws::Server& s, ws::Handler& h, F done, int seconds = 60) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
  while (std::chrono::steady_clock::now() < end) {
    s.poll(h, 5);
    if (done()) return true;
  }
  return false;
}

// What the client read next is a close frame with `code`, and the server closed the connection.
void expectClosedWith(RawClient& c, int code) {
  const Bytes got = c.read();
  ws::FrameParser p(false);
  p.feed(got.data(), got.size());
  ws::Message m;
  ASSERT_TRUE(p.next(m));
  EXPECT_EQ(m.opcode, ws::Opcode::kClose);
  ASSERT_GE(m.payload.size(), 2u);
  EXPECT_EQ((m.payload[0] << 8) | m.payload[1], code);
  EXPECT_TRUE(c.closedByPeer());
}

const char* kUpgrade =
    "GET / HTTP/1.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
    "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n";

const char* kRequest =
    "GET / HTTP/1.1\r\nHost: localhost\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
    "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Protocol: foxglove.websocket.v1\r\n"
    "Sec-WebSocket-Version: 13\r\n\r\n";

}  // namespace

TEST(Server, HandshakeEchoPingAndClose) {
  ws::ServerOptions o;
  o.port = 0;
  o.subprotocol = "foxglove.websocket.v1";
  ws::Server server(o);
  Echo h;
  h.server = &server;
  RawClient c(server.port());
  ASSERT_TRUE(c.ok());
  c.write(std::string(kRequest));
  pump(server, h);
  const std::string answer = text(c.read());
  EXPECT_EQ(answer.rfind("HTTP/1.1 101", 0), 0u) << answer;
  EXPECT_NE(answer.find("s3pPLMBiTxaQ9kYGzzhZRbK+xOo="), std::string::npos);
  ASSERT_EQ(h.opened.size(), 1u);
  EXPECT_EQ(server.openClients(), 1u);

  const Bytes mask = bytes({9, 8, 7, 6});
  Bytes f;
  const std::string hi = "hi";
  ws::encodeFrame(ws::Opcode::kText, reinterpret_cast<const std::uint8_t*>(hi.data()), hi.size(), f, true, mask.data());
  ws::encodeFrame(ws::Opcode::kPing, reinterpret_cast<const std::uint8_t*>(hi.data()), hi.size(), f, true, mask.data());
  c.write(f);
  pump(server, h);
  ws::FrameParser p(false);
  const Bytes got = c.read();
  p.feed(got.data(), got.size());
  ws::Message m;
  ASSERT_TRUE(p.next(m));
  EXPECT_EQ(m.opcode, ws::Opcode::kText);
  EXPECT_EQ(text(m.payload), "echo:hi");
  ASSERT_TRUE(p.next(m));
  EXPECT_EQ(m.opcode, ws::Opcode::kPong);
  EXPECT_EQ(text(m.payload), "hi");

  f.clear();
  const Bytes close = ws::closePayload(1000, "done");
  ws::encodeFrame(ws::Opcode::kClose, close.data(), close.size(), f, true, mask.data());
  c.write(f);
  pump(server, h);
  const Bytes closing = c.read();
  p.feed(closing.data(), closing.size());
  ASSERT_TRUE(p.next(m));
  EXPECT_EQ(m.opcode, ws::Opcode::kClose);
  EXPECT_EQ(m.payload, bytes({0x03, 0xE8}));
  EXPECT_TRUE(c.closedByPeer());
  EXPECT_EQ(h.closed.size(), 1u);
  EXPECT_EQ(server.openClients(), 0u);
}

TEST(Server, RefusesAClientWithoutTheSubprotocolAndClosesOnAProtocolError) {
  ws::ServerOptions o;
  o.port = 0;
  o.subprotocol = "foxglove.websocket.v1";
  ws::Server server(o);
  Echo h;
  h.server = &server;
  {
    RawClient c(server.port());
    c.write(std::string("GET / HTTP/1.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: x\r\n"
                        "Sec-WebSocket-Version: 13\r\n\r\n"));
    pump(server, h);
    EXPECT_EQ(text(c.read()).rfind("HTTP/1.1 400", 0), 0u);
    EXPECT_TRUE(h.opened.empty());
  }
  RawClient c(server.port());
  c.write(std::string(kRequest));
  pump(server, h);
  c.read();
  c.write(bytes({0x81, 0x02, 'h', 'i'}));  // unmasked: a protocol error
  pump(server, h);
  expectClosedWith(c, 1002);
}

// What a client may make the server hold is bounded: a client that does not read is dropped
// once its unsent bytes would pass max_pending; until then nothing blocks.
TEST(Server, AClientThatDoesNotReadIsDroppedAtMaxPending) {
  ws::ServerOptions o;
  o.port = 0;
  o.max_pending = 4u << 20;
  ws::Server server(o);
  Echo h;
  h.server = &server;
  RawClient c(server.port());
  c.write(std::string(kUpgrade));
  pump(server, h);
  ASSERT_EQ(h.opened.size(), 1u);
  const Bytes block(1 << 20, 0x55);
  int accepted = 0;
  for (int i = 0; i < 64 && server.send(h.opened[0], ws::Opcode::kBinary, block.data(), block.size()); ++i) {
    ++accepted;
    EXPECT_LE(server.pendingBytes(h.opened[0]), o.max_pending);
  }
  EXPECT_LT(accepted, 64);  // the socket took less than 60 MiB: refused, never blocked
  EXPECT_TRUE(pumpUntil(server, h, [&] { return h.closed.size() == 1; }));
  EXPECT_EQ(server.openClients(), 0u);
}

// Pings are answered; a client that sends pings and never reads the pongs is dropped at
// max_pending instead of growing the server's buffer.
TEST(Server, APingFloodWithoutReadingIsDropped) {
  ws::ServerOptions o;
  o.port = 0;
  o.max_pending = 64u << 10;
  ws::Server server(o);
  Echo h;
  h.server = &server;
  RawClient c(server.port(), 4096);
  c.write(std::string(kUpgrade));
  pump(server, h);
  ASSERT_EQ(h.opened.size(), 1u);
  Bytes pings;
  const Bytes payload(125, 0x42), mask = bytes({1, 2, 3, 4});
  for (int i = 0; i < 1000; ++i) ws::encodeFrame(ws::Opcode::kPing, payload.data(), payload.size(), pings, true, mask.data());
  std::size_t most = 0;
  EXPECT_TRUE(pumpUntil(server, h, [&] {
    c.tryWrite(pings);
    most = std::max(most, server.pendingBytes(h.opened[0]));
    return h.closed.size() == 1;
  }));
  EXPECT_LE(most, o.max_pending);
}

// A frame announcing more than max_message bytes is refused from its header (close 1009),
// before its payload is awaited or buffered.
TEST(Server, AnOversizeFrameIsRefusedFromItsHeader) {
  ws::ServerOptions o;
  o.port = 0;
  o.max_message = 1024;
  ws::Server server(o);
  Echo h;
  h.server = &server;
  RawClient c(server.port());
  c.write(std::string(kUpgrade));
  pump(server, h);
  c.read();
  c.write(bytes({0x82, 0xFF, 0, 0, 1, 0, 0, 0, 0, 0, 1, 2, 3, 4}));  // 2^40 bytes announced
  pump(server, h);
  expectClosedWith(c, 1009);
}

// Garbage instead of a handshake, a head longer than 16 KiB, a handshake never completed and a
// connection beyond max_clients are all refused; the server goes on serving.
TEST(Server, RefusesGarbageLongHeadsSlowHandshakesAndTooManyClients) {
  ws::ServerOptions o;
  o.port = 0;
  o.max_clients = 2;
  o.handshake_timeout_ms = 200;
  ws::Server server(o);
  Echo h;
  h.server = &server;
  {
    RawClient garbage(server.port());
    Bytes junk(4096);
    for (std::size_t i = 0; i < junk.size(); ++i) junk[i] = static_cast<std::uint8_t>(i * 131 + 7);
    junk.push_back('\r');
    junk.push_back('\n');
    junk.push_back('\r');
    junk.push_back('\n');
    garbage.write(junk);
    pump(server, h);
    EXPECT_EQ(text(garbage.read()).rfind("HTTP/1.1 400", 0), 0u);
  }
  {
    RawClient longhead(server.port());
    longhead.write(std::string("GET / HTTP/1.1\r\n") + std::string(17 * 1024, 'x'));
    EXPECT_TRUE(pumpUntil(server, h, [&] { return longhead.closedByPeer(); }));
  }
  RawClient slow(server.port());
  slow.write(std::string("GET / HTTP/1.1\r\n"));
  EXPECT_TRUE(pumpUntil(server, h, [&] { return slow.closedByPeer(); }));
  RawClient a(server.port()), b(server.port());
  a.write(std::string(kUpgrade));
  b.write(std::string(kUpgrade));
  EXPECT_TRUE(pumpUntil(server, h, [&] { return h.opened.size() == 2; }));
  RawClient third(server.port());
  pump(server, h);
  EXPECT_EQ(text(third.read()).rfind("HTTP/1.1 503", 0), 0u);
  EXPECT_TRUE(third.closedByPeer());
  EXPECT_TRUE(h.closed.empty());
  EXPECT_EQ(server.openClients(), 2u);
}

TEST(Server, LimitsConnectionsPerAddress) {
  ws::ServerOptions o;
  o.port = 0;
  o.max_clients = 10;
  o.max_per_address = 2;
  ws::Server server(o);
  Echo h;
  h.server = &server;
  RawClient a(server.port()), b(server.port());
  a.write(std::string(kUpgrade));
  b.write(std::string(kUpgrade));
  EXPECT_TRUE(pumpUntil(server, h, [&] { return h.opened.size() == 2; }));
  RawClient third(server.port());  // a third from 127.0.0.1: refused at once
  pump(server, h);
  EXPECT_EQ(text(third.read()).rfind("HTTP/1.1 503", 0), 0u);
  EXPECT_TRUE(third.closedByPeer());
  RawClient other(server.port(), 0, "127.0.0.2");  // another address: let in
  ASSERT_TRUE(other.ok());
  other.write(std::string(kUpgrade));
  EXPECT_TRUE(pumpUntil(server, h, [&] { return h.opened.size() == 3; }));
  EXPECT_EQ(server.openClients(), 3u);
}

TEST(Server, ASilentClientIsPingedThenClosedAndOneThatAnswersStays) {
  ws::ServerOptions o;
  o.port = 0;
  o.idle_timeout_ms = 400;
  ws::Server server(o);
  Echo h;
  h.server = &server;
  RawClient silent(server.port()), alive(server.port());
  silent.write(std::string(kUpgrade));
  alive.write(std::string(kUpgrade));
  ASSERT_TRUE(pumpUntil(server, h, [&] { return h.opened.size() == 2; }));
  silent.read();
  alive.read();
  // `alive` answers every ping with a pong, for 3 idle timeouts (and while the silent one closes).
  const Bytes mask = bytes({1, 2, 3, 4});
  ws::FrameParser p(false);
  int pings = 0;
  auto answer = [&] {
    const Bytes got = alive.read();
    p.feed(got.data(), got.size());
    ws::Message m;
    while (p.next(m))
      if (m.opcode == ws::Opcode::kPing) {
        ++pings;
        Bytes f;
        ws::encodeFrame(ws::Opcode::kPong, m.payload.data(), m.payload.size(), f, true, mask.data());
        alive.write(f);
      }
  };
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(1200);
  while (std::chrono::steady_clock::now() < until) {
    server.poll(h, 5);
    answer();
  }
  EXPECT_GE(pings, 2);
  // The silent one got a ping, then a close frame (1001), and is dropped within the close timeout.
  const Bytes got = silent.read();
  ws::FrameParser q(false);
  q.feed(got.data(), got.size());
  ws::Message m;
  ASSERT_TRUE(q.next(m));
  EXPECT_EQ(m.opcode, ws::Opcode::kPing);
  ASSERT_TRUE(q.next(m));
  EXPECT_EQ(m.opcode, ws::Opcode::kClose);
  ASSERT_GE(m.payload.size(), 2u);
  EXPECT_EQ((m.payload[0] << 8) | m.payload[1], 1001);
  EXPECT_TRUE(pumpUntil(server, h, [&] {
    answer();
    return silent.closedByPeer();
  }, 10));
  pump(server, h);
  EXPECT_EQ(h.closed.size(), 1u);  // only the silent one
  EXPECT_EQ(server.openClients(), 1u);
}

TEST(Server, AHandshakeTrickledByteByByteIsDroppedAtItsDeadline) {
  ws::ServerOptions o;
  o.port = 0;
  o.handshake_timeout_ms = 300;
  ws::Server server(o);
  Echo h;
  h.server = &server;
  RawClient slow(server.port());
  const std::string head = kUpgrade;
  const auto start = std::chrono::steady_clock::now();
  bool closed = false;
  for (std::size_t i = 0; i + 4 < head.size() && !closed; ++i) {  // never the final blank line
    slow.tryWrite(Bytes{static_cast<std::uint8_t>(head[i])});
    for (int k = 0; k < 10 && !closed; ++k) {
      server.poll(h, 5);
      closed = server.connections() == 0;
    }
  }
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_TRUE(closed);
  EXPECT_GE(waited, 0.3);
  EXPECT_TRUE(slow.closedByPeer());
  EXPECT_TRUE(h.opened.empty());
}

struct Pages : Echo {
  std::string file;
  std::optional<ws::HttpResponse> onHttp(const ws::HttpRequest& r) override {
    ws::HttpResponse a;
    if (r.target == "/") {
      a.content_type = "text/html";
      a.body = "<html>page</html>";
      return a;
    }
    if (r.target == "/big") {
      a.file = file;
      return a;
    }
    return std::nullopt;
  }
};

TEST(Server, AnswersPlainGetsWithPagesAndFilesAndRefusesTheRest) {
  ws::ServerOptions o;
  o.port = 0;
  ws::Server server(o);
  Pages h;
  h.server = &server;
  char path[] = "/tmp/singularis-ws-test-XXXXXX";
  const int fd = mkstemp(path);
  ASSERT_GE(fd, 0);
  Bytes content(3 * 1024 * 1024 + 17);  // several of the server's 256 KiB pieces
  for (std::size_t i = 0; i < content.size(); ++i) content[i] = static_cast<std::uint8_t>(i * 7 + i / 251);
  ASSERT_EQ(::write(fd, content.data(), content.size()), static_cast<ssize_t>(content.size()));
  ::close(fd);
  h.file = path;
  auto get = [&](const std::string& target) {
    RawClient c(server.port());
    c.write("GET " + target + " HTTP/1.1\r\nHost: x\r\n\r\n");
    Bytes all;
    pumpUntil(server, h, [&] {
      const Bytes got = c.read();
      all.insert(all.end(), got.begin(), got.end());
      return server.connections() == 0;
    });
    const Bytes rest = c.read();
    all.insert(all.end(), rest.begin(), rest.end());
    return all;
  };
  const std::string page = text(get("/"));
  EXPECT_EQ(page.rfind("HTTP/1.1 200", 0), 0u) << page;
  EXPECT_NE(page.find("Content-Type: text/html"), std::string::npos);
  EXPECT_EQ(page.substr(page.size() - 17), "<html>page</html>");
  const Bytes big = get("/big");
  const std::string head = text(Bytes(big.begin(), big.begin() + std::min<std::size_t>(big.size(), 400)));
  EXPECT_NE(head.find("Content-Length: " + std::to_string(content.size())), std::string::npos) << head;
  const std::size_t body = head.find("\r\n\r\n") + 4;
  ASSERT_EQ(big.size() - body, content.size());
  EXPECT_TRUE(std::equal(content.begin(), content.end(), big.begin() + static_cast<std::ptrdiff_t>(body)));
  EXPECT_EQ(text(get("/other")).rfind("HTTP/1.1 426", 0), 0u);  // not served: a WebSocket server
  ::unlink(path);
  EXPECT_TRUE(h.opened.empty());
}

TEST(Server, BusyPortIsReportedAsInUse) {
  ws::ServerOptions o;
  o.port = 0;
  ws::Server first(o);
  o.port = first.port();
  try {
    ws::Server second(o);
    FAIL() << "bound a port that is in use";
  } catch (const ws::BindError& e) {
    EXPECT_TRUE(e.address_in_use);
    EXPECT_NE(std::string(e.what()).find(std::to_string(o.port)), std::string::npos);
  }
  o.address = "not-an-address";
  EXPECT_THROW(ws::Server bad(o), ws::BindError);
}
