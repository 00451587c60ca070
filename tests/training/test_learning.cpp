// Learning is shown, not assumed: a planar attacker trained for about a minute
// scores against a scripted defender standing in its path (a contact it
// initiates loses), which it cannot do untrained.
#include <gtest/gtest.h>

#include "backend/nn/checkpoint.h"
#include "backend/sim/world.h"
#include "tests/training/train_fixtures.h"
#include "training/arena/arena.h"
#include "training/ppo/agent.h"

using namespace s2c;

namespace {
double touchdown_rate(const std::vector<arena::GameResult>& games) {
  double n = 0;
  for (auto& g : games) n += g.summary.verdict.cause == game::Cause::Touchdown && g.summary.verdict.winner == 0;
  return n / double(games.size());
}
}  // namespace

TEST(Learning, AttackerLearnsToScoreAgainstTheScriptedDefender) {
  auto s = test::attacker_setup("still", "et", 40);
  s.out_dir = test::fresh_dir("learning");
  auto sum = ppo::train(s);
  ASSERT_TRUE(sum.complete);

  auto world = sim::World::build(s.sim, s.rules);
  ThreadPool pool(2);
  arena::MatchOptions mo;
  mo.games = 100;
  mo.seed = 77;
  arena::Player defender;
  defender.scripted = "still";

  // The same network untrained (the trainer's own initialization).
  Rng init(derive_seed(uint64_t(s.train.seed), 1));
  ppo::Agent fresh(27, 3, s.train.ppo, false, init);
  policy::PolicyMeta meta;
  meta.robot = "planar";
  meta.variant = "asymmetric";
  arena::Player untrained;
  untrained.policy = std::make_shared<policy::TaskPolicy>(fresh.policy(meta));
  double before = touchdown_rate(arena::play(world, untrained, defender, mo, &pool));

  auto ck = nn::Checkpoint::load(s.out_dir + "/final.ckpt");
  arena::Player trained;
  trained.policy = std::make_shared<policy::TaskPolicy>(policy::TaskPolicy::load(ck, "seat0"));
  double after = touchdown_rate(arena::play(world, trained, defender, mo, &pool));

  RecordProperty("touchdown_rate_untrained", std::to_string(before));
  RecordProperty("touchdown_rate_trained", std::to_string(after));
  std::printf("touchdown rate against a defender in the way: untrained %.2f, trained %.2f\n", before, after);
  EXPECT_LT(before, 0.2);
  EXPECT_GT(after, 0.6);
  EXPECT_GT(after, before + 0.4);
}
