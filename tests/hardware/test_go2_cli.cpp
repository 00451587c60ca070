// `s2c go2-bridge` and `s2c go2-sim-port` as separate processes. Bad input
// (exit 2, one line naming the field) needs no network and runs anywhere;
// Go2CliNetns.* open DDS and udpm:// and run only inside the wrapper: the
// bridge refusing to start without lowstate (exit 1), a dry run against the
// sim port, and the console's side of LCM (this test) driving bridge and sim
// port processes: stand-up, then ROBOT_CMD cut -> damping in ROBOT_STATE.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <future>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>

#include "backend/comm/bus.h"
#include "tests/app/cli.h"
#include "tests/tools/netns.h"

using s2c::test::lines;
using s2c::test::run;
using Cmd = s2c_lcm::robot_cmd_t;

namespace {

const std::string kUdpm = std::string("'") + s2c::test::kUdpmUrl + "'";

std::string tmp(const std::string& name) {
  return ::testing::TempDir() + "s2c_go2_cli_" + name;
}

// Runs a shell line (several processes), capturing stdout and stderr.
s2c::test::Run shell(const std::string& line) {
  s2c::test::Run r;
  FILE* p = popen(("(" + line + ") 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  int st = pclose(p);
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  return r;
}

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

const std::string exe = S2C_EXE;

}  // namespace

TEST(Go2Cli, HelpListsTheFlags) {
  auto r = run("go2-bridge --help");
  EXPECT_EQ(r.code, 0);
  for (auto f : {"--iface", "--domain", "--lcm", "--config", "--dry-run"})
    EXPECT_NE(r.out.find(f), std::string::npos) << f;
  EXPECT_EQ(run("go2-sim-port --help").code, 0);
  auto keys = run("config keys");
  EXPECT_NE(keys.out.find("go2_bridge.cmd_timeout_s"), std::string::npos);
  EXPECT_NE(keys.out.find("go2_bridge.sim_port.physics_dt"), std::string::npos);
}

// Issue 12 item 10 through the CLI: a directory, an empty file, duplicate
// keys and a non-scalar value are bad input (exit 2, one line naming the file
// and the key), not defaults or "bad conversion" with exit 1.
TEST(Go2Cli, HostileConfigFilesExit2) {
  const std::string dir = tmp("cfgdir");
  std::filesystem::create_directories(dir);
  auto r = run("go2-bridge --iface lo --lcm memq:// --config " + dir);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(lines(r.out), 1) << r.out;
  EXPECT_NE(r.out.find(dir), std::string::npos) << r.out;
  struct Case {
    const char* name;
    const char* text;
    const char* must;
  };
  for (const Case& c : {Case{"empty.yaml", "", "empty"},
                        Case{"dup.yaml", "go2_bridge:\n  kp_max: 50\n  kp_max: 90\n", "go2_bridge.kp_max"},
                        Case{"map.yaml", "go2_bridge:\n  kp_max: {a: 1}\n", "go2_bridge.kp_max"},
                        Case{"key.yaml", "go2_bridge:\n  ? [kp_max]\n  : 1\n", "go2_bridge"}}) {
    const std::string f = tmp(c.name);
    { std::ofstream(f) << c.text; }
    r = run("go2-bridge --iface lo --lcm memq:// --config " + f);
    EXPECT_EQ(r.code, 2) << c.name << ": " << r.out;
    EXPECT_EQ(lines(r.out), 1) << c.name << ": " << r.out;
    EXPECT_NE(r.out.find(f), std::string::npos) << r.out;
    EXPECT_NE(r.out.find(c.must), std::string::npos) << c.name << ": " << r.out;
    EXPECT_EQ(r.out.find("bad conversion"), std::string::npos) << r.out;
  }
  std::filesystem::remove_all(dir);
}

TEST(Go2Cli, BadInputIsOneLineAndExit2) {
  // None of these gets as far as opening DDS.
  auto r = run("go2-bridge --iface lo");  // --lcm missing
  EXPECT_EQ(r.code, 2) << r.out;
  r = run("go2-bridge --iface 'no such!' --lcm memq://");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(lines(r.out), 1) << r.out;
  EXPECT_NE(r.out.find("iface = 'no such!'"), std::string::npos) << r.out;
  r = run("go2-bridge --iface nosuchif0 --lcm memq://");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(lines(r.out), 1) << r.out;
  EXPECT_NE(r.out.find("no network interface"), std::string::npos) << r.out;
  r = run("go2-bridge --iface lo --lcm memq:// --domain 400");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("domain = '400'"), std::string::npos) << r.out;
  r = run("go2-bridge --iface lo --lcm memq:// --set go2_bridge.cmd_timeout_s=99");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(lines(r.out), 1) << r.out;
  EXPECT_NE(r.out.find("cmd_timeout_s"), std::string::npos) << r.out;

  const std::string bad = tmp("bad.yaml");
  { std::ofstream(bad) << "go2_bridge:\n  tau_max: [10, 10]\n"; }
  r = run("go2-bridge --iface lo --lcm memq:// --config " + bad);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(lines(r.out), 1) << r.out;
  EXPECT_NE(r.out.find(bad), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("go2_bridge.tau_max"), std::string::npos) << r.out;
  const std::string unknown = tmp("unknown.yaml");
  { std::ofstream(unknown) << "go2_bridge:\n  cmd_timeout: 0.2\n"; }
  r = run("go2-bridge --iface lo --lcm memq:// --config " + unknown);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("cmd_timeout"), std::string::npos) << r.out;
  r = run("go2-sim-port --set go2_bridge.sim_port.physics_dt=0.003");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("physics_dt"), std::string::npos) << r.out;
}

TEST(Go2CliNetns, RefusesToStartWithoutLowstate) {
  S2C_REQUIRE_LOOPBACK_ONLY();
  auto r = run("go2-bridge --iface lo --lcm " + kUdpm + " --set go2_bridge.startup_wait_s=0.5");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("refusing to start"), std::string::npos) << r.out;
}

TEST(Go2CliNetns, DryRunAgainstTheSimPort) {
  S2C_REQUIRE_LOOPBACK_ONLY();
  const std::string log = tmp("dry_port.log");
  auto r = shell(exe + " go2-sim-port --iface lo --duration 3 --set go2_bridge.sim_port.settle_s=0 > " +
                 log + " 2>&1 & " + exe + " go2-bridge --iface lo --lcm " + kUdpm +
                 " --dry-run --duration 1; rc=$?; wait; exit $rc");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("dry-run t="), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("mode=damping"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("printed (not sent)"), std::string::npos) << r.out;
  const std::string port = slurp(log);
  EXPECT_NE(port.find("rt/lowcmd 0 received"), std::string::npos) << port;
}

TEST(Go2CliNetns, ProcessesStandUpThenDampWhenRobotCmdStops) {
  S2C_REQUIRE_LOOPBACK_ONLY();
  const std::string port_log = tmp("port.log"), bridge_log = tmp("bridge.log");
  // Sim port and bridge as their own processes; this test is the console.
  auto procs = std::async(std::launch::async, [&] {
    return shell(exe + " go2-sim-port --iface lo --duration 9 --set go2_bridge.sim_port.settle_s=0.5 > " +
                 port_log + " 2>&1 & " + exe + " go2-bridge --iface lo --lcm " + kUdpm +
                 " --duration 6 --set go2_bridge.stand_up_s=1.0 > " + bridge_log +
                 " 2>&1; rc=$?; wait; exit $rc");
  });
  s2c::comm::Bus bus(s2c::test::kUdpmUrl);
  std::mutex mu;
  s2c_lcm::robot_state_t last{};
  int64_t n = 0;
  bus.subscribe<s2c_lcm::robot_state_t>(s2c::comm::channel::kRobotState,
                                        [&](const s2c_lcm::robot_state_t& m,
                                            const s2c::comm::MessageInfo&) {
                                          std::lock_guard<std::mutex> lock(mu);
                                          last = m;
                                          ++n;
                                        });
  bus.start_receive_thread();
  auto get = [&] {
    std::lock_guard<std::mutex> lock(mu);
    return std::make_pair(n, last);
  };
  auto wait_for = [&](auto pred, double s) {
    auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(s);
    while (std::chrono::steady_clock::now() < end) {
      if (pred()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return pred();
  };
  ASSERT_TRUE(wait_for([&] { return get().first > 10; }, 6.0)) << "no ROBOT_STATE from the bridge";
  EXPECT_EQ(get().second.mode, 1) << "damping before any ROBOT_CMD";

  // Stand up: MODE_STAND_UP at 50 Hz for 2 s.
  Cmd c{};
  c.mode = Cmd::MODE_STAND_UP;
  auto next = std::chrono::steady_clock::now();
  for (int k = 0; k < 100; ++k) {
    c.seq = k;
    c.utime = std::chrono::duration_cast<std::chrono::microseconds>(
                  std::chrono::system_clock::now().time_since_epoch())
                  .count();  // wall clock, as the console stamps it
    bus.publish(s2c::comm::channel::kRobotCmd, c);
    next += std::chrono::milliseconds(20);
    std::this_thread::sleep_until(next);
  }
  auto standing = get().second;
  EXPECT_EQ(standing.mode, 0);
  for (int leg = 0; leg < 4; ++leg) {
    EXPECT_NEAR(standing.q[3 * leg + 1], 0.67, 0.2) << "thigh of leg " << leg;
    EXPECT_NEAR(standing.q[3 * leg + 2], -1.3, 0.2) << "calf of leg " << leg;
  }
  // Cut ROBOT_CMD: damping (mode 1) within the timeout (0.2 s) plus slack.
  EXPECT_TRUE(wait_for([&] { return get().second.mode == 1; }, 1.5))
      << "the bridge did not damp after ROBOT_CMD stopped";

  auto r = procs.get();
  EXPECT_EQ(r.code, 0) << r.out << slurp(bridge_log) << slurp(port_log);
  const std::string b = slurp(bridge_log), p = slurp(port_log);
  EXPECT_NE(b.find("watchdog trips: ROBOT_CMD 1"), std::string::npos) << b;
  EXPECT_NE(p.find("0 dropped for a wrong CRC"), std::string::npos) << p;
}
