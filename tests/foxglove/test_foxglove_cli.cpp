// `s2c foxglove` as a process on loopback (its bus memq://): it prints where
// it listens, a client reaches it and is counted in the final status line;
// bad input is one line naming the flag, exit 2.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdio>
#include <regex>
#include <string>

#include "backend/comm/bus.h"
#include "backend/foxglove/server.h"
#include "tests/app/cli.h"

using s2c::test::lines;
using s2c::test::run;

TEST(FoxgloveCli, ListensOnLoopbackAndReportsItsClients) {
  const std::string cmd = std::string(S2C_EXE) + " foxglove --lcm memq:// --port 0 --seconds 3 --status 0 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  char line[1024] = {0};
  ASSERT_NE(std::fgets(line, sizeof line, p), nullptr);
  const std::string first = line;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(first, m, std::regex("listening on ws://127\\.0\\.0\\.1:([0-9]+) "))) << first;
  {
    // A WebSocket handshake offering the Foxglove subprotocol.
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(uint16_t(std::stoi(m[1].str())));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    const std::string req =
        "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
        "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n"
        "Sec-WebSocket-Protocol: foxglove.websocket.v1\r\n\r\n";
    ASSERT_EQ(::send(fd, req.data(), req.size(), 0), ssize_t(req.size()));
    std::string got;
    char buf[4096];
    while (got.find("serverInfo") == std::string::npos) {
      const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
      if (n <= 0) break;
      got.append(buf, size_t(n));
    }
    EXPECT_NE(got.find("HTTP/1.1 101"), std::string::npos) << got;
    EXPECT_NE(got.find("serverInfo"), std::string::npos) << got;
    ::close(fd);
  }
  std::string rest;
  while (std::fgets(line, sizeof line, p)) rest += line;
  const int st = pclose(p);
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << rest;
  EXPECT_NE(rest.find("client 1 connected from "), std::string::npos) << rest;
  EXPECT_NE(rest.find("stopped: 0 client(s), 1 accepted, 0 dropped slow, 2 channels"), std::string::npos) << rest;
}

TEST(FoxgloveCli, BadInputIsOneLineNamingTheFlagExit2) {
  s2c::comm::Bus bus("memq://");
  s2c::foxglove::ServerOptions o;
  o.port = 0;
  o.log = [](const std::string&) {};
  s2c::foxglove::Server taken(bus, o);
  const std::string in_use = std::to_string(taken.port());
  struct Case {
    std::string args, flag, value;
  };
  for (const Case& c : std::vector<Case>{
           {"--port 99999", "--port", "99999"},
           {"--port -2", "--port", "-2"},
           {"--listen field-pc", "--listen", "field-pc"},
           {"--listen 127.0.0.1:8765", "--listen", "127.0.0.1:8765"},
           {"--port " + in_use, "--port", in_use},
           {"--queue-bytes 10", "--queue-bytes", "10"},
           {"--lcm file:///tmp/round.lcmlog", "--lcm", "file:///tmp/round.lcmlog"},
       }) {
    const bool own_bus = c.args.find("--lcm") != std::string::npos;
    auto r = run("foxglove --seconds 0.2 " + std::string(own_bus ? "" : "--lcm memq:// ") + c.args);
    EXPECT_EQ(r.code, 2) << c.args << ": " << r.out;
    EXPECT_EQ(lines(r.out), 1) << c.args << ": " << r.out;
    EXPECT_NE(r.out.find(c.flag), std::string::npos) << c.args << ": " << r.out;
    EXPECT_NE(r.out.find("'" + c.value + "'"), std::string::npos) << c.args << ": " << r.out;
  }
}
