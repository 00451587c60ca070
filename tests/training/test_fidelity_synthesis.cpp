// Fidelity of stage 1: the warm-up actions come from the run's seed.
#include <gtest/gtest.h>

#include <filesystem>

#include "backend/base/csv.h"
#include "backend/base/fileio.h"
#include "training/synthesis/synthesizer.h"

using namespace s2c;
using namespace s2c::synthesis;

namespace {
SynthesisSetup tiny(const std::string& name, int64_t seed) {
  SynthesisSetup s;
  s.cfg.seed = seed;
  s.cfg.env_steps = 768;
  s.cfg.num_envs = 16;
  s.cfg.warmup_steps = 512;  // most of the run is warm-up
  s.cfg.eval_every = 1 << 20;  // one evaluation, at the end
  s.cfg.eval_states = 8;
  s.cfg.eval_horizon_s = 0.2;
  s.cfg.batch = 32;
  s.cfg.replay = 2000;
  s.cfg.critic_hidden = {16, 16};
  s.cfg.actor_hidden = {16, 16};
  s.cfg.threads = 2;
  s.config_yaml = "fidelity synthesis " + name;
  s.out_dir = (std::filesystem::temp_directory_path() / ("s2c_fid_synth_" + name)).string();
  std::filesystem::remove_all(s.out_dir);
  return s;
}

}  // namespace

// The warm-up actions used std::rand (MatrixXf::Random), which the seed never
// reaches: two runs with the same seed in one process differed.
TEST(FidelitySynthesis, WarmupFollowsTheSeed) {
  auto a = tiny("seed_a", 5), b = tiny("seed_b", 5), c = tiny("seed_c", 6);
  ASSERT_TRUE(synthesize(a).complete);
  ASSERT_TRUE(synthesize(b).complete);
  ASSERT_TRUE(synthesize(c).complete);
  const std::string fa = read_file(a.out_dir + "/filter/networks.ckpt");
  EXPECT_EQ(fa, read_file(b.out_dir + "/filter/networks.ckpt")) << "same seed, same filter";
  EXPECT_NE(fa, read_file(c.out_dir + "/filter/networks.ckpt")) << "another seed, another filter";
}
