// A small single-threaded WebSocket server (RFC 6455): POSIX sockets, non-blocking, poll().
//
// One thread owns the server and calls poll(): it accepts connections, answers the opening
// handshake (the subprotocol given, e.g. "foxglove.websocket.v1"), reads and parses client
// frames (answers ping with pong, close with close), hands whole text and binary messages to a
// Handler, and writes what send() queued, as far as each socket takes it without blocking. A
// client's unsent bytes are visible (pendingBytes), so that the caller can stop feeding a slow
// client instead of growing its buffer. wake() may be called from any thread (it writes an
// eventfd) to end a poll() early, e.g. when new data is queued for the clients.
//
// A plain HTTP GET or HEAD (no Upgrade header) is offered to Handler::onHttp, which may answer it with a
// page or a file (streamed as the socket takes it, never read whole into memory); otherwise, and
// for any other request that is not a WebSocket upgrade, the answer is 426 or 400. An HTTP
// connection is closed once its answer is sent.
//
// What a hostile client can cost is bounded, so that the server stays reachable: at most
// max_clients connections in all and max_per_address from one IPv4 address (more are refused
// with 503 at once), a handshake of at most 16 KiB that must complete within
// handshake_timeout_ms of the connection's accept (a client that trickles bytes does not extend
// it: the slot is freed at the deadline), an open client from which nothing has been received for
// idle_timeout_ms is closed (after idle_timeout_ms / 2 of silence it is pinged: a live client's
// pong keeps it), a message of at most max_message bytes (refused with close 1009 from its
// header, before any of it is buffered), at most max_pending unsent bytes (a client that asks for
// answers, e.g. pings, and does not read them is dropped), and at most 1 MiB read from one client
// per poll() round (a flooding client cannot keep the thread from the others).
#pragma once

#include "singularis/websocket/frame.hpp"

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace singularis::websocket {

using ClientId = std::uint64_t;

// The listening socket could not be made: `address_in_use` for EADDRINUSE.
class BindError : public std::runtime_error {
 public:
  BindError(const std::string& what, bool in_use) : std::runtime_error(what), address_in_use(in_use) {}
  bool address_in_use;
};

// A plain HTTP request (not a WebSocket upgrade) and the answer to it.
struct HttpRequest {
  std::string method, target;  // target: the path and query as sent ("/", "/app.js?x")
};
struct HttpResponse {
  int status = 200;                   // 200, 404, ...
  std::string content_type = "text/plain; charset=utf-8";
  std::string body;                   // the body, when `file` is empty
  std::string file;                   // else the file to send (opened when the answer starts)
  std::vector<std::pair<std::string, std::string>> headers;  // extra headers
};

class Handler {
 public:
  virtual ~Handler() = default;
  // A plain GET or HEAD (HEAD: the answer's head only); nullopt: not served (the server answers
  // 426 Upgrade Required).
  virtual std::optional<HttpResponse> onHttp(const HttpRequest&) { return std::nullopt; }
  virtual void onOpen(ClientId) {}
  virtual void onText(ClientId, const std::string&) {}
  virtual void onBinary(ClientId, const std::vector<std::uint8_t>&) {}
  virtual void onClose(ClientId) {}
};

struct ServerOptions {
  std::string address = "127.0.0.1";  // IPv4 address to bind
  int port = 8765;                    // 0: any free port (port() tells which)
  std::string subprotocol;            // required of clients; empty: none
  std::size_t max_message = 1u << 20; // largest client message accepted
  std::size_t max_pending = 8u << 20; // unsent bytes to one client before it is dropped
  std::size_t max_clients = 64;       // connections at once (handshaking, open or HTTP)
  std::size_t max_per_address = 8;    // of them from one IPv4 address
  int handshake_timeout_ms = 5000;    // from accept: a connection without a complete request is dropped
  int idle_timeout_ms = 30000;        // an open client silent this long is closed (0: never)
};

class Server {
 public:
  // Binds and listens. Throws BindError.
  explicit Server(const ServerOptions& options);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  int port() const { return port_; }
  // One round: waits up to timeout_ms for socket events or wake(), then handles them.
  void poll(Handler& handler, int timeout_ms);
  // Queues a whole message for an open client; false if it is not open, or if the message would
  // take its unsent bytes above max_pending (the client is then dropped).
  bool send(ClientId client, Opcode opcode, const std::uint8_t* data, std::size_t size);
  bool sendText(ClientId client, const std::string& text);
  // Two-part binary message (header + body), without joining them first.
  bool sendBinary(ClientId client, const std::uint8_t* head, std::size_t head_size, const std::uint8_t* body,
                  std::size_t body_size);
  std::size_t pendingBytes(ClientId client) const;
  // The target of an open client's upgrade request ("/", "/?rate=100"); empty if unknown.
  std::string target(ClientId client) const;
  // Starts the closing handshake with a client (it is dropped after its close or a timeout).
  void close(ClientId client, std::uint16_t code, const std::string& reason);
  // Closes every client and waits up to timeout_ms for the close frames to leave.
  void shutdown(Handler& handler, int timeout_ms);
  std::size_t openClients() const;
  std::size_t connections() const { return connections_.size(); }
  // Thread-safe and async-signal-safe.
  void wake();

 private:
  struct Connection;
  void accept(Handler& handler);
  void readFrom(ClientId id, Connection& c, Handler& handler);
  void flush(Connection& c);
  bool room(Connection& c, std::size_t bytes);
  void drop(ClientId id, Handler& handler);
  void answerHttp(Connection& c, const HttpResponse& r, bool head_only);
  void sweep(Handler& handler);

  int listen_fd_ = -1;
  int wake_fd_ = -1;
  int port_ = 0;
  ServerOptions options_;
  ClientId next_id_ = 1;
  std::map<ClientId, std::unique_ptr<Connection>> connections_;
  std::map<std::uint32_t, std::size_t> per_address_;  // connections by peer address
};

}  // namespace singularis::websocket
