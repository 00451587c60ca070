// s2c walker train / eval (training/walker): PPO on the go2walk residual
// learns (beats the untrained policy, which is the gait alone, on the
// training reward over a fixed seed set), resumes bit for bit, rejects bad
// configs with a one-line error and exit code 2, and the shipped walker (the
// default robots.go2walk.policy) tracks the 60 s schedule under
// randomization and pushes at least as well as the gait alone.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "backend/base/csv.h"
#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "backend/base/paths.h"
#include "backend/base/progress.h"
#include "backend/nn/checkpoint.h"
#include "backend/sim/robots/go2walk/walker.h"
#include "tests/app/cli.h"
#include "training/walker/eval.h"
#include "training/walker/trainer.h"

using namespace s2c;
namespace fs = std::filesystem;

namespace {

std::string tmp(const std::string& name) {
  auto d = fs::temp_directory_path() / ("s2c_walker_train_" + name);
  fs::remove_all(d);
  return d.string();
}

// A small run: 16 walkers, 64-step rollouts.
walker::WalkerTrainConfig small_config(int64_t iterations) {
  walker::WalkerTrainConfig c;
  c.ppo.num_envs = 16;
  c.ppo.rollout_steps = 64;
  c.ppo.iterations = iterations;
  c.ppo.hidden = {64, 64};
  c.ppo.threads = 2;
  c.walker.checkpoint_every = 2;
  return c;
}

walker::WalkerTrainSummary train(const walker::WalkerTrainConfig& c, const std::string& dir,
                                 int64_t stop_after = -1, bool resume = false) {
  walker::WalkerTrainSetup s;
  s.cfg = c;
  s.out_dir = dir;
  s.resume = resume;
  s.stop_after = stop_after;
  walker::WalkerTrainConfig canon = c;
  s.config_yaml = config::to_yaml(canon, "test");
  return walker::train_walker(s);
}

policy::TaskPolicy load(const std::string& path) {
  return policy::TaskPolicy::load(nn::Checkpoint::load(path), walker::kWalkerPrefix);
}

const std::vector<uint64_t> kEvalSeeds = {101, 102, 103, 104};

}  // namespace

TEST(WalkerTrain, UntrainedPolicyIsTheGaitAlone) {
  // The zero output layer: one iteration at learning rate 0 leaves the
  // initial policy, which scores exactly what r = 0 scores.
  Progress::set_quiet(true);
  auto c = small_config(1);
  c.ppo.lr = 0;
  const std::string dir = tmp("untrained");
  train(c, dir);
  auto pol = load(dir + "/walker.ckpt");
  EXPECT_EQ(pol.meta().layout, sim::kWalkerObsLayout);
  EXPECT_EQ(pol.meta().obs_dim, sim::kWalkerObsDim);
  EXPECT_EQ(pol.meta().act_dim, sim::kWalkerActDim);
  const auto u = walker::evaluate_training_reward(c, &pol, kEvalSeeds, 200);
  const auto g = walker::evaluate_training_reward(c, nullptr, kEvalSeeds, 200);
  EXPECT_EQ(u.reward_per_step, g.reward_per_step);
  EXPECT_EQ(u.lin_error, g.lin_error);
}

TEST(WalkerTrain, ShortRunBeatsTheUntrainedPolicyOnTheTrainingReward) {
  // About 60k steps; the deterministic policy against r = 0 (the untrained
  // policy, previous test) on seeds training never saw.
  Progress::set_quiet(true);
  auto c = small_config(60);
  c.ppo.lr = 1e-3;
  const std::string dir = tmp("learn");
  auto sum = train(c, dir);
  ASSERT_TRUE(sum.complete);
  auto pol = load(dir + "/walker.ckpt");
  const auto learned = walker::evaluate_training_reward(c, &pol, kEvalSeeds, 500);
  const auto gait = walker::evaluate_training_reward(c, nullptr, kEvalSeeds, 500);
  std::printf("training reward per step: gait alone %.4f (error %.3f m/s, %d falls), learned %.4f "
              "(error %.3f m/s, %d falls)\n",
              gait.reward_per_step, gait.lin_error, gait.falls, learned.reward_per_step,
              learned.lin_error, learned.falls);
  EXPECT_GT(learned.reward_per_step, gait.reward_per_step + 0.02);
  EXPECT_LE(learned.falls, gait.falls);
  // The log: one row per iteration with the named columns.
  auto log = csv_parse(read_file(dir + "/log.csv"));
  ASSERT_EQ(log.size(), 61u);
  EXPECT_EQ(log[0][5], "mean_reward");
  EXPECT_EQ(log[0][6], "tracking_error");
  EXPECT_EQ(log[0][8], "falls");
  EXPECT_TRUE(fs::exists(dir + "/checkpoints/iter_000060.ckpt"));
}

TEST(WalkerTrain, ResumeEqualsAnUninterruptedRun) {
  Progress::set_quiet(true);
  const auto c = small_config(6);
  const std::string a = tmp("whole"), b = tmp("parts");
  train(c, a);
  auto part = train(c, b, /*stop_after=*/3);
  EXPECT_FALSE(part.complete);
  EXPECT_FALSE(fs::exists(b + "/walker.ckpt"));
  auto rest = train(c, b, -1, /*resume=*/true);
  EXPECT_TRUE(rest.complete);
  EXPECT_EQ(rest.env_steps, 6 * 16 * 64);
  EXPECT_EQ(read_file(a + "/walker.ckpt"), read_file(b + "/walker.ckpt"));
  EXPECT_EQ(read_file(a + "/checkpoints/iter_000006.ckpt"), read_file(b + "/checkpoints/iter_000006.ckpt"));
  // The logs agree row by row except the wall-clock columns (time_s, sps).
  auto la = csv_parse(read_file(a + "/log.csv")), lb = csv_parse(read_file(b + "/log.csv"));
  ASSERT_EQ(la.size(), 7u);
  ASSERT_EQ(la.size(), lb.size());
  for (size_t r = 0; r < la.size(); ++r)
    for (size_t k = 0; k < la[r].size(); ++k)
      if (k != 2 && k != 3) {
        EXPECT_EQ(la[r][k], lb[r][k]) << "row " << r << " column " << la[0][k];
      }
  // Another configuration does not resume the run.
  auto other = c;
  other.walker.reward.fall = 3;
  EXPECT_THROW(train(other, b, -1, true), InputError);
}

TEST(WalkerTrain, BadConfigIsOneLineExitTwo) {
  const std::string dir = tmp("bad");
  fs::create_directories(dir);
  struct Case {
    std::string yaml, field, value;
  };
  const std::vector<Case> cases = {
      {"walker:\n  pushes:\n    force: [70, 20]\n", "walker.pushes.force", "70"},
      {"ppo:\n  num_envs: 0\n", "num_envs", "0"},
      {"walker:\n  reward:\n    sigmaa: 1\n", "sigmaa", ""},
      {"sim:\n  player0: planar\n", "sim.player0", "planar"},
  };
  for (size_t k = 0; k < cases.size(); ++k) {
    const std::string file = dir + "/bad" + std::to_string(k) + ".yaml";
    std::ofstream(file) << cases[k].yaml;
    auto r = test::run("walker train --quiet --config " + file + " --out " + dir + "/out");
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_EQ(test::lines(r.out), 1) << r.out;
    EXPECT_NE(r.out.find("bad" + std::to_string(k) + ".yaml"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find(cases[k].field), std::string::npos) << r.out;
    EXPECT_NE(r.out.find(cases[k].value), std::string::npos) << r.out;
  }
  EXPECT_FALSE(fs::exists(dir + "/out/state.ckpt"));
  // A policy file that is not there.
  auto r = test::run("walker eval --policy " + dir + "/nosuch.ckpt");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(test::lines(r.out), 1) << r.out;
}

TEST(WalkerTrain, ShippedWalkerTracksTheScheduleAtLeastAsWellAsTheGait) {
  // The default robots.go2walk.policy: three randomized seeds of the 60 s
  // schedule with a 60 N push every 4 s, no fall, mean error <= 0.15 m/s
  // and no worse than the gait alone; from a stand to 0.5 m/s within 2 s.
  const sim::Go2WalkParams defaults;
  ASSERT_FALSE(defaults.policy.empty()) << "the shipped walker is the default";
  ASSERT_TRUE(fs::exists(asset_path(defaults.policy))) << defaults.policy;
  sim::SimConfig s;
  double learned = 0, gait = 0;
  for (uint64_t seed : {1, 2, 3}) {
    auto l = walker::run_schedule(s, defaults.policy, walker::schedule_60s(), seed, true, true);
    auto g = walker::run_schedule(s, "", walker::schedule_60s(), seed, true, true);
    std::printf("seed %llu: learned %.3f m/s (yaw %.3f rad/s), gait alone %.3f m/s (yaw %.3f rad/s)\n",
                (unsigned long long)seed, l.mean_error, l.mean_yaw_error, g.mean_error, g.mean_yaw_error);
    EXPECT_FALSE(l.fell) << "seed " << seed;
    EXPECT_GE(l.seconds, 60.0) << "seed " << seed;
    EXPECT_LE(l.mean_error, 0.2) << "seed " << seed;
    for (const auto& seg : l.segments) EXPECT_LE(seg.turn_error, 0.3) << "seed " << seed;
    learned += l.mean_error / 3;
    gait += g.mean_error / 3;
  }
  EXPECT_LE(learned, 0.15);
  EXPECT_LE(learned, gait);
  auto st = walker::standing_start(s, defaults.policy, 1);
  EXPECT_FALSE(st.fell);
  EXPECT_NEAR(st.speed, 0.5, 0.2);
  EXPECT_GT(st.distance, 0.4);
}
