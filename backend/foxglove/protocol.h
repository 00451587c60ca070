// The pure parts of the Foxglove WebSocket protocol (subprotocol
// "foxglove.websocket.v1", written from the protocol's specification): the
// server's JSON messages, the binary Message Data frame, the client's
// subscribe / unsubscribe requests and one client's subscriptions.
//
// Server -> client, text: serverInfo, advertise, unadvertise, status.
// Server -> client, binary: opcode 0x01, subscription id (uint32 LE),
//   receive time (uint64 LE, nanoseconds since the epoch), payload.
// Client -> server, text: subscribe {subscriptions: [{id, channelId}]},
//   unsubscribe {subscriptionIds: [...]}; any other op is answered with a
//   status (this server offers no capabilities: no client publishing,
//   parameters, services or assets).
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "backend/comm/json.h"

namespace s2c::foxglove {

using comm::Json;

inline constexpr const char* kSubprotocol = "foxglove.websocket.v1";

struct Channel {
  uint32_t id = 0;
  std::string topic;
  std::string encoding = "json";
  std::string schema_name;
  std::string schema;  // the JSON Schema as text (schemaEncoding "jsonschema")
};

enum class Level { info = 0, warning = 1, error = 2 };

Json server_info(const std::string& name, const std::string& session_id);
Json advertise(const std::vector<Channel>& channels);
Json unadvertise(const std::vector<uint32_t>& channel_ids);
Json status(Level level, const std::string& message);

// The binary Message Data frame.
std::string message_data(uint32_t subscription_id, uint64_t timestamp_ns, std::string_view payload);

struct Subscription {
  uint32_t id = 0;          // chosen by the client
  uint32_t channel_id = 0;  // an advertised channel
};

// One request of a client, as parsed.
struct ClientRequest {
  enum Kind { subscribe, unsubscribe } kind = subscribe;
  std::vector<Subscription> subscriptions;  // subscribe
  std::vector<uint32_t> subscription_ids;   // unsubscribe
};

// The request a text message holds, or the reason it is not one this server
// serves (one line, for a status message): not JSON, no "op", an op not
// offered, a field missing or of the wrong kind, an id not a uint32.
struct ParsedRequest {
  std::optional<ClientRequest> request;
  std::string error;
};
ParsedRequest parse_request(std::string_view text);

// One client's subscriptions. apply() takes what it can of a request and
// returns one warning per part it refused: a channel not advertised, a
// subscription id already in use, an unsubscribe of an id not subscribed.
class Subscriptions {
 public:
  // Applies a subscribe or unsubscribe request; returns a warning per part
  // refused. `added` (when given) receives the (subscription id, channel id)
  // of every subscription the request made.
  std::vector<std::string> apply(const ClientRequest& r, const std::map<uint32_t, Channel>& advertised,
                                 std::vector<std::pair<uint32_t, uint32_t>>* added = nullptr);
  // The client's subscription ids on a channel.
  std::vector<uint32_t> of_channel(uint32_t channel_id) const;
  // Drops the subscriptions on a channel no longer advertised.
  void forget_channel(uint32_t channel_id);
  size_t size() const { return by_id_.size(); }

 private:
  std::map<uint32_t, uint32_t> by_id_;  // subscription id -> channel id
};

}  // namespace s2c::foxglove
