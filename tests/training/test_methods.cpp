#include <gtest/gtest.h>

#include "backend/base/error.h"
#include "backend/base/rng.h"
#include "backend/nn/checkpoint.h"
#include "backend/nn/distributions.h"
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
  // Only CPO takes a trust-region actor step; the others keep PPO's actor loss.
  for (auto& n : safe::method_names()) {
    auto m = safe::make_method(n, mc);
    EXPECT_EQ(m->trust_region() != nullptr, n == "cpo") << n;
  }
  EXPECT_EQ(safe::display_name("et+f"), "ET\u2020");
  EXPECT_THROW(safe::make_method("trpo", mc), InputError);
}

// CPO's trust-region step (SafeMethod::trust_region) on one batch without
// costs: the feasible TRPO case, accepted inside the trust region, with a
// higher reward surrogate than the old policy's.
TEST(Methods, CpoTrustRegionStepStaysInItsTrustRegion) {
  safe::MethodsConfig mc;
  auto m = safe::make_method("cpo", mc);
  safe::TrustRegionStep* tr = m->trust_region();
  ASSERT_NE(tr, nullptr);
  Rng rng(7);
  ppo::Agent ag(3, 2, ppo::PpoConfig{}, true, rng);
  const int B = 256;
  Eigen::MatrixXf obs(3, B);
  for (int i = 0; i < B; ++i)
    for (int k = 0; k < 3; ++k) obs(k, i) = float(rng.normal());
  nn::Mlp::Workspace ws;
  const Eigen::MatrixXf mean_old = ag.actor.forward(obs, ws);
  const Eigen::VectorXf log_std_old = ag.log_std;
  Eigen::MatrixXf actions(2, B);
  for (int i = 0; i < B; ++i)
    for (int k = 0; k < 2; ++k) actions(k, i) = mean_old(k, i) + std::exp(log_std_old[k]) * float(rng.normal());
  const Eigen::VectorXf logp_old = nn::DiagGaussian::log_prob(mean_old, log_std_old, actions).transpose();
  // The reward favours a larger first action component.
  Eigen::VectorXf adv(B), cost_adv = Eigen::VectorXf::Zero(B);
  for (int i = 0; i < B; ++i) adv[i] = actions(0, i) - mean_old(0, i);
  safe::IterationCosts costs;
  costs.episodes = 4;
  costs.episode_cost = 0;
  costs.mean_episode_length = 100;
  const safe::ActorStepStats st = tr->step(ag.actor, ag.log_std,
                                           {.obs = obs, .actions = actions, .logp_old = logp_old, .adv = adv,
                                            .cost_adv = cost_adv, .costs = costs});
  EXPECT_EQ(st.optim_case, 4);
  ASSERT_TRUE(st.accepted);
  const Eigen::MatrixXf mean_new = ag.actor.forward(obs, ws);
  const double kl = double(nn::DiagGaussian::kl(mean_old, log_std_old, mean_new, ag.log_std).mean());
  EXPECT_GT(kl, 0.0);
  EXPECT_LE(kl, mc.cpo.target_kl * (1 + 1e-6));
  EXPECT_NEAR(st.kl, kl, 1e-6);
  const Eigen::RowVectorXf ratio =
      (nn::DiagGaussian::log_prob(mean_new, ag.log_std, actions) - logp_old.transpose()).array().exp();
  EXPECT_GT((ratio.array() * adv.transpose().array()).mean(), adv.mean());
}

// The same step over a batch split into shards (a data-parallel run): the
// shards' sums through ShardSum give the whole batch's means, so the step
// lands where the unsplit one does (other float sums: close, not equal), with
// costs in play (an infeasible start: the recovery case). An uneven split and
// an empty shard change nothing.
TEST(Methods, CpoShardedStepMatchesTheWholeBatchStep) {
  safe::MethodsConfig mc;
  Rng rng(11);
  ppo::Agent base(3, 2, ppo::PpoConfig{}, true, rng);
  const int B = 300;
  Eigen::MatrixXf obs(3, B);
  for (int i = 0; i < B; ++i)
    for (int k = 0; k < 3; ++k) obs(k, i) = float(rng.normal());
  nn::Mlp::Workspace ws;
  const Eigen::MatrixXf mean_old = base.actor.forward(obs, ws);
  Eigen::MatrixXf actions(2, B);
  for (int i = 0; i < B; ++i)
    for (int k = 0; k < 2; ++k) actions(k, i) = mean_old(k, i) + std::exp(base.log_std[k]) * float(rng.normal());
  const Eigen::VectorXf logp_old = nn::DiagGaussian::log_prob(mean_old, base.log_std, actions).transpose();
  Eigen::VectorXf adv(B), cost_adv(B);
  for (int i = 0; i < B; ++i) {
    adv[i] = actions(0, i) - mean_old(0, i);
    cost_adv[i] = actions(1, i) - mean_old(1, i);  // cost rises with the second component
  }
  for (double episode_cost : {0.0, 3.0}) {
    safe::IterationCosts costs;
    costs.episodes = 4;
    costs.episode_cost = episode_cost;  // budget 1: feasible, then infeasible
    costs.mean_episode_length = 10;
    ppo::Agent whole = base;
    auto m1 = safe::make_method("cpo", mc);
    const safe::ActorStepStats st1 = m1->trust_region()->step(
        whole.actor, whole.log_std,
        {.obs = obs, .actions = actions, .logp_old = logp_old, .adv = adv, .cost_adv = cost_adv, .costs = costs});
    ASSERT_TRUE(st1.accepted) << episode_cost;
    for (const std::vector<int>& cuts : {std::vector<int>{0, 120, 300}, std::vector<int>{0, 0, 77, 300}}) {
      std::vector<Eigen::MatrixXf> o, a;
      std::vector<Eigen::VectorXf> lp, ad, ca;
      for (size_t k = 0; k + 1 < cuts.size(); ++k) {
        const int b0 = cuts[k], n = cuts[k + 1] - cuts[k];
        o.push_back(obs.middleCols(b0, n));
        a.push_back(actions.middleCols(b0, n));
        lp.push_back(logp_old.segment(b0, n));
        ad.push_back(adv.segment(b0, n));
        ca.push_back(cost_adv.segment(b0, n));
      }
      std::vector<safe::TrustRegionBatch> parts;
      for (size_t k = 0; k < o.size(); ++k)
        parts.push_back({.obs = o[k], .actions = a[k], .logp_old = lp[k], .adv = ad[k], .cost_adv = ca[k],
                         .costs = costs});
      int calls = 0;
      const safe::ShardSum sum = [&](const std::vector<Eigen::VectorXd>& v) {
        ++calls;
        EXPECT_EQ(v.size(), parts.size());
        Eigen::VectorXd t = v.front();
        for (size_t k = 1; k < v.size(); ++k) t += v[k];
        return t;
      };
      ppo::Agent sharded = base;
      auto m2 = safe::make_method("cpo", mc);
      const safe::ActorStepStats st2 = m2->trust_region()->step_sharded(sharded.actor, sharded.log_std, parts, B, sum);
      EXPECT_EQ(st2.optim_case, st1.optim_case) << episode_cost;
      EXPECT_EQ(st2.accepted, st1.accepted);
      EXPECT_EQ(st2.backtracks, st1.backtracks);
      EXPECT_NEAR(st2.kl, st1.kl, 1e-5 + 1e-3 * st1.kl);
      const Eigen::VectorXf d1 = whole.actor.params() - base.actor.params();
      const Eigen::VectorXf d2 = sharded.actor.params() - base.actor.params();
      ASSERT_GT(d1.norm(), 0.f);
      EXPECT_LT((d2 - d1).norm(), 1e-3f * d1.norm()) << episode_cost;
      EXPECT_LT((sharded.log_std - whole.log_std).norm(), 1e-5f);
      EXPECT_GT(calls, 3);  // the gradients, the products of both solves, the line search
    }
  }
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
