// Foxglove's reference client against our server: node runs
// foxglove_client.mjs (FoxgloveClient of npm @foxglove/ws-protocol), which
// subscribes to every advertised channel; a round is published on the
// server's memq:// bus; the client's summary must show every channel with
// its schema, every message of the round decoded to exactly what was
// published, and the scene and filter channels derived from each TRIAL_STATE.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "backend/comm/bus.h"
#include "backend/foxglove/protocol.h"
#include "backend/foxglove/scene.h"
#include "backend/foxglove/server.h"
#include "tests/comm/sample_messages.h"

using namespace s2c;
using namespace s2c::foxglove;
namespace t = s2c::comm::testing;

namespace {

bool read_line(FILE* p, std::string& line) {
  line.clear();
  int c;
  while ((c = std::fgetc(p)) != EOF) {
    if (c == '\n') return true;
    line.push_back(char(c));
  }
  return !line.empty();
}

// What was published, per topic, as the JSON the client must decode.
struct Expected {
  std::map<std::string, std::vector<Json>> messages;
  int64_t total = 0;
  template <class T>
  void publish(comm::Bus& bus, const std::string& channel, const T& m) {
    ASSERT_TRUE(bus.publish(channel, m));
    messages[channel].push_back(Json::parse(comm::json_line(comm::to_json(m))));
    ++total;
  }
};

}  // namespace

TEST(FoxgloveClient, ReferenceClientDecodesARound) {
  comm::Bus bus("memq://");
  ServerOptions o;
  o.port = 0;
  std::vector<std::string> log;
  o.log = [&log](const std::string& l) { log.push_back(l); };
  Server server(bus, o);

  // One message per channel first: the server advertises what it has seen,
  // and hands each new subscription its channel's latest message, so the
  // client (not yet connected) gets these too, first on each channel.
  const std::vector<std::pair<std::string, std::string>> bus_channels = {
      {comm::channel::kTrialState, "trial_state_t"},   {comm::channel::kRoundEvent, "round_event_t"},
      {comm::channel::kConsoleStatus, "console_status_t"}, {comm::channel::kOperatorCmd, "operator_cmd_t"},
      {comm::channel::kRobotState, "robot_state_t"},   {comm::channel::kRobotCmd, "robot_cmd_t"},
      {comm::channel::kTrackerPose, "tracker_pose_t"}};
  Expected want;
  std::vector<s2c_lcm::trial_state_t> states{t::sample_trial_state()};
  want.publish(bus, comm::channel::kTrialState, states.front());
  want.publish(bus, comm::channel::kRoundEvent, t::sample_round_event());
  want.publish(bus, comm::channel::kConsoleStatus, t::sample_console_status());
  want.publish(bus, comm::channel::kOperatorCmd, t::sample_operator_cmd());
  want.publish(bus, comm::channel::kRobotState, t::sample_robot_state());
  want.publish(bus, comm::channel::kRobotCmd, t::sample_robot_cmd());
  want.publish(bus, comm::channel::kTrackerPose, t::sample_tracker_pose());
  bus.drain();
  const int64_t n_channels = int64_t(bus_channels.size()) + 2;
  const auto t0 = std::chrono::steady_clock::now();
  while (server.stats().channels < n_channels && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(5))
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_EQ(server.stats().channels, n_channels);

  const std::string cmd = std::string(S2C_NODE) + " " + S2C_FOXGLOVE_CLIENT + " --url ws://127.0.0.1:" +
                          std::to_string(server.port()) + " --npm " + S2C_FOXGLOVE_NPM + " --channels " +
                          std::to_string(n_channels) + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string line;
  ASSERT_TRUE(read_line(p, line));
  ASSERT_EQ(line, "ready " + std::to_string(n_channels)) << line;

  // A round.
  auto ev = t::sample_round_event();
  ev.kind = s2c_lcm::round_event_t::STARTED;
  ev.winner = "";
  want.publish(bus, comm::channel::kRoundEvent, ev);
  want.publish(bus, comm::channel::kConsoleStatus, t::sample_console_status());
  want.publish(bus, comm::channel::kOperatorCmd, t::sample_operator_cmd());
  for (int k = 0; k < 20; ++k) {
    auto m = t::sample_trial_state();
    m.tick = k;
    m.utime += k * 20000;
    m.clock_s = 0.02f * float(k);
    m.robot.position[0] = -1.4f + 0.1f * float(k);
    m.human.position[1] = 0.05f * float(k);
    m.filter.mode = int8_t(k % 3);
    m.filter.q_hat = 0.5f - 0.03f * float(k);
    m.filter.value = 0.4f;
    m.interventions = k / 3;
    want.publish(bus, comm::channel::kTrialState, m);
    states.push_back(m);
    auto rs = t::sample_robot_state();
    rs.tick = k;
    want.publish(bus, comm::channel::kRobotState, rs);
    auto rc = t::sample_robot_cmd();
    rc.seq = k;
    want.publish(bus, comm::channel::kRobotCmd, rc);
    auto tp = t::sample_tracker_pose();
    tp.utime += k;
    want.publish(bus, comm::channel::kTrackerPose, tp);
  }
  ev.kind = s2c_lcm::round_event_t::FINISHED;
  ev.winner = "robot";
  want.publish(bus, comm::channel::kRoundEvent, ev);
  bus.drain();
  const int64_t frames = want.total + 2 * int64_t(states.size());
  const auto t1 = std::chrono::steady_clock::now();
  while (server.stats().sent < frames && std::chrono::steady_clock::now() - t1 < std::chrono::seconds(10))
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_EQ(server.stats().sent, frames);
  server.stop();  // closes the connection after what is queued: the client prints its summary

  std::string rest, summary_text;
  while (read_line(p, line)) {
    if (line.rfind("summary ", 0) == 0) summary_text = line.substr(8);
    else rest += line + "\n";
  }
  const int st = pclose(p);
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << rest;
  ASSERT_FALSE(summary_text.empty()) << rest;
  Json s = Json::parse(summary_text);  // not const: a missing key reads as null
  EXPECT_TRUE(s["errors"].empty()) << s["errors"].dump();
  EXPECT_EQ(s["serverInfo"]["name"], "s2c");

  // Every channel, with its schema.
  std::map<std::string, Json> adv;
  for (const auto& ch : s["channels"]) adv[ch["topic"]] = ch;
  ASSERT_EQ(int64_t(adv.size()), n_channels);
  for (const auto& [topic, type] : bus_channels) {
    ASSERT_TRUE(adv.count(topic)) << topic;
    EXPECT_EQ(adv[topic]["encoding"], "json");
    EXPECT_EQ(adv[topic]["schemaName"], type);
    EXPECT_EQ(Json::parse(adv[topic]["schema"].get<std::string>()), comm::json_schema(type)) << topic;
  }
  EXPECT_EQ(adv[kSceneTopic]["schemaName"], kSceneSchemaName);
  EXPECT_EQ(Json::parse(adv[kSceneTopic]["schema"].get<std::string>()), scene_update_schema());
  EXPECT_EQ(adv[kFilterTopic]["schemaName"], kFilterSchemaName);

  // Every message of the round, decoded, equal to what was published, in order.
  for (const auto& [topic, list] : want.messages) {
    Json& got = s["messages"][topic];
    ASSERT_EQ(got.size(), list.size()) << topic;
    for (size_t i = 0; i < list.size(); ++i) EXPECT_EQ(got[i], list[i]) << topic << " #" << i;
  }
  // The derived channels: one scene and one filter sample per TRIAL_STATE,
  // stamped with the console's clock.
  Json& scenes = s["messages"][kSceneTopic];
  Json& filters = s["messages"][kFilterTopic];
  ASSERT_EQ(scenes.size(), states.size());
  ASSERT_EQ(filters.size(), states.size());
  for (size_t i = 0; i < states.size(); ++i) {
    EXPECT_EQ(scenes[i], Json::parse(comm::json_line(scene_update(states[i], o.scene)))) << i;
    EXPECT_EQ(filters[i], Json::parse(comm::json_line(filter_sample(states[i])))) << i;
    EXPECT_EQ(s["timestamps"][kSceneTopic][i], std::to_string(states[i].utime * 1000));
  }
  std::vector<std::string> ids;
  for (const auto& e : scenes.back()["entities"]) ids.push_back(e["id"]);
  EXPECT_EQ(ids, (std::vector<std::string>{"field", "robot", "human", "score"}));
  EXPECT_EQ(filters.back()["mode_name"], mode_name(states.back().filter.mode));
  // The one status: the answer to the probe for a channel that does not exist.
  ASSERT_EQ(s["statuses"].size(), 1u);
  EXPECT_EQ(s["statuses"][0]["level"], 1);
}
