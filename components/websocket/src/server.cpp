#include "singularis/websocket/server.hpp"

#include "singularis/websocket/handshake.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

namespace singularis::websocket {

namespace {

constexpr std::size_t kMaxHandshake = 16 * 1024;
constexpr int kMaxReadsPerRound = 64;  // 64 x 16 KiB from one client per poll() round

void setNonBlocking(int fd) { fcntl(fd, F_SETFL, fcntl(fd, F_GETFL, 0) | O_NONBLOCK); }

}  // namespace

struct Server::Connection {
  // kHttp: answering a plain HTTP request (closed when the answer is sent).
  enum class State { kHandshake, kOpen, kClosing, kHttp } state = State::kHandshake;
  int fd = -1;
  std::uint32_t address = 0;  // the peer's IPv4 address (network order)
  int file_fd = -1;           // an HTTP answer's file, still being sent
  std::string head;    // handshake request so far
  std::string target;  // the request's target ("/", "/?rate=100")
  FrameParser parser;
  std::vector<std::uint8_t> out;
  std::size_t out_sent = 0;
  bool close_after_flush = false;
  std::chrono::steady_clock::time_point closing_since{};
  std::chrono::steady_clock::time_point accepted_at = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point last_received = accepted_at;  // bytes from the client
  std::chrono::steady_clock::time_point last_sent = accepted_at;      // bytes taken by its socket
  bool pinged = false;  // since last_received
  explicit Connection(std::size_t max_message) : parser(true, max_message) {}
  std::size_t pending() const { return out.size() - out_sent; }
  bool sending() const { return pending() > 0 || file_fd >= 0; }
};

Server::Server(const ServerOptions& options) : options_(options) {
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(options.port));
  if (inet_pton(AF_INET, options.address.c_str(), &addr.sin_addr) != 1)
    throw BindError("'" + options.address + "' is not an IPv4 address", false);
  listen_fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (listen_fd_ < 0) throw BindError(std::string("socket: ") + std::strerror(errno), false);
  const int one = 1;
  setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  const std::string where = options.address + ":" + std::to_string(options.port);
  if (::bind(listen_fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    const int e = errno;
    ::close(listen_fd_);
    listen_fd_ = -1;
    throw BindError("cannot listen on " + where + ": " + std::strerror(e), e == EADDRINUSE);
  }
  if (::listen(listen_fd_, 16) != 0) {
    const int e = errno;
    ::close(listen_fd_);
    listen_fd_ = -1;
    throw BindError("cannot listen on " + where + ": " + std::strerror(e), e == EADDRINUSE);
  }
  setNonBlocking(listen_fd_);
  socklen_t len = sizeof addr;
  getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&addr), &len);
  port_ = ntohs(addr.sin_port);
  wake_fd_ = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (wake_fd_ < 0) {
    ::close(listen_fd_);
    throw BindError(std::string("eventfd: ") + std::strerror(errno), false);
  }
}

Server::~Server() {
  for (auto& [id, c] : connections_) {
    ::close(c->fd);
    if (c->file_fd >= 0) ::close(c->file_fd);
  }
  if (listen_fd_ >= 0) ::close(listen_fd_);
  if (wake_fd_ >= 0) ::close(wake_fd_);
}

void Server::wake() {
  const std::uint64_t one = 1;
  [[maybe_unused]] const ssize_t n = ::write(wake_fd_, &one, sizeof one);
}

std::size_t Server::openClients() const {
  std::size_t n = 0;
  for (const auto& [id, c] : connections_)
    if (c->state == Connection::State::kOpen) ++n;
  return n;
}

void Server::poll(Handler& handler, int timeout_ms) {
  std::vector<pollfd> fds;
  std::vector<ClientId> ids;
  fds.push_back({listen_fd_, POLLIN, 0});
  fds.push_back({wake_fd_, POLLIN, 0});
  for (const auto& [id, c] : connections_) {
    short ev = POLLIN;
    if (c->sending()) ev |= POLLOUT;
    fds.push_back({c->fd, ev, 0});
    ids.push_back(id);
  }
  const int n = ::poll(fds.data(), fds.size(), timeout_ms);
  if (n < 0) return;  // EINTR (a signal): the caller looks at its stop flag
  if (fds[1].revents & POLLIN) {
    std::uint64_t v;
    [[maybe_unused]] const ssize_t r = ::read(wake_fd_, &v, sizeof v);
  }
  for (std::size_t i = 0; i < ids.size(); ++i) {
    auto it = connections_.find(ids[i]);
    if (it == connections_.end()) continue;
    Connection& c = *it->second;
    const short re = fds[i + 2].revents;
    if (re & (POLLIN | POLLHUP | POLLERR)) readFrom(ids[i], c, handler);
    it = connections_.find(ids[i]);
    if (it == connections_.end()) continue;
    if (re & POLLOUT) flush(c);
  }
  if (fds[0].revents & POLLIN) accept(handler);
  sweep(handler);
}

// Drops connections whose close has been sent, closing ones that never answered, those that did
// not complete their request in time and HTTP answers that stopped moving; pings silent clients
// and closes those silent for idle_timeout_ms.
void Server::sweep(Handler& handler) {
  using std::chrono::milliseconds;
  const auto now = std::chrono::steady_clock::now();
  const milliseconds idle(options_.idle_timeout_ms);
  std::vector<ClientId> done, idle_ones, ping;
  for (const auto& [id, c] : connections_) {
    if (c->close_after_flush && !c->sending()) done.push_back(id);
    else if (c->state == Connection::State::kClosing && now - c->closing_since > std::chrono::seconds(2))
      done.push_back(id);
    else if (c->state == Connection::State::kHandshake &&
             now - c->accepted_at > milliseconds(options_.handshake_timeout_ms))
      done.push_back(id);
    else if (c->state == Connection::State::kHttp &&
             now - c->last_sent > (options_.idle_timeout_ms > 0 ? idle : std::chrono::seconds(30)))
      done.push_back(id);
    else if (c->state == Connection::State::kOpen && options_.idle_timeout_ms > 0) {
      if (now - c->last_received > idle) idle_ones.push_back(id);
      else if (!c->pinged && now - c->last_received > idle / 2) ping.push_back(id);
    }
  }
  for (ClientId id : done) drop(id, handler);
  for (ClientId id : ping) {
    Connection& c = *connections_.at(id);
    c.pinged = true;
    if (room(c, 16)) {
      encodeFrame(Opcode::kPing, nullptr, 0, c.out);
      flush(c);
    }
  }
  for (ClientId id : idle_ones)
    close(id, kCloseGoingAway,
          "idle: nothing received for " + std::to_string(options_.idle_timeout_ms / 1000.0).substr(0, 4) + " s");
}

void Server::accept(Handler&) {
  while (true) {
    sockaddr_in peer{};
    socklen_t peer_len = sizeof peer;
    const int fd = ::accept4(listen_fd_, reinterpret_cast<sockaddr*>(&peer), &peer_len, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) return;
    const std::uint32_t address = peer.sin_addr.s_addr;
    const bool full = connections_.size() >= options_.max_clients;
    if (full || per_address_[address] >= options_.max_per_address) {
      static const char kBusy[] =
          "HTTP/1.1 503 Service Unavailable\r\nConnection: close\r\nContent-Length: 17\r\n\r\ntoo many clients\n";
      static const char kBusyHere[] =
          "HTTP/1.1 503 Service Unavailable\r\nConnection: close\r\nContent-Length: 36\r\n\r\n"
          "too many connections from this host\n";
      [[maybe_unused]] const ssize_t n = full ? ::send(fd, kBusy, sizeof kBusy - 1, MSG_NOSIGNAL)
                                              : ::send(fd, kBusyHere, sizeof kBusyHere - 1, MSG_NOSIGNAL);
      ::close(fd);
      if (per_address_[address] == 0) per_address_.erase(address);
      continue;
    }
    ++per_address_[address];
    const int one = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    auto c = std::make_unique<Connection>(options_.max_message);
    c->fd = fd;
    c->address = address;
    connections_.emplace(next_id_++, std::move(c));
  }
}

void Server::drop(ClientId id, Handler& handler) {
  auto it = connections_.find(id);
  if (it == connections_.end()) return;
  const Connection& c = *it->second;
  const bool was_open = c.state == Connection::State::kOpen || c.state == Connection::State::kClosing;
  ::close(c.fd);
  if (c.file_fd >= 0) ::close(c.file_fd);
  const auto a = per_address_.find(c.address);
  if (a != per_address_.end() && --a->second == 0) per_address_.erase(a);
  connections_.erase(it);
  if (was_open) handler.onClose(id);
}

void Server::readFrom(ClientId id, Connection& c, Handler& handler) {
  std::uint8_t buf[16384];
  for (int reads = 0; reads < kMaxReadsPerRound; ++reads) {
    const ssize_t n = ::recv(c.fd, buf, sizeof buf, 0);
    if (n == 0 || (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)) {
      drop(id, handler);
      return;
    }
    if (n < 0) return;
    c.last_received = std::chrono::steady_clock::now();
    c.pinged = false;
    if (c.state == Connection::State::kHttp) continue;  // what an HTTP client sends after its request is ignored
    if (c.state == Connection::State::kHandshake) {
      c.head.append(reinterpret_cast<const char*>(buf), static_cast<std::size_t>(n));
      const auto end = c.head.find("\r\n\r\n");
      if (end == std::string::npos) {
        if (c.head.size() > kMaxHandshake) {
          drop(id, handler);
          return;
        }
        continue;
      }
      const std::string rest = c.head.substr(end + 4);
      const std::optional<HandshakeRequest> request = parseHandshake(c.head.substr(0, end + 4));
      if (request && (request->method == "GET" || request->method == "HEAD") && !request->upgrade_websocket) {
        const std::optional<HttpResponse> page = handler.onHttp(HttpRequest{request->method, request->target});
        if (page) {
          c.state = Connection::State::kHttp;
          c.head.clear();
          answerHttp(c, *page, request->method == "HEAD");
          c.close_after_flush = true;
          flush(c);
          return;
        }
      }
      const HandshakeResponse a = answerHandshake(request, options_.subprotocol);
      c.out.insert(c.out.end(), a.text.begin(), a.text.end());
      if (!a.accepted) {
        c.close_after_flush = true;
        flush(c);
        return;
      }
      c.state = Connection::State::kOpen;
      c.target = request ? request->target : std::string();
      flush(c);
      handler.onOpen(id);
      if (connections_.count(id) == 0) return;
      if (!rest.empty()) c.parser.feed(reinterpret_cast<const std::uint8_t*>(rest.data()), rest.size());
    } else {
      c.parser.feed(buf, static_cast<std::size_t>(n));
    }
    Message m;
    try {
      while (c.parser.next(m)) {
        switch (m.opcode) {
          case Opcode::kText:
            if (c.state == Connection::State::kOpen)
              handler.onText(id, std::string(m.payload.begin(), m.payload.end()));
            break;
          case Opcode::kBinary:
            if (c.state == Connection::State::kOpen) handler.onBinary(id, m.payload);
            break;
          case Opcode::kPing:
            if (room(c, m.payload.size() + 14)) encodeFrame(Opcode::kPong, m.payload.data(), m.payload.size(), c.out);
            break;
          case Opcode::kPong:
            break;
          case Opcode::kClose:
            if (c.state == Connection::State::kOpen) {
              // Echo the status code (RFC 6455 5.5.1), then close.
              std::vector<std::uint8_t> p(m.payload.begin(), m.payload.begin() + std::min<std::size_t>(2, m.payload.size()));
              encodeFrame(Opcode::kClose, p.data(), p.size(), c.out);
            }
            c.state = Connection::State::kClosing;
            c.close_after_flush = true;
            break;
          default:
            break;
        }
        if (connections_.count(id) == 0) return;
        if (c.close_after_flush) break;
      }
    } catch (const ProtocolError& e) {
      const auto p = closePayload(e.code, e.what());
      encodeFrame(Opcode::kClose, p.data(), p.size(), c.out);
      c.state = Connection::State::kClosing;
      c.close_after_flush = true;
    }
    flush(c);
    if (c.close_after_flush) return;
  }
}

void Server::flush(Connection& c) {
  constexpr std::size_t kFileChunk = 256 * 1024;
  while (c.sending()) {
    if (c.pending() == 0) {  // the next piece of an HTTP answer's file
      c.out.resize(kFileChunk);
      c.out_sent = 0;
      const ssize_t r = ::read(c.file_fd, c.out.data(), kFileChunk);
      c.out.resize(r > 0 ? static_cast<std::size_t>(r) : 0);
      if (r <= 0) {  // the end (or a read error: the answer is cut, the client sees a short body)
        ::close(c.file_fd);
        c.file_fd = -1;
        continue;
      }
    }
    const ssize_t n = ::send(c.fd, c.out.data() + c.out_sent, c.pending(), MSG_NOSIGNAL);
    if (n <= 0) {
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) break;
      c.out.clear();  // the peer is gone: the next poll() drops it
      c.out_sent = 0;
      if (c.file_fd >= 0) ::close(c.file_fd);
      c.file_fd = -1;
      c.close_after_flush = true;
      return;
    }
    c.out_sent += static_cast<std::size_t>(n);
    c.last_sent = std::chrono::steady_clock::now();
  }
  if (c.out_sent == c.out.size()) {
    c.out.clear();
    c.out_sent = 0;
  } else if (c.out_sent > (1u << 20)) {
    c.out.erase(c.out.begin(), c.out.begin() + static_cast<std::ptrdiff_t>(c.out_sent));
    c.out_sent = 0;
  }
}

void Server::answerHttp(Connection& c, const HttpResponse& r, bool head_only) {
  static const std::map<int, const char*> kReasons{{200, "OK"}, {400, "Bad Request"}, {403, "Forbidden"},
                                                   {404, "Not Found"}, {405, "Method Not Allowed"},
                                                   {500, "Internal Server Error"}, {503, "Service Unavailable"}};
  HttpResponse answer = r;
  std::uint64_t length = answer.body.size();
  if (!answer.file.empty()) {
    const int fd = ::open(answer.file.c_str(), O_RDONLY | O_CLOEXEC);
    struct stat st {};
    if (fd < 0 || fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
      if (fd >= 0) ::close(fd);
      answer = HttpResponse{};
      answer.status = 404;
      answer.body = "cannot open the file to serve\n";
      length = answer.body.size();
    } else {
      length = static_cast<std::uint64_t>(st.st_size);
      answer.body.clear();
      if (head_only) ::close(fd);
      else c.file_fd = fd;
    }
  }
  const auto reason = kReasons.find(answer.status);
  std::string head = "HTTP/1.1 " + std::to_string(answer.status) + " " +
                     (reason != kReasons.end() ? reason->second : "Status") + "\r\nContent-Type: " +
                     answer.content_type + "\r\nContent-Length: " + std::to_string(length) +
                     "\r\nCache-Control: no-store\r\nX-Content-Type-Options: nosniff\r\nConnection: close\r\n";
  for (const auto& [name, value] : answer.headers) head += name + ": " + value + "\r\n";
  head += "\r\n";
  c.out.insert(c.out.end(), head.begin(), head.end());
  if (!head_only) c.out.insert(c.out.end(), answer.body.begin(), answer.body.end());
}

bool Server::room(Connection& c, std::size_t bytes) {
  if (c.pending() + bytes <= options_.max_pending) return true;
  // The client does not read what it is sent: drop it rather than buffer without bound.
  c.out.clear();
  c.out_sent = 0;
  c.state = Connection::State::kClosing;
  c.close_after_flush = true;
  return false;
}

bool Server::send(ClientId client, Opcode opcode, const std::uint8_t* data, std::size_t size) {
  auto it = connections_.find(client);
  if (it == connections_.end() || it->second->state != Connection::State::kOpen) return false;
  if (!room(*it->second, size + 14)) return false;
  encodeFrame(opcode, data, size, it->second->out);
  flush(*it->second);
  return true;
}

bool Server::sendText(ClientId client, const std::string& text) {
  return send(client, Opcode::kText, reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
}

bool Server::sendBinary(ClientId client, const std::uint8_t* head, std::size_t head_size, const std::uint8_t* body,
                        std::size_t body_size) {
  auto it = connections_.find(client);
  if (it == connections_.end() || it->second->state != Connection::State::kOpen) return false;
  Connection& c = *it->second;
  if (!room(c, head_size + body_size + 14)) return false;
  std::uint8_t h[14];
  const std::size_t hn = encodeHeader(Opcode::kBinary, head_size + body_size, h);
  c.out.insert(c.out.end(), h, h + hn);
  if (head_size > 0) c.out.insert(c.out.end(), head, head + head_size);
  if (body_size > 0) c.out.insert(c.out.end(), body, body + body_size);
  flush(c);
  return true;
}

std::string Server::target(ClientId client) const {
  auto it = connections_.find(client);
  return it == connections_.end() ? std::string() : it->second->target;
}

std::size_t Server::pendingBytes(ClientId client) const {
  auto it = connections_.find(client);
  return it == connections_.end() ? 0 : it->second->pending();
}

void Server::close(ClientId client, std::uint16_t code, const std::string& reason) {
  auto it = connections_.find(client);
  if (it == connections_.end()) return;
  Connection& c = *it->second;
  if (c.state != Connection::State::kOpen) return;
  const auto p = closePayload(code, reason);
  encodeFrame(Opcode::kClose, p.data(), p.size(), c.out);
  c.state = Connection::State::kClosing;
  c.closing_since = std::chrono::steady_clock::now();
  flush(c);
}

void Server::shutdown(Handler& handler, int timeout_ms) {
  std::vector<ClientId> ids;
  for (const auto& [id, c] : connections_) ids.push_back(id);
  for (ClientId id : ids) close(id, kCloseGoingAway, "server shutting down");
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (!connections_.empty() && std::chrono::steady_clock::now() < end) {
    bool sending = false;
    for (const auto& [id, c] : connections_) sending |= c->sending();
    if (!sending) break;
    poll(handler, 20);
  }
  ids.clear();
  for (const auto& [id, c] : connections_) ids.push_back(id);
  for (ClientId id : ids) drop(id, handler);
}

}  // namespace singularis::websocket
