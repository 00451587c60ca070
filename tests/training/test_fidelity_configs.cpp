// Fidelity: every shipped experiment config anneals the dense shaping term
// away during training, as the paper does (a dense locomotion term annealed
// after 1000 of 5000 iterations), so the last part of training optimizes the
// game's own sparse reward.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "backend/base/config.h"
#include "backend/filter/filter.h"
#include "backend/game/rules.h"
#include "backend/sim/config.h"
#include "training/experiment/config.h"
#include "training/ppo/config.h"
#include "training/synthesis/config.h"

using namespace s2c;

namespace {
// The sections an experiment config holds (app::Config without the hardware
// ones, which the shipped experiment configs do not list).
struct ExperimentFile {
  game::Rules game;
  sim::SimConfig sim;
  synthesis::SynthesisConfig synthesis;
  filter::FilterParams filter;
  ppo::TrainConfig train;
  experiment::ExperimentConfig experiment;
  void visit(config::Visitor& v) {
    config::section(v, "game", game, "");
    config::section(v, "sim", sim, "");
    config::section(v, "synthesis", synthesis, "");
    config::section(v, "filter", filter, "");
    config::section(v, "train", train, "");
    config::section(v, "experiment", experiment, "");
  }
};

std::vector<std::string> shipped_configs() {
  std::vector<std::string> out;
  for (const auto& e :
       std::filesystem::directory_iterator(std::string(S2C_SOURCE_DIR) + "/assets/experiments"))
    if (e.path().extension() == ".yaml") out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}
}  // namespace

TEST(FidelityConfigs, ShapingAnnealedToZeroBeforeTheLastIteration) {
  const auto files = shipped_configs();
  ASSERT_GE(files.size(), 6u);
  for (const auto& f : files) {
    SCOPED_TRACE(f);
    ExperimentFile c;
    config::load_file(f, c);
    const auto& sh = c.train.shaping;
    const int64_t n = c.train.ppo.iterations;
    // The trainer uses factor(it / n) in iteration it = 0 .. n-1.
    EXPECT_GT(sh.factor(0.0), 0.0) << "shaping on at the start";
    int64_t unshaped = 0, first_zero = -1;
    for (int64_t it = 0; it < n; ++it)
      if (sh.factor(double(it) / double(n)) == 0.0) {
        ++unshaped;
        if (first_zero < 0) first_zero = it;
      }
    EXPECT_EQ(sh.factor(double(n - 1) / double(n)), 0.0) << "shaping still on in the last iteration";
    // As the paper (annealing starts at 1000 of 5000 iterations): the term is
    // gone for at least half of training.
    EXPECT_GE(2 * unshaped, n) << unshaped << " of " << n << " iterations unshaped";
    EXPECT_LE(sh.hold, 0.2 + 1e-12) << "annealing starts later than the paper's 1000 of 5000";
  }
}
