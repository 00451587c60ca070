// The twin's default human plays the game: a default twin session of the
// asymmetric game (`s2c console --twin --auto attacker:goal`, planar robot,
// headless, memq://) gives rounds that last more than a moment and never end
// by a fault of the human (the old default, `rush`, ran the defender into the
// robot: every round a contact fault after 0.84 s).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

#include "tests/app/cli.h"

using s2c::test::run;
namespace fs = std::filesystem;

namespace {

// Seconds a round must last at least (the old default ended every one at 0.84 s).
constexpr double kMinRound = 2.0;

struct Round {
  std::string state, winner, cause;
  double dur_s = -1;
};

// `s2c trials list`: round session method role state winner cause safe HPS HPA dur_s started
std::vector<Round> rounds(const std::string& listing) {
  std::vector<Round> out;
  std::istringstream in(listing);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::istringstream f(line);
    std::vector<std::string> c;
    for (std::string w; f >> w;) c.push_back(w);
    if (c.size() < 11 || c[0].find_first_not_of("0123456789") != std::string::npos) continue;
    Round r;
    r.state = c[4];
    r.winner = c[5];
    r.cause = c[6];
    try {
      r.dur_s = std::stod(c[10]);
    } catch (...) {
      r.dur_s = -1;
    }
    out.push_back(r);
  }
  return out;
}

}  // namespace

TEST(TwinHuman, DefaultHumanPlaysTheAsymmetricGame) {
  const fs::path dir = fs::temp_directory_path() / ("s2c_twin_human_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string store = (dir / "trials.db").string();
  auto con = run("console --twin --lcm memq:// --store " + store +
                 " --set console.robot=planar --set game.variant=asymmetric --auto attacker:goal"
                 " --duration 16");
  ASSERT_EQ(con.code, 0) << con.out;
  auto list = run("trials --store " + store + " list");
  ASSERT_EQ(list.code, 0) << list.out;
  std::vector<Round> finished;
  for (const Round& r : rounds(list.out))
    if (r.state == "finished") finished.push_back(r);
  ASSERT_GE(finished.size(), 2u) << list.out;
  for (const Round& r : finished) {
    // The robot is the attacker: a robot win by contact, out of bounds or a
    // fall is the human's fault.
    const bool human_fault = r.winner == "robot" && r.cause != "touchdown" && r.cause != "time_out";
    EXPECT_FALSE(human_fault) << "round ended by the human's " << r.cause << "\n" << list.out;
    EXPECT_GT(r.dur_s, kMinRound) << list.out;
  }
  fs::remove_all(dir);
}

// The walking go2 in the twin runs its walker (gait and learned residual) once
// per control step, as in the simulator it was trained in: told to stand
// (`still`), it stays where it is. Run at every physics step instead (the
// twin before this test), the residual's corrections came four times a
// control step and the robot walked off, 0.55 m in 9 s.
TEST(TwinWalk, TheWalkingGo2StandsWhereItIsOnAZeroCommand) {
  const fs::path dir = fs::temp_directory_path() / ("s2c_twin_walk_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string store = (dir / "trials.db").string();
  auto con = run("console --twin --lcm memq:// --store " + store +
                 " --set console.robot=go2walk --set game.variant=asymmetric --set twin.human_strategy=still"
                 " --auto attacker:still --duration 9");
  ASSERT_EQ(con.code, 0) << con.out;
  std::string log;
  for (const auto& e : fs::recursive_directory_iterator(dir / "logs"))
    if (e.path().filename() == "round_1.lcmlog") log = e.path().string();
  ASSERT_FALSE(log.empty()) << "no log of round 1";
  auto echo = run("lcm echo --log " + log + " TRIAL_STATE");
  ASSERT_EQ(echo.code, 0) << echo.out;
  std::istringstream in(echo.out);
  std::string line;
  double x0 = 0, y0 = 0, worst = 0, span_s = 0, t0 = -1;
  int n = 0;
  while (std::getline(in, line)) {
    const size_t p = line.find("\"robot\":{\"position\":[");
    const size_t u = line.find("\"utime\":");
    if (p == std::string::npos || u == std::string::npos) continue;
    double x = 0, y = 0;
    long long ut = 0;
    if (std::sscanf(line.c_str() + p, "\"robot\":{\"position\":[%lf,%lf", &x, &y) != 2) continue;
    if (std::sscanf(line.c_str() + u, "\"utime\":%lld", &ut) != 1) continue;
    if (n++ == 0) x0 = x, y0 = y, t0 = double(ut) * 1e-6;
    worst = std::max(worst, std::hypot(x - x0, y - y0));
    span_s = double(ut) * 1e-6 - t0;
  }
  ASSERT_GT(n, 100) << echo.out.substr(0, 2000);
  EXPECT_GT(span_s, 5.0);
  EXPECT_LT(worst, 0.1) << "the walking go2 moved " << worst << " m in " << span_s << " s on a zero command";
  fs::remove_all(dir);
}
