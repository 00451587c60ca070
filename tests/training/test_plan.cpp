// training/experiment/plan.h: the wall-time model of `s2c plan`, its work
// counts, its fit and its scheduling, on hand-made numbers (how well it
// predicts a real run is measured, not tested: docs/BENCHMARKS.md, "plan").
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "backend/base/config.h"
#include "backend/base/error.h"
#include "training/experiment/plan.h"

using namespace s2c;
using namespace s2c::experiment;

namespace {

// The sections the plan reads, as the app's configuration names them.
struct Sections {
  game::Rules game;
  sim::SimConfig sim;
  synthesis::SynthesisConfig synthesis;
  filter::FilterParams filter;
  ppo::TrainConfig train;
  ExperimentConfig experiment;
  void visit(config::Visitor& v) {
    config::section(v, "game", game, "game");
    config::section(v, "sim", sim, "sim");
    config::section(v, "synthesis", synthesis, "synthesis");
    config::section(v, "filter", filter, "filter");
    config::section(v, "train", train, "train");
    config::section(v, "experiment", experiment, "experiment");
  }
};

ExperimentSetup setup_from(const std::string& yaml) {
  Sections c;
  config::load_text(yaml, "test.yaml", c);
  ExperimentSetup s;
  s.game = c.game;
  s.sim = c.sim;
  s.synthesis = c.synthesis;
  s.filter = c.filter;
  s.train = c.train;
  s.experiment = c.experiment;
  return s;
}

WorkItem item(const std::string& kind, const std::string& label, double units) {
  WorkItem w;
  w.stage = kind;
  w.label = label;
  w.units = units;
  return w;
}

const WorkStage* stage(const std::vector<WorkStage>& w, const std::string& name) {
  for (const auto& s : w)
    if (s.name == name) return &s;
  return nullptr;
}

}  // namespace

TEST(Plan, AmdahlFactorAndRoundRobin) {
  EXPECT_DOUBLE_EQ(thread_factor(0.0, 4), 0.25);
  EXPECT_DOUBLE_EQ(thread_factor(1.0, 16), 1.0);
  EXPECT_DOUBLE_EQ(thread_factor(0.2, 2), 0.6);
  EXPECT_DOUBLE_EQ(thread_factor(0.5, 0), 1.0) << "no threads counts as one";
  // Items 0..4 over 2 ranks: rank 0 gets 1 + 3 + 5, rank 1 gets 2 + 4.
  EXPECT_DOUBLE_EQ(round_robin_makespan({1, 2, 3, 4, 5}, 2), 9.0);
  EXPECT_DOUBLE_EQ(round_robin_makespan({1, 2, 3, 4, 5}, 10), 5.0);
  EXPECT_DOUBLE_EQ(round_robin_makespan({1, 2, 3}, 1), 6.0);
  EXPECT_DOUBLE_EQ(round_robin_makespan({}, 3), 0.0);
}

TEST(Plan, WorkFollowsTheExperimentsStructure) {
  auto s = setup_from(
      "experiment: {variants: [symmetric, asymmetric], methods: [s2c, et, cpo], filtered: [et], seeds: [1, 2],"
      " games_per_cell: 3, bootstrap: 40, exploit_budget: 5, transfer: [], unseen: [rush, ram], unseen_games: 2}\n"
      "train: {ppo: {iterations: 10, num_envs: 8, rollout_steps: 16}}\n"
      "synthesis: {env_steps: 1000, eval_every: 300}\n");
  const auto w = experiment_work(s);
  const WorkStage* s1 = stage(w, "stage 1");
  ASSERT_TRUE(s1);
  ASSERT_EQ(s1->items.size(), 1u);
  EXPECT_DOUBLE_EQ(s1->items[0].units, 1000);
  const WorkStage* s1e = stage(w, "stage 1 evaluations");
  ASSERT_TRUE(s1e);
  ASSERT_EQ(s1e->items.size(), 1u);
  EXPECT_EQ(s1e->items[0].stage, "stage 1 evaluation");
  EXPECT_DOUBLE_EQ(s1e->items[0].units, 3) << "floor(1000 / 300) evaluations";
  const WorkStage* s2 = stage(w, "stage 2");
  ASSERT_TRUE(s2);
  EXPECT_TRUE(s2->spread);
  ASSERT_EQ(s2->items.size(), 2u * 3u * 2u) << "games x methods x seeds";
  for (const auto& it : s2->items) EXPECT_DOUBLE_EQ(it.units, 10.0 * 8 * 16);
  // Checkpoint selection at the defaults:
  // 2 seats x candidates x (snapshots + scripted) references x games.
  {
    const auto& tc = s.train;
    const double cand = std::ceil(10.0 / tc.checkpoint_every);
    const double refs = std::min<double>(tc.select.snapshots, cand) + double(tc.select.scripted.size());
    ASSERT_EQ(s2->items[0].priced_as.size(), 1u);
    EXPECT_EQ(s2->items[0].priced_as[0].first, "tournament");
    EXPECT_DOUBLE_EQ(s2->items[0].priced_as[0].second, 2 * cand * refs * tc.select.games);
  }
  EXPECT_EQ(s2->items[0].stage, "stage 2 s2c");
  EXPECT_EQ(s2->items[0].label, "symmetric s2c seed 1");
  // Pool: (3 methods + 1 filtered) x 2 seeds = 8 members, 8 x 7 cells.
  const WorkStage* t = stage(w, "tournament: asymmetric");
  ASSERT_TRUE(t);
  EXPECT_EQ(t->items.size(), 56u);
  EXPECT_DOUBLE_EQ(t->items[0].units, 3);
  const WorkStage* u = stage(w, "unseen: symmetric");
  ASSERT_TRUE(u);
  EXPECT_FALSE(u->spread);
  EXPECT_DOUBLE_EQ(u->items[0].units, 8.0 * 2 * 2 * 2);
  EXPECT_FALSE(stage(w, "transfer: symmetric")) << "no transfer bodies: no stage";
  const WorkStage* b = stage(w, "best responses: symmetric");
  ASSERT_TRUE(b);
  EXPECT_EQ(b->items.size(), 8u);
  EXPECT_DOUBLE_EQ(b->items[0].units, 2.0 * 5 * 8 * 16);
  const WorkStage* r = stage(w, "report");
  ASSERT_TRUE(r);
  EXPECT_DOUBLE_EQ(r->items[0].units, 40);
  // No method needs the filter: no stage 1.
  auto plain = setup_from("experiment: {methods: [et, cpo], filtered: [], ablations: []}\n");
  EXPECT_FALSE(stage(experiment_work(plain), "stage 1"));
}

TEST(Plan, FitRecoversALinearCostAndTheSerialShare) {
  // Work at units u and 2u; seconds = 3 + 0.01 * units on one thread; on two
  // threads serial 0.25: the time times 0.625.
  auto work = [](double u) {
    return std::vector<WorkStage>{{"stage 2", "stage 2", "game steps", true, false, {item("stage 2 et", "symmetric et seed 1", u)}},
                                  {"tournament: symmetric", "tournament", "games", true, true,
                                   {item("tournament", "cell", u / 2), item("tournament", "cell", u / 2)}}};
  };
  auto times = [](double u, double f) {
    return std::vector<StageTime>{{"stage 2: symmetric et seed 1", (3 + 0.01 * u) * f, false},
                                  {"tournament: symmetric", (1 + 0.002 * u) * f, false}};
  };
  const CostProfile p = fit_profile(work(1000), times(1000, 1), work(2000), times(2000, 1), times(2000, 0.625));
  ASSERT_TRUE(p.count("stage 2 et"));
  EXPECT_NEAR(p.at("stage 2 et").fixed, 3, 1e-9);
  EXPECT_NEAR(p.at("stage 2 et").per_unit, 0.01, 1e-12);
  EXPECT_NEAR(p.at("stage 2 et").serial, 0.25, 1e-12);
  ASSERT_TRUE(p.count("tournament"));
  EXPECT_NEAR(p.at("tournament").fixed, 1, 1e-9);
  EXPECT_NEAR(p.at("tournament").per_unit, 0.002, 1e-12);

  // Predicting with it: 4 runs of 10 000 units on 3 nodes x 4 cores: the
  // busiest rank holds 2 runs of (3 + 100) s x (0.25 + 0.75 / 4).
  std::vector<WorkStage> big{{"stage 2", "stage 2", "game steps", true, false, {}}};
  for (int i = 0; i < 4; ++i) big[0].items.push_back(item("stage 2 et", "run", 10000));
  const Plan plan = predict(big, p, Cluster{3, 4});
  EXPECT_NEAR(plan.wall_seconds, 2 * 103 * 0.4375, 1e-6);
  EXPECT_EQ(plan.stages[0].ranks_busy, 3);
  EXPECT_NEAR(plan.stages[0].core_seconds, 4 * 103, 1e-6);
  EXPECT_TRUE(plan.missing.empty());
  // Selection games priced at the tournament's cost per game: 500 games of
  // 0.002 s each add 1 s per run (before the thread factor).
  for (auto& it : big[0].items) it.priced_as = {{"tournament", 500}};
  EXPECT_NEAR(predict(big, p, Cluster{3, 4}).wall_seconds, 2 * 104 * 0.4375, 1e-6);
  // A kind the profile lacks is reported, not guessed.
  big[0].items.push_back(item("stage 2 nom", "run", 10000));
  EXPECT_EQ(predict(big, p, Cluster{3, 4}).missing, std::vector<std::string>{"stage 2 nom"});
}

TEST(Plan, ASingleShardedSynthesisSplitsOverRanksThatDivideItsShards) {
  auto s = setup_from("synthesis: {env_steps: 1000, shards: 4}\n");
  auto w = experiment_work(s);
  const WorkStage* s1 = stage(w, "stage 1");
  ASSERT_TRUE(s1);
  EXPECT_EQ(s1->data_parallel, 4);
  CostProfile p{{"stage 1", {0, 0.01, 0}}, {"stage 1 evaluation", {0, 5, 0}}};
  std::vector<WorkStage> only{*s1};
  EXPECT_NEAR(predict(only, p, Cluster{1, 1}).wall_seconds, 10, 1e-9);
  EXPECT_NEAR(predict(only, p, Cluster{2, 1}).wall_seconds, 5, 1e-9) << "2 divides 4";
  EXPECT_NEAR(predict(only, p, Cluster{4, 1}).wall_seconds, 2.5, 1e-9);
  EXPECT_NEAR(predict(only, p, Cluster{3, 1}).wall_seconds, 10, 1e-9) << "3 does not: one rank";
  // With an ablation's own filter there are two syntheses: spread, not split.
  auto two = setup_from("synthesis: {shards: 4}\nexperiment: {ablations: [hull_margin]}\n");
  EXPECT_EQ(stage(experiment_work(two), "stage 1")->data_parallel, 1);
}

TEST(Plan, ShardedStage2RunsSplitOneAfterAnotherOverRanksThatDivideTheShards) {
  auto s = setup_from("train: {ppo: {shards: 4}}\nexperiment: {methods: [et], seeds: [1, 2, 3], filtered: []}\n");
  auto w = experiment_work(s);
  const WorkStage* s2 = stage(w, "stage 2");
  ASSERT_TRUE(s2);
  EXPECT_EQ(s2->data_parallel, 4);
  EXPECT_TRUE(s2->every_item);
  ASSERT_EQ(s2->items.size(), 3u);
  // Three runs of 10 s each (no selection games priced: tournament cost 0).
  const double units = s2->items[0].units;
  CostProfile p{{"stage 2 et", {0, 10 / units, 0}}, {"tournament", {0, 0, 0}}};
  std::vector<WorkStage> only{*s2};
  EXPECT_NEAR(predict(only, p, Cluster{1, 1}).wall_seconds, 30, 1e-6);
  EXPECT_NEAR(predict(only, p, Cluster{2, 1}).wall_seconds, 15, 1e-6) << "every run on both ranks";
  EXPECT_EQ(predict(only, p, Cluster{2, 1}).stages[0].ranks_busy, 2);
  EXPECT_NEAR(predict(only, p, Cluster{4, 1}).wall_seconds, 7.5, 1e-6);
  EXPECT_NEAR(predict(only, p, Cluster{3, 1}).wall_seconds, 10, 1e-6) << "3 does not divide 4: one run per rank";
  // One shard: the runs spread, one per rank.
  auto plain = setup_from("experiment: {methods: [et], seeds: [1, 2, 3], filtered: []}\n");
  std::vector<WorkStage> spread{*stage(experiment_work(plain), "stage 2")};
  EXPECT_EQ(spread[0].data_parallel, 1);
  EXPECT_NEAR(predict(spread, p, Cluster{2, 1}).wall_seconds, 20, 1e-6);
}

TEST(Plan, Stage1SplitsIntoSteppingAndEvaluations) {
  std::vector<StageTime> t{{"stage 1: filter synthesis", 10, false}, {"stage 2: symmetric et seed 1", 2, false}};
  auto s = split_stage1(t, 7.5);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s[0].stage, "stage 1: filter synthesis");
  EXPECT_DOUBLE_EQ(s[0].seconds, 7.5);
  EXPECT_EQ(s[1].stage, "stage 1 evaluations");
  EXPECT_DOUBLE_EQ(s[1].seconds, 2.5);
  EXPECT_EQ(s[2].stage, "stage 2: symmetric et seed 1");
  EXPECT_EQ(split_stage1(t, -1).size(), 2u) << "no stepping time: unchanged";
  EXPECT_DOUBLE_EQ(split_stage1(t, 20)[1].seconds, 0) << "never negative";
}

TEST(Plan, ProfileRoundTripsAndBadProfilesNameTheField) {
  CostProfile p{{"stage 1", {12.5, 1e-3, 0.3}}, {"report", {0.5, 0.01, 1}}};
  const CostProfile q = parse_profile(profile_json(p, "x.yaml"), "p.json");
  ASSERT_EQ(q.size(), 2u);
  EXPECT_DOUBLE_EQ(q.at("stage 1").fixed, 12.5);
  EXPECT_DOUBLE_EQ(q.at("stage 1").per_unit, 1e-3);
  EXPECT_DOUBLE_EQ(q.at("stage 1").serial, 0.3);
  auto err = [](const std::string& text) {
    try {
      parse_profile(text, "p.json");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(err("{").find("p.json"), std::string::npos);
  EXPECT_NE(err(R"({"format":"other","stages":{}})").find("format"), std::string::npos);
  const std::string neg = err(R"({"format":"s2c plan profile 1","stages":{"report":{"fixed_s":-1,"per_unit_s":0,"serial":0}}})");
  EXPECT_NE(neg.find("stages.report.fixed_s"), std::string::npos) << neg;
  EXPECT_NE(neg.find("-1"), std::string::npos) << neg;
  const std::string ser = err(R"({"format":"s2c plan profile 1","stages":{"report":{"fixed_s":1,"per_unit_s":0,"serial":2}}})");
  EXPECT_NE(ser.find("serial"), std::string::npos) << ser;
}

TEST(Plan, ScaledSetupKeepsTheNetworksAndShrinksTheCounts) {
  auto s = setup_from(
      "experiment: {seeds: [1, 2, 3], games_per_cell: 50, bootstrap: 500}\n"
      "train: {ppo: {iterations: 5000, num_envs: 8192, rollout_steps: 24, minibatches: 4, hidden: [512, 512]}}\n"
      "synthesis: {env_steps: 100000000, num_envs: 1024, eval_every: 1000000, warmup_steps: 100000,"
      " actor_hidden: [512, 512, 512]}\n");
  const auto a = scaled_setup(s, 1, 64, 1), b = scaled_setup(s, 2, 64, 2);
  EXPECT_EQ(a.experiment.seeds, std::vector<int>{1});
  EXPECT_EQ(a.train.ppo.num_envs, 64);
  EXPECT_EQ(a.synthesis.num_envs, 1024) << "stage 1 keeps its updates per environment step";
  EXPECT_EQ(a.synthesis.env_steps, 1024 * 16);
  EXPECT_EQ(a.train.ppo.rollout_steps, 24);
  EXPECT_EQ(a.train.ppo.hidden, s.train.ppo.hidden);
  EXPECT_EQ(a.synthesis.actor_hidden, s.synthesis.actor_hidden);
  EXPECT_EQ(b.train.ppo.iterations, 2 * a.train.ppo.iterations);
  EXPECT_EQ(b.synthesis.env_steps, 2 * a.synthesis.env_steps);
  EXPECT_EQ(b.experiment.games_per_cell, 2 * a.experiment.games_per_cell);
  EXPECT_EQ(a.synthesis.eval_every, a.synthesis.env_steps) << "one evaluation per measuring run";
  EXPECT_LE(a.synthesis.warmup_steps, a.synthesis.env_steps / 4);
  EXPECT_EQ(b.train.ppo.threads, 2);
  EXPECT_EQ(b.synthesis.threads, 2);
  EXPECT_FALSE(a.experiment.figures || a.experiment.render || a.experiment.deploy);
}

TEST(Plan, RunsAtOnceShareTheCoresOfOneNode) {
  // Two jobs of 2 threads on 2 cores: each has one core.
  EXPECT_DOUBLE_EQ(shared_factor(0.25, 2, 2), 1.0);
  EXPECT_DOUBLE_EQ(shared_factor(0.25, 2, 1), thread_factor(0.25, 2));
  EXPECT_DOUBLE_EQ(shared_factor(0.0, 8, 2), 0.25) << "4 cores a job";
  EXPECT_DOUBLE_EQ(shared_factor(0.5, 8, 2), 0.625);
  EXPECT_DOUBLE_EQ(shared_factor(0.0, 2, 4), 2.0) << "half a core a job: twice as slow";
  EXPECT_DOUBLE_EQ(shared_factor(1.0, 2, 4), 2.0);

  auto s = setup_from("experiment: {methods: [et], seeds: [1, 2, 3, 4], filtered: [], jobs: 2,"
                      " exploit_budget: 0, unseen: []}\n");
  const auto work = experiment_work(s);
  const WorkStage* s2 = stage(work, "stage 2");
  ASSERT_TRUE(s2);
  EXPECT_EQ(s2->jobs, 2);
  const double units = s2->items[0].units;
  // Four runs of 10 s on one thread, serial share 0.5 (7.5 s on 2 threads).
  CostProfile p{{"stage 2 et", {0, 10 / units, 0.5}}, {"tournament", {0, 0, 0}}};
  std::vector<WorkStage> only{*s2};
  EXPECT_NEAR(predict(only, p, Cluster{1, 2}).wall_seconds, 2 * 10.0, 1e-6)
      << "two at a time, each on one core: 2 rounds of 10 s";
  only[0].jobs = 1;
  EXPECT_NEAR(predict(only, p, Cluster{1, 2}).wall_seconds, 4 * 7.5, 1e-6) << "one at a time on both cores";
  only[0].jobs = 2;
  EXPECT_NEAR(predict(only, p, Cluster{2, 2}).wall_seconds, 2 * 7.5, 1e-6)
      << "under mpirun one a rank: 2 ranks, 2 runs each on both cores";
}
