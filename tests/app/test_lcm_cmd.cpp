// `s2c lcm echo|stats|spy` on a recorded .lcmlog (and memq:// for the live
// path): echo's JSON lines are the messages, stats counts what a gap in a
// counter lost, spy prints a table when stdout is not a terminal, and bad
// input is one line with exit code 2.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <map>
#include <sstream>
#include <thread>

#include "backend/comm/json.h"
#include "backend/comm/log.h"
#include "tests/app/cli.h"
#include "tests/comm/sample_messages.h"
#include "tests/tools/netns.h"

using namespace s2c;
using namespace s2c::comm;
using namespace s2c::comm::testing;
using s2c::test::run;

namespace {

std::vector<std::string> split_lines(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  std::string l;
  while (std::getline(in, l))
    if (!l.empty()) out.push_back(l);
  return out;
}

// A 2 s recording at 50 Hz: ROBOT_CMD seq 1..100 with seq 30-34 and 70-74
// dropped (10 lost), TRACKER_POSE for two trackers (none lost), one
// TRIAL_STATE per tick with tick 1..100 (tick 51-52 dropped), a garbage
// ROBOT_STATE and an OPAQUE channel of no s2c type.
class LcmCmd : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::filesystem::temp_directory_path() / ("s2c_lcm_cmd_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
    log_ = (dir_ / "round.lcmlog").string();
    LogWriter w(log_);
    const int64_t t0 = 1717171700000000;
    for (int k = 1; k <= 100; ++k) {
      const int64_t t = t0 + int64_t(k) * 20000;
      if (!((k >= 30 && k <= 34) || (k >= 70 && k <= 74))) {
        auto c = sample_robot_cmd();
        c.seq = k;
        c.utime = t;
        c.q[0] = 0.1f * float(k);
        w.write(channel::kRobotCmd, t, c);
      }
      for (const char* id : {"robot", "human"}) {
        auto p = sample_tracker_pose();
        p.tracker_id = id;
        p.utime = t;
        w.write(channel::kTrackerPose, t + 100, p);
      }
      if (k != 51 && k != 52) {
        auto s = sample_trial_state();
        s.tick = k;
        w.write(channel::kTrialState, t + 200, s);
      }
    }
    const uint8_t junk[12] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
    w.write(channel::kRobotState, t0 + 1000000, junk, sizeof junk);
    w.write("OPAQUE", t0 + 1000001, junk, sizeof junk);
    w.close();
  }
  static void TearDownTestSuite() { std::filesystem::remove_all(dir_); }

  static inline std::filesystem::path dir_;
  static inline std::string log_;
};

}  // namespace

TEST_F(LcmCmd, EchoPrintsEachMessageAsOneJsonLine) {
  auto r = run("lcm echo ROBOT_CMD --log " + log_);
  ASSERT_EQ(r.code, 0) << r.out;
  auto lines = split_lines(r.out);
  ASSERT_EQ(lines.size(), 90u) << r.out.substr(0, 500);
  auto want = sample_robot_cmd();
  for (size_t i = 0; i < lines.size(); ++i) {
    Json j = Json::parse(lines[i]);
    ASSERT_TRUE(j.contains("seq")) << lines[i];
    EXPECT_EQ(j["mode"], want.mode);
    EXPECT_EQ(j["kp"].size(), 12u);
    // The JSON encodes back to the message that was logged.
    auto back = from_json(j, "robot_cmd_t");
    s2c_lcm::robot_cmd_t m{};
    ASSERT_EQ(decode(back.data(), back.size(), m), DecodeStatus::ok);
    EXPECT_EQ(m.q[0], 0.1f * float(m.seq)) << lines[i];
  }
  EXPECT_EQ(Json::parse(lines[0])["seq"], 1);
  EXPECT_EQ(Json::parse(lines[29])["seq"], 35);  // 30..34 were not logged

  // The same through a file:// URL; --count stops early; --envelope wraps.
  auto u = run("lcm echo TRACKER_POSE --url 'file://" + log_ + "?mode=r' --count 3 --envelope");
  ASSERT_EQ(u.code, 0) << u.out;
  auto ul = split_lines(u.out);
  ASSERT_EQ(ul.size(), 3u) << u.out;
  Json e = Json::parse(ul[1]);
  EXPECT_EQ(e["channel"], "TRACKER_POSE");
  EXPECT_EQ(e["type"], "tracker_pose_t");
  EXPECT_EQ(e["utime"], 1717171700000000 + 20000 + 100);
  EXPECT_EQ(e["message"]["tracker_id"], "human");
  EXPECT_EQ(e["message"]["valid"], true);
}

TEST_F(LcmCmd, EchoReportsMessagesThatDoNotDecodeAndGoesOn) {
  auto r = run("lcm echo ROBOT_STATE --log " + log_);
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("ROBOT_STATE: robot_state_t: 12 bytes"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1 message(s) did not decode"), std::string::npos) << r.out;
}

TEST_F(LcmCmd, StatsCountsLossFromCounterGaps) {
  auto r = run("lcm stats --log " + log_ + " --json");
  ASSERT_EQ(r.code, 0) << r.out;
  std::map<std::string, Json> rows;
  for (const auto& l : split_lines(r.out)) {
    Json j = Json::parse(l);
    rows[j["stream"].get<std::string>()] = j;
  }
  ASSERT_TRUE(rows.count("ROBOT_CMD")) << r.out;
  EXPECT_EQ(rows["ROBOT_CMD"]["count"], 90);
  EXPECT_EQ(rows["ROBOT_CMD"]["counter"], "seq");
  EXPECT_EQ(rows["ROBOT_CMD"]["lost"], 10);
  EXPECT_EQ(rows["ROBOT_CMD"]["errors"], 0);
  EXPECT_NEAR(rows["ROBOT_CMD"]["max_gap_ms"].get<double>(), 120.0, 1e-6);  // 6 periods across a drop
  EXPECT_EQ(rows["TRIAL_STATE"]["counter"], "tick");
  EXPECT_EQ(rows["TRIAL_STATE"]["lost"], 2);
  for (const char* t : {"TRACKER_POSE[human]", "TRACKER_POSE[robot]"}) {
    ASSERT_TRUE(rows.count(t)) << r.out;
    EXPECT_EQ(rows[t]["count"], 100);
    EXPECT_EQ(rows[t]["counter"], "utime");
    EXPECT_EQ(rows[t]["lost"], 0);
    EXPECT_NEAR(rows[t]["period_ms"].get<double>(), 20.0, 1e-6);
    EXPECT_NEAR(rows[t]["jitter_ms"].get<double>(), 0.0, 1e-6);
    EXPECT_NEAR(rows[t]["rate_hz"].get<double>(), 50.0, 1.0);
  }
  EXPECT_EQ(rows["ROBOT_STATE"]["errors"], 1);
  EXPECT_EQ(rows["OPAQUE"]["type"], "?");

  // The table says the same.
  auto t = run("lcm stats --log " + log_);
  ASSERT_EQ(t.code, 0) << t.out;
  EXPECT_NE(t.out.find("LOSS%"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("10.0"), std::string::npos) << "10 of 100 ROBOT_CMD lost:\n" << t.out;

  // A window: the first 0.99 s after the first event (seq 1) holds ROBOT_CMD seq 1..50 less 30..34.
  auto w = run("lcm stats --log " + log_ + " --json --seconds 0.99");
  ASSERT_EQ(w.code, 0) << w.out;
  for (const auto& l : split_lines(w.out)) {
    Json j = Json::parse(l);
    if (j["stream"] == "ROBOT_CMD") {
      EXPECT_EQ(j["count"], 45);
      EXPECT_EQ(j["lost"], 5);
    }
  }
}

TEST_F(LcmCmd, SpyPrintsATableOnAPipe) {
  auto r = run("lcm spy --log " + log_);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out.find("\033["), std::string::npos) << "no terminal codes on a pipe";
  EXPECT_NE(r.out.find("CHANNEL"), std::string::npos) << r.out;
  bool robot_cmd = false, robot_state = false;
  for (const auto& l : split_lines(r.out)) {
    std::istringstream in(l);
    std::string ch, type, rate, age, size, count, errors;
    in >> ch >> type >> rate >> age >> size >> count >> errors;
    if (ch == "ROBOT_CMD") {
      robot_cmd = true;
      EXPECT_EQ(type, "robot_cmd_t");
      EXPECT_EQ(count, "90");
      EXPECT_EQ(errors, "0");
      EXPECT_EQ(size, std::to_string(encode(sample_robot_cmd()).size()));
    }
    if (ch == "ROBOT_STATE") {
      robot_state = true;
      EXPECT_EQ(errors, "1") << l;
    }
  }
  EXPECT_TRUE(robot_cmd && robot_state) << r.out;

  // Live (memq:// hears only its own process): an empty table, then exit.
  auto live = run("lcm spy --url memq:// --once --seconds 0.2");
  EXPECT_EQ(live.code, 0) << live.out;
  EXPECT_NE(live.out.find("(no messages yet)"), std::string::npos) << live.out;
  auto st = run("lcm stats --url memq:// --seconds 0.2");
  EXPECT_EQ(st.code, 0) << st.out;
  EXPECT_NE(st.out.find("(no messages)"), std::string::npos) << st.out;
}

// BUS_CLIENTS (a bus server's remote clients): spy prints a "remote
// clients" table under the channel table, the lagging client marked; echo
// prints the message as JSON.
TEST_F(LcmCmd, SpyAndEchoShowTheRemoteClientsOfBusServers) {
  const std::string log = (dir_ / "clients.lcmlog").string();
  {
    LogWriter w(log);
    auto m = sample_bus_clients();  // client 2 lag 12.5 ms, client 3 idle
    m.clients[1].lag_ms = 750;
    w.write(channel::kBusClients, m.utime, m);
    auto f = sample_bus_clients();
    f.server = "foxglove";
    f.listen = "127.0.0.1:8765";
    f.clients.clear();
    w.write(channel::kBusClients, m.utime + 500000, f);
    w.close();
  }
  auto r = run("lcm spy --log " + log);
  ASSERT_EQ(r.code, 0) << r.out;
  const auto lines = split_lines(r.out);
  size_t table = lines.size();
  for (size_t i = 0; i < lines.size(); ++i)
    if (lines[i].rfind("remote clients (BUS_CLIENTS)", 0) == 0) table = i;
  ASSERT_LT(table + 1, lines.size()) << r.out;
  bool channel_row = false;
  for (size_t i = 0; i < table; ++i) channel_row = channel_row || lines[i].rfind("BUS_CLIENTS ", 0) == 0;
  EXPECT_TRUE(channel_row) << "the channel table comes first: " << r.out;
  std::vector<std::vector<std::string>> rows;
  for (size_t i = table + 2; i < lines.size(); ++i) {
    std::istringstream in(lines[i]);
    std::vector<std::string> f;
    for (std::string w; in >> w;) f.push_back(w);
    rows.push_back(f);
  }
  // SERVER(2 words) PEER ID UP_S QUEUE_B SENT REFUSED LAG_MS [!] CHANNELS
  ASSERT_GE(rows.size(), 4u) << r.out;
  EXPECT_EQ(rows[0][0], "foxglove");
  EXPECT_EQ(rows[0][2], "(no") << "a server without clients says so: " << r.out;
  const auto& a = rows[2];  // relay's first client
  ASSERT_EQ(a.size(), 10u) << r.out;
  EXPECT_EQ(a[0] + " " + a[1], "relay 127.0.0.1:7700");
  EXPECT_EQ(a[2], "127.0.0.1:50312");
  EXPECT_EQ(a[3], "2");
  EXPECT_EQ(a[4], "21") << "connected 21 s before the report";
  EXPECT_EQ(a[5], "4096");
  EXPECT_EQ(a[6], "1234");
  EXPECT_EQ(a[7], "1");
  EXPECT_EQ(a[8], "12.5");
  EXPECT_EQ(a[9], "TRIAL_STATE,CONSOLE_STATUS");
  const auto& b = rows[3];
  ASSERT_EQ(b.size(), 11u) << r.out;
  EXPECT_EQ(b[8], "750.0");
  EXPECT_EQ(b[9], "!") << "lag over 500 ms is marked";
  EXPECT_EQ(b[10], "-") << "no subscriptions";
  EXPECT_NE(r.out.find("relay 127.0.0.1:7700: 3 accepted, 1 dropped slow, 0 dropped bad"), std::string::npos) << r.out;

  auto e = run("lcm echo BUS_CLIENTS --log " + log);
  ASSERT_EQ(e.code, 0) << e.out;
  const auto j = split_lines(e.out);
  ASSERT_EQ(j.size(), 2u) << e.out;
  auto back = from_json(Json::parse(j[0]), "bus_clients_t");
  s2c_lcm::bus_clients_t m{};
  ASSERT_EQ(decode(back.data(), back.size(), m), DecodeStatus::ok);
  EXPECT_EQ(m.clients.size(), 2u);
  EXPECT_FLOAT_EQ(m.clients[1].lag_ms, 750.f);
  EXPECT_NE(j[1].find("\"server\":\"foxglove\""), std::string::npos) << j[1];
}

TEST_F(LcmCmd, BadInputIsOneLineAndExitTwo) {
  for (const std::string& args :
       {"lcm echo NO_SUCH_CHANNEL --log " + log_, std::string("lcm spy --url bogus://x --once"),
        std::string("lcm stats --url ''"), "lcm stats --log " + (dir_ / "missing.lcmlog").string(),
        "lcm echo ROBOT_CMD --url 'file://" + log_ + "?mode=w'", std::string("lcm spy --interval 0 --url memq://"),
        "lcm echo ROBOT_CMD --url memq:// --log " + log_}) {
    auto r = run(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.out;
    EXPECT_EQ(s2c::test::lines(r.out), 1) << args << "\n" << r.out;
  }
  auto r = run("lcm echo NO_SUCH_CHANNEL --log " + log_);
  EXPECT_NE(r.out.find("TRIAL_STATE"), std::string::npos) << "names the channels: " << r.out;
}

// The live bus for real: another process (this test) publishes ROBOT_CMD at
// 100 Hz over udpm:// with every 10th seq left out while `s2c lcm` listens
// (inside tests/tools/lcm-netns only; ctest lcm_cmd_udpm_in_netns).
TEST(LcmCmdUdpm, StatsAndEchoHearAnotherProcess) {
  S2C_REQUIRE_LOOPBACK_ONLY();
  std::atomic<bool> stop{false};
  std::thread pub([&] {
    Bus bus(s2c::test::kUdpmUrl);
    auto c = sample_robot_cmd();
    for (int64_t seq = 1; !stop.load(); ++seq) {
      if (seq % 10 != 0) {
        c.seq = seq;
        bus.publish(channel::kRobotCmd, c);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  });
  const std::string url = std::string("'") + s2c::test::kUdpmUrl + "'";
  auto st = run("lcm stats --url " + url + " --seconds 1.5 --json");
  auto echo = run("lcm echo ROBOT_CMD --url " + url + " --count 12");
  auto spy = run("lcm spy --url " + url + " --once --seconds 0.5");
  stop = true;
  pub.join();

  ASSERT_EQ(st.code, 0) << st.out;
  Json row;
  for (const auto& l : split_lines(st.out))
    if (Json j = Json::parse(l); j["stream"] == "ROBOT_CMD") row = j;
  ASSERT_FALSE(row.is_null()) << st.out;
  const int64_t count = row["count"], lost = row["lost"];
  EXPECT_GT(count, 60) << st.out;  // ~135 in 1.5 s; a loaded machine sleeps longer
  EXPECT_NEAR(double(lost), double(count) / 9.0, 2.0) << "one in ten left out: " << st.out;
  EXPECT_EQ(row["errors"], 0);

  ASSERT_EQ(echo.code, 0) << echo.out;
  auto lines = split_lines(echo.out);
  ASSERT_EQ(lines.size(), 12u) << echo.out;
  for (const auto& l : lines) EXPECT_NE(Json::parse(l)["seq"].get<int64_t>() % 10, 0) << l;

  ASSERT_EQ(spy.code, 0) << spy.out;
  EXPECT_NE(spy.out.find("robot_cmd_t"), std::string::npos) << spy.out;
}
