// Hostile strings on the bus: NUL bytes and invalid UTF-8 are refused at
// decode for every message type that has strings (or flagged, for a receiver
// that asks), publishing never throws, and a round log stops at its size cap
// or on a failed write without throwing into the bus.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>

#include <filesystem>
#include <functional>

#include "backend/comm/bus.h"
#include "backend/comm/log.h"
#include "tests/comm/sample_messages.h"

using namespace s2c;
using namespace s2c::comm;
using namespace s2c::comm::testing;

namespace {

const std::string kNul("bad\0name", 8);
const std::string kBadUtf8 = "bad\xC3(";

// Encodes `m` as a sender that does not check would (lcm-gen writes a
// string up to its NUL, so build the bytes of the long form by hand: put the
// bad text in with a same-length placeholder, then patch the bytes).
template <class T>
std::vector<uint8_t> encode_with(T m, std::string T::*field, const std::string& bad) {
  m.*field = std::string(bad.size(), 'Q');
  auto buf = encode(m);
  const std::string marker(bad.size(), 'Q');
  auto it = std::search(buf.begin(), buf.end(), marker.begin(), marker.end());
  EXPECT_NE(it, buf.end());
  std::copy(bad.begin(), bad.end(), it);
  return buf;
}

template <class T>
void expect_refused(const T& sample, std::string T::*field, const char* name) {
  for (const std::string& bad : {kNul, kBadUtf8}) {
    auto buf = encode_with(sample, field, bad);
    T out{};
    EXPECT_EQ(decode(buf.data(), buf.size(), out), DecodeStatus::bad_text) << name;
    EXPECT_EQ(out.*field, bad) << name << ": the fields are still filled";
  }
}

// Strings inside arrays and nested types: each mutation puts a placeholder
// where the bad text goes; the bytes are patched to hold a NUL there.
template <class T>
void expect_nested_refused(const T& sample,
                           const std::vector<std::function<void(T&, const std::string&)>>& mutations) {
  for (const auto& mutate : mutations) {
    T m = sample;
    mutate(m, "QQQQQQQQ");
    auto buf = encode(m);
    const std::string marker(8, 'Q');
    auto it = std::search(buf.begin(), buf.end(), marker.begin(), marker.end());
    ASSERT_NE(it, buf.end());
    std::copy(kNul.begin(), kNul.end(), it);
    T out{};
    EXPECT_EQ(decode(buf.data(), buf.size(), out), DecodeStatus::bad_text);
  }
}

std::filesystem::path temp_dir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() /
           ("s2c_text_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace

TEST(HostileText, EveryStringFieldIsCheckedAtDecode) {
  using s2c_lcm::operator_cmd_t;
  expect_refused(sample_operator_cmd(), &operator_cmd_t::sender, "sender");
  expect_refused(sample_operator_cmd(), &operator_cmd_t::role, "role");
  expect_refused(sample_operator_cmd(), &operator_cmd_t::method, "method");
  expect_refused(sample_operator_cmd(), &operator_cmd_t::text, "text");
  expect_refused(sample_operator_cmd(), &operator_cmd_t::outcome_override, "outcome_override");
  expect_refused(sample_tracker_pose(), &s2c_lcm::tracker_pose_t::tracker_id, "tracker_id");
  using s2c_lcm::round_event_t;
  for (auto f : {&round_event_t::method, &round_event_t::robot_role, &round_event_t::winner,
                 &round_event_t::cause, &round_event_t::fault, &round_event_t::reason})
    expect_refused(sample_round_event(), f, "round_event_t");
  using s2c_lcm::trial_state_t;
  for (auto f : {&trial_state_t::game, &trial_state_t::method, &trial_state_t::robot_role,
                 &trial_state_t::robot_model})
    expect_refused(sample_trial_state(), f, "trial_state_t");
  using s2c_lcm::console_status_t;
  for (auto f : {&console_status_t::state, &console_status_t::game, &console_status_t::robot_model,
                 &console_status_t::armed_method, &console_status_t::armed_role, &console_status_t::io_error})
    expect_refused(sample_console_status(), f, "console_status_t");
  // Strings inside arrays and nested types.
  auto cs = sample_console_status();
  ASSERT_FALSE(cs.methods.empty());
  ASSERT_FALSE(cs.links.empty());
  ASSERT_FALSE(cs.jobs.empty());
  expect_nested_refused<console_status_t>(
      cs, {[](console_status_t& m, const std::string& t) { m.methods[0] = t; },
           [](console_status_t& m, const std::string& t) { m.links[0].channel = t; },
           [](console_status_t& m, const std::string& t) { m.jobs[0].line = t; },
           [](console_status_t& m, const std::string& t) { m.jobs[0].kind = t; }});
  using s2c_lcm::bus_clients_t;
  for (auto f : {&bus_clients_t::server, &bus_clients_t::listen})
    expect_refused(sample_bus_clients(), f, "bus_clients_t");
  expect_nested_refused<bus_clients_t>(
      sample_bus_clients(), {[](bus_clients_t& m, const std::string& t) { m.clients[0].peer = t; },
                             [](bus_clients_t& m, const std::string& t) { m.clients[0].channels[1] = t; }});
  // The good samples still decode.
  {
    auto b = encode(sample_bus_clients());
    bus_clients_t out{};
    EXPECT_EQ(decode(b.data(), b.size(), out), DecodeStatus::ok);
  }
  auto good = encode(sample_operator_cmd());
  s2c_lcm::operator_cmd_t out{};
  EXPECT_EQ(decode(good.data(), good.size(), out), DecodeStatus::ok);
}

TEST(HostileText, BusRejectsBadTextUnlessTheSubscriptionAsksForIt) {
  Bus bus("memq://");
  int strict = 0, flagged = 0, flagged_bad = 0;
  bus.subscribe<s2c_lcm::operator_cmd_t>(channel::kOperatorCmd,
                                         [&](const s2c_lcm::operator_cmd_t&, const MessageInfo&) { ++strict; });
  bus.subscribe<s2c_lcm::operator_cmd_t>(
      channel::kOperatorCmd,
      [&](const s2c_lcm::operator_cmd_t&, const MessageInfo& i) {
        ++flagged;
        if (!i.text_ok) ++flagged_bad;
      },
      TextPolicy::flag);
  auto bad = encode_with(sample_operator_cmd(), &s2c_lcm::operator_cmd_t::sender, kNul);
  bus.publish_raw(channel::kOperatorCmd, bad.data(), bad.size());
  bus.publish(channel::kOperatorCmd, sample_operator_cmd());
  bus.drain();
  EXPECT_EQ(strict, 1);
  EXPECT_EQ(flagged, 2);
  EXPECT_EQ(flagged_bad, 1);
  // The strict subscription counted it as malformed.
  EXPECT_GE(bus.channel_stats(channel::kOperatorCmd).rejected_malformed, 1);
}

TEST(HostileText, PublishingAStringWithANulFailsWithoutThrowing) {
  Bus bus("memq://");
  auto ev = sample_round_event();
  ev.reason = kNul;  // what an unchecked peer string would have made the console send
  bool sent = true;
  EXPECT_NO_THROW(sent = bus.publish(channel::kRoundEvent, ev));
  EXPECT_FALSE(sent);
  EXPECT_EQ(bus.publish_failures(), 1);
  EXPECT_NE(bus.last_publish_failure().find(channel::kRoundEvent), std::string::npos);
}

TEST(HostileText, RoundLogStopsAtItsCapAndKeepsWhatItHas) {
  auto d = temp_dir("cap");
  const std::string path = (d / "round.lcmlog").string();
  Bus bus("memq://");
  {
    LogWriter log(path, 20'000);
    auto id = log.record_from(bus, "TRIAL_STATE|ROUND_EVENT");
    std::vector<uint8_t> big(1000, 7);
    for (int i = 0; i < 100; ++i) {
      bus.publish_raw(channel::kTrialState, big.data(), big.size());
      bus.publish_raw("SOMEONE_ELSES_CHANNEL", big.data(), big.size());  // not recorded
      bus.publish_raw("TRIAL_STATE_2", big.data(), 10);  // nor what only starts or ends like a name
      bus.publish_raw("X_ROUND_EVENT", big.data(), 10);
      EXPECT_NO_THROW(bus.drain());
    }
    EXPECT_NE(log.failure().find("size cap"), std::string::npos) << log.failure();
    EXPECT_FALSE(log.is_open());
    EXPECT_LE(log.bytes(), 20'000);
    EXPECT_GE(log.events(), 15);
    bus.unsubscribe(id);
  }
  // Closed and renamed as far as it got: a complete, readable log.
  EXPECT_FALSE(std::filesystem::exists(path + ".partial"));
  LogReader in(path);
  auto all = in.read_all();
  EXPECT_GE(all.size(), 15u);
  for (const auto& e : all) EXPECT_EQ(e.channel, channel::kTrialState);
  EXPECT_LE(std::filesystem::file_size(path), 20'000u);
}

TEST(HostileText, RoundLogWriteFailureStopsRecordingWithoutThrowing) {
  // A real write failure: a file size limit (EFBIG past it, like ENOSPC on a
  // full disk), for this process and this test only.
  Bus bus("memq://");
  auto d = temp_dir("full");
  const std::string path = (d / "round.lcmlog").string();
  auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  rlimit old{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
  {
    LogWriter log(path);
    auto id = log.record_from(bus, ".*");
    std::vector<uint8_t> big(60000, 1);
    rlimit small = old;
    small.rlim_cur = 100'000;
    ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
    for (int i = 0; i < 50; ++i) {
      bus.publish_raw(channel::kTrialState, big.data(), big.size());
      EXPECT_NO_THROW(bus.drain());
    }
    ::setrlimit(RLIMIT_FSIZE, &old);
    EXPECT_FALSE(log.failure().empty());
    EXPECT_FALSE(log.is_open());
    EXPECT_LT(log.events(), 50);
    bus.unsubscribe(id);
  }
  std::signal(SIGXFSZ, old_handler);
}
