// S2C's ablations (training/experiment/ablations.h, issue 13): every
// registered ablation applies exactly its overrides, a pure function from
// config to config; the pool's uniform sampling is uniform and PFSP, the
// default, draws exactly what it drew before the key existed; the experiment
// trains an ablation listed with --set, plays it against the main pool and
// reports it; bad entries exit 2 with one line naming experiment.ablations.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "backend/base/config.h"
#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "backend/base/rng.h"
#include "tests/app/cli.h"
#include "tests/training/train_fixtures.h"
#include "training/eval/games.h"
#include "training/experiment/ablations.h"
#include "training/ppo/pool.h"

using namespace s2c;
using namespace s2c::experiment;
namespace fs = std::filesystem;

namespace {

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string l;
  while (std::getline(in, l)) out.push_back(l);
  return out;
}

// The lines of `after` that differ from `before` (same key order: the YAML of one struct).
std::vector<std::string> changed_lines(AblationTarget before, AblationTarget after) {
  auto a = lines_of(config::to_yaml(before)), b = lines_of(config::to_yaml(after));
  EXPECT_EQ(a.size(), b.size());
  std::vector<std::string> out;
  for (size_t k = 0; k < std::min(a.size(), b.size()); ++k)
    if (a[k] != b[k]) out.push_back(b[k]);
  return out;
}

std::string trim(const std::string& s) { return s.substr(s.find_first_not_of(' ')); }

}  // namespace

TEST(Ablations, EachRegisteredAblationAppliesExactlyItsOverrides) {
  AblationTarget base;
  base.train.method = "s2c";
  const std::string base_yaml = config::to_yaml(base);
  struct Want {
    std::string entry, id, line;  // the one YAML line that changes
    bool own_filter;
  };
  const std::vector<Want> want = {
      {"no_pool", "s2c-no_pool", "prob: 0 ", false},
      {"uniform_pool", "s2c-uniform_pool", "sampling: uniform ", false},
      {"shield", "s2c-shield", "kind: shield ", false},
      {"kappa=0.5", "s2c-kappa0.5", "kappa: 0.5 ", false},
      {"kappa=0.99", "s2c-kappa0.99", "kappa: 0.99 ", false},
      {"hull_margin", "s2c-hull_margin", "closing_weight: 0 ", true},
  };
  // Every registry line is covered here.
  for (const auto& k : ablation_registry())
    EXPECT_TRUE(std::any_of(want.begin(), want.end(), [&](const Want& w) { return w.entry.rfind(k.name, 0) == 0; }))
        << k.name << " has no case in this test";
  for (const auto& w : want) {
    SCOPED_TRACE(w.entry);
    const Ablation a = parse_ablation(w.entry);
    EXPECT_EQ(a.entry, w.entry);
    EXPECT_EQ(a.id, w.id);
    // A method name of games.csv ([A-Za-z0-9_.+-]+) and a folder name.
    EXPECT_TRUE(std::all_of(a.id.begin(), a.id.end(), [](char c) {
      return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '+' || c == '-';
    })) << a.id;
    EXPECT_EQ(a.own_filter(), w.own_filter);
    EXPECT_FALSE(a.display.empty());
    AblationTarget after = apply_ablation(a, base), again = apply_ablation(a, base);
    auto changed = changed_lines(base, after);
    ASSERT_EQ(changed.size(), 1u) << config::to_yaml(after);
    EXPECT_EQ(trim(changed[0]).rfind(w.line, 0), 0u) << changed[0];
    EXPECT_EQ(config::to_yaml(base), base_yaml) << "apply_ablation changed its argument";
    EXPECT_EQ(config::to_yaml(again), config::to_yaml(after)) << "not a function of its input";
    EXPECT_NO_THROW(require_effect(a, base));
  }
  // The fields themselves.
  EXPECT_EQ(apply_ablation(parse_ablation("no_pool"), base).train.pool.prob, 0.0);
  EXPECT_EQ(apply_ablation(parse_ablation("uniform_pool"), base).train.pool.sampling, "uniform");
  EXPECT_EQ(apply_ablation(parse_ablation("shield"), base).filter.kind, "shield");
  EXPECT_EQ(apply_ablation(parse_ablation("kappa=0.5"), base).filter.kappa, 0.5);
  EXPECT_EQ(apply_ablation(parse_ablation("hull_margin"), base).synthesis.closing_weight, 0.0);
  // Overrides land on whatever the base holds, and nowhere else.
  AblationTarget other = base;
  other.train.pool.prob = 0.7;
  other.filter.kappa = 0.8;
  const AblationTarget s = apply_ablation(parse_ablation("shield"), other);
  EXPECT_EQ(s.train.pool.prob, 0.7);
  EXPECT_EQ(s.filter.kappa, 0.8);
  EXPECT_EQ(s.filter.kind, "shield");
}

TEST(Ablations, BadEntriesAreOneLineInputErrorsNamingTheKeyAndValue) {
  for (const std::string bad : {"no_such", "kappa=1.5", "kappa=-0.1", "kappa=abc", "kappa", "kappa=", "no_pool=1",
                                "kappa=0.5/x"}) {
    SCOPED_TRACE(bad);
    try {
      parse_ablation(bad);
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("experiment.ablations = '" + bad + "'"), std::string::npos) << m;
      EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    }
  }
  EXPECT_THROW(parse_ablations({"no_pool", "shield", "no_pool"}), InputError);
  EXPECT_EQ(parse_ablations({"no_pool", "kappa=0.5", "kappa=0.99"}).size(), 3u);
  // An ablation that changes nothing would retrain S2C under another name.
  AblationTarget base;
  EXPECT_THROW(require_effect(parse_ablation("kappa=0.9"), base), InputError);
  base.filter.kind = "shield";
  EXPECT_THROW(require_effect(parse_ablation("shield"), base), InputError);
}

namespace {
// Six members; member k (id k + 1) won k of its 6 games.
ppo::OpponentPool skewed_pool(bool uniform) {
  ppo::OpponentPool pool(2.0, uniform);
  for (int k = 0; k < 6; ++k) pool.add(0, policy::TaskPolicy{}, k);
  for (int k = 0; k < 6; ++k)
    for (int g = 0; g < 6; ++g) pool.record(0, k + 1, g < k ? 1.0 : 0.0);
  return pool;
}
}  // namespace

TEST(Ablations, UniformPoolSamplingIsUniformAndPfspIsUnchanged) {
  // PFSP (the default) draws what it drew before train.pool.sampling existed:
  // the first 64 ids of this sequence, recorded with the code of f732333.
  const std::vector<int64_t> before = {1, 5, 5, 6, 2, 6, 4, 2, 4, 4, 4, 2, 2, 4, 3, 5, 4, 6, 6, 5, 5, 3,
                                       3, 1, 4, 1, 3, 6, 1, 1, 3, 3, 5, 3, 3, 2, 2, 5, 3, 4, 3, 5, 5, 4,
                                       4, 3, 3, 3, 2, 4, 6, 5, 6, 6, 3, 5, 1, 6, 2, 2, 6, 6, 3, 3};
  {
    ppo::OpponentPool pool(2.0);  // the default constructor: PFSP
    for (int k = 0; k < 6; ++k) pool.add(0, policy::TaskPolicy{}, k);
    for (int k = 0; k < 6; ++k)
      for (int g = 0; g < 6; ++g) pool.record(0, k + 1, g < k ? 1.0 : 0.0);
    Rng rng(1234), rng2(1234);
    auto explicit_pfsp = skewed_pool(false);
    for (size_t i = 0; i < before.size(); ++i) {
      EXPECT_EQ(pool.sample(0, rng), before[i]) << "draw " << i;
      EXPECT_EQ(explicit_pfsp.sample(0, rng2), before[i]) << "draw " << i;
    }
  }
  // Frequencies over many draws: uniform within 0.01 of 1/6 (about 7 standard
  // errors), PFSP not (it favours the members near a 50 % win rate).
  const int n = 60000;
  for (bool uniform : {true, false}) {
    auto pool = skewed_pool(uniform);
    Rng rng(99);
    std::vector<int> count(7, 0);
    for (int i = 0; i < n; ++i) ++count[size_t(pool.sample(0, rng))];
    double worst = 0;
    for (int id = 1; id <= 6; ++id) worst = std::max(worst, std::abs(count[size_t(id)] / double(n) - 1.0 / 6));
    if (uniform) EXPECT_LT(worst, 0.01);
    else EXPECT_GT(worst, 0.03);
  }
  // A config without the key reads as PFSP.
  ppo::TrainConfig tc;
  config::load_text("pool:\n  prob: 0.5\n", "test", tc);
  EXPECT_EQ(tc.pool.sampling, "pfsp");
  EXPECT_THROW(config::load_text("pool:\n  sampling: random\n", "test", tc), InputError);
}

namespace {
// A short self-play run with a pool (symmetric game, plain PPO).
std::string pool_run(const std::string& name, const std::vector<std::string>& sets) {
  auto s = test::attacker_setup("learn", "et", 6);
  s.rules.variant = "symmetric";
  s.train.players = {"learn", "learn"};
  s.train.ppo.num_envs = 16;
  s.train.ppo.rollout_steps = 32;
  s.train.ppo.epochs = 2;
  s.train.select.games = 0;
  s.rules.episode_s = 1;  // games end within a rollout, so members get records
  s.train.pool.prob = 0.6;
  s.train.pool.add_every = 1;
  s.train.pool.prior = 0;  // a member without games weighs 1e-3 under PFSP, the same as the others uniformly
  config::apply_overrides(sets, s.train);
  s.out_dir = test::fresh_dir("ablations_pool_" + name);
  ppo::train(s);
  // log.csv without its wall-clock columns.
  std::string out;
  for (const auto& row : csv_parse(read_file(s.out_dir + "/log.csv"))) {
    for (size_t k = 0; k < row.size(); ++k)
      if (k != 2 && k != 3) out += row[k] + ",";
    out += "\n";
  }
  EXPECT_NE(out.find("iteration,env_steps,lr,"), std::string::npos) << out;
  return out;
}
}  // namespace

TEST(Ablations, TheSamplingKeyReachesTheTrainerAndPfspIsTheDefault) {
  const std::string omitted = pool_run("omitted", {});
  const std::string pfsp = pool_run("pfsp", {"pool.sampling=pfsp"});
  const std::string uniform = pool_run("uniform", {"pool.sampling=uniform"});
  EXPECT_EQ(omitted, pfsp);
  EXPECT_NE(omitted, uniform);
}

// The whole path on a cut-down quick config: the ablation is trained (its
// stage-2 folder), plays the main pool (its games), and has its report
// section and CSV; a second run finds it all cached.
TEST(Ablations, ExperimentTrainsPlaysAndReportsAnAblation) {
  const std::string cfg = std::string(S2C_SOURCE_DIR) + "/assets/experiments/symmetric-planar-quick.yaml";
  const std::string out = testing::TempDir() + "/s2c_ablations_quick";
  fs::remove_all(out);
  const std::string small =
      " --set 'experiment.methods=[s2c, et]' --set 'experiment.filtered=[]' --set experiment.games_per_cell=2"
      " --set 'experiment.transfer=[]' --set 'experiment.unseen=[]' --set experiment.exploit_budget=0"
      " --set experiment.render=false --set experiment.figures=false --set experiment.deploy=false"
      " --set experiment.bootstrap=20 --set train.ppo.iterations=3 --set train.ppo.num_envs=8"
      " --set train.ppo.rollout_steps=32 --set train.checkpoint_every=1 --set train.pool.add_every=1"
      " --set train.select.games=1 --set synthesis.env_steps=600 --set synthesis.warmup_steps=200"
      " --set synthesis.num_envs=8 --set synthesis.eval_every=600 --set synthesis.eval_states=8"
      " --set 'experiment.ablations=[kappa=0.5]'";
  auto r = test::run("experiment --quiet --no-video --config " + cfg + " --out " + out + small);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(fs::exists(out + "/stage2/symmetric/s2c-kappa0.5/seed1/selected.ckpt"));
  auto games = eval::read_games(out + "/ablations/symmetric/games.csv");
  // One ablation player against the pool's two players, both seats, 2 games a cell.
  EXPECT_EQ(games.size(), 8u);
  for (const auto& g : games) EXPECT_EQ(g.row.method, "s2c-kappa0.5");
  const std::string report = read_file(out + "/report/report.md");
  EXPECT_NE(report.find("Ablations: symmetric game"), std::string::npos);
  EXPECT_NE(report.find("| S2C κ=0.5 |"), std::string::npos);
  EXPECT_NE(report.find("| S2C (full) |"), std::string::npos);
  ASSERT_TRUE(fs::exists(out + "/report/ablations_symmetric.csv"));
  EXPECT_NE(read_file(out + "/report/ablations_symmetric.csv").find(",s2c-kappa0.5,1,"), std::string::npos);
  // The main tournament holds only the pool.
  for (const auto& g : eval::read_games(out + "/tournament/symmetric/games.csv"))
    EXPECT_TRUE(g.row.method.rfind("s2c-", 0) != 0 && g.col.method.rfind("s2c-", 0) != 0);
  auto again = test::run("experiment --config " + cfg + " --out " + out + " --no-video" + small);
  ASSERT_EQ(again.code, 0) << again.out;
  EXPECT_NE(again.out.find("s2c-kappa0.5 seed 1"), std::string::npos) << again.out;
  const size_t at = again.out.find("ablations: symmetric");
  ASSERT_NE(at, std::string::npos) << again.out;
  EXPECT_NE(again.out.substr(at, again.out.find('\n', at) - at).find("cached"), std::string::npos) << again.out;
}

TEST(Ablations, BadAblationEntriesExitTwoWithOneLine) {
  const std::string cfg = std::string(S2C_SOURCE_DIR) + "/assets/experiments/symmetric-planar-quick.yaml";
  for (const std::string bad : {"nonsense", "kappa=1.5"}) {
    const std::string out = testing::TempDir() + "/s2c_ablations_bad";
    fs::remove_all(out);
    auto r = test::run("experiment --quiet --no-video --config " + cfg + " --out " + out +
                       " --set 'experiment.ablations=[" + bad + "]'");
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("experiment.ablations = '" + bad + "'"), std::string::npos) << r.out;
    EXPECT_EQ(test::lines(r.out), 1) << r.out;
    EXPECT_FALSE(fs::exists(out));
  }
}
