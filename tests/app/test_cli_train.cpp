// s2c synthesize / train / filter-eval from the command line: what they print
// and write, and one-line errors with exit code 2 for bad input.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "backend/base/csv.h"
#include "backend/base/fileio.h"
#include "tests/app/cli.h"

namespace fs = std::filesystem;
using s2c::test::lines;
using s2c::test::run;

namespace {
std::string tmp(const std::string& name) {
  auto d = fs::temp_directory_path() / ("s2c_cli_train_" + name);
  fs::remove_all(d);
  return d.string();
}
const char* kSmallSynth =
    " --steps 3000 --set synthesis.num_envs=8 --set synthesis.warmup_steps=500 --set synthesis.eval_every=1500"
    " --set synthesis.eval_states=16 --set synthesis.batch=32 --set 'synthesis.critic_hidden=[16]'"
    " --set 'synthesis.actor_hidden=[16]' --set synthesis.eval_horizon_s=0.5";
const char* kSmallTrain =
    " --iterations 3 --set train.ppo.num_envs=8 --set train.ppo.rollout_steps=16 --set train.checkpoint_every=1";
}  // namespace

TEST(CliTrain, SynthesizeTrainS2cAndEvaluateTheFilter) {
  const std::string syn = tmp("syn"), tr = tmp("tr");
  auto r = run("synthesize --quiet --out " + syn + kSmallSynth);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("certified share"), std::string::npos);
  EXPECT_TRUE(fs::exists(syn + "/filter/networks.ckpt"));
  auto rows = s2c::csv_parse(s2c::read_file(syn + "/synth.csv"));
  EXPECT_EQ(rows.size(), 3u);

  r = run("train --quiet --method s2c --filter " + syn + "/filter --out " + tr + kSmallTrain);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(fs::exists(tr + "/selected.ckpt"));
  auto log = s2c::csv_parse(s2c::read_file(tr + "/log.csv"));
  ASSERT_EQ(log.size(), 4u);
  // The filter sits in the dynamics: the intervention rate is measured.
  size_t c = 0;
  while (log[0][c] != "intervention_rate") ++c;
  EXPECT_FALSE(log[3][c].empty());

  r = run("filter-eval --filter " + syn + "/filter --episodes 2 --opponents ram");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("random+qcbf"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("fallback"), std::string::npos);
}

TEST(CliTrain, BadInputIsOneLineExitTwo) {
  // s2c without a filter.
  auto r = run("train --method s2c --out " + tmp("nofilter") + kSmallTrain);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(lines(r.out), 1) << r.out;
  EXPECT_NE(r.out.find("train.filter"), std::string::npos) << r.out;
  // A filter folder that is not one.
  r = run("filter-eval --filter " + tmp("nothing") + " --episodes 1");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(lines(r.out), 1) << r.out;
  // Unknown method, out-of-range key.
  EXPECT_EQ(run("train --method trpo --out " + tmp("x")).code, 2);
  r = run("train --method et --out " + tmp("y") + " --set train.ppo.clip=-1");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("train.ppo.clip = '-1'"), std::string::npos) << r.out;
  // A filter made for another robot.
  const std::string syn = tmp("syn2");
  ASSERT_EQ(run("synthesize --quiet --out " + syn + kSmallSynth).code, 0);
  r = run("train --method s2c --filter " + syn + "/filter --out " + tmp("go2") +
          " --set sim.player0=go2 --set sim.player1=go2" + kSmallTrain);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("filter robot = 'planar'"), std::string::npos) << r.out;
}
