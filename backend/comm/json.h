// Every s2c LCM message as JSON, and back: what `s2c lcm echo` prints and a
// tool or test can turn into bytes again.
//
//   auto j = comm::to_json(buf.data(), buf.size());          // type from the fingerprint
//   auto j = comm::to_json(buf.data(), buf.size(), "trial_state_t");
//   std::cout << comm::json_line(j) << '\n';                 // one line
//   auto bytes = comm::from_json(j, "trial_state_t");        // == buf
//
// One field list per type (json.cpp) drives both directions, in the .lcm
// file's order and with its names (length fields such as njoint included).
// Numbers: integers exactly (int64 too); float fields as the shortest decimal
// that reads back as the same float ("0.1", not 0.10000000149011612); a
// non-finite float as the string "NaN", "Infinity" or "-Infinity" (JSON has
// no such numbers; a NaN's sign and payload are not kept); booleans as true/false; fixed and variable arrays as
// arrays; nested types as objects. Bytes that are not a valid message of the
// type never crash: they raise DecodeError with the reason.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "backend/comm/messages.h"

namespace s2c::comm {

using Json = nlohmann::ordered_json;

// A message type of the vocabulary (assets/lcmtypes/*.lcm).
struct MessageType {
  std::string name;     // "trial_state_t"
  int64_t fingerprint;  // T::getHash()
};
// All of them, nested-only types (player_state_t, link_health_t, ...) included.
const std::vector<MessageType>& message_types();
// The type whose fingerprint starts the buffer; "" when none does.
std::string type_of(const void* data, size_t size);

// Why bytes did not become JSON; what() is one line naming the type, the
// size and the reason.
class DecodeError : public std::runtime_error {
 public:
  DecodeError(DecodeStatus status, const std::string& what) : std::runtime_error(what), status_(status) {}
  DecodeStatus status() const { return status_; }

 private:
  DecodeStatus status_;
};

// Decodes an encoded message (fingerprint included) as `type`, or as the type
// its fingerprint names when `type` is "". Throws DecodeError when the buffer
// is too short, of an unknown or other type, truncated, longer than the
// message, inconsistent in its lengths, or holds a string that is not text
// (NUL or invalid UTF-8); std::invalid_argument for an unknown type name.
Json to_json(const void* data, size_t size, const std::string& type = "");

// Typed: the message as JSON.
Json to_json(const s2c_lcm::trial_state_t& m);
Json to_json(const s2c_lcm::round_event_t& m);
Json to_json(const s2c_lcm::console_status_t& m);
Json to_json(const s2c_lcm::operator_cmd_t& m);
Json to_json(const s2c_lcm::robot_state_t& m);
Json to_json(const s2c_lcm::robot_cmd_t& m);
Json to_json(const s2c_lcm::tracker_pose_t& m);
Json to_json(const s2c_lcm::player_state_t& m);
Json to_json(const s2c_lcm::filter_record_t& m);
Json to_json(const s2c_lcm::link_health_t& m);
Json to_json(const s2c_lcm::job_status_t& m);
Json to_json(const s2c_lcm::bus_clients_t& m);
Json to_json(const s2c_lcm::bus_client_t& m);

// The encoded message of `type` that `j` describes (every field required, no
// others, each of its kind and range). Throws InputError naming the field.
std::vector<uint8_t> from_json(const Json& j, const std::string& type);

// The JSON Schema (draft 2020-12) of what to_json writes for `type`: an
// object with every field required and no others, integers with their
// range, fixed arrays with their length; what an MCAP file's or a Foxglove
// channel's "jsonschema" encoding carries. std::invalid_argument for an
// unknown type name.
Json json_schema(const std::string& type);

// `j` on one line (no spaces); strings stay UTF-8.
std::string json_line(const Json& j);

// A float as JSON the way to_json writes it (shortest round-trip decimal, or
// "NaN" / "Infinity" / "-Infinity"), and back.
Json float_json(float f);
// `where` and `field` name the value in the InputError a non-float raises.
float json_float(const Json& j, const std::string& where, const std::string& field);

}  // namespace s2c::comm
