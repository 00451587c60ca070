// `s2c trials ...` end to end: the built executable on a store made here;
// exit codes 0 (done) and 2 (bad input), output, files written.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "backend/base/csv.h"
#include "backend/base/fileio.h"
#include "backend/comm/log.h"
#include "backend/comm/messages.h"
#include "backend/trial/store.h"
#include "tests/trial/trial_fixtures.h"

#ifndef S2C_EXE
#error "S2C_EXE must name the built s2c executable"
#endif

using namespace s2c;
using namespace s2c::trial;
using namespace s2c::trial::testing;

namespace {

struct CliResult {
  int code = -1;
  std::string out;  // stdout and stderr together
};

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

CliResult run_s2c(const std::string& args) {
  std::string cmd = quote(S2C_EXE) + " " + args + " 2>&1";
  CliResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  int st = pclose(p);
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

struct Store {
  std::filesystem::path dir = temp_dir();
  std::string path = (dir / "trials.db").string();
  int64_t r1 = 0, r2 = 0, r3 = 0;
  Store() {
    TrialStore s(path);
    int64_t sid = add_session(s);
    r1 = add_round(s, sid, {});
    r2 = add_round(s, sid, {"et", "defender", "human", "touchdown", "", true, 1.5, 3.0});
    r3 = add_round(s, sid, {"s2c", "attacker", "human", "contact", "robot", false, 2.2, 6.5});
    s.annotate(r3, 5, "the human charged", "robot");
  }
  std::string store() const { return "--store " + quote(path); }
};

}  // namespace

TEST(TrialsCli, ListShowsRoundsWithOverridesMarked) {
  Store st;
  CliResult r = run_s2c("trials " + st.store() + " list");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("3 round(s)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("robot*"), std::string::npos) << r.out;  // r3's override
  EXPECT_NE(r.out.find(" et "), std::string::npos) << r.out;

  CliResult f = run_s2c("trials list " + st.store() + " --method et");  // flags after the subcommand too
  ASSERT_EQ(f.code, 0) << f.out;
  EXPECT_NE(f.out.find("1 round(s)"), std::string::npos) << f.out;

  CliResult bad = run_s2c("trials " + st.store() + " list --role goalie");
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_NE(bad.out.find("role = 'goalie'"), std::string::npos) << bad.out;
}

TEST(TrialsCli, ShowOneRound) {
  Store st;
  CliResult r = run_s2c("trials " + st.store() + " show " + std::to_string(st.r3));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("contact"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("the human charged"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("effective winner robot"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("finished"), std::string::npos) << r.out;

  CliResult last = run_s2c("trials " + st.store() + " show 0");
  ASSERT_EQ(last.code, 0) << last.out;
  EXPECT_NE(last.out.find("round            " + std::to_string(st.r3)), std::string::npos) << last.out;

  CliResult missing = run_s2c("trials " + st.store() + " show 999");
  EXPECT_EQ(missing.code, 2) << missing.out;
  EXPECT_NE(missing.out.find("round = '999'"), std::string::npos) << missing.out;
  CliResult junk = run_s2c("trials " + st.store() + " show abc");
  EXPECT_EQ(junk.code, 2) << junk.out;
}

TEST(TrialsCli, AnnotateStoresAnOverrideAndRejectsBadOnes) {
  Store st;
  CliResult r = run_s2c("trials " + st.store() + " annotate " + std::to_string(st.r1) +
              " --text 'tracker glitch' --outcome void");
  ASSERT_EQ(r.code, 0) << r.out;
  {
    TrialStore s(st.path, StoreMode::tool);
    auto a = s.annotations(st.r1);
    ASSERT_EQ(a.size(), 1u);
    EXPECT_EQ(a[0].text, "tracker glitch");
    EXPECT_EQ(a[0].outcome_override, "void");
    EXPECT_EQ(s.round(st.r1)->winner, "robot");  // the original stays
  }
  CliResult bad = run_s2c("trials " + st.store() + " annotate " + std::to_string(st.r1) + " --outcome maybe");
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_NE(bad.out.find("outcome = 'maybe'"), std::string::npos) << bad.out;
  EXPECT_EQ(std::count(bad.out.begin(), bad.out.end(), '\n'), 1) << "one line: " << bad.out;
  CliResult none = run_s2c("trials " + st.store() + " annotate " + std::to_string(st.r1));
  EXPECT_EQ(none.code, 2) << none.out;
  CliResult unknown = run_s2c("trials " + st.store() + " annotate 77 --text x");
  EXPECT_EQ(unknown.code, 2) << unknown.out;
  TrialStore s(st.path, StoreMode::tool);
  EXPECT_EQ(s.annotations(st.r1).size(), 1u);
}

TEST(TrialsCli, ExportFormatsToStdoutAndFiles) {
  Store st;
  CliResult csv = run_s2c("trials " + st.store() + " export --format csv");
  ASSERT_EQ(csv.code, 0) << csv.out;
  auto rows = csv_parse(csv.out);
  ASSERT_EQ(rows.size(), 4u) << csv.out;
  EXPECT_EQ(rows[0][0], "id");

  std::string json_path = (st.dir / "out" / "rounds.json").string();
  CliResult js = run_s2c("trials " + st.store() + " export --format json --out " + quote(json_path));
  ASSERT_EQ(js.code, 0) << js.out;
  auto j = nlohmann::json::parse(read_file(json_path));
  ASSERT_EQ(j["rounds"].size(), 3u);
  EXPECT_EQ(j["rounds"][2]["winner"], "human");
  EXPECT_EQ(j["rounds"][2]["effective"]["winner"], "robot");

  CliResult rep = run_s2c("trials " + st.store() + " export --format report");
  ASSERT_EQ(rep.code, 0) << rep.out;
  EXPECT_NE(rep.out.find("## Robot attacking"), std::string::npos) << rep.out;
  EXPECT_NE(rep.out.find("| s2c | 50.0 | 50.0 | 100.0 |"), std::string::npos) << rep.out;
  EXPECT_NE(rep.out.find("| et | 0.0 | 100.0 | 0.0 |"), std::string::npos) << rep.out;

  // A bad format leaves an existing output file alone.
  std::string keep = (st.dir / "keep.csv").string();
  { std::ofstream(keep) << "precious\n"; }
  CliResult bad = run_s2c("trials " + st.store() + " export --format xlsx --out " + quote(keep));
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_NE(bad.out.find("format = 'xlsx'"), std::string::npos) << bad.out;
  EXPECT_EQ(read_file(keep), "precious\n");
}

TEST(TrialsCli, BadStoresExitTwoNamingTheFile) {
  auto d = temp_dir();
  std::string missing = (d / "nope.db").string();
  CliResult r = run_s2c("trials --store " + quote(missing) + " list");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("nope.db"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(missing));

  std::string text = (d / "notes.txt").string();
  { std::ofstream(text) << "not a database\n"; }
  CliResult t = run_s2c("trials --store " + quote(text) + " export --format csv");
  EXPECT_EQ(t.code, 2) << t.out;
  EXPECT_NE(t.out.find("not an SQLite database"), std::string::npos) << t.out;
  EXPECT_EQ(read_file(text), "not a database\n");

  CliResult no_store = run_s2c("trials list");
  EXPECT_EQ(no_store.code, 2) << no_store.out;
}

// `identify` on a round whose log holds velocity commands and tracker poses
// of a known first-order-plus-dead-time response (L 0.1 s, tau 0.2 s on the
// forward axis); a round whose log is missing is bad input naming the file.
TEST(TrialsCli, IdentifyFitsTheVelocityResponseFromARoundsLog) {
  Store st;
  const std::string log = (st.dir / "round.lcmlog").string();
  {
    comm::LogWriter w(log);
    const double L = 0.1, tau = 0.2, yaw = 0.3, h = 1e-4;
    const double levels[] = {0.0, 0.8, 0.2, 0.6, 0.0, 0.7};
    double v = 0, x = 0, y = 0, t = 0;
    const int64_t t0 = 1'700'000'000'000'000;
    int next_cmd = 0, next_pose = 0;
    while (t < 6.0) {
      if (t >= 0.02 * next_cmd - 1e-9) {
        s2c_lcm::robot_cmd_t c{};
        c.utime = t0 + int64_t(std::llround(0.02 * next_cmd * 1e6));
        c.mode = s2c_lcm::robot_cmd_t::MODE_VELOCITY;
        c.dq[0] = float(levels[(next_cmd / 50) % 6]);
        w.write(comm::channel::kRobotCmd, c.utime, c);
        ++next_cmd;
      }
      if (t >= 0.01 * next_pose - 1e-9) {
        s2c_lcm::tracker_pose_t p{};
        p.utime = t0 + int64_t(std::llround(0.01 * next_pose * 1e6));
        p.tracker_id = "robot";
        p.position[0] = float(x);
        p.position[1] = float(y);
        p.orientation[0] = float(std::cos(yaw / 2));
        p.orientation[3] = float(std::sin(yaw / 2));
        p.valid = true;
        w.write(comm::channel::kTrackerPose, p.utime, p);
        ++next_pose;
      }
      const double td = t - L;
      const double u = td < 0 ? 0.0 : levels[(int(std::floor(td / 0.02 + 1e-9)) / 50) % 6];
      v += h * (u - v) / tau;
      x += h * v * std::cos(yaw);
      y += h * v * std::sin(yaw);
      t += h;
    }
    w.close();
  }
  {
    TrialStore s(st.path);
    s.set_log_path(st.r3, log);
  }
  auto r = run_s2c("trials --store " + quote(st.path) + " identify " + std::to_string(st.r3));
  ASSERT_EQ(r.code, 0) << r.out;
  const size_t at = r.out.find("\nforward ");
  ASSERT_NE(at, std::string::npos) << r.out;
  double L = -1, tau = -1, rms = -1;
  ASSERT_EQ(std::sscanf(r.out.c_str() + at, "\nforward %lf %lf %lf", &L, &tau, &rms), 3) << r.out;
  EXPECT_NEAR(L, 0.1, 0.021) << r.out;
  EXPECT_NEAR(tau, 0.2, 0.031) << r.out;
  EXPECT_LT(rms, 0.05) << r.out;
  EXPECT_NE(r.out.find("not identified"), std::string::npos) << "lateral and yaw commands never change";
  EXPECT_NE(r.out.find("go2_bridge.sport.sim_latency_s = 0.1"), std::string::npos) << r.out;

  r = run_s2c("trials --store " + quote(st.path) + " identify " + std::to_string(st.r1));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("round_1.lcmlog"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("cannot open"), std::string::npos) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
}
