// Bus over memq://: every message type round-trips; malformed buffers and
// wrong types are rejected and counted, never delivered; link health.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/time.h>

#include <atomic>
#include <condition_variable>
#include <cstring>
#include <limits>
#include <mutex>

#include "backend/base/error.h"
#include "backend/comm/bus.h"
#include "backend/comm/link_health.h"
#include "tests/comm/sample_messages.h"

using namespace s2c;
using namespace s2c::comm;
using namespace s2c::comm::testing;

namespace {

// Publishes `msg` on `ch`, dispatches, and returns what the typed handler got.
template <class T>
T roundtrip(Bus& bus, const std::string& ch, const T& msg) {
  int calls = 0;
  T got{};
  auto id = bus.subscribe<T>(ch, [&](const T& m, const MessageInfo& info) {
    ++calls;
    got = m;
    EXPECT_EQ(info.channel, ch);
    EXPECT_EQ(info.size, static_cast<size_t>(msg.getEncodedSize()));
  });
  EXPECT_TRUE(bus.publish(ch, msg));
  EXPECT_EQ(bus.drain(), 1);
  bus.unsubscribe(id);
  EXPECT_EQ(calls, 1) << ch;
  // Same bytes back means every field survived.
  EXPECT_EQ(encode(got), encode(msg)) << ch;
  return got;
}

}  // namespace

TEST(Bus, EveryMessageTypeRoundTripsOverMemq) {
  Bus bus("memq://");

  auto ts = roundtrip(bus, channel::kTrialState, sample_trial_state());
  EXPECT_EQ(ts.session_id, 42);
  EXPECT_EQ(ts.method, "s2c");
  EXPECT_EQ(ts.njoint, 12);
  ASSERT_EQ(ts.joint_position.size(), 12u);
  EXPECT_FLOAT_EQ(ts.joint_position[11], 0.01f * 11 - 0.5f);
  ASSERT_EQ(ts.executed.size(), 3u);
  EXPECT_FLOAT_EQ(ts.executed[2], 0.25f);
  EXPECT_EQ(ts.filter.mode, s2c_lcm::filter_record_t::MODE_PROJECTED);
  EXPECT_FLOAT_EQ(ts.human.position[0], -2.0f);
  EXPECT_EQ(ts.interventions, 17);

  auto ev = roundtrip(bus, channel::kRoundEvent, sample_round_event());
  EXPECT_EQ(ev.kind, s2c_lcm::round_event_t::FINISHED);
  EXPECT_EQ(ev.cause, "time_out");
  EXPECT_TRUE(ev.robot_safe);

  auto cs = roundtrip(bus, channel::kConsoleStatus, sample_console_status());
  ASSERT_EQ(cs.methods.size(), 5u);
  EXPECT_EQ(cs.methods[4], "lag");
  ASSERT_EQ(cs.links.size(), 2u);
  EXPECT_EQ(cs.links[1].channel, "TRACKER_POSE");
  EXPECT_FLOAT_EQ(cs.links[1].age_ms, -1.0f);
  ASSERT_EQ(cs.jobs.size(), 1u);
  EXPECT_EQ(cs.jobs[0].line, "step 1000/4000");

  auto oc = roundtrip(bus, channel::kOperatorCmd, sample_operator_cmd());
  EXPECT_EQ(oc.sender, "ui@operator");
  EXPECT_EQ(oc.outcome_override, "void");
  EXPECT_FLOAT_EQ(oc.human_cmd[1], -0.25f);

  auto rs = roundtrip(bus, channel::kRobotState, sample_robot_state());
  EXPECT_EQ(rs.tick, 99999);
  EXPECT_FLOAT_EQ(rs.tau_est[11], 11.5f);
  EXPECT_EQ(rs.foot_force[3], 23);

  auto rc = roundtrip(bus, channel::kRobotCmd, sample_robot_cmd());
  EXPECT_FLOAT_EQ(rc.kp[0], 40.0f);
  EXPECT_FLOAT_EQ(rc.q[5], -0.5f);

  auto tp = roundtrip(bus, channel::kTrackerPose, sample_tracker_pose());
  EXPECT_EQ(tp.tracker_id, "human");
  EXPECT_TRUE(tp.valid);

  // The nested types are messages too.
  roundtrip(bus, "TEST_PLAYER", sample_player(3.0f));
  roundtrip(bus, "TEST_FILTER", sample_trial_state().filter);
  roundtrip(bus, "TEST_LINK", sample_console_status().links[0]);
  roundtrip(bus, "TEST_JOB", sample_console_status().jobs[0]);

  auto bc = roundtrip(bus, channel::kBusClients, sample_bus_clients());
  ASSERT_EQ(bc.clients.size(), 2u);
  EXPECT_EQ(bc.clients[0].channels[1], "CONSOLE_STATUS");
  EXPECT_FLOAT_EQ(bc.clients[0].lag_ms, 12.5f);
  EXPECT_TRUE(bc.clients[1].channels.empty());
}

TEST(Bus, MalformedBuffersAreRejectedAndCounted) {
  Bus bus("memq://");
  int delivered = 0;
  bus.subscribe<s2c_lcm::trial_state_t>(channel::kTrialState,
                                        [&](const s2c_lcm::trial_state_t&, const MessageInfo&) {
                                          ++delivered;
                                        });
  auto good = encode(sample_trial_state());
  std::vector<uint8_t> truncated(good.begin(), good.end() - 5);
  std::vector<uint8_t> trailing = good;
  trailing.push_back(0);
  const uint8_t tiny[3] = {1, 2, 3};
  bus.publish_raw(channel::kTrialState, truncated.data(), truncated.size());
  bus.publish_raw(channel::kTrialState, trailing.data(), trailing.size());
  bus.publish_raw(channel::kTrialState, tiny, sizeof tiny);
  bus.publish_raw(channel::kTrialState, nullptr, 0);
  EXPECT_EQ(bus.drain(), 4);
  EXPECT_EQ(delivered, 0);
  ChannelStats st = bus.channel_stats(channel::kTrialState);
  EXPECT_EQ(st.received, 4);
  EXPECT_EQ(st.rejected_malformed, 4);
  EXPECT_EQ(st.accepted(), 0);
  EXPECT_EQ(st.last_accepted_us, -1);

  bus.publish_raw(channel::kTrialState, good.data(), good.size());
  EXPECT_EQ(bus.drain(), 1);
  EXPECT_EQ(delivered, 1);
  st = bus.channel_stats(channel::kTrialState);
  EXPECT_EQ(st.received, 5);
  EXPECT_EQ(st.rejected(), 4);
  EXPECT_GE(st.last_accepted_us, 0);

  auto health = bus.link_health();
  ASSERT_EQ(health.size(), 1u);
  EXPECT_EQ(health[0].channel, channel::kTrialState);
  EXPECT_EQ(health[0].received, 5);
  EXPECT_EQ(health[0].rejected, 4);
  EXPECT_GE(health[0].age_ms, 0.0f);
}

TEST(Bus, WrongTypeOnAChannelIsRejectedAndCounted) {
  Bus bus("memq://");
  int delivered = 0;
  bus.subscribe<s2c_lcm::robot_state_t>(channel::kRobotState,
                                        [&](const s2c_lcm::robot_state_t&, const MessageInfo&) {
                                          ++delivered;
                                        });
  // Same shape family, different fingerprint: a robot command sent as state.
  bus.publish(channel::kRobotState, sample_robot_cmd());
  bus.publish(channel::kRobotState, sample_tracker_pose());
  EXPECT_EQ(bus.drain(), 2);
  EXPECT_EQ(delivered, 0);
  ChannelStats st = bus.channel_stats(channel::kRobotState);
  EXPECT_EQ(st.rejected_type, 2);
  EXPECT_EQ(st.rejected_malformed, 0);
  EXPECT_EQ(bus.link_health().at(0).rejected, 2);
}

TEST(Bus, AbsurdLengthFieldsDecodeAsMalformed) {
  // operator_cmd_t with nhmac = 0 ends with the 2-byte nhmac field.
  auto good = encode(sample_operator_cmd());
  s2c_lcm::operator_cmd_t out{};
  ASSERT_EQ(decode(good.data(), good.size(), out), DecodeStatus::ok);

  auto neg = good;
  neg[neg.size() - 2] = 0xff;  // nhmac = -1
  neg[neg.size() - 1] = 0xff;
  EXPECT_EQ(decode(neg.data(), neg.size(), out), DecodeStatus::malformed);

  auto huge = good;
  huge[huge.size() - 2] = 0x7f;  // nhmac = 32767 with no bytes behind it
  huge[huge.size() - 1] = 0xff;
  EXPECT_EQ(decode(huge.data(), huge.size(), out), DecodeStatus::malformed);

  // The sender string length sits after fingerprint, utime, session_id, seq.
  // INT32_MIN is the nasty one: unhardened lcm-gen code copies len - 1 bytes.
  for (int32_t bad : {0, -7, 1 << 30, std::numeric_limits<int32_t>::min(),
                      std::numeric_limits<int32_t>::min() + 1}) {
    auto s = good;
    uint32_t u = static_cast<uint32_t>(bad);
    for (int i = 0; i < 4; ++i) s[32 + i] = static_cast<uint8_t>(u >> (24 - 8 * i));
    EXPECT_EQ(decode(s.data(), s.size(), out), DecodeStatus::malformed) << bad;
  }

  auto fp = good;
  fp[3] ^= 0x40;
  EXPECT_EQ(decode(fp.data(), fp.size(), out), DecodeStatus::wrong_type);
}

TEST(Bus, RandomCorruptionNeverCrashesAndIsCountedWhenItFails) {
  Bus bus("memq://");
  int delivered = 0;
  bus.subscribe<s2c_lcm::console_status_t>("FUZZ", [&](const s2c_lcm::console_status_t& m,
                                                       const MessageInfo&) {
    ++delivered;
    EXPECT_TRUE(lengths_consistent(m));
  });
  auto good = encode(sample_console_status());
  uint64_t x = 0x9e3779b97f4a7c15ull;
  auto rnd = [&] {
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    return x;
  };
  const int kTrials = 2000;
  for (int i = 0; i < kTrials; ++i) {
    auto b = good;
    int flips = 1 + static_cast<int>(rnd() % 4);
    for (int f = 0; f < flips; ++f) b[8 + rnd() % (b.size() - 8)] = static_cast<uint8_t>(rnd());
    if (rnd() % 5 == 0) b.resize(8 + rnd() % (b.size() - 8));
    bus.publish_raw("FUZZ", b.data(), b.size());
    bus.drain();
  }
  ChannelStats st = bus.channel_stats("FUZZ");
  EXPECT_EQ(st.received, kTrials);
  EXPECT_EQ(st.accepted(), delivered);
  EXPECT_EQ(st.rejected_type, 0);
  EXPECT_GT(st.rejected_malformed, 0);
}

TEST(Bus, HandlerReturningFalseCountsAsRejectedAndDoesNotRefreshAge) {
  Bus bus("memq://");
  bus.subscribe<s2c_lcm::operator_cmd_t>(channel::kOperatorCmd,
                                         [](const s2c_lcm::operator_cmd_t& m, const MessageInfo&) {
                                           return m.session_id == 42;  // wrong session → reject
                                         });
  auto cmd = sample_operator_cmd();
  cmd.session_id = 41;
  bus.publish(channel::kOperatorCmd, cmd);
  bus.drain();
  ChannelStats st = bus.channel_stats(channel::kOperatorCmd);
  EXPECT_EQ(st.rejected_handler, 1);
  EXPECT_EQ(st.last_accepted_us, -1);
  EXPECT_FLOAT_EQ(bus.link_health().at(0).age_ms, -1.0f);

  cmd.session_id = 42;
  bus.publish(channel::kOperatorCmd, cmd);
  bus.drain();
  st = bus.channel_stats(channel::kOperatorCmd);
  EXPECT_EQ(st.accepted(), 1);
  EXPECT_EQ(st.received, 2);
}

namespace {
std::atomic<int> g_alarms{0};
extern "C" void count_alarm(int) { g_alarms.fetch_add(1); }
}  // namespace

// A signal that interrupts LCM's select() (here a 300 us interval timer whose
// handler has no SA_RESTART, as libFuzzer's and many watchdogs' are) is no
// transport failure: handle() keeps waiting or polling and never throws
// "LCM handle failed", and messages published meanwhile are all delivered.
TEST(Bus, SignalsInterruptingTheWaitAreNotFailures) {
  Bus bus("memq://");
  int got = 0;
  bus.subscribe<s2c_lcm::robot_state_t>(
      channel::kRobotState, [&](const s2c_lcm::robot_state_t&, const MessageInfo&) { ++got; });
  struct sigaction sa {}, old {};
  sa.sa_handler = count_alarm;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  ASSERT_EQ(sigaction(SIGALRM, &sa, &old), 0);
  itimerval every{{0, 300}, {0, 300}}, off{};
  ASSERT_EQ(setitimer(ITIMER_REAL, &every, nullptr), 0);
  int published = 0, timeouts = 0;
  const int before = g_alarms.load();
  std::string error;
  try {
    for (int i = 0; i < 400; ++i) {
      if (i % 2 == 0 && bus.publish(channel::kRobotState, sample_robot_state())) ++published;
      if (bus.handle(i % 4 == 3 ? 0 : 2) == 0) ++timeouts;
    }
    bus.drain();
  } catch (const std::exception& e) {
    error = e.what();
  }
  setitimer(ITIMER_REAL, &off, nullptr);
  sigaction(SIGALRM, &old, nullptr);
  EXPECT_EQ(error, "");
  EXPECT_GT(g_alarms.load() - before, 100) << "the timer should have fired throughout";
  EXPECT_EQ(published, 200);
  EXPECT_EQ(got, published);
  EXPECT_GT(timeouts, 0);
}

TEST(Bus, HandlerExceptionsSurfaceFromHandle) {
  Bus bus("memq://");
  bus.subscribe<s2c_lcm::robot_state_t>(channel::kRobotState,
                                        [](const s2c_lcm::robot_state_t&, const MessageInfo&) {
                                          throw std::runtime_error("handler broke");
                                        });
  bus.publish(channel::kRobotState, sample_robot_state());
  EXPECT_THROW(bus.handle(100), std::runtime_error);
  EXPECT_EQ(bus.channel_stats(channel::kRobotState).rejected_handler, 1);
  // The bus keeps working.
  EXPECT_EQ(bus.handle(0), 0);
}

TEST(Bus, LengthFieldsFollowTheVectors) {
  Bus bus("memq://");
  auto m = sample_trial_state();
  m.njoint = 0;  // stale length fields: the vectors win
  m.naction = 99;
  s2c_lcm::trial_state_t got{};
  bus.subscribe<s2c_lcm::trial_state_t>(channel::kTrialState,
                                        [&](const s2c_lcm::trial_state_t& r, const MessageInfo&) {
                                          got = r;
                                        });
  ASSERT_TRUE(bus.publish(channel::kTrialState, m));
  bus.drain();
  EXPECT_EQ(got.njoint, 12);
  EXPECT_EQ(got.naction, 3);
  EXPECT_EQ(got.joint_position, m.joint_position);

  m.executed.pop_back();  // proposed and executed must have the same length
  EXPECT_THROW(encode(m), std::length_error);
  // Publishing reports it instead of throwing into a control loop.
  const int64_t failures = bus.publish_failures();
  EXPECT_FALSE(bus.publish(channel::kTrialState, m));
  EXPECT_EQ(bus.publish_failures(), failures + 1);
  EXPECT_NE(bus.last_publish_failure().find("executed"), std::string::npos) << bus.last_publish_failure();
}

TEST(Bus, ReceiveThreadDeliversAndStops) {
  Bus bus("memq://");
  std::mutex mu;
  std::condition_variable cv;
  int n = 0;
  bus.subscribe<s2c_lcm::tracker_pose_t>(channel::kTrackerPose,
                                         [&](const s2c_lcm::tracker_pose_t&, const MessageInfo&) {
                                           std::lock_guard<std::mutex> l(mu);
                                           ++n;
                                           cv.notify_all();
                                         });
  bus.start_receive_thread();
  EXPECT_TRUE(bus.receiving());
  for (int i = 0; i < 5; ++i) bus.publish(channel::kTrackerPose, sample_tracker_pose());
  {
    std::unique_lock<std::mutex> l(mu);
    // A liveness bound, not a timing assertion.
    ASSERT_TRUE(cv.wait_for(l, std::chrono::seconds(30), [&] { return n == 5; }));
  }
  bus.stop_receive_thread();
  EXPECT_FALSE(bus.receiving());
  EXPECT_EQ(bus.channel_stats(channel::kTrackerPose).accepted(), 5);
}

TEST(Bus, UnsubscribeStopsDeliveryAndRawSeesEverything) {
  Bus bus("memq://");
  int typed = 0, raw = 0;
  auto id = bus.subscribe<s2c_lcm::robot_cmd_t>(
      channel::kRobotCmd, [&](const s2c_lcm::robot_cmd_t&, const MessageInfo&) { ++typed; });
  bus.subscribe_raw(".*", [&](const RawMessage& m) {
    ++raw;
    EXPECT_GT(m.size, 0u);
  });
  bus.publish(channel::kRobotCmd, sample_robot_cmd());
  bus.publish(channel::kTrackerPose, sample_tracker_pose());
  bus.drain();
  EXPECT_EQ(typed, 1);
  EXPECT_EQ(raw, 2);
  bus.unsubscribe(id);
  bus.publish(channel::kRobotCmd, sample_robot_cmd());
  bus.drain();
  EXPECT_EQ(typed, 1);
  EXPECT_EQ(raw, 3);
}

TEST(Bus, BadUrlsAreInputErrorsNamingTheUrl) {
  for (std::string url : {"", "bogus://x", "tcp://127.0.0.1:1"}) {
    try {
      Bus b(url);
      ADD_FAILURE() << "accepted '" << url << "'";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("url = '" + url + "'"), std::string::npos) << e.what();
    }
  }
}

TEST(Bus, LinkHealthListsSilentChannels) {
  Bus bus("memq://");
  bus.subscribe<s2c_lcm::robot_state_t>(channel::kRobotState,
                                        [](const s2c_lcm::robot_state_t&, const MessageInfo&) {});
  bus.subscribe<s2c_lcm::tracker_pose_t>(channel::kTrackerPose,
                                         [](const s2c_lcm::tracker_pose_t&, const MessageInfo&) {});
  bus.publish(channel::kRobotState, sample_robot_state());
  bus.drain();
  auto h = bus.link_health();
  ASSERT_EQ(h.size(), 2u);
  EXPECT_EQ(h[0].channel, channel::kRobotState);
  EXPECT_EQ(h[0].received, 1);
  EXPECT_GE(h[0].age_ms, 0.0f);
  EXPECT_GE(h[0].rate_hz, 1.0f);
  EXPECT_EQ(h[1].channel, channel::kTrackerPose);
  EXPECT_EQ(h[1].received, 0);
  EXPECT_FLOAT_EQ(h[1].age_ms, -1.0f);
  EXPECT_FLOAT_EQ(h[1].rate_hz, 0.0f);
}

TEST(LinkMonitor, RateAndAgeOverTheLastSecond) {
  LinkMonitor lm;
  lm.watch("A");
  EXPECT_DOUBLE_EQ(lm.age_ms("A", 0), -1.0);
  // 50 Hz for one second: t = 0, 20 ms, ..., 980 ms.
  for (int i = 0; i < 50; ++i) lm.record("A", Reject::none, i * 20'000);
  // Rejected messages count as received, never towards rate or age.
  lm.record("A", Reject::malformed, 990'000);
  lm.record("A", Reject::wrong_type, 991'000);
  lm.record("A", Reject::by_handler, 992'000);
  EXPECT_DOUBLE_EQ(lm.rate_hz("A", 990'000), 50.0);
  // At 1.5 s only the samples after 0.5 s remain: 520 ms .. 980 ms.
  EXPECT_DOUBLE_EQ(lm.rate_hz("A", 1'500'000), 24.0);
  EXPECT_DOUBLE_EQ(lm.age_ms("A", 1'500'000), 520.0);
  EXPECT_DOUBLE_EQ(lm.rate_hz("A", 5'000'000), 0.0);
  ChannelStats s = lm.stats("A");
  EXPECT_EQ(s.received, 53);
  EXPECT_EQ(s.rejected(), 3);
  EXPECT_EQ(s.accepted(), 50);
  auto snap = lm.snapshot(1'500'000);
  ASSERT_EQ(snap.size(), 1u);
  EXPECT_EQ(snap[0].received, 53);
  EXPECT_EQ(snap[0].rejected, 3);
  EXPECT_FLOAT_EQ(snap[0].rate_hz, 24.0f);
  EXPECT_FLOAT_EQ(snap[0].age_ms, 520.0f);
}

TEST(Messages, ChannelTypesAndFingerprints) {
  EXPECT_EQ(channel_type(channel::kTrialState), "trial_state_t");
  EXPECT_EQ(channel_type(channel::kTrackerPose), "tracker_pose_t");
  EXPECT_EQ(channel_type(channel::kBusClients), "bus_clients_t");
  EXPECT_EQ(channel_type("SOMETHING_ELSE"), "");
  auto b = encode(sample_robot_state());
  EXPECT_EQ(fingerprint_of(b.data(), b.size()), s2c_lcm::robot_state_t::getHash());
  EXPECT_EQ(fingerprint_of(b.data(), 7), 0);
}
