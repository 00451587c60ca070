// Fidelity of stage 1: the warm-up actions come from the run's seed, and the
// ratchet re-scores the kept filter against the current adversary set before
// it compares.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>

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

std::map<std::string, size_t> columns(const std::vector<std::string>& head) {
  std::map<std::string, size_t> c;
  for (size_t k = 0; k < head.size(); ++k) c[head[k]] = k;
  return c;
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

// Every evaluation after the first re-scores the incumbent against the same
// adversaries as the candidate, and the ratchet compares those two numbers.
TEST(FidelitySynthesis, RatchetRescoresTheIncumbent) {
  auto s = tiny("ratchet", 3);
  s.cfg.env_steps = 2560;
  s.cfg.warmup_steps = 256;
  s.cfg.eval_every = 512;
  s.cfg.eval_states = 16;
  s.cfg.eval_horizon_s = 0.5;
  s.cfg.leaderboard = 2;
  auto sum = synthesize(s);
  ASSERT_TRUE(sum.complete);
  auto rows = csv_parse(read_file(s.out_dir + "/synth.csv"));
  ASSERT_GE(rows.size(), 5u) << "four evaluations or more";
  auto col = columns(rows[0]);
  for (const char* k : {"certified_share", "false_safe_share", "incumbent_certified_share",
                        "incumbent_false_safe_share", "kept", "best_certified_share"})
    ASSERT_TRUE(col.count(k)) << k;
  EXPECT_EQ(rows[1][col["incumbent_certified_share"]], "") << "no incumbent before the first";
  EXPECT_EQ(rows[1][col["kept"]], "1");
  for (size_t r = 2; r < rows.size(); ++r) {
    SCOPED_TRACE("evaluation " + std::to_string(r));
    const auto& row = rows[r];
    ASSERT_NE(row[col["incumbent_certified_share"]], "");
    const double cert = std::stod(row[col["certified_share"]]);
    const double inc = std::stod(row[col["incumbent_certified_share"]]);
    const bool kept = row[col["kept"]] == "1";
    if (kept) EXPECT_GE(cert, inc - 1e-3);
    else EXPECT_LE(cert, inc + 1e-3);
    // The kept filter's share is the number it was compared with: the
    // candidate's when it was kept, else the incumbent's re-scored one.
    EXPECT_EQ(row[col["best_certified_share"]],
              kept ? row[col["certified_share"]] : row[col["incumbent_certified_share"]]);
  }
}
