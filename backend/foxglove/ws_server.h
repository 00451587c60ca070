// A WebSocket server on one thread of its own: the transport under the
// Foxglove server (server.h), nothing Foxglove-specific. websocketpp over
// standalone asio; this header names neither, and ws_server.cpp is compiled
// as C++17 (websocketpp 0.8.2 does not build as C++20).
//
//   WsServer ws(options, handlers);   // binds and listens now (throws std::system_error)
//   ws.start();                       // the I/O thread; every handler runs there
//   ws.post([&] { ws.send_text(id, "..."); });  // from any thread
//
// Connection ids are never reused. send_*, buffered, close and connections
// must be called on the I/O thread (a handler, or a function given to post).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace s2c::foxglove {

struct WsOptions {
  std::string host = "127.0.0.1";  // an IPv4 address
  uint16_t port = 0;               // 0: a free port
  // The subprotocol a client must offer; it is the one selected. A client
  // that offers none of it is refused at the handshake (HTTP 400).
  std::string subprotocol;
  size_t max_message_bytes = size_t(1) << 20;  // a bigger client message closes it
};

struct WsHandlers {
  std::function<void(int64_t id, const std::string& peer)> open;
  std::function<void(int64_t id, const std::string& why)> close;
  std::function<void(int64_t id, const std::string& text)> text;
  std::function<void(int64_t id, const std::string& bytes)> binary;
  std::function<void(const std::string& line)> log;  // a refused handshake, a failed write
};

class WsServer {
 public:
  WsServer(const WsOptions& options, WsHandlers handlers);
  ~WsServer();
  WsServer(const WsServer&) = delete;
  WsServer& operator=(const WsServer&) = delete;

  uint16_t port() const;
  void start();
  // Runs fn on the I/O thread (in order of posting); dropped after stop().
  void post(std::function<void()> fn);
  // Closes every connection (after what is queued to it is written), waits up
  // to `grace_ms` for the closing handshakes, and ends the I/O thread.
  void stop(int grace_ms = 1000);

  // I/O thread only. False when the connection is gone or the write failed.
  bool send_text(int64_t id, const std::string& text);
  bool send_binary(int64_t id, const std::string& bytes);
  // Bytes queued to a connection and not yet written to its socket (0 when gone).
  size_t buffered(int64_t id) const;
  // Starts the closing handshake (code 1008, policy violation, or 1001 going away).
  void close(int64_t id, const std::string& reason, bool policy = true);
  std::vector<int64_t> connections() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace s2c::foxglove
