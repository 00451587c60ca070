// `s2c lcm relay` as a process on loopback: it prints where it listens, a
// liblcm tcpq client publishes through it onto its (memq://) bus and gets the
// message back because it subscribed, the channel off the allow list is
// refused, and the final status line counts it all; bad input is one line
// naming the flag, exit 2. RelayNetns (inside tests/tools/lcm-netns, ctest
// relay_cli_in_netns): the console with its twin on udpm://, the relay and a
// remote `s2c lcm echo` on tcpq:// as separate processes.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <lcm/lcm-cpp.hpp>
#include <regex>
#include <string>
#include <thread>

#include "backend/comm/bus.h"
#include "backend/comm/relay.h"
#include "backend/comm/json.h"
#include "tests/app/cli.h"
#include "tests/tools/netns.h"

using s2c::test::lines;
using s2c::test::run;

namespace {

struct Echo {
  int n = 0;
  std::string last;
  static void on(const lcm::ReceiveBuffer* rb, const std::string&, Echo* self) {
    ++self->n;
    self->last.assign(static_cast<const char*>(rb->data), rb->data_size);
  }
};

}  // namespace

TEST(RelayCli, ServesTcpqClientsAndReportsThem) {
  const std::string cmd = std::string(S2C_EXE) +
                          " lcm relay --lcm memq:// --listen 127.0.0.1:0 --allow OPERATOR_CMD --allow 'TRIAL_.*'"
                          " --seconds 4 --status 0 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  char line[1024] = {0};
  ASSERT_NE(std::fgets(line, sizeof line, p), nullptr);
  std::smatch m;
  const std::string first = line;
  ASSERT_TRUE(std::regex_search(first, m, std::regex("listening on 127\\.0\\.0\\.1:([0-9]+) ")) ) << first;
  EXPECT_NE(first.find("allow OPERATOR_CMD TRIAL_.*"), std::string::npos) << first;
  const std::string url = "tcpq://127.0.0.1:" + m[1].str();
  {
    lcm::LCM client(url);
    ASSERT_GE(client.getFileno(), 0);
    Echo echo;
    client.subscribeFunction<Echo*>("OPERATOR_CMD", &Echo::on, &echo);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the SUBSCRIBE reaches the relay
    ASSERT_EQ(client.publish("ROBOT_CMD", "no", 2), 0);
    ASSERT_EQ(client.publish("OPERATOR_CMD", "signed", 6), 0);
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(3);
    while (echo.n == 0 && std::chrono::steady_clock::now() < end) client.handleTimeout(50);
    EXPECT_EQ(echo.n, 1) << "published on the relay's bus and back to the subscribed sender";
    EXPECT_EQ(echo.last, "signed");
  }
  std::string rest;
  while (std::fgets(line, sizeof line, p)) rest += line;
  const int st = pclose(p);
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << rest;
  EXPECT_NE(rest.find("client 1 connected from 127.0.0.1:"), std::string::npos) << rest;
  EXPECT_NE(rest.find("may not publish on 'ROBOT_CMD'"), std::string::npos) << rest;
  EXPECT_NE(rest.find("stopped: 0 client(s), 1 accepted, 0 dropped slow, 0 dropped bad, 1 sent, 1 published, 1 refused"),
            std::string::npos)
      << rest;
}

TEST(RelayCli, BadInputIsOneLineNamingTheFlagExit2) {
  s2c::comm::Bus bus("memq://");
  s2c::comm::RelayOptions o;
  o.listen = "127.0.0.1:0";
  o.log = [](const std::string&) {};
  s2c::comm::Relay taken(bus, o);
  const std::string in_use = "127.0.0.1:" + std::to_string(taken.port());
  struct Case {
    std::string args, flag, value;
  };
  for (const Case& c : std::vector<Case>{
           {"--lcm memq:// --listen 127.0.0.1:99999", "--listen", "127.0.0.1:99999"},
           {"--lcm memq:// --listen field-pc:7700", "--listen", "field-pc:7700"},
           {"--lcm memq:// --listen 7700", "--listen", "7700"},
           {"--lcm memq:// --listen " + in_use, "--listen", in_use},
           {"--lcm memq:// --allow 'ROUND_(EVENT'", "--allow", "ROUND_(EVENT"},
           {"--lcm memq:// --queue-bytes 10", "--queue-bytes", "10"},
           {"--lcm bogus://x", "url", "bogus://x"},
           {"--lcm file:///tmp/round.lcmlog", "--lcm", "file:///tmp/round.lcmlog"},
       }) {
    auto r = run("lcm relay --seconds 0.2 " + c.args);
    EXPECT_EQ(r.code, 2) << c.args << ": " << r.out;
    EXPECT_EQ(lines(r.out), 1) << c.args << ": " << r.out;
    EXPECT_NE(r.out.find(c.flag), std::string::npos) << c.args << ": " << r.out;
    EXPECT_NE(r.out.find("'" + c.value + "'"), std::string::npos) << c.args << ": " << r.out;
  }
  auto busy = run("lcm relay --lcm memq:// --seconds 0.2 --listen " + in_use);
  EXPECT_NE(busy.out.find("in use"), std::string::npos) << busy.out;
}

namespace {

std::string read_text(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::stringstream b;
  b << f.rdbuf();
  return b.str();
}

}  // namespace

// Three processes over the real transports, loopback only: the console with
// its twin publishing TRIAL_STATE on udpm://, `s2c lcm relay` serving that
// bus on tcpq://127.0.0.1, and a remote `s2c lcm echo TRIAL_STATE --url
// tcpq://...` that prints them; meanwhile the relay's BUS_CLIENTS, heard on
// udpm:// by a fourth, lists the remote echo. Every process is bounded by
// --duration / --seconds / --count, and the test ends the ones it started.
TEST(RelayNetns, ConsoleTwinRelayAndRemoteEchoAsProcesses) {
  S2C_REQUIRE_LOOPBACK_ONLY();
  namespace fs = std::filesystem;
  const fs::path d = fs::temp_directory_path() / ("s2c_relay_netns_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  const std::string url = std::string("'") + s2c::test::kUdpmUrl + "'";
  const std::string exe = S2C_EXE;
  auto spawn = [&](const std::string& args, const std::string& name) {
    const std::string cmd = "(" + exe + " " + args + " > " + (d / (name + ".log")).string() + " 2>&1 & echo $! > " +
                            (d / (name + ".pid")).string() + ")";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
  };
  auto pid_of = [&](const std::string& name) { return std::stoi(read_text(d / (name + ".pid"))); };
  // Whatever happens below, the processes this test started end with it.
  struct Reaper {
    std::function<void()> f;
    ~Reaper() { f(); }
  } reaper{[&] {
    for (const char* name : {"relay", "console", "clients"})
      if (fs::exists(d / (std::string(name) + ".pid"))) ::kill(pid_of(name), SIGTERM);
  }};
  spawn("console --twin --lcm " + url + " --store " + (d / "trials.db").string() + " --duration 20", "console");
  spawn("lcm relay --lcm " + url + " --listen 127.0.0.1:0 --seconds 20 --status 0", "relay");
  // The relay's port, from its first line.
  std::string port;
  for (int i = 0; i < 100 && port.empty(); ++i) {
    std::smatch m;
    const std::string log = read_text(d / "relay.log");
    if (std::regex_search(log, m, std::regex("listening on 127\\.0\\.0\\.1:([0-9]+) "))) port = m[1];
    if (port.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_FALSE(port.empty()) << read_text(d / "relay.log");
  spawn("lcm echo BUS_CLIENTS --url " + url + " --seconds 10", "clients");
  // It listens once it has printed the relay's first (1 Hz) report.
  bool listening = false;
  for (int i = 0; i < 50 && !listening; ++i) {
    listening = read_text(d / "clients.log").find("{\"utime\"") != std::string::npos;
    if (!listening) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_TRUE(listening) << read_text(d / "clients.log");
  const auto r = run("lcm echo TRIAL_STATE --url tcpq://127.0.0.1:" + port + " --count 25 --seconds 10");
  EXPECT_EQ(r.code, 0) << r.out;
  std::istringstream in(r.out);
  int states = 0;
  int64_t first_utime = -1, last_utime = -1;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] != '{') continue;  // stderr's lines, if any
    const auto j = s2c::comm::Json::parse(line);
    ASSERT_TRUE(j.contains("tick")) << line;
    if (first_utime < 0) first_utime = j["utime"].get<int64_t>();
    last_utime = j["utime"].get<int64_t>();
    EXPECT_EQ(j["session_id"].get<int64_t>() != 0, true) << line;
    ++states;
  }
  EXPECT_EQ(states, 25) << r.out << read_text(d / "console.log") << read_text(d / "relay.log");
  EXPECT_GT(last_utime, first_utime + 300000) << "25 live states at 50 Hz span about half a second";

  // The relay's reports of the remote echo: what it subscribed to (echo
  // subscribes to every channel, ".*", which liblcm sends as "(.*)"), and
  // the 25 states or more it was sent.
  for (const char* name : {"relay", "console", "clients"}) ::kill(pid_of(name), SIGTERM);
  for (const char* name : {"relay", "console", "clients"})
    for (int i = 0; i < 100 && ::kill(pid_of(name), 0) == 0; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const std::string relay_log = read_text(d / "relay.log");
  EXPECT_NE(relay_log.find("client 1 connected from 127.0.0.1:"), std::string::npos) << relay_log;
  bool listed = false, counted = false;
  std::istringstream reports(read_text(d / "clients.log"));
  for (std::string line; std::getline(reports, line);) {
    if (line.empty() || line[0] != '{') continue;
    const auto j = s2c::comm::Json::parse(line);
    EXPECT_EQ(j["server"], "relay");
    EXPECT_EQ(j["listen"], "127.0.0.1:" + port);
    for (const auto& c : j["clients"]) {
      EXPECT_EQ(c["peer"].get<std::string>().rfind("127.0.0.1:", 0), 0u) << line;
      listed = listed || (c["channels"].size() == 1 && c["channels"][0] == "(.*)");
      counted = counted || c["sent"].get<int64_t>() >= 25;
    }
  }
  EXPECT_TRUE(listed && counted) << read_text(d / "clients.log");
  fs::remove_all(d);
}
