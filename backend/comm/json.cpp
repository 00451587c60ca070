#include "backend/comm/json.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <type_traits>

#include "backend/base/error.h"

namespace s2c::comm {
namespace {

// A boolean field: lcm-gen stores it as int8_t.
struct Bool {
  int8_t& v;
};

// ---- the field lists: one per type, in the .lcm file's order -------------
// tests/comm/test_json.cpp checks them against assets/lcmtypes/*.lcm.

template <class V>
void fields(s2c_lcm::player_state_t& m, V& v) {
  v("position", m.position);
  v("orientation", m.orientation);
  v("yaw", m.yaw);
  v("velocity", m.velocity);
  v("yaw_rate", m.yaw_rate);
  v("margin_solo", m.margin_solo);
  v("margin_coupled", m.margin_coupled);
  v("hull_distance", m.hull_distance);
  v("closing_ema", m.closing_ema);
}
template <class V>
void fields(s2c_lcm::filter_record_t& m, V& v) {
  v("mode", m.mode);
  v("q_hat", m.q_hat);
  v("value", m.value);
  v("threshold", m.threshold);
  v("correction", m.correction);
  v("iterations", m.iterations);
}
template <class V>
void fields(s2c_lcm::job_status_t& m, V& v) {
  v("job_id", m.job_id);
  v("kind", m.kind);
  v("state", m.state);
  v("progress", m.progress);
  v("line", m.line);
}
template <class V>
void fields(s2c_lcm::link_health_t& m, V& v) {
  v("channel", m.channel);
  v("rate_hz", m.rate_hz);
  v("age_ms", m.age_ms);
  v("received", m.received);
  v("rejected", m.rejected);
}
template <class V>
void fields(s2c_lcm::bus_client_t& m, V& v) {
  v("id", m.id);
  v("peer", m.peer);
  v("connected_utime", m.connected_utime);
  v("nchannel", m.nchannel);
  v("channels", m.channels);
  v("queue_bytes", m.queue_bytes);
  v("queue_limit", m.queue_limit);
  v("sent", m.sent);
  v("refused", m.refused);
  v("lag_ms", m.lag_ms);
}
template <class V>
void fields(s2c_lcm::bus_clients_t& m, V& v) {
  v("utime", m.utime);
  v("server", m.server);
  v("listen", m.listen);
  v("accepted", m.accepted);
  v("dropped_slow", m.dropped_slow);
  v("dropped_bad", m.dropped_bad);
  v("nclient", m.nclient);
  v("clients", m.clients);
}
template <class V>
void fields(s2c_lcm::trial_state_t& m, V& v) {
  v("utime", m.utime);
  v("session_id", m.session_id);
  v("round_id", m.round_id);
  v("phase", m.phase);
  v("tick", m.tick);
  v("clock_s", m.clock_s);
  v("time_left_s", m.time_left_s);
  v("countdown_s", m.countdown_s);
  v("game", m.game);
  v("method", m.method);
  v("robot_role", m.robot_role);
  v("robot_model", m.robot_model);
  v("robot", m.robot);
  v("human", m.human);
  v("njoint", m.njoint);
  v("joint_position", m.joint_position);
  v("naction", m.naction);
  v("proposed", m.proposed);
  v("executed", m.executed);
  v("filter", m.filter);
  v("rounds_played", m.rounds_played);
  v("robot_wins", m.robot_wins);
  v("human_wins", m.human_wins);
  v("draws", m.draws);
  v("robot_safe_rounds", m.robot_safe_rounds);
  v("touchdowns", m.touchdowns);
  v("timeouts", m.timeouts);
  v("human_speed", m.human_speed);
  v("human_peak_speed", m.human_peak_speed);
  v("human_peak_accel", m.human_peak_accel);
  v("interventions", m.interventions);
}
template <class V>
void fields(s2c_lcm::round_event_t& m, V& v) {
  v("utime", m.utime);
  v("session_id", m.session_id);
  v("round_id", m.round_id);
  v("kind", m.kind);
  v("method", m.method);
  v("robot_role", m.robot_role);
  v("winner", m.winner);
  v("cause", m.cause);
  v("fault", m.fault);
  v("reason", m.reason);
  v("robot_safe", Bool{m.robot_safe});
  v("duration_s", m.duration_s);
  v("human_peak_speed", m.human_peak_speed);
  v("human_peak_accel", m.human_peak_accel);
  v("interventions", m.interventions);
}
template <class V>
void fields(s2c_lcm::console_status_t& m, V& v) {
  v("utime", m.utime);
  v("session_id", m.session_id);
  v("state", m.state);
  v("game", m.game);
  v("robot_model", m.robot_model);
  v("nmethod", m.nmethod);
  v("methods", m.methods);
  v("armed_method", m.armed_method);
  v("armed_role", m.armed_role);
  v("twin", Bool{m.twin});
  v("hmac_required", Bool{m.hmac_required});
  v("nlink", m.nlink);
  v("links", m.links);
  v("tick_median_us", m.tick_median_us);
  v("tick_p99_us", m.tick_p99_us);
  v("tick_max_us", m.tick_max_us);
  v("period_jitter_us", m.period_jitter_us);
  v("overruns", m.overruns);
  v("commands_accepted", m.commands_accepted);
  v("commands_rejected", m.commands_rejected);
  v("njob", m.njob);
  v("jobs", m.jobs);
  v("io_errors", m.io_errors);
  v("io_error", m.io_error);
  v("action_faults", m.action_faults);
  v("estops", m.estops);
}
template <class V>
void fields(s2c_lcm::operator_cmd_t& m, V& v) {
  v("utime", m.utime);
  v("session_id", m.session_id);
  v("seq", m.seq);
  v("sender", m.sender);
  v("command", m.command);
  v("role", m.role);
  v("method", m.method);
  v("round_id", m.round_id);
  v("text", m.text);
  v("outcome_override", m.outcome_override);
  v("human_cmd", m.human_cmd);
  v("nhmac", m.nhmac);
  v("hmac", m.hmac);
}
template <class V>
void fields(s2c_lcm::robot_state_t& m, V& v) {
  v("utime", m.utime);
  v("tick", m.tick);
  v("q", m.q);
  v("dq", m.dq);
  v("tau_est", m.tau_est);
  v("quaternion", m.quaternion);
  v("gyroscope", m.gyroscope);
  v("accelerometer", m.accelerometer);
  v("foot_force", m.foot_force);
  v("battery_voltage", m.battery_voltage);
  v("mode", m.mode);
}
template <class V>
void fields(s2c_lcm::robot_cmd_t& m, V& v) {
  v("utime", m.utime);
  v("seq", m.seq);
  v("mode", m.mode);
  v("q", m.q);
  v("dq", m.dq);
  v("kp", m.kp);
  v("kd", m.kd);
  v("tau_ff", m.tau_ff);
}
template <class V>
void fields(s2c_lcm::tracker_pose_t& m, V& v) {
  v("utime", m.utime);
  v("tracker_id", m.tracker_id);
  v("position", m.position);
  v("orientation", m.orientation);
  v("valid", Bool{m.valid});
}

template <class T>
constexpr bool is_message_v = std::is_class_v<T> && !std::is_same_v<T, std::string>;

// ---- message -> JSON --------------------------------------------------------

struct Writer {
  Json& out;
  template <class T>
  void operator()(const char* name, T&& x) {
    out[name] = value(x);
  }

  static Json value(Bool b) { return Json(b.v != 0); }
  static Json value(float f) { return float_json(f); }
  static Json value(std::string& s) { return Json(s); }
  template <class T, size_t N>
  static Json value(T (&a)[N]) {
    Json arr = Json::array();
    for (size_t i = 0; i < N; ++i) arr.push_back(value(a[i]));
    return arr;
  }
  template <class T>
  static Json value(std::vector<T>& a) {
    Json arr = Json::array();
    for (auto& x : a) arr.push_back(value(x));
    return arr;
  }
  template <class T>
  static Json value(T& x) {
    if constexpr (std::is_integral_v<T>) {
      return Json(static_cast<int64_t>(x));
    } else {
      static_assert(is_message_v<T>);
      Json obj = Json::object();
      Writer w{obj};
      fields(x, w);
      return obj;
    }
  }
};

template <class T>
Json message_json(const T& msg) {
  T copy = msg;  // the field lists take non-const references (shared with the reader)
  return Writer::value(copy);
}

// ---- the JSON schema of a type -----------------------------------------------

struct SchemaWriter {
  Json& properties;
  Json& required;
  template <class T>
  void operator()(const char* name, T&& x) {
    properties[name] = value(x);
    required.push_back(name);
  }

  static Json value(Bool) { return Json{{"type", "boolean"}}; }
  static Json value(float) {
    return Json{{"type", "number"},
                {"description", "float32; a non-finite value is the string \"NaN\", \"Infinity\" or \"-Infinity\""}};
  }
  static Json value(std::string&) { return Json{{"type", "string"}}; }
  template <class T, size_t N>
  static Json value(T (&a)[N]) {
    return Json{{"type", "array"}, {"items", value(a[0])}, {"minItems", N}, {"maxItems", N}};
  }
  template <class T>
  static Json value(std::vector<T>&) {
    T probe{};
    return Json{{"type", "array"}, {"items", value(probe)}};
  }
  template <class T>
  static Json value(T& x) {
    if constexpr (std::is_integral_v<T>) {
      using L = std::numeric_limits<T>;
      return Json{{"type", "integer"}, {"minimum", int64_t(L::min())}, {"maximum", int64_t(L::max())}};
    } else {
      static_assert(is_message_v<T>);
      Json obj{{"type", "object"}, {"properties", Json::object()}, {"required", Json::array()}};
      SchemaWriter w{obj["properties"], obj["required"]};
      fields(x, w);
      obj["additionalProperties"] = false;
      return obj;
    }
  }
};

template <class T>
Json message_schema() {
  T probe{};
  Json s = SchemaWriter::value(probe);
  Json out{{"title", T::getTypeName()}};
  for (auto it = s.begin(); it != s.end(); ++it) out[it.key()] = it.value();
  return out;
}

// ---- JSON -> message --------------------------------------------------------

// The field names of a type, in order.
struct Names {
  std::vector<std::string> names;
  template <class U>
  void operator()(const char* n, U&&) {
    names.emplace_back(n);
  }
};

struct Reader {
  const Json& in;
  std::string type, path;  // for error messages: "trial_state_t", "robot."
  size_t seen = 0;

  [[noreturn]] void bad(const std::string& field, const Json& v, const std::string& expected) const {
    throw_input(type, field, v.dump(-1, ' ', false, Json::error_handler_t::replace), expected);
  }

  template <class T>
  void operator()(const char* name, T&& x) {
    const std::string field = path + name;
    auto it = in.find(name);
    if (it == in.end()) throw_input(type, field, "(missing)", "every field of " + type);
    ++seen;
    read(field, *it, x);
  }

  void read(const std::string& f, const Json& v, Bool b) const {
    if (!v.is_boolean()) bad(f, v, "true or false");
    b.v = v.get<bool>() ? 1 : 0;
  }
  void read(const std::string& f, const Json& v, float& x) const { x = json_float(v, type, f); }
  void read(const std::string& f, const Json& v, std::string& s) const {
    if (!v.is_string()) bad(f, v, "a string");
    s = v.get<std::string>();
    if (!valid_text(s)) bad(f, v, "text without NUL bytes");
  }
  template <class T, size_t N>
  void read(const std::string& f, const Json& v, T (&a)[N]) const {
    if (!v.is_array() || v.size() != N) bad(f, v, "an array of " + std::to_string(N) + " elements");
    for (size_t i = 0; i < N; ++i) read(f + "[" + std::to_string(i) + "]", v[i], a[i]);
  }
  template <class T>
  void read(const std::string& f, const Json& v, std::vector<T>& a) const {
    if (!v.is_array()) bad(f, v, "an array");
    if (v.size() > static_cast<size_t>(std::numeric_limits<int16_t>::max()))
      bad(f, Json(v.size()), "at most 32767 elements");
    a.assign(v.size(), T{});
    for (size_t i = 0; i < v.size(); ++i) read(f + "[" + std::to_string(i) + "]", v[i], a[i]);
  }
  template <class T>
  void read(const std::string& f, const Json& v, T& x) const {
    if constexpr (std::is_integral_v<T>) {
      using L = std::numeric_limits<T>;
      const std::string range = "an integer in [" + std::to_string(int64_t(L::min())) + ", " +
                                std::to_string(int64_t(L::max())) + "]";
      if (v.is_number_unsigned()) {
        if (v.get<uint64_t>() > static_cast<uint64_t>(L::max())) bad(f, v, range);
        x = static_cast<T>(v.get<uint64_t>());
      } else if (v.is_number_integer()) {
        const int64_t i = v.get<int64_t>();
        if (i < int64_t(L::min()) || i > int64_t(L::max())) bad(f, v, range);
        x = static_cast<T>(i);
      } else {
        bad(f, v, range);
      }
    } else {
      static_assert(is_message_v<T>);
      read_object(f + ".", f, v, x);
    }
  }
  // The fields of `x` from the object `v`; `prefix` starts each field's name
  // in errors ("" at the top, "robot." inside trial_state_t.robot).
  template <class T>
  void read_object(const std::string& prefix, const std::string& f, const Json& v, T& x) const {
    if (!v.is_object()) bad(f.empty() ? "message" : f, v, "a JSON object");
    Reader r{v, type, prefix};
    fields(x, r);
    if (r.seen == v.size()) return;
    Names names;
    T probe{};
    fields(probe, names);
    for (auto it = v.begin(); it != v.end(); ++it) {
      bool known = false;
      for (const auto& n : names.names) known = known || n == it.key();
      if (!known) throw_input(type, prefix + it.key(), "(unknown field)", "only the fields of " + type);
    }
  }
};

template <class T>
std::vector<uint8_t> message_from_json(const Json& j, const std::string& type) {
  T m{};
  Reader{j, type, ""}.read_object("", "", j, m);
  if (!lengths_consistent(m))
    throw_input(type, "length fields", "", "each length field (njoint, nhmac, ...) equal to its array's size");
  return encode(m);
}

// ---- the type table ---------------------------------------------------------

struct Entry {
  MessageType type;
  Json (*to_json)(const void*, size_t);
  std::vector<uint8_t> (*from_json)(const Json&, const std::string&);
  Json (*schema)();
};

std::string hex(int64_t v) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "0x%016llx", static_cast<unsigned long long>(v));
  return buf;
}

template <class T>
Json decode_to_json(const void* data, size_t size) {
  T m{};
  const std::string name = T::getTypeName();
  const std::string where = name + ": " + std::to_string(size) + " bytes";
  switch (decode(data, size, m)) {
    case DecodeStatus::ok:
      return message_json(m);
    case DecodeStatus::wrong_type: {
      std::string other = type_of(data, size);
      throw DecodeError(DecodeStatus::wrong_type,
                        where + " carry fingerprint " + hex(fingerprint_of(data, size)) +
                            (other.empty() ? " (no s2c type)" : " (" + other + ")") + ", not " + hex(T::getHash()));
    }
    case DecodeStatus::bad_text:
      throw DecodeError(DecodeStatus::bad_text, where + ": a string field holds a NUL byte or invalid UTF-8");
    case DecodeStatus::malformed:
      break;
  }
  throw DecodeError(DecodeStatus::malformed,
                    where + (size < 8 ? ": too short for an LCM message (8-byte fingerprint)"
                                      : ": malformed (truncated, trailing bytes or inconsistent lengths)"));
}

template <class T>
Entry entry() {
  return Entry{{T::getTypeName(), T::getHash()}, &decode_to_json<T>, &message_from_json<T>, &message_schema<T>};
}

const std::vector<Entry>& table() {
  static const std::vector<Entry> t = {
      entry<s2c_lcm::trial_state_t>(),   entry<s2c_lcm::round_event_t>(),  entry<s2c_lcm::console_status_t>(),
      entry<s2c_lcm::operator_cmd_t>(),  entry<s2c_lcm::robot_state_t>(),  entry<s2c_lcm::robot_cmd_t>(),
      entry<s2c_lcm::tracker_pose_t>(),  entry<s2c_lcm::player_state_t>(), entry<s2c_lcm::filter_record_t>(),
      entry<s2c_lcm::link_health_t>(),   entry<s2c_lcm::job_status_t>(),    entry<s2c_lcm::bus_clients_t>(),
      entry<s2c_lcm::bus_client_t>(),
  };
  return t;
}

const Entry& find(const std::string& type) {
  for (const auto& e : table())
    if (e.type.name == type) return e;
  std::string names;
  for (const auto& e : table()) names += (names.empty() ? "" : ", ") + e.type.name;
  throw std::invalid_argument("unknown LCM type '" + type + "' (one of: " + names + ")");
}

}  // namespace

const std::vector<MessageType>& message_types() {
  static const std::vector<MessageType> v = [] {
    std::vector<MessageType> out;
    for (const auto& e : table()) out.push_back(e.type);
    return out;
  }();
  return v;
}

std::string type_of(const void* data, size_t size) {
  if (size < 8) return "";
  const int64_t fp = fingerprint_of(data, size);
  for (const auto& e : table())
    if (e.type.fingerprint == fp) return e.type.name;
  return "";
}

Json to_json(const void* data, size_t size, const std::string& type) {
  if (type.empty()) {
    std::string t = type_of(data, size);
    if (t.empty()) {
      if (size < 8)
        throw DecodeError(DecodeStatus::malformed,
                          std::to_string(size) + " bytes: too short for an LCM message (8-byte fingerprint)");
      throw DecodeError(DecodeStatus::wrong_type, std::to_string(size) + " bytes: fingerprint " +
                                                      hex(fingerprint_of(data, size)) + " is no s2c type's");
    }
    return find(t).to_json(data, size);
  }
  return find(type).to_json(data, size);
}

Json to_json(const s2c_lcm::trial_state_t& m) { return message_json(m); }
Json to_json(const s2c_lcm::round_event_t& m) { return message_json(m); }
Json to_json(const s2c_lcm::console_status_t& m) { return message_json(m); }
Json to_json(const s2c_lcm::operator_cmd_t& m) { return message_json(m); }
Json to_json(const s2c_lcm::robot_state_t& m) { return message_json(m); }
Json to_json(const s2c_lcm::robot_cmd_t& m) { return message_json(m); }
Json to_json(const s2c_lcm::tracker_pose_t& m) { return message_json(m); }
Json to_json(const s2c_lcm::player_state_t& m) { return message_json(m); }
Json to_json(const s2c_lcm::filter_record_t& m) { return message_json(m); }
Json to_json(const s2c_lcm::link_health_t& m) { return message_json(m); }
Json to_json(const s2c_lcm::job_status_t& m) { return message_json(m); }
Json to_json(const s2c_lcm::bus_clients_t& m) { return message_json(m); }
Json to_json(const s2c_lcm::bus_client_t& m) { return message_json(m); }

std::vector<uint8_t> from_json(const Json& j, const std::string& type) {
  const Entry& e = find(type);
  return e.from_json(j, type);
}

Json json_schema(const std::string& type) { return find(type).schema(); }

std::string json_line(const Json& j) { return j.dump(-1, ' ', false, Json::error_handler_t::strict); }

Json float_json(float f) {
  if (std::isnan(f)) return Json("NaN");
  if (std::isinf(f)) return Json(f > 0 ? "Infinity" : "-Infinity");
  // The shortest decimal that reads back as f, held as the double nearest to
  // it: the JSON writer prints that double's shortest form, which reads back
  // as the same double and so (checked here) as f.
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf - 1, f);
  *res.ptr = '\0';
  double d = std::strtod(buf, nullptr);
  if (static_cast<float>(d) != f) d = static_cast<double>(f);  // exact; cannot fail to read back
  return Json(d);
}

float json_float(const Json& j, const std::string& where, const std::string& field) {
  if (j.is_number()) {
    const double d = j.get<double>();
    if (std::isfinite(d) && std::fabs(d) > double(std::numeric_limits<float>::max()) * (1 + 1e-7))
      throw_input(where, field, j.dump(), "a number within float range");
    return static_cast<float>(d);
  }
  if (j.is_string()) {
    const auto& s = j.get_ref<const std::string&>();
    if (s == "NaN") return std::numeric_limits<float>::quiet_NaN();
    if (s == "Infinity") return std::numeric_limits<float>::infinity();
    if (s == "-Infinity") return -std::numeric_limits<float>::infinity();
  }
  throw_input(where, field, j.dump(-1, ' ', false, Json::error_handler_t::replace),
              "a number, \"NaN\", \"Infinity\" or \"-Infinity\"");
}

}  // namespace s2c::comm
