#include "backend/foxglove/protocol.h"

#include <limits>

namespace s2c::foxglove {

Json server_info(const std::string& name, const std::string& session_id) {
  return Json{{"op", "serverInfo"},
              {"name", name},
              {"capabilities", Json::array()},
              {"supportedEncodings", Json::array()},
              {"metadata", Json::object()},
              {"sessionId", session_id}};
}

Json advertise(const std::vector<Channel>& channels) {
  Json list = Json::array();
  for (const auto& c : channels)
    list.push_back(Json{{"id", c.id},
                        {"topic", c.topic},
                        {"encoding", c.encoding},
                        {"schemaName", c.schema_name},
                        {"schema", c.schema},
                        {"schemaEncoding", "jsonschema"}});
  return Json{{"op", "advertise"}, {"channels", std::move(list)}};
}

Json unadvertise(const std::vector<uint32_t>& channel_ids) {
  return Json{{"op", "unadvertise"}, {"channelIds", channel_ids}};
}

Json status(Level level, const std::string& message) {
  return Json{{"op", "status"}, {"level", int(level)}, {"message", message}};
}

std::string message_data(uint32_t subscription_id, uint64_t timestamp_ns, std::string_view payload) {
  std::string f;
  f.reserve(13 + payload.size());
  f.push_back(char(0x01));
  for (int i = 0; i < 4; ++i) f.push_back(char((subscription_id >> (8 * i)) & 0xff));
  for (int i = 0; i < 8; ++i) f.push_back(char((timestamp_ns >> (8 * i)) & 0xff));
  f.append(payload);
  return f;
}

namespace {

// A uint32 field of `j`; none, with `error` set, when it is missing or not one.
std::optional<uint32_t> u32(const Json& j, const char* field, const std::string& where, std::string& error) {
  if (!j.is_object() || !j.contains(field)) {
    error = where + ": no \"" + field + "\"";
    return std::nullopt;
  }
  const Json& v = j[field];
  constexpr uint64_t kMax = std::numeric_limits<uint32_t>::max();
  const bool ok = v.is_number_unsigned()  ? v.get<uint64_t>() <= kMax
                  : v.is_number_integer() ? v.get<int64_t>() >= 0 && uint64_t(v.get<int64_t>()) <= kMax
                                          : false;
  if (!ok) {
    error = where + ": \"" + field + "\" = " + v.dump() + " is not an integer 0..4294967295";
    return std::nullopt;
  }
  return uint32_t(v.get<uint64_t>());
}

}  // namespace

ParsedRequest parse_request(std::string_view text) {
  ParsedRequest out;
  Json j = Json::parse(text.begin(), text.end(), nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    out.error = "the message is not a JSON object";
    return out;
  }
  if (!j.contains("op") || !j["op"].is_string()) {
    out.error = "the message has no \"op\"";
    return out;
  }
  const std::string op = j["op"].get<std::string>();
  ClientRequest r;
  if (op == "subscribe") {
    r.kind = ClientRequest::subscribe;
    if (!j.contains("subscriptions") || !j["subscriptions"].is_array()) {
      out.error = "subscribe: \"subscriptions\" is not an array";
      return out;
    }
    for (const Json& s : j["subscriptions"]) {
      auto id = u32(s, "id", "subscribe", out.error);
      if (!id) return out;
      auto ch = u32(s, "channelId", "subscribe", out.error);
      if (!ch) return out;
      r.subscriptions.push_back({*id, *ch});
    }
  } else if (op == "unsubscribe") {
    r.kind = ClientRequest::unsubscribe;
    if (!j.contains("subscriptionIds") || !j["subscriptionIds"].is_array()) {
      out.error = "unsubscribe: \"subscriptionIds\" is not an array";
      return out;
    }
    for (const Json& s : j["subscriptionIds"]) {
      Json holder{{"id", s}};
      auto id = u32(holder, "id", "unsubscribe", out.error);
      if (!id) return out;
      r.subscription_ids.push_back(*id);
    }
  } else {
    out.error = "op \"" + op + "\" is not offered by this server (it serves subscribe and unsubscribe)";
    return out;
  }
  out.request = std::move(r);
  return out;
}

std::vector<std::string> Subscriptions::apply(const ClientRequest& r, const std::map<uint32_t, Channel>& advertised,
                                              std::vector<std::pair<uint32_t, uint32_t>>* added) {
  std::vector<std::string> warnings;
  if (r.kind == ClientRequest::subscribe) {
    for (const auto& s : r.subscriptions) {
      if (!advertised.count(s.channel_id)) {
        warnings.push_back("subscribe: channel " + std::to_string(s.channel_id) + " is not advertised");
      } else if (by_id_.count(s.id)) {
        warnings.push_back("subscribe: subscription id " + std::to_string(s.id) + " is already in use");
      } else {
        by_id_[s.id] = s.channel_id;
        if (added) added->emplace_back(s.id, s.channel_id);
      }
    }
  } else {
    for (uint32_t id : r.subscription_ids)
      if (by_id_.erase(id) == 0)
        warnings.push_back("unsubscribe: subscription id " + std::to_string(id) + " is not subscribed");
  }
  return warnings;
}

std::vector<uint32_t> Subscriptions::of_channel(uint32_t channel_id) const {
  std::vector<uint32_t> v;
  for (const auto& [id, ch] : by_id_)
    if (ch == channel_id) v.push_back(id);
  return v;
}

void Subscriptions::forget_channel(uint32_t channel_id) {
  std::erase_if(by_id_, [&](const auto& kv) { return kv.second == channel_id; });
}

}  // namespace s2c::foxglove
