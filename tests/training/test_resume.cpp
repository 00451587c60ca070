// --resume continues bit for bit: a run stopped after 5 iterations and resumed
// ends with the same policies and the same per-iteration log as a run that
// never stopped.
#include <gtest/gtest.h>

#include <algorithm>

#include "backend/base/config.h"
#include "backend/base/error.h"
#include "training/ppo/config.h"
#include "tests/training/train_fixtures.h"

using namespace s2c;

namespace {
// log.csv without the wall-clock columns.
std::string log_without_time(const std::string& dir) {
  auto rows = csv_parse(read_file(dir + "/log.csv"));
  std::string out;
  for (auto& r : rows) {
    r.erase(r.begin() + 2, r.begin() + 4);  // time_s, sps
    out += csv_line(r);
  }
  return out;
}
}  // namespace

TEST(Resume, StoppedAndResumedRunMatchesAnUninterruptedOne) {
  for (std::string method : {"lag", "s2c_free_et"}) {
    // Self-play with the pool, randomization and a scripted-free setup.
    auto s = test::attacker_setup("learn", method == "lag" ? "lag" : "et", 8);
    s.rules.variant = "symmetric";
    s.sim.randomization.enabled = true;
    s.train.ppo.num_envs = 12;
    s.train.ppo.rollout_steps = 40;
    s.train.ppo.threads = 2;
    s.train.pool.add_every = 2;
    s.train.checkpoint_every = 4;
    s.train.players = {"learn", "learn"};
    s.out_dir = test::fresh_dir("resume_a_" + method);
    ppo::train(s);

    auto r = s;
    r.out_dir = test::fresh_dir("resume_b_" + method);
    r.stop_after = 5;
    auto partial = ppo::train(r);
    EXPECT_FALSE(partial.complete);
    EXPECT_FALSE(file_exists(r.out_dir + "/final.ckpt"));
    r.stop_after = -1;
    r.resume = true;
    auto full = ppo::train(r);
    EXPECT_TRUE(full.complete);

    EXPECT_EQ(read_file(s.out_dir + "/final.ckpt"), read_file(r.out_dir + "/final.ckpt")) << method;
    EXPECT_EQ(read_file(s.out_dir + "/selected.ckpt"), read_file(r.out_dir + "/selected.ckpt"));
    EXPECT_EQ(log_without_time(s.out_dir), log_without_time(r.out_dir));
    EXPECT_EQ(read_file(s.out_dir + "/checkpoints/index.csv"),
              read_file(r.out_dir + "/checkpoints/index.csv"));
  }
}

TEST(Resume, RefusesAnotherConfiguration) {
  auto s = test::attacker_setup("intercept", "et", 4);
  s.train.ppo.num_envs = 4;
  s.train.ppo.rollout_steps = 8;
  s.out_dir = test::fresh_dir("resume_cfg");
  s.stop_after = 2;
  ppo::train(s);
  s.stop_after = -1;
  s.resume = true;
  s.config_yaml += " changed";
  EXPECT_THROW(ppo::train(s), InputError);
}

// Keys added after runs existed (train.pool.sampling, train.ppo.shards) are
// left out of a run's keys while at their default, so a run cached or
// interrupted before they existed is still found and resumed; any other
// value of them counts.
TEST(Resume, KeysAddedLaterCountOnlyAwayFromTheirDefault) {
  s2c::ppo::TrainConfig t;
  const std::string y = s2c::config::to_yaml(t, "t");
  ASSERT_NE(y.find("shards: 1"), std::string::npos) << y;
  ASSERT_NE(y.find("sampling: pfsp"), std::string::npos) << y;
  const std::string h = s2c::ppo::without_new_defaults(y);
  EXPECT_EQ(h.find("shards:"), std::string::npos) << h;
  EXPECT_EQ(h.find("sampling:"), std::string::npos) << h;
  // Everything else is kept, line for line.
  EXPECT_EQ(std::count(y.begin(), y.end(), '\n'), std::count(h.begin(), h.end(), '\n') + 2);
  EXPECT_NE(h.find("num_envs:"), std::string::npos);
  t.ppo.shards = 10;
  t.pool.sampling = "uniform";
  const std::string h2 = s2c::ppo::without_new_defaults(s2c::config::to_yaml(t, "t"));
  EXPECT_NE(h2.find("shards: 10"), std::string::npos) << h2;
  EXPECT_NE(h2.find("sampling: uniform"), std::string::npos) << h2;
}
