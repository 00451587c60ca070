#include <gtest/gtest.h>

#include "backend/base/error.h"
#include "backend/base/rng.h"
#include "backend/nn/checkpoint.h"
#include "training/ppo/agent.h"
#include "training/ppo/pool.h"
#include "training/safe/lag/lag.h"
#include "training/safe/method.h"

using namespace s2c;

TEST(Lagrange, GradientAscentOnTheViolationClippedAtZero) {
  safe::LagConfig c;
  c.budget = 2.0;
  c.lr = 0.1;
  c.max = 1.0;
  EXPECT_DOUBLE_EQ(safe::lagrange_update(0.0, 5.0, c), 0.3);   // J_C above budget: up
  EXPECT_DOUBLE_EQ(safe::lagrange_update(0.3, 1.0, c), 0.2);   // below: down
  EXPECT_DOUBLE_EQ(safe::lagrange_update(0.05, 0.0, c), 0.0);  // never negative
  EXPECT_DOUBLE_EQ(safe::lagrange_update(0.95, 10.0, c), 1.0); // capped
}

TEST(Lagrange, CombinedAdvantageAndMultiplierFromCosts) {
  safe::MethodsConfig mc;
  mc.lag.init = 1.0;
  auto m = safe::make_method("lag", mc);
  Eigen::VectorXf adv(2), cadv(2);
  adv << 1.0f, -1.0f;
  cadv << 2.0f, 0.0f;
  m->combine(adv, cadv);
  EXPECT_FLOAT_EQ(adv[0], (1.0f - 2.0f) / 2.0f);
  EXPECT_FLOAT_EQ(adv[1], -0.5f);
  safe::IterationCosts costs;
  costs.episodes = 10;
  costs.episode_cost = mc.lag.budget + 4.0;
  m->before_update(costs);
  EXPECT_NEAR(m->metrics().at(0).second, 1.0 + mc.lag.lr * 4.0, 1e-12);
  costs.episodes = 0;  // nothing measured: no update
  m->before_update(costs);
  EXPECT_NEAR(m->metrics().at(0).second, 1.0 + mc.lag.lr * 4.0, 1e-12);
}

TEST(Methods, RegistryNamesGamesAndPenalty) {
  safe::MethodsConfig mc;
  mc.nom.penalty = 0.5;
  for (auto& n : safe::method_names()) EXPECT_EQ(safe::make_method(n, mc)->name(), n);
  EXPECT_TRUE(safe::make_method("s2c", mc)->filtered());
  EXPECT_TRUE(safe::make_method("et", mc)->env_options().absorbing_violations);
  EXPECT_FALSE(safe::make_method("nom", mc)->env_options().absorbing_violations);
  EXPECT_DOUBLE_EQ(safe::make_method("nom", mc)->reward(1.0, 1.0), 0.5);
  EXPECT_TRUE(safe::make_method("cpo", mc)->own_actor_step());
  EXPECT_EQ(safe::display_name("et+f"), "ET\u2020");
  EXPECT_THROW(safe::make_method("trpo", mc), InputError);
}

TEST(Pool, PfspPrefersEvenMatchesAndTracksScores) {
  EXPECT_DOUBLE_EQ(ppo::pfsp_weight(0.5), 0.25);
  EXPECT_LT(ppo::pfsp_weight(0.95), ppo::pfsp_weight(0.6));
  ppo::OpponentPool pool(2.0);
  int64_t easy = pool.add(1, policy::TaskPolicy{}, 10);
  int64_t even = pool.add(1, policy::TaskPolicy{}, 20);
  for (int i = 0; i < 50; ++i) {
    pool.record(1, easy, 1.0);             // the learner always beats it
    pool.record(1, even, i % 2 ? 1.0 : 0); // half the time
  }
  EXPECT_GT(pool.win_probability(1, easy), 0.9);
  EXPECT_NEAR(pool.win_probability(1, even), 0.5, 0.02);
  Rng rng(3);
  int n_even = 0;
  for (int i = 0; i < 2000; ++i) n_even += pool.sample(1, rng) == even;
  EXPECT_GT(n_even, 1600);
  pool.evict(1, 1, {easy});  // `easy` is in use: the other one goes
  EXPECT_EQ(pool.size(1), 1u);
  EXPECT_EQ(pool.members(1).front().id, easy);
}

TEST(TaskPolicy, SaveLoadKeepsTheNormalizationExactly) {
  Rng rng(2);
  ppo::PpoConfig c;
  c.obs_norm_eps = 0.05;
  ppo::Agent ag(5, 2, c, false, rng);
  Eigen::MatrixXf batch = Eigen::MatrixXf::Random(5, 64) * 0.01f;  // tiny variance: eps matters
  ag.norm.update(batch);
  policy::PolicyMeta m;
  m.robot = "planar";
  auto pol = ag.policy(m);
  nn::Checkpoint ck;
  pol.save(ck, "seat0");
  auto back = policy::TaskPolicy::load(nn::Checkpoint::parse(ck.serialize(), "mem"), "seat0");
  EXPECT_DOUBLE_EQ(back.normalizer().eps(), 0.05);
  Eigen::MatrixXf obs = Eigen::MatrixXf::Random(5, 7), a1, a2;
  nn::Mlp::Workspace w1, w2;
  pol.act(obs, true, nullptr, a1, w1);
  back.act(obs, true, nullptr, a2, w2);
  EXPECT_EQ(a1, a2);
}
