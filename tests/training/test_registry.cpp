// "A method is a folder and one line; a robot is a folder and one line": a
// test-only method and a test-only robot, registered from here, go through
// config validation, stage-2 training and the simulator like the built-in
// ones, and every list of names (CLI choices, config choices, the report's
// order and display names) is the registry's. Game variants have no registry:
// their lists must agree (docs/ARCHITECTURE.md, "A game variant").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "backend/base/config.h"
#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "backend/sim/env.h"
#include "backend/sim/robots/registry.h"
#include "backend/sim/world.h"
#include "backend/trial/store.h"
#include "tests/base/config_choices.h"
#include "train_fixtures.h"
#include "training/eval/games.h"
#include "training/eval/report.h"
#include "training/experiment/config.h"
#include "training/safe/method.h"

using namespace s2c;

namespace {

// A reward-penalty method with its own penalty (3 per violation step).
class TripleCost final : public safe::SafeMethod {
 public:
  std::string name() const override { return "tst_triple"; }
  sim::EnvOptions env_options() const override {
    return {.absorbing_violations = false, .end_on_touchdown = true};
  }
  double reward(double r, double cost) const override { return r - 3.0 * cost; }
};

// The planar body under another name, at a quarter of its top speed.
class SlowPlanar final : public sim::RobotModel {
 public:
  explicit SlowPlanar(const sim::RobotsConfig& c) {
    sim::PlanarParams p = c.planar;
    p.max_forward *= 0.25;
    p.max_backward *= 0.25;
    p.max_lateral *= 0.25;
    in_ = sim::make_robot_model("planar", [&] {
      sim::RobotsConfig rc = c;
      rc.planar = p;
      return rc;
    }());
  }
  std::string name() const override { return "tst_slow"; }
  std::string mjcf_asset() const override { return in_->mjcf_asset(); }
  game::Hull hull() const override { return in_->hull(); }
  int action_dim() const override { return in_->action_dim(); }
  int policy_proprio_dim() const override { return in_->policy_proprio_dim(); }
  int filter_proprio_dim() const override { return in_->filter_proprio_dim(); }
  void policy_proprio(const sim::Measurement& m, double* out) const override { in_->policy_proprio(m, out); }
  void filter_proprio(const sim::Measurement& m, double* out) const override { in_->filter_proprio(m, out); }
  bool velocity_action(const sim::Measurement& m, game::Vec2 v, double yaw, double* a) const override {
    return in_->velocity_action(m, v, yaw, a);
  }
  std::unique_ptr<sim::Robot> bind(const mjModel* m, const std::string& prefix) const override {
    return in_->bind(m, prefix);
  }

 private:
  std::unique_ptr<sim::RobotModel> in_;
};

// Registered once for the whole binary (registries only grow).
void register_test_entries() {
  static const bool once = [] {
    safe::register_method({"tst_triple", "Triple", false,
                           [](const safe::MethodsConfig&) { return std::make_unique<TripleCost>(); }});
    sim::register_robot("tst_slow", [](const sim::RobotsConfig& c) { return std::make_unique<SlowPlanar>(c); });
    return true;
  }();
  (void)once;
}

// Top forward speed reached in 1.5 s of full forward command.
double top_speed(const std::string& robot) {
  sim::SimConfig sc;
  sc.player0 = sc.player1 = robot;
  sc.randomization.enabled = false;
  game::Rules rules;
  rules.variant = "asymmetric";
  sim::Env env(sim::World::build(sc, rules), 1);
  env.reset_to({game::Pose2{-1.5, 0, 0}, game::Pose2{1.5, 1.2, 3.14159}});
  const double fwd[3] = {1, 0, 0}, still[3] = {0, 0, 0};
  double v = 0;
  for (int k = 0; k < 75 && !env.done(); ++k) {
    env.step({fwd, still});
    const auto& m = env.measurement(0);
    v = std::max(v, std::hypot(m.planar.vel.x, m.planar.vel.y));
  }
  return v;
}

}  // namespace

TEST(Registry, NamesAndChoicesComeFromTheRegistry) {
  const auto before = safe::method_names();
  EXPECT_EQ(before.size() >= 5, true);
  ppo::TrainConfig tc;
  if (std::find(before.begin(), before.end(), "tst_triple") == before.end()) {
    // Not registered yet: the config refuses it, naming the registered choices.
    try {
      config::apply_overrides({"method=tst_triple"}, tc);
      FAIL() << "expected InputError";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("tst_triple"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("lag"), std::string::npos) << e.what();
    }
  }
  register_test_entries();
  const auto& names = safe::method_names();
  ASSERT_EQ(names.back(), "tst_triple");
  EXPECT_EQ(safe::method_choices().substr(0, 24), "s2c | et | nom | cpo | l");
  EXPECT_NE(safe::method_choices().find("| tst_triple"), std::string::npos);
  // The paper's five stay the experiment's defaults; the new one is a baseline.
  experiment::ExperimentConfig ec;
  EXPECT_EQ(ec.methods, (std::vector<std::string>{"s2c", "et", "nom", "cpo", "lag"}));
  EXPECT_EQ(ec.filtered, (std::vector<std::string>{"et", "nom", "cpo", "lag"}));
  const auto base = safe::baseline_names();
  EXPECT_NE(std::find(base.begin(), base.end(), "tst_triple"), base.end());
  EXPECT_EQ(std::find(base.begin(), base.end(), "s2c"), base.end());  // S2C trains inside its filter
  EXPECT_TRUE(safe::trains_behind_filter("s2c"));
  EXPECT_FALSE(safe::trains_behind_filter("tst_triple"));
  // Config validation accepts it wherever a method name goes.
  config::apply_overrides({"method=tst_triple"}, tc);
  EXPECT_EQ(tc.method, "tst_triple");
  config::apply_overrides({"methods=[s2c, tst_triple]", "filtered=[tst_triple]", "exploit_method=tst_triple"}, ec);
  EXPECT_EQ(ec.filtered, std::vector<std::string>{"tst_triple"});
  // S2C is no baseline to deploy behind the filter.
  EXPECT_THROW(config::apply_overrides({"filtered=[s2c]"}, ec), InputError);
  // Display names and the report's order: after the built-in ones, † variants after those.
  EXPECT_EQ(eval::method_display("tst_triple+f"), "Triple\u2020");
  EXPECT_EQ(eval::method_display("cpo"), "CPO");
  EXPECT_EQ(eval::order_methods({"tst_triple+f", "zzz", "et+f", "tst_triple", "s2c", "lag"}),
            (std::vector<std::string>{"s2c", "lag", "tst_triple", "et+f", "tst_triple+f", "zzz"}));
  // Names are unique and plain.
  EXPECT_THROW(safe::register_method({"et", "x", false, [](const safe::MethodsConfig&) {
                                        return std::make_unique<TripleCost>();
                                      }}),
               InputError);
  EXPECT_THROW(safe::register_method({"bad+f", "x", false, [](const safe::MethodsConfig&) {
                                        return std::make_unique<TripleCost>();
                                      }}),
               InputError);
  EXPECT_THROW(sim::register_robot("planar", [](const sim::RobotsConfig& c) { return std::make_unique<SlowPlanar>(c); }),
               InputError);
}

TEST(Registry, ATestRobotRunsInTheSimulator) {
  register_test_entries();
  const auto& r = sim::robot_names();
  EXPECT_NE(std::find(r.begin(), r.end(), "tst_slow"), r.end());
  const auto pr = sim::policy_robot_names();
  EXPECT_NE(std::find(pr.begin(), pr.end(), "tst_slow"), pr.end());
  EXPECT_EQ(std::find(pr.begin(), pr.end(), "human"), pr.end());
  sim::SimConfig sc;
  config::apply_overrides({"player0=tst_slow"}, sc);
  EXPECT_EQ(sc.player0, "tst_slow");
  // Its own factory is what the world builds: a quarter of the planar top speed.
  const double fast = top_speed("planar"), slow = top_speed("tst_slow");
  EXPECT_GT(fast, 1.5);
  EXPECT_LT(slow, 0.3 * fast);
  EXPECT_GT(slow, 0.2 * fast);
}

TEST(Registry, ATestMethodTrainsOnATestRobot) {
  register_test_entries();
  auto s = test::attacker_setup("intercept", "tst_triple", 2);
  s.sim.player0 = "tst_slow";
  s.train.ppo.num_envs = 16;
  s.train.ppo.rollout_steps = 32;
  s.train.select.games = 1;
  s.out_dir = test::fresh_dir("registry_method");
  const auto sum = ppo::train(s);
  EXPECT_EQ(sum.iterations, 2);
  EXPECT_TRUE(file_exists(s.out_dir + "/selected.ckpt"));
  EXPECT_EQ(test::log_column(s.out_dir, "iteration").size(), 2u);
  EXPECT_NE(read_file(s.out_dir + "/train.json").find("\"tst_triple\""), std::string::npos);
}

// The game-variant recipe: every variant the game section accepts is one the
// experiment runs, the trial store records and the report evaluates; each
// has its own Variant, validates with its default layout and plays a game.
TEST(Registry, EveryGameVariantIsAcceptedEverywhere) {
  game::Rules rules;
  const auto variants = test::config_choices(rules, "variant");
  ASSERT_GE(variants.size(), 2u);
  experiment::ExperimentConfig ec;
  EXPECT_EQ(test::config_choices(ec, "variants"), variants);
  std::set<int> kinds;
  for (const auto& v : variants) {
    EXPECT_TRUE(eval::valid_game_name(v)) << v;
    EXPECT_TRUE(trial::valid_game(v)) << v;
    EXPECT_NE(eval::seat_label(v, 0), eval::seat_label(v, 1)) << v;
    game::Rules r;
    r.variant = v;
    EXPECT_NO_THROW(r.validate("test")) << v;
    kinds.insert(int(r.kind()));
    sim::SimConfig sc;
    sc.player0 = sc.player1 = "planar";
    sc.randomization.enabled = false;
    sim::Env env(sim::World::build(sc, r), 1);
    env.reset();
    const double still[3] = {0, 0, 0};
    for (int k = 0; k < 5 && !env.done(); ++k) env.step({still, still});
    EXPECT_FALSE(env.done()) << v << ": a game that ends while both players stand still";
  }
  EXPECT_EQ(kinds.size(), variants.size()) << "two variant names map to one game::Variant";
  EXPECT_FALSE(eval::valid_game_name("no_such_game"));
  EXPECT_FALSE(trial::valid_game("no_such_game"));
}
