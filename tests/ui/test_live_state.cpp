// LiveState: trails and markers per round, plotted windows, events and the
// round an annotation refers to, the session id, and the bus wiring.
#include <gtest/gtest.h>

#include "backend/comm/bus.h"
#include "tests/ui/ui_fixtures.h"
#include "ui/live_state.h"

namespace s2c::ui {
namespace {

using TS = s2c_lcm::trial_state_t;

TEST(UiLiveState, TrailGrowsWithMotionAndResetsOnANewRound) {
  LiveOptions o;
  o.trail_step_m = 0.05;
  LiveState live(o);
  int64_t t = 1'700'000'000'000'000;
  for (int i = 0; i < 50; ++i, t += 20'000)
    live.on_trial_state(test::trial(-2.0f + 0.02f * i, 0, 1, 0, 0, t), t);
  // 0.98 m of motion in 2 cm steps, a point once 5 cm were covered (every
  // third step): 17 points.
  EXPECT_GE(live.robot_trail().size(), 15u);
  EXPECT_LE(live.robot_trail().size(), 20u);
  EXPECT_LE(live.human_trail().size(), 4u) << "a still human leaves (almost) no trail";
  auto m = test::trial(0, 0, 1, 0, 0, t);
  m.round_id = 4;
  live.on_trial_state(m, t);
  EXPECT_EQ(live.robot_trail().size(), 1u);
  EXPECT_EQ(live.trial().round_id, 4);
}

TEST(UiLiveState, TrailForgetsPointsOlderThanItsLength) {
  LiveOptions o;
  o.trail_s = 1.0;
  LiveState live(o);
  int64_t t = 1'700'000'000'000'000;
  for (int i = 0; i < 200; ++i, t += 20'000)
    live.on_trial_state(test::trial(-2.0f + 0.02f * i, 0, 1, 0, 0, t), t);
  ASSERT_FALSE(live.robot_trail().empty());
  EXPECT_GE(live.robot_trail().front().t, seconds(t) - 1.0 - 0.05);
  EXPECT_GE(live.robot_trail().front().x, 0.97f) << "the last second covers x from 0.98 m on";
}

TEST(UiLiveState, MarkersOnlyWhereTheFilterIntervenedWhileRunning) {
  LiveState live;
  int64_t t = 1'700'000'000'000'000;
  for (int i = 0; i < 30; ++i, t += 20'000) {
    int8_t mode = i >= 10 && i < 20 ? (i < 15 ? 1 : 2) : 0;
    live.on_trial_state(test::trial(-2.0f + 0.05f * i, 0, 1, 0, mode, t), t);
  }
  ASSERT_FALSE(live.interventions().empty());
  for (const auto& p : live.interventions()) {
    EXPECT_NE(p.mode, 0);
    EXPECT_GE(p.x, -2.0f + 0.05f * 10 - 1e-4f);
    EXPECT_LE(p.x, -2.0f + 0.05f * 19 + 1e-4f);
  }
  // Not while armed (the robot is being placed).
  LiveState armed;
  auto m = test::trial(0, 0, 1, 0, 2, t);
  m.phase = TS::PHASE_ARMED;
  armed.on_trial_state(m, t);
  EXPECT_TRUE(armed.interventions().empty());
}

TEST(UiLiveState, PlottedSeriesKeepTheirWindow) {
  LiveOptions o;
  o.plot_s = 2.0;
  LiveState live(o);
  int64_t t = 1'700'000'000'000'000;
  for (int i = 0; i < 250; ++i, t += 20'000) {
    auto m = test::trial(0, 0, 1, 0, 0, t);
    m.filter.q_hat = float(i);
    m.human_speed = 0.01f * i;
    live.on_trial_state(m, t);
  }
  const auto& q = live.q_hat().points;
  ASSERT_FALSE(q.empty());
  EXPECT_FLOAT_EQ(q.back().second, 249.f);
  EXPECT_LE(q.back().first - q.front().first, 2.0 + 1e-9);
  EXPECT_GE(q.size(), 99u);
  EXPECT_NEAR(live.human_speed().points.back().second, 2.49f, 1e-5);
  EXPECT_NEAR(live.latest_t(), seconds(t - 20'000), 1e-6);
}

TEST(UiLiveState, EventsSessionAndTheRoundToAnnotate) {
  LiveState live;
  EXPECT_FALSE(live.session_id().has_value());
  live.on_trial_state(test::trial(0, 0, 1, 0), 1);
  EXPECT_EQ(live.session_id().value(), 42);
  live.on_console_status(test::status(77), 2);
  EXPECT_EQ(live.session_id().value(), 77) << "CONSOLE_STATUS announces the session";
  EXPECT_EQ(live.last_round_id(), 0);
  s2c_lcm::round_event_t e{};
  e.kind = s2c_lcm::round_event_t::STARTED;
  e.round_id = 5;
  live.on_round_event(e, 3);
  EXPECT_EQ(live.last_round_id(), 0) << "a started round is not over yet";
  e.kind = s2c_lcm::round_event_t::FINISHED;
  live.on_round_event(e, 4);
  EXPECT_EQ(live.last_round_id(), 5);
  EXPECT_EQ(live.events().size(), 2u);
}

TEST(UiLiveState, LinkHealthOfTheUisInputs) {
  LiveState live;
  const int64_t t0 = 10'000'000;
  for (int i = 0; i < 50; ++i) live.on_trial_state(test::trial(0, 0, 1, 0), t0 + i * 20'000);
  auto links = live.ui_links(t0 + 49 * 20'000 + 100'000);
  bool found = false;
  for (const auto& l : links)
    if (l.channel == "TRIAL_STATE") {
      found = true;
      EXPECT_NEAR(l.rate_hz, 45.0, 6.0);  // 45 of the 50 messages fall in the last second
      EXPECT_NEAR(l.age_ms, 100.0, 1e-6);
    } else if (l.channel == "CONSOLE_STATUS") {
      EXPECT_LT(l.age_ms, 0) << "never seen";
    }
  EXPECT_TRUE(found);
}

TEST(UiLiveState, RemoteClientsPerServerUntilItStopsReporting) {
  LiveState live;
  EXPECT_TRUE(live.bus_clients(0).empty());
  live.on_bus_clients(test::bus_clients(2), 1'000'000);
  live.on_bus_clients(test::bus_clients(1, "foxglove"), 1'500'000);
  live.on_bus_clients(test::bus_clients(3), 2'000'000);  // the relay's newer report replaces its older one
  auto now = live.bus_clients(2'000'000);
  ASSERT_EQ(now.size(), 2u);
  size_t relay_clients = 0;
  for (const auto& b : now)
    if (b.server == "relay") relay_clients = b.clients.size();
  EXPECT_EQ(relay_clients, 3u);
  auto later = live.bus_clients(1'500'000 + 5'000'001);
  ASSERT_EQ(later.size(), 1u) << "the foxglove server's report is over 5 s old";
  EXPECT_EQ(later[0].server, "relay");
}

TEST(UiLiveState, AttachedToABusOverMemq) {
  comm::Bus bus("memq://");
  LiveState live;
  live.attach(bus);
  bus.publish(comm::channel::kTrialState, test::trial(0.5f, 0.25f, 1, 0));
  bus.publish(comm::channel::kConsoleStatus, test::status(9));
  bus.publish(comm::channel::kBusClients, test::bus_clients(2));
  bus.drain();
  ASSERT_EQ(live.bus_clients(comm::Bus::monotonic_us()).size(), 1u);
  EXPECT_EQ(live.bus_clients(comm::Bus::monotonic_us())[0].clients[1].peer, "127.0.0.1:50001");
  ASSERT_TRUE(live.has_trial());
  EXPECT_FLOAT_EQ(live.trial().robot.position[0], 0.5f);
  EXPECT_EQ(live.status().session_id, 9);
  live.detach(bus);
  bus.publish(comm::channel::kTrialState, test::trial(1.5f, 0.25f, 1, 0));
  bus.drain();
  EXPECT_FLOAT_EQ(live.trial().robot.position[0], 0.5f) << "detached: no more updates";
}

}  // namespace
}  // namespace s2c::ui
