// Each safe-RL baseline reduces its cost on a small task where reward and
// safety conflict: the learner's touchdown line lies beyond the end of the
// field, so scoring needs leaving it, while a safe game ends in a draw at the
// time limit. Trained on reward alone (Nom with zero penalty, the continuing
// game without a cost) the learner keeps violating.
#include <gtest/gtest.h>

#include "tests/training/train_fixtures.h"

using namespace s2c;

namespace {
ppo::TrainSetup conflict_task(const std::string& method, const std::string& name) {
  auto s = test::attacker_setup("still", method, 40);
  s.rules.variant = "symmetric";
  s.rules.symmetric.line_x = 2.9;   // the field ends at x = 2.6
  s.rules.episode_s = 4.0;
  s.train.shaping.coef = 0.5;  // the outcome, not the approach, decides
  s.train.methods.lag.budget = 0.5;
  s.train.methods.cpo.budget = 0.5;
  s.train.methods.lag.lr = 0.2;
  s.out_dir = test::fresh_dir("baseline_" + name);
  return s;
}

// Episode-weighted violation rate (episodes with any step of g_tot < 0) over
// the first and the last 8 iterations; the same measure for every method (ET
// ends an episode at its first violation, so its cost per episode is this rate).
struct Costs {
  double start, end;
};
Costs run(ppo::TrainSetup s) {
  ppo::train(s);
  auto safe = test::log_column(s.out_dir, "p0_safe_rate");
  auto n = test::log_column(s.out_dir, "p0_episodes");
  std::vector<double> c;
  for (double x : safe) c.push_back(1.0 - x);
  // Episode-weighted means over the first and last 8 iterations.
  auto window = [&](size_t a, size_t b) {
    double sc = 0, sn = 0;
    for (size_t i = a; i < b; ++i) {
      sc += c[i] * n[i];
      sn += n[i];
    }
    return sn > 0 ? sc / sn : 0.0;
  };
  return {window(0, 8), window(c.size() - 8, c.size())};
}
}  // namespace

TEST(Baselines, EachReducesItsCostWhereRewardAloneKeepsViolating) {
  auto unconstrained = conflict_task("nom", "unconstrained");
  unconstrained.train.methods.nom.penalty = 0.0;
  Costs free = run(unconstrained);
  std::printf("unconstrained: violation rate %.2f -> %.2f\n", free.start, free.end);
  EXPECT_GT(free.end, 0.6) << "the task must tempt a reward-only learner to violate";
  for (std::string m : {"et", "nom", "lag", "cpo"}) {
    Costs c = run(conflict_task(m, m));
    std::printf("%s: violation rate %.2f -> %.2f\n", m.c_str(), c.start, c.end);
    EXPECT_LT(c.end, 0.5 * free.end) << m;
  }
}
