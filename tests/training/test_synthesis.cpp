// Stage 1: the avoid backup, the fault-attributed synthesis margin, and a
// short run that produces a loadable filter and resumes bit for bit.
#include <gtest/gtest.h>

#include <filesystem>

#include "backend/base/csv.h"
#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "backend/filter/learned.h"
#include "training/synthesis/filter_eval.h"
#include "training/synthesis/sac.h"
#include "training/synthesis/safety_game.h"
#include "training/synthesis/synthesizer.h"

using namespace s2c;
using namespace s2c::synthesis;

TEST(AvoidBackup, HandComputedTransitions) {
  // y = (1 - gamma) g' + gamma min(g', V'): the next margin caps the value.
  EXPECT_DOUBLE_EQ(avoid_target(0.5, 0.2, 0.9, false), 0.1 * 0.5 + 0.9 * 0.2);
  EXPECT_DOUBLE_EQ(avoid_target(0.2, 0.5, 0.9, false), 0.1 * 0.2 + 0.9 * 0.2);
  EXPECT_DOUBLE_EQ(avoid_target(-0.3, 0.8, 0.99, false), 0.01 * -0.3 + 0.99 * -0.3);
  // Terminal: the margin itself.
  EXPECT_DOUBLE_EQ(avoid_target(-0.3, 0.8, 0.99, true), -0.3);
  EXPECT_DOUBLE_EQ(avoid_target(0.4, -1.0, 0.99, true), 0.4);
}

namespace {
game::StepReport contact_report(double ema_ego, double ema_opp, int ego) {
  game::StepReport r;
  r.margins.solo[0].boundary = r.margins.solo[1].boundary = 1.0;
  r.margins.solo[0].fall = r.margins.solo[1].fall = 1.0;
  r.margins.hull_distance = -0.02;
  r.ema[ego] = ema_ego;
  r.ema[1 - ego] = ema_opp;
  int initiator = game::contact_initiator({r.ema[0], r.ema[1]});
  for (int p = 0; p < 2; ++p) {
    r.margins.coupled[p] = game::coupled_margin(-0.02, p, initiator);
    r.margins.total[p] = std::min(1.0, r.margins.coupled[p]);
    r.margins.violated[p] = r.margins.total[p] < 0;
  }
  return r;
}
}  // namespace

TEST(SynthesisMargin, OnlyTheEgosOwnContactsAreViolations) {
  // The opponent rams a still ego: no violation of the ego; only its solo
  // margin (1 m) binds.
  EXPECT_FLOAT_EQ(synthesis_margin(contact_report(0.0, 1.0, 0), 0, 10.0), 1.0f);
  // A slower opponent still raises the coupled term by w times the difference.
  EXPECT_NEAR(synthesis_margin(contact_report(0.0, 0.05, 0), 0, 10.0), -0.02 + 0.5, 1e-6);
  // The ego closes faster: a violation, as the referee says.
  EXPECT_LT(synthesis_margin(contact_report(1.0, 0.2, 0), 0, 10.0), 0.0);
  // Apart, both still: the hull distance.
  game::StepReport apart = contact_report(0, 0, 1);
  apart.margins.hull_distance = 0.7;
  apart.margins.violated = {false, false};
  EXPECT_FLOAT_EQ(synthesis_margin(apart, 1, 10.0), 0.7f);
  // The opponent's violation ended the game: the ego's solo margin only.
  game::StepReport won = contact_report(0.0, 1.0, 0);
  won.verdict.terminal = true;
  won.verdict.fault = 1;
  EXPECT_FLOAT_EQ(synthesis_margin(won, 0, 10.0), 1.0f);
}

namespace {
SynthesisSetup small_setup(const std::string& name) {
  SynthesisSetup s;
  s.cfg.env_steps = 6144;
  s.cfg.num_envs = 16;
  s.cfg.warmup_steps = 1024;
  s.cfg.eval_every = 3072;
  s.cfg.eval_states = 24;
  s.cfg.eval_horizon_s = 1.0;
  s.cfg.batch = 64;
  s.cfg.replay = 10000;
  s.cfg.critic_hidden = {32, 32};
  s.cfg.actor_hidden = {32, 32};
  s.cfg.threads = 2;
  s.config_yaml = "synthesis test";
  s.out_dir = (std::filesystem::temp_directory_path() / ("s2c_synth_" + name)).string();
  std::filesystem::remove_all(s.out_dir);
  return s;
}
}  // namespace

TEST(Synthesis, ShortRunExportsALoadableFilterAndResumesBitForBit) {
  auto a = small_setup("a");
  auto sum = synthesize(a);
  ASSERT_TRUE(sum.complete);
  EXPECT_EQ(sum.evaluations, 2);
  auto nets = filter::SafetyNetworks::load(sum.filter_dir);
  EXPECT_EQ(nets->meta.robot, "planar");
  EXPECT_EQ(nets->meta.obs_dim, 20);
  EXPECT_EQ(nets->meta.act_dim, 3);
  EXPECT_EQ(nets->meta.opp_dim, 3);
  auto rows = csv_parse(read_file(a.out_dir + "/synth.csv"));
  ASSERT_EQ(rows.size(), 3u);
  for (size_t r = 1; r < rows.size(); ++r) {
    double certified = std::stod(rows[r][9]);
    EXPECT_GE(certified, 0.0);
    EXPECT_LE(certified, 1.0);
  }
  // The same filter serves the Q-CBF cascade.
  auto f = filter::make_filter(filter::FilterParams{}, nets, 20, 3);
  EXPECT_EQ(f->kind(), "qcbf");

  auto b = small_setup("b");
  b.stop_after_steps = 3072;
  EXPECT_FALSE(synthesize(b).complete);
  b.stop_after_steps = -1;
  b.resume = true;
  EXPECT_TRUE(synthesize(b).complete);
  EXPECT_EQ(read_file(a.out_dir + "/filter/networks.ckpt"), read_file(b.out_dir + "/filter/networks.ckpt"));
  EXPECT_EQ(read_file(a.out_dir + "/synth.csv"), read_file(b.out_dir + "/synth.csv"));

  // filter-eval runs on it and reports rates in range.
  FilterEvalSetup fe;
  fe.filter_dir = sum.filter_dir;
  fe.episodes = 4;
  fe.opponents = {"adversary", "ram"};
  auto table = evaluate_filter(fe);
  ASSERT_EQ(table.size(), 6u);
  for (const auto& r : table) {
    EXPECT_EQ(r.episodes, 4);
    EXPECT_GE(r.safe_rate, 0.0);
    EXPECT_LE(r.safe_rate, 1.0);
    EXPECT_GE(r.far_steps_share, 0.0);
    EXPECT_LE(r.far_steps_share, 1.0);
    if (r.ego == "random") {
      EXPECT_EQ(r.intervention_rate, 0.0) << "nothing filters it";
    }
    if (r.ego == "random+qcbf") {
      EXPECT_GT(r.far_steps_share, 0.0) << "games start in the middle of the field";
      EXPECT_LE(r.far_intervention_rate, 1.0);
    }
  }
  // A filter for another robot is a clear error.
  fe.sim.player0 = fe.sim.player1 = "go2";
  EXPECT_THROW(evaluate_filter(fe), InputError);
}
