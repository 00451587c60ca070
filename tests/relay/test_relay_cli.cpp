// `s2c lcm relay` as a process on loopback: it prints where it listens, a
// liblcm tcpq client publishes through it onto its (memq://) bus and gets the
// message back because it subscribed, the channel off the allow list is
// refused, and the final status line counts it all; bad input is one line
// naming the flag, exit 2.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <lcm/lcm-cpp.hpp>
#include <regex>
#include <string>
#include <thread>

#include "backend/comm/bus.h"
#include "backend/comm/relay.h"
#include "tests/app/cli.h"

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
