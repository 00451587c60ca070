#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "backend/base/csv.h"
#include "backend/base/fileio.h"
#include "tests/app/cli.h"

using s2c::test::lines;
using s2c::test::run;

namespace fs = std::filesystem;

namespace {
std::string tmp(const std::string& name) {
  auto d = fs::temp_directory_path() / "s2c_cli_tests";
  fs::create_directories(d);
  return (d / name).string();
}
std::string write(const std::string& name, const std::string& text) {
  std::string p = tmp(name);
  std::ofstream(p) << text;
  return p;
}
}  // namespace

TEST(Cli, HelpOnEveryLevelAndExitCodes) {
  auto r = run("--help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("sim"), std::string::npos);
  EXPECT_EQ(run("sim --help").code, 0);
  EXPECT_EQ(run("config show --help").code, 0);
  EXPECT_EQ(run("no-such-command").code, 2);
  EXPECT_EQ(run("").code, 2);
}

TEST(Cli, SimPrintsOutcomesByCauseAndRecords) {
  std::string csv = tmp("traj.csv");
  auto r = run("sim --game asymmetric --robot planar --opponent planar --policy random "
               "--episodes 6 --seed 3 --record " + csv);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("outcome"), std::string::npos);
  EXPECT_NE(r.out.find("mean episode length"), std::string::npos);
  auto rows = s2c::csv_parse(s2c::read_file(csv));
  ASSERT_GT(rows.size(), 10u);
  EXPECT_EQ(rows[0][0], "episode");
  // The event column by name: later columns are appended (orientation, joints, models).
  const size_t ev = size_t(std::find(rows[0].begin(), rows[0].end(), "event") - rows[0].begin());
  ASSERT_LT(ev, rows[0].size());
  int ends = 0;
  for (size_t i = 1; i < rows.size(); ++i) ends += rows[i].size() > ev && !rows[i][ev].empty();
  EXPECT_EQ(ends, 6) << "one terminal row per episode of game 0";
  // Same seed, same counts.
  auto a = run("sim --policy random --episodes 8 --seed 9"), b = run("sim --policy random --episodes 8 --seed 9");
  EXPECT_EQ(a.out, b.out);
}

TEST(Cli, BadInputIsOneLineAndExitTwo) {
  std::string bad_key = write("bad_key.yaml", "game:\n  field_lenght: 5\n");
  auto r = run("sim --episodes 1 --config " + bad_key);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(lines(r.out), 1) << r.out;
  EXPECT_NE(r.out.find("bad_key.yaml:2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("game.field_lenght"), std::string::npos) << r.out;

  std::string bad_val = write("bad_val.yaml", "sim:\n  substeps: -3\n");
  r = run("sim --episodes 1 --config " + bad_val);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("sim.substeps = '-3'"), std::string::npos) << r.out;

  std::string malformed = write("malformed.yaml", "game: [unclosed\n");
  r = run("sim --episodes 1 --config " + malformed);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("YAML syntax error"), std::string::npos) << r.out;

  r = run("sim --episodes 1 --config " + tmp("does_not_exist.yaml"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("does_not_exist.yaml: cannot open"), std::string::npos) << r.out;

  r = run("sim --episodes 1 --set game.rho=abc");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(lines(r.out), 1) << r.out;
  r = run("sim --episodes 0");
  EXPECT_EQ(r.code, 2);
  r = run("sim --robot tank");
  EXPECT_EQ(r.code, 2);
}

TEST(Cli, BrokenModelFileIsExitTwo) {
  // A copy of the assets with a malformed robot template, chosen by S2C_ASSETS.
  auto dir = fs::temp_directory_path() / "s2c_cli_bad_assets";
  fs::remove_all(dir);
  fs::copy(fs::path(S2C_SOURCE_DIR) / "assets", dir, fs::copy_options::recursive);
  std::ofstream(dir / "robots" / "planar.xml") << "<mujoco><worldbody><body></mujoco>";
  auto r = run("sim --episodes 1", "S2C_ASSETS=" + dir.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(lines(r.out), 1) << r.out;
  EXPECT_NE(r.out.find("planar.xml:1: malformed MJCF"), std::string::npos) << r.out;
  fs::remove_all(dir);
}

TEST(Cli, ConfigShowRoundTrips) {
  auto r = run("config show --set game.rho=2.5");
  ASSERT_EQ(r.code, 0);
  std::string f = write("shown.yaml", r.out);
  auto again = run("config show --config " + f);
  ASSERT_EQ(again.code, 0) << again.out;
  EXPECT_NE(again.out.find("rho: 2.5"), std::string::npos);
}
