#include "hardware/go2/sport_types.h"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

namespace s2c::go2 {

std::string sport_api_name(int64_t id) {
  switch (id) {
    case sport_api::kDamp: return "Damp";
    case sport_api::kBalanceStand: return "BalanceStand";
    case sport_api::kStopMove: return "StopMove";
    case sport_api::kStandUp: return "StandUp";
    case sport_api::kStandDown: return "StandDown";
    case sport_api::kRecoveryStand: return "RecoveryStand";
    case sport_api::kMove: return "Move";
    default: return "api " + std::to_string(id);
  }
}

std::string move_parameter(const SportVelocity& v) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "{\"x\":%.4f,\"y\":%.4f,\"z\":%.4f}", v.vx, v.vy, v.vyaw);
  return buf;
}

std::optional<SportVelocity> parse_move_parameter(const std::string& text) {
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object()) return std::nullopt;
  double xyz[3];
  const char* keys[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) {
    auto it = j.find(keys[k]);
    if (it == j.end() || !it->is_number()) return std::nullopt;
    xyz[k] = it->get<double>();
    if (!std::isfinite(xyz[k])) return std::nullopt;
  }
  return SportVelocity{xyz[0], xyz[1], xyz[2]};
}

void fill_request(const SportCall& c, SportRequest& out) {
  out = SportRequest{};
  out.header.identity.id = c.id;
  out.header.identity.api_id = c.api_id;
  out.header.lease.id = 0;
  out.header.policy.priority = 0;
  out.header.policy.noreply = c.noreply;
  out.parameter = const_cast<char*>(c.parameter.c_str());  // serialized by dds_write, not kept
  out.binary._length = out.binary._maximum = 0;
  out.binary._buffer = nullptr;
  out.binary._release = false;
}

SportCall read_request(const SportRequest& in) {
  SportCall c;
  c.id = in.header.identity.id;
  c.api_id = in.header.identity.api_id;
  c.parameter = in.parameter ? std::string(in.parameter) : std::string();
  c.noreply = in.header.policy.noreply;
  return c;
}

}  // namespace s2c::go2
