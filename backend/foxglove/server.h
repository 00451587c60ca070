// A Foxglove WebSocket server on the LCM bus: `s2c foxglove` (docs/UI.md,
// "Watching a trial in Foxglove").
//
//   comm::Bus bus("udpm://239.255.76.67:7667?ttl=1");
//   foxglove::ServerOptions o;            // 127.0.0.1:8765
//   foxglove::Server server(bus, o);      // listens now; serves on its own thread
//   bus.start_receive_thread();           // or any loop calling bus.handle()
//
// Every channel seen on the bus whose messages decode as an s2c type (the
// type from the fingerprint, comm::type_of) is advertised with encoding
// "json", schemaName the LCM type and schema comm::json_schema(type); each of
// its messages goes as comm::json_line(to_json(...)) in a Message Data frame,
// timestamped with its LCM receive time, to the clients subscribed. A channel
// whose type changes is unadvertised and advertised again under a new id.
// From TRIAL_STATE the server derives /s2c/scene (foxglove.SceneUpdate) and
// /s2c/filter (scene.h), advertised from the start and timestamped with the
// console's clock. Clients only read: a request the server does not serve
// (publishing, parameters, services, a bad subscribe) is answered with a
// status message and the connection kept.
//
// The bus is never slowed: its handler only copies the message for the
// server's thread (bounded by backlog_bytes; beyond that messages are dropped
// and counted). A client whose queue of unwritten bytes would pass
// queue_bytes is dropped and logged; the others are not delayed.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "backend/foxglove/scene.h"

namespace s2c::comm {
class Bus;
}

namespace s2c::foxglove {

struct ServerOptions {
  // An IPv4 address or "localhost"; another address than loopback only when
  // the operator names it.
  std::string listen = "127.0.0.1";
  int64_t port = 8765;  // 0: a free port (tests)
  int64_t queue_bytes = int64_t(4) << 20;     // per client, bytes waiting to be written
  int64_t backlog_bytes = int64_t(64) << 20;  // bus messages waiting for the server's thread
  SceneOptions scene;
  std::string name = "s2c";  // serverInfo's name
  // One line per event (a client connects, is dropped, a channel is
  // advertised, a channel does not decode). Default: stderr, "s2c foxglove: ".
  std::function<void(const std::string&)> log;
  // Name the flags in errors.
  std::string where_listen = "--listen", where_port = "--port", where_queue = "--queue-bytes";
};

struct ServerStats {
  int64_t clients = 0;          // connected now
  int64_t accepted = 0;         // connections so far
  int64_t dropped_slow = 0;     // dropped: queue over queue_bytes
  int64_t disconnected = 0;     // closed by the client
  int64_t channels = 0;         // advertised now (the two derived ones included)
  int64_t bus_messages = 0;     // taken from the bus
  int64_t undecoded = 0;        // of no s2c type, or not decoding as theirs
  int64_t backlog_dropped = 0;  // not taken: the server's thread was behind by backlog_bytes
  int64_t sent = 0;             // Message Data frames queued to clients
  int64_t sent_bytes = 0;
  int64_t bad_requests = 0;     // client requests answered with a warning or error status
};

class Server {
 public:
  // Binds, listens and starts serving. Throws InputError naming the flag for
  // a bad listen address, a port out of range or in use, a queue size out of
  // range. The bus must outlive the Server (declare it first).
  Server(comm::Bus& bus, ServerOptions options);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  uint16_t port() const;
  std::string address() const;  // "HOST:PORT" bound
  ServerStats stats() const;
  // Closes every client (after what is queued to it) and stops (also done by the destructor).
  void stop();

 private:
  struct Core;
  std::shared_ptr<Core> core_;  // shared with the bus handler
  comm::Bus& bus_;
  int64_t sub_id_ = 0;
};

}  // namespace s2c::foxglove
