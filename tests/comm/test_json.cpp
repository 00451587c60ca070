// Messages as JSON (backend/comm/json.h): every type round-trips bytes ->
// JSON line -> bytes, the field lists follow assets/lcmtypes/*.lcm, floats
// print shortest and read back exactly, and bytes that are not a message
// raise DecodeError with a reason, never a crash.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <regex>
#include <sstream>

#include "backend/base/error.h"
#include "backend/comm/json.h"
#include "tests/comm/sample_messages.h"

using namespace s2c;
using namespace s2c::comm;
using namespace s2c::comm::testing;

namespace {

struct Sample {
  std::string type;
  std::vector<uint8_t> bytes;
};

s2c_lcm::link_health_t sample_link() { return sample_console_status().links[0]; }
s2c_lcm::job_status_t sample_job() { return sample_console_status().jobs[0]; }

std::vector<Sample> samples() {
  auto op = sample_operator_cmd();
  op.hmac = {0, 1, 127, 128, 255};  // bytes as numbers, the full range
  return {
      {"trial_state_t", encode(sample_trial_state())},
      {"round_event_t", encode(sample_round_event())},
      {"console_status_t", encode(sample_console_status())},
      {"operator_cmd_t", encode(op)},
      {"robot_state_t", encode(sample_robot_state())},
      {"robot_cmd_t", encode(sample_robot_cmd())},
      {"tracker_pose_t", encode(sample_tracker_pose())},
      {"player_state_t", encode(sample_player(1.5f))},
      {"filter_record_t", encode(sample_trial_state().filter)},
      {"link_health_t", encode(sample_link())},
      {"job_status_t", encode(sample_job())},
      {"bus_clients_t", encode(sample_bus_clients())},
      {"bus_client_t", encode(sample_bus_clients().clients[0])},
  };
}

// Field names of every struct in assets/lcmtypes/*.lcm, in order: lines
// "TYPE NAME;" or "TYPE NAME[...];" inside the braces, const lines skipped.
std::map<std::string, std::vector<std::string>> lcm_fields() {
  std::map<std::string, std::vector<std::string>> out;
  const std::regex field(R"(^\s*[A-Za-z_][A-Za-z0-9_]*\s+([A-Za-z_][A-Za-z0-9_]*)\s*(\[[^\]]*\])?\s*;)");
  const std::regex strct(R"(^\s*struct\s+([A-Za-z0-9_]+))");
  for (const auto& f : std::filesystem::directory_iterator(S2C_LCMTYPES_DIR)) {
    if (f.path().extension() != ".lcm") continue;
    std::ifstream in(f.path());
    std::string line, current;
    while (std::getline(in, line)) {
      line = line.substr(0, line.find("//"));
      std::smatch m;
      if (std::regex_search(line, m, strct)) {
        current = m[1];
        out[current];
      } else if (!current.empty() && line.find("const ") == std::string::npos &&
                 std::regex_search(line, m, field)) {
        out[current].push_back(m[1]);
      }
    }
  }
  return out;
}

std::vector<std::string> keys(const Json& j) {
  std::vector<std::string> k;
  for (auto it = j.begin(); it != j.end(); ++it) k.push_back(it.key());
  return k;
}

uint32_t bits(float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}

}  // namespace

TEST(Json, EveryTypeRoundTripsThroughOneJsonLine) {
  auto all = samples();
  ASSERT_EQ(all.size(), message_types().size()) << "a sample per type of the vocabulary";
  for (const auto& s : all) {
    EXPECT_EQ(type_of(s.bytes.data(), s.bytes.size()), s.type);
    Json j = to_json(s.bytes.data(), s.bytes.size());  // type from the fingerprint
    EXPECT_EQ(j, to_json(s.bytes.data(), s.bytes.size(), s.type));
    std::string line = json_line(j);
    EXPECT_EQ(line.find('\n'), std::string::npos) << s.type;
    Json back = Json::parse(line);
    EXPECT_EQ(from_json(back, s.type), s.bytes) << s.type << ": " << line;
  }
}

TEST(Json, FieldsFollowTheLcmFilesInOrder) {
  auto lcm = lcm_fields();
  ASSERT_EQ(lcm.size(), message_types().size());
  for (const auto& s : samples()) {
    ASSERT_TRUE(lcm.count(s.type)) << s.type;
    EXPECT_EQ(keys(to_json(s.bytes.data(), s.bytes.size())), lcm[s.type]) << s.type;
  }
}

TEST(Json, ValuesAreWrittenAsTheirKinds) {
  auto ts = sample_trial_state();
  Json j = to_json(ts);
  std::string line = json_line(j);
  EXPECT_NE(line.find("\"utime\":1717171717000123,"), std::string::npos) << line;
  EXPECT_NE(line.find("\"clock_s\":2.46,"), std::string::npos) << "shortest float: " << line;
  EXPECT_NE(line.find("\"proposed\":[0.1,-0.2,0.3]"), std::string::npos) << line;
  EXPECT_NE(line.find("\"game\":\"asymmetric\""), std::string::npos);
  EXPECT_EQ(j["robot"]["position"].size(), 3u);
  EXPECT_EQ(j["filter"]["mode"], 1);
  EXPECT_EQ(j["njoint"], 12);
  Json c = to_json(sample_console_status());
  EXPECT_EQ(c["twin"], true);
  EXPECT_EQ(c["links"][1]["age_ms"], -1.0);
  EXPECT_EQ(c["methods"].size(), 5u);
  auto op = sample_operator_cmd();
  op.hmac = {0, 255};
  op.nhmac = 2;
  EXPECT_EQ(json_line(to_json(op)).find("\"hmac\":[0,255]") != std::string::npos, true);
  auto tp = sample_tracker_pose();
  tp.valid = false;
  EXPECT_EQ(to_json(tp)["valid"], false);
}

TEST(Json, FloatsReadBackBitForBit) {
  EXPECT_EQ(json_line(float_json(0.1f)), "0.1");
  EXPECT_EQ(json_line(float_json(1.0f)), "1.0");
  EXPECT_EQ(json_line(float_json(std::numeric_limits<float>::quiet_NaN())), "\"NaN\"");
  EXPECT_EQ(json_line(float_json(-std::numeric_limits<float>::infinity())), "\"-Infinity\"");
  std::vector<float> special = {0.0f, -0.0f, std::numeric_limits<float>::denorm_min(),
                                std::numeric_limits<float>::min(), std::numeric_limits<float>::max(),
                                -std::numeric_limits<float>::max(), 16777217.0f, 3.4028235e38f,
                                std::numeric_limits<float>::infinity()};
  std::mt19937 rng(7);
  for (int i = 0; i < 200000; ++i) {
    uint32_t u = rng();
    float f;
    std::memcpy(&f, &u, 4);
    if (!std::isnan(f)) special.push_back(f);
  }
  for (float f : special) {
    float back = json_float(Json::parse(json_line(float_json(f))), "test", "f");
    ASSERT_EQ(bits(back), bits(f)) << f << " printed " << json_line(float_json(f));
  }
  EXPECT_TRUE(std::isnan(json_float(Json::parse("\"NaN\""), "t", "f")));
  EXPECT_THROW(json_float(Json::parse("\"nan\""), "t", "f"), InputError);
  EXPECT_THROW(json_float(Json::parse("1e39"), "t", "f"), InputError);
}

TEST(Json, NonFiniteFloatsInAMessageRoundTrip) {
  auto m = sample_robot_state();
  m.q[3] = std::numeric_limits<float>::quiet_NaN();
  m.dq[0] = std::numeric_limits<float>::infinity();
  auto bytes = encode(m);
  Json j = to_json(bytes.data(), bytes.size());
  EXPECT_EQ(j["q"][3], "NaN");
  EXPECT_EQ(j["dq"][0], "Infinity");
  EXPECT_EQ(from_json(Json::parse(json_line(j)), "robot_state_t"), bytes);
}

TEST(Json, TruncatedAndPaddedBuffersAreRejected) {
  for (const auto& s : samples()) {
    for (size_t n = 0; n < s.bytes.size(); ++n) {
      try {
        to_json(s.bytes.data(), n, s.type);
        ADD_FAILURE() << s.type << " decoded from " << n << " of " << s.bytes.size() << " bytes";
      } catch (const DecodeError& e) {
        EXPECT_EQ(e.status(), DecodeStatus::malformed) << s.type << " " << n;
        EXPECT_NE(std::string(e.what()).find(s.type), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find(std::to_string(n) + " bytes"), std::string::npos) << e.what();
      }
    }
    auto longer = s.bytes;
    longer.push_back(0);
    EXPECT_THROW(to_json(longer.data(), longer.size(), s.type), DecodeError) << s.type;
    EXPECT_THROW(to_json(longer.data(), longer.size()), DecodeError) << s.type;
  }
}

TEST(Json, OtherTypesAndUnknownFingerprintsAreNamed) {
  auto rs = encode(sample_robot_state());
  try {
    to_json(rs.data(), rs.size(), "trial_state_t");
    FAIL() << "robot_state_t bytes decoded as trial_state_t";
  } catch (const DecodeError& e) {
    EXPECT_EQ(e.status(), DecodeStatus::wrong_type);
    EXPECT_NE(std::string(e.what()).find("robot_state_t"), std::string::npos) << e.what();
  }
  std::vector<uint8_t> junk(40, 0xAB);
  try {
    to_json(junk.data(), junk.size());
    FAIL();
  } catch (const DecodeError& e) {
    EXPECT_EQ(e.status(), DecodeStatus::wrong_type);
    EXPECT_NE(std::string(e.what()).find("0xabababababababab"), std::string::npos) << e.what();
  }
  EXPECT_THROW(to_json(nullptr, 0), DecodeError);
  EXPECT_THROW(to_json(rs.data(), rs.size(), "no_such_t"), std::invalid_argument);
  EXPECT_THROW(from_json(Json::object(), "no_such_t"), std::invalid_argument);
}

TEST(Json, StringsThatAreNotTextAreRejected) {
  auto ev = sample_round_event();
  ev.reason = "QQQQ";
  auto buf = encode(ev);
  const std::string marker = "QQQQ";
  auto it = std::search(buf.begin(), buf.end(), marker.begin(), marker.end());
  ASSERT_NE(it, buf.end());
  it[1] = 0xC3;
  it[2] = '(';
  try {
    to_json(buf.data(), buf.size());
    FAIL();
  } catch (const DecodeError& e) {
    EXPECT_EQ(e.status(), DecodeStatus::bad_text);
  }
}

TEST(Json, MutatedBuffersNeverCrash) {
  // Random byte flips and absurd length fields after a valid fingerprint:
  // each buffer either decodes to JSON that encodes back to the same JSON
  // (not always the same bytes: a flipped float may be a NaN, whose payload
  // JSON does not keep), or is refused with DecodeError.
  std::mt19937 rng(11);
  int refused = 0, decoded = 0;
  for (const auto& s : samples()) {
    for (int k = 0; k < 400; ++k) {
      auto b = s.bytes;
      int flips = 1 + int(rng() % 4);
      for (int f = 0; f < flips; ++f) b[8 + rng() % (b.size() - 8)] = uint8_t(rng());
      try {
        Json j = to_json(b.data(), b.size());
        auto again = from_json(j, s.type);
        EXPECT_EQ(to_json(again.data(), again.size()), j) << s.type;
        EXPECT_EQ(again.size(), b.size()) << s.type;
        ++decoded;
      } catch (const DecodeError&) {
        ++refused;
      }
    }
  }
  EXPECT_GT(refused, 0);
  EXPECT_GT(decoded, 0);
}

TEST(Json, FromJsonNamesTheBadField) {
  auto ts = sample_trial_state();
  Json good = to_json(ts);
  auto expect_error = [&](Json j, const std::string& needle) {
    try {
      from_json(j, "trial_state_t");
      ADD_FAILURE() << "accepted: " << needle;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    }
  };
  Json j = good;
  j.erase("tick");
  expect_error(j, "trial_state_t: tick = '(missing)'");
  j = good;
  j["robot"]["extra"] = 1;
  expect_error(j, "robot.extra");
  j = good;
  j["phase"] = 300;
  expect_error(j, "phase = '300'");
  j = good;
  j["round_id"] = 1.5;
  expect_error(j, "round_id");
  j = good;
  j["robot"]["position"] = Json::array({1, 2});
  expect_error(j, "robot.position");
  j = good;
  j["njoint"] = 3;
  expect_error(j, "length fields");
  j = good;
  j["game"] = std::string("a\0b", 3);
  expect_error(j, "game");
  j = good;
  j["human"]["yaw"] = "fast";
  expect_error(j, "human.yaw");
  expect_error(Json::array(), "message");
}

namespace {

// The subset of JSON Schema json_schema() writes, checked against a value;
// "" when it conforms, else the path of the first mismatch.
std::string violation(const Json& schema, const Json& v, const std::string& path) {
  const std::string type = schema.at("type");
  if (type == "boolean") return v.is_boolean() ? "" : path;
  if (type == "string") return v.is_string() ? "" : path;
  if (type == "number") return v.is_number() ? "" : path;
  if (type == "integer") {
    if (!v.is_number_integer()) return path;
    if (v.is_number_unsigned()) return v.get<uint64_t>() <= schema.at("maximum").get<uint64_t>() ? "" : path;
    const int64_t i = v.get<int64_t>();
    return i >= schema.at("minimum").get<int64_t>() && i <= schema.at("maximum").get<int64_t>() ? "" : path;
  }
  if (type == "array") {
    if (!v.is_array()) return path;
    if (schema.contains("minItems") && v.size() < schema["minItems"].get<size_t>()) return path;
    if (schema.contains("maxItems") && v.size() > schema["maxItems"].get<size_t>()) return path;
    for (size_t i = 0; i < v.size(); ++i) {
      std::string bad = violation(schema.at("items"), v[i], path + "[" + std::to_string(i) + "]");
      if (!bad.empty()) return bad;
    }
    return "";
  }
  if (type == "object") {
    if (!v.is_object()) return path;
    const Json& props = schema.at("properties");
    if (keys(v) != keys(props)) return path + " (fields)";
    for (const auto& r : schema.at("required"))
      if (!v.contains(r.get<std::string>())) return path + "." + r.get<std::string>();
    for (auto it = v.begin(); it != v.end(); ++it) {
      std::string bad = violation(props.at(it.key()), it.value(), path + "." + it.key());
      if (!bad.empty()) return bad;
    }
    return "";
  }
  return path + " (unknown schema type " + type + ")";
}

}  // namespace

TEST(Json, EveryMessageConformsToItsTypesSchema) {
  for (const auto& s : samples()) {
    Json schema = json_schema(s.type);
    EXPECT_EQ(schema.at("title"), s.type);
    EXPECT_EQ(schema.at("additionalProperties"), false);
    Json j = to_json(s.bytes.data(), s.bytes.size());
    EXPECT_EQ(violation(schema, j, s.type), "") << s.type;
    EXPECT_EQ(schema.at("required").size(), j.size()) << s.type;
  }
  // The schema says what the reader demands: a value out of an integer's
  // range, a fixed array of the wrong length, a missing field.
  Json ts = json_schema("trial_state_t");
  Json j = to_json(sample_trial_state());
  Json bad = j;
  bad["round_id"] = int64_t(std::numeric_limits<int32_t>::max()) + 1;
  EXPECT_EQ(violation(ts, bad, "m"), "m.round_id");
  EXPECT_THROW(from_json(bad, "trial_state_t"), InputError);
  bad = j;
  bad["robot"]["position"].push_back(0.0);
  EXPECT_EQ(violation(ts, bad, "m"), "m.robot.position");
  EXPECT_THROW(from_json(bad, "trial_state_t"), InputError);
  bad = j;
  bad.erase("tick");
  EXPECT_NE(violation(ts, bad, "m"), "");
  EXPECT_THROW(json_schema("no_such_t"), std::invalid_argument);
}
