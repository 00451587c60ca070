// The s2c LCM vocabulary in one include: every generated message type
// (assets/lcmtypes/*.lcm, package s2c_lcm), the channel names, and the helpers
// that keep a message's length fields consistent with its vectors.
//
// Generated classes have no constructors: always value-initialize them
// (`s2c_lcm::trial_state_t m{};`), otherwise scalar fields hold garbage.
#pragma once

#include <chrono>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "backend/base/text.h"
#include "s2c_lcm/bus_client_t.hpp"
#include "s2c_lcm/bus_clients_t.hpp"
#include "s2c_lcm/console_status_t.hpp"
#include "s2c_lcm/filter_record_t.hpp"
#include "s2c_lcm/job_status_t.hpp"
#include "s2c_lcm/link_health_t.hpp"
#include "s2c_lcm/operator_cmd_t.hpp"
#include "s2c_lcm/player_state_t.hpp"
#include "s2c_lcm/robot_cmd_t.hpp"
#include "s2c_lcm/robot_state_t.hpp"
#include "s2c_lcm/round_event_t.hpp"
#include "s2c_lcm/tracker_pose_t.hpp"
#include "s2c_lcm/trial_state_t.hpp"

namespace s2c::comm {

// Channel names (one message type per channel; see docs/CONSOLE.md).
namespace channel {
inline constexpr const char* kTrialState = "TRIAL_STATE";        // trial_state_t, console, every tick
inline constexpr const char* kRoundEvent = "ROUND_EVENT";        // round_event_t, console
inline constexpr const char* kConsoleStatus = "CONSOLE_STATUS";  // console_status_t, console, 1 Hz
inline constexpr const char* kOperatorCmd = "OPERATOR_CMD";      // operator_cmd_t, UI / s2c ctl
inline constexpr const char* kRobotState = "ROBOT_STATE";        // robot_state_t, robot or twin
inline constexpr const char* kRobotCmd = "ROBOT_CMD";            // robot_cmd_t, console
inline constexpr const char* kTrackerPose = "TRACKER_POSE";      // tracker_pose_t, tracker bridge or twin
inline constexpr const char* kBusClients = "BUS_CLIENTS";        // bus_clients_t, s2c lcm relay / s2c foxglove, 1 Hz
}  // namespace channel

// Now as a message's utime: microseconds since the Unix epoch.
inline int64_t utime_now() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// A remote client (bus_clients_t) whose lag passes this is marked "!" by
// `s2c lcm spy` and the UI's link-health panel: at 50 Hz, 25 states behind.
inline constexpr float kBusClientLagWarnMs = 500;

// The message type name ("trial_state_t") carried on a known channel, or ""
// for a channel outside the vocabulary. Lets a log reader pick the decoder.
std::string channel_type(const std::string& channel);

// Big-endian fingerprint in the first 8 bytes of an encoded message (0 when
// the buffer is shorter than 8 bytes).
int64_t fingerprint_of(const void* data, size_t size);

// ---- length fields -------------------------------------------------------
// lcm-gen encodes a variable array using its length field (njoint, nhmac, ...),
// not the vector's size; a mismatch would read past the vector. The vectors
// are authoritative: sync_lengths sets every length field from its vector
// (recursively) and lengths_consistent checks them without changing anything.
// Bus::publish and LogWriter::write apply these, so callers only fill vectors.

namespace detail {
template <class V>
int16_t len16(const V& v, const char* field) {
  if (v.size() > static_cast<size_t>(std::numeric_limits<int16_t>::max()))
    throw std::length_error(std::string("LCM message: ") + field + " has " +
                            std::to_string(v.size()) + " elements (at most 32767)");
  return static_cast<int16_t>(v.size());
}
}  // namespace detail

inline void sync_lengths(s2c_lcm::trial_state_t& m) {
  m.njoint = detail::len16(m.joint_position, "joint_position");
  if (m.proposed.size() != m.executed.size())
    throw std::length_error("trial_state_t: proposed has " + std::to_string(m.proposed.size()) +
                            " elements but executed has " + std::to_string(m.executed.size()));
  m.naction = detail::len16(m.proposed, "proposed");
}
inline void sync_lengths(s2c_lcm::console_status_t& m) {
  m.nmethod = detail::len16(m.methods, "methods");
  m.nlink = detail::len16(m.links, "links");
  m.njob = detail::len16(m.jobs, "jobs");
}
inline void sync_lengths(s2c_lcm::operator_cmd_t& m) { m.nhmac = detail::len16(m.hmac, "hmac"); }
inline void sync_lengths(s2c_lcm::bus_client_t& m) { m.nchannel = detail::len16(m.channels, "channels"); }
inline void sync_lengths(s2c_lcm::bus_clients_t& m) {
  for (auto& c : m.clients) sync_lengths(c);
  m.nclient = detail::len16(m.clients, "clients");
}
// Types without variable arrays: nothing to do.
template <class T>
void sync_lengths(T&) {}

inline bool lengths_consistent(const s2c_lcm::trial_state_t& m) {
  return m.njoint >= 0 && static_cast<size_t>(m.njoint) == m.joint_position.size() &&
         m.naction >= 0 && static_cast<size_t>(m.naction) == m.proposed.size() &&
         static_cast<size_t>(m.naction) == m.executed.size();
}
inline bool lengths_consistent(const s2c_lcm::console_status_t& m) {
  return m.nmethod >= 0 && static_cast<size_t>(m.nmethod) == m.methods.size() && m.nlink >= 0 &&
         static_cast<size_t>(m.nlink) == m.links.size() && m.njob >= 0 &&
         static_cast<size_t>(m.njob) == m.jobs.size();
}
inline bool lengths_consistent(const s2c_lcm::operator_cmd_t& m) {
  return m.nhmac >= 0 && static_cast<size_t>(m.nhmac) == m.hmac.size();
}
inline bool lengths_consistent(const s2c_lcm::bus_client_t& m) {
  return m.nchannel >= 0 && static_cast<size_t>(m.nchannel) == m.channels.size();
}
inline bool lengths_consistent(const s2c_lcm::bus_clients_t& m) {
  if (m.nclient < 0 || static_cast<size_t>(m.nclient) != m.clients.size()) return false;
  for (const auto& c : m.clients)
    if (!lengths_consistent(c)) return false;
  return true;
}
template <class T>
bool lengths_consistent(const T&) {
  return true;
}

// ---- text fields ---------------------------------------------------------
// Strings from the network must be text: no NUL byte (lcm-gen sizes a string
// by size() but writes strlen() bytes, so an embedded NUL breaks re-encoding
// it) and valid UTF-8 (JSON, SQLite and terminals downstream expect it).
// texts_valid checks every string field of a message (recursively).

inline bool texts_valid(const s2c_lcm::operator_cmd_t& m) {
  return valid_text(m.sender) && valid_text(m.role) && valid_text(m.method) && valid_text(m.text) &&
         valid_text(m.outcome_override);
}
inline bool texts_valid(const s2c_lcm::tracker_pose_t& m) { return valid_text(m.tracker_id); }
inline bool texts_valid(const s2c_lcm::round_event_t& m) {
  return valid_text(m.method) && valid_text(m.robot_role) && valid_text(m.winner) &&
         valid_text(m.cause) && valid_text(m.fault) && valid_text(m.reason);
}
inline bool texts_valid(const s2c_lcm::trial_state_t& m) {
  return valid_text(m.game) && valid_text(m.method) && valid_text(m.robot_role) &&
         valid_text(m.robot_model);
}
inline bool texts_valid(const s2c_lcm::link_health_t& m) { return valid_text(m.channel); }
inline bool texts_valid(const s2c_lcm::job_status_t& m) {
  return valid_text(m.kind) && valid_text(m.state) && valid_text(m.line);
}
inline bool texts_valid(const s2c_lcm::console_status_t& m) {
  if (!(valid_text(m.state) && valid_text(m.game) && valid_text(m.robot_model) &&
        valid_text(m.armed_method) && valid_text(m.armed_role) && valid_text(m.io_error)))
    return false;
  for (const auto& s : m.methods)
    if (!valid_text(s)) return false;
  for (const auto& l : m.links)
    if (!texts_valid(l)) return false;
  for (const auto& j : m.jobs)
    if (!texts_valid(j)) return false;
  return true;
}
inline bool texts_valid(const s2c_lcm::bus_client_t& m) {
  if (!valid_text(m.peer)) return false;
  for (const auto& s : m.channels)
    if (!valid_text(s)) return false;
  return true;
}
inline bool texts_valid(const s2c_lcm::bus_clients_t& m) {
  if (!(valid_text(m.server) && valid_text(m.listen))) return false;
  for (const auto& c : m.clients)
    if (!texts_valid(c)) return false;
  return true;
}
// Types without strings (robot_state_t, robot_cmd_t, player_state_t,
// filter_record_t): nothing to check. A new type with strings needs an
// overload above; tests/comm/test_bus.cpp checks each one.
template <class T>
bool texts_valid(const T&) {
  return true;
}

// Encodes a message (fingerprint included) after checking its length fields;
// a copy is synced first when they disagree with the vectors.
template <class T>
std::vector<uint8_t> encode(const T& msg) {
  if (!lengths_consistent(msg)) {
    T copy = msg;
    sync_lengths(copy);
    return encode(copy);
  }
  int n = msg.getEncodedSize();
  std::vector<uint8_t> buf(static_cast<size_t>(n));
  if (msg.encode(buf.data(), 0, n) != n)
    throw std::runtime_error(std::string("LCM encode failed for ") + T::getTypeName());
  return buf;
}

// Why a buffer did not decode as T.
enum class DecodeStatus { ok, wrong_type, malformed, bad_text };

// Decodes `data` as T: wrong_type when the fingerprint is not T's, malformed
// when the body does not parse, is shorter or longer than the buffer, or has
// inconsistent lengths; bad_text when it parses but a string holds a NUL
// byte or invalid UTF-8 (`out` is then filled, for a receiver that must still
// act on the non-text fields, as the console does for an e-stop). Never
// throws; `out` is only meaningful when ok or bad_text.
template <class T>
DecodeStatus decode(const void* data, size_t size, T& out) {
  if (size < 8) return DecodeStatus::malformed;
  if (fingerprint_of(data, size) != T::getHash()) return DecodeStatus::wrong_type;
  if (size > static_cast<size_t>(std::numeric_limits<int>::max())) return DecodeStatus::malformed;
  try {
    int n = out.decode(data, 0, static_cast<int>(size));
    if (n < 0 || static_cast<size_t>(n) != size) return DecodeStatus::malformed;
  } catch (const std::exception&) {  // negative or absurd lengths make std::vector/string throw
    return DecodeStatus::malformed;
  }
  if (!lengths_consistent(out)) return DecodeStatus::malformed;
  return texts_valid(out) ? DecodeStatus::ok : DecodeStatus::bad_text;
}

}  // namespace s2c::comm
