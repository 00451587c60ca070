// The server side of LCM's TCP transport (tcpq://), bridged to a Bus.
//
//   comm::Bus bus("udpm://239.255.76.67:7667?ttl=1");
//   comm::RelayOptions o;                 // 127.0.0.1:7700, the viewer channels
//   comm::Relay relay(bus, o);            // listens now; serves on its own thread
//   bus.start_receive_thread();           // or any loop calling bus.handle()
//
// Any liblcm program then reaches the bus with lcm::LCM("tcpq://HOST:PORT")
// (`s2c ui --lcm tcpq://...`, `s2c ctl ... --lcm tcpq://...`). liblcm 1.3.1
// ships that client but no server; this is one, written from the protocol.
//
// The protocol (every integer a big-endian uint32):
//   handshake: the client sends MAGIC_CLIENT and its version, the server
//              answers MAGIC_SERVER and its version;
//   client -> server: SUBSCRIBE or UNSUBSCRIBE, length, channel pattern;
//                     PUBLISH, length, channel, length, payload;
//   server -> client: PUBLISH, length, channel, length, payload.
// A client's patterns are the regular expressions it gave lcm subscribe(),
// matched here as liblcm does ("^" + pattern + "$"); the client matches every
// message against its own handlers again, so the server may send a superset:
// a pattern std::regex cannot read matches every channel here.
//
// What a client gets: the bus's messages on channels that match the relay's
// allow list or its read-only list, AND one of the client's patterns. What it
// may publish: channels on the allow list and not on the read-only list
// (anything else is refused, logged once per client and channel, and the
// connection kept). A remote client's message is published
// on the bus as-is (operator commands stay signed by their sender: the
// console verifies the HMAC, the relay needs no key); it comes back to remote
// clients, the sender included, only through the bus, so only to those that
// subscribed to it - the semantics of LCM's own tcpq server.
//
// The bus is never slowed: the bus handler only appends a shared copy of the
// message to each matching client's queue (bounded by queue_bytes) and wakes
// the relay's thread, which writes to non-blocking sockets under poll(). A
// client whose queue would pass queue_bytes (stalled, or too slow for what it
// subscribed to) is dropped and logged; the others are not delayed. A client
// that connects and does not complete the handshake within handshake_ms is
// closed (dropped_bad); it never holds up the others.
//
// Who is connected: every status_ms, and when a client completes its
// handshake, subscribes or unsubscribes, or goes, the relay publishes a bus_clients_t on BUS_CLIENTS
// (server "relay"; per client its peer, patterns, queue, messages sent and
// lag: the age of the oldest message still queued for it). `s2c lcm spy` and
// the UI's link-health panel show it (docs/UI.md).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "backend/comm/messages.h"

namespace s2c::comm {

class Bus;

// A remote viewer's channels (s2c ui) and the operator's commands (s2c ui,
// s2c ctl): not the robot's, tracker or filter streams.
std::vector<std::string> relay_default_allow();
// Channels clients may receive but never publish: the servers' own reports
// (BUS_CLIENTS: who is connected, for the remote UI's link panel), which a
// client must not be able to forge.
std::vector<std::string> relay_default_read_only();

struct RelayOptions {
  // HOST:PORT, HOST an IPv4 address or "localhost"; port 0 picks a free port
  // (tests). Another address than loopback only when the operator names it.
  std::string listen = "127.0.0.1:7700";
  // Channel patterns (ECMAScript regular expressions matching the whole
  // channel name) bounding what any client may receive or publish.
  std::vector<std::string> allow = relay_default_allow();
  // Channel patterns clients may receive (when subscribed) but not publish,
  // on top of `allow`; a channel matching both is read-only.
  std::vector<std::string> read_only = relay_default_read_only();
  int64_t queue_bytes = int64_t(4) << 20;          // per client, bytes waiting to be written
  int64_t max_message_bytes = int64_t(16) << 20;   // a bigger frame from a client drops it
  // A client that has not sent its handshake this long after connecting is
  // closed (100..600000 ms).
  int64_t handshake_ms = 5000;
  // Period of the BUS_CLIENTS status message (0: never, also not on events).
  int64_t status_ms = 1000;
  // One line per event (a client connects, is dropped, is refused a channel).
  // Default: stderr, prefixed "s2c lcm relay: ".
  std::function<void(const std::string&)> log;
  // Names the flags in errors ("--listen", "--allow", "--queue-bytes").
  std::string where_listen = "--listen", where_allow = "--allow", where_queue = "--queue-bytes",
              where_read_only = "--read-only";
};

struct RelayStats {
  int64_t clients = 0;           // connected now (handshake done)
  int64_t accepted = 0;          // connections accepted so far
  int64_t dropped_slow = 0;      // dropped: queue over queue_bytes
  int64_t dropped_bad = 0;       // dropped: bad magic, bad frame, too large, no handshake in time
  int64_t status_published = 0;  // BUS_CLIENTS messages published
  int64_t disconnected = 0;      // closed by the client
  int64_t bus_messages = 0;      // seen on the bus (any channel)
  int64_t forwarded = 0;         // message copies queued for clients
  int64_t forwarded_bytes = 0;
  int64_t sent = 0;              // message copies fully written to sockets
  int64_t published = 0;         // client messages published on the bus
  int64_t refused = 0;           // client messages on channels not allowed
  int64_t publish_failures = 0;  // the bus refused a client's message
  int64_t max_handler_us = 0;    // longest time the bus handler took
};

struct RelayClientInfo {
  int64_t id = 0;
  std::string peer;                        // address:port
  std::vector<std::string> subscriptions;  // the client's patterns
  int64_t queued_bytes = 0;                // waiting to be written
  int64_t sent = 0, published = 0, refused = 0;
  int64_t last_lag_us = 0, max_lag_us = 0;  // bus handler to the last byte written
  int64_t connected_utime = 0;              // wall clock at accept (us since the Unix epoch)
  int64_t lag_us = 0;  // age now of the oldest message still queued for it (0: none queued)
};

class Relay {
 public:
  // Binds and listens now and starts serving. Throws InputError naming the
  // flag for a bad listen address, a port in use, a bad allow pattern or a
  // queue size out of range. The bus must outlive the Relay (declare it first).
  Relay(Bus& bus, RelayOptions options);
  ~Relay();
  Relay(const Relay&) = delete;
  Relay& operator=(const Relay&) = delete;

  uint16_t port() const;        // the bound port (the real one when 0 was asked)
  std::string address() const;  // "HOST:PORT" bound
  RelayStats stats() const;
  std::vector<RelayClientInfo> clients() const;  // handshake done
  // The BUS_CLIENTS message as it would be published now.
  s2c_lcm::bus_clients_t bus_clients() const;
  // Closes every client and the listening socket (also done by the destructor).
  void stop();

  // tcpq wire constants.
  static constexpr uint32_t kMagicServer = 0x287617fa;
  static constexpr uint32_t kMagicClient = 0x287617fb;
  static constexpr uint32_t kVersion = 0x0100;
  static constexpr uint32_t kPublish = 1, kSubscribe = 2, kUnsubscribe = 3;

 private:
  struct Core;
  std::shared_ptr<Core> core_;  // shared with the bus handler, which may outlive the Relay
  Bus& bus_;
  int64_t sub_id_ = 0;
};

}  // namespace s2c::comm
