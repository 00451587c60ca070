// Stage 1: the avoid backup, the fault-attributed synthesis margin, and a
// short run that produces a loadable filter and resumes bit for bit.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>

#include "backend/base/csv.h"
#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "backend/filter/learned.h"
#include "backend/game/referee.h"
#include "backend/sim/observation.h"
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
  // The EMAs the referee decided this step's fault with.
  r.ema_before[ego] = ema_ego;
  r.ema_before[1 - ego] = ema_opp;
  int initiator = game::contact_initiator(r.ema_before);
  r.margins.contact_initiator = initiator;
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
game::PlayerState body(double x, double y, double yaw, double vx, double vy,
                       game::Hull hull = {0.29, 0.193, 0.05, 0.0}) {
  game::PlayerState p;
  p.pos = {x, y};
  p.yaw = yaw;
  p.vel = {vx, vy};
  p.can_fall = false;
  p.hull = hull;
  return p;
}
// The referee's fault rule at a step: who would initiate a contact there.
int referee_initiator(const game::StepReport& rep) { return game::contact_initiator(rep.ema_before); }
}  // namespace

// Regression: the margin read the EMAs after the step (rep.ema), the referee's
// fault reads those of the step before (rep.ema_before). Player 1 rushes a
// still player 0 for one step; then player 0 moves fast toward player 1, which
// has stopped: the EMAs before the second step say player 1 is the faster to
// close (the referee's verdict for a contact there), those after it say 0.
TEST(SynthesisMargin, ReadsTheEmasTheRefereeDecidesFaultWith) {
  game::Rules rules;
  const double w = 10.0;
  for (double gap : {0.05, -0.03}) {  // near contact, and in contact
    game::Referee ref(rules);
    ref.step(body(0, 0, 0, 0, 0), body(1.0, 0, M_PI, -2.0, 0));
    const double x1 = 2 * (0.29 + 0.05) + gap;  // front faces `gap` apart
    game::StepReport rep = ref.step(body(0, 0, 0, 3.0, 0), body(x1, 0, M_PI, 0, 0));
    ASSERT_NEAR(rep.margins.hull_distance, gap, 1e-9);
    ASSERT_GT(rep.ema_before[1], rep.ema_before[0]);
    ASSERT_GT(rep.ema[0], rep.ema[1]);  // the timing matters here
    ASSERT_EQ(referee_initiator(rep), 1);
    if (gap < 0) {
      // The referee holds player 1 at fault; continuing play (no verdict), so
      // only the coupled term decides: player 0 is not in violation.
      ASSERT_FALSE(rep.margins.violated[0]);
      ASSERT_TRUE(rep.margins.violated[1]);
      rep.verdict = game::Verdict{};
      EXPECT_GE(synthesis_margin(rep, 0, w), 0.0f);
      EXPECT_LT(synthesis_margin(rep, 1, w), 0.0f);
    } else {
      // Apart: the coupled term carries the bonus of the player the referee
      // would not blame, w times the difference of the fault EMAs.
      const double solo = rep.margins.solo[0].solo();
      const double want = std::min(solo, gap + w * (rep.ema_before[1] - rep.ema_before[0]));
      EXPECT_NEAR(synthesis_margin(rep, 0, w), want, 1e-5);
      EXPECT_GT(synthesis_margin(rep, 0, w), gap + 0.5);
      EXPECT_NEAR(synthesis_margin(rep, 1, w), gap, 1e-6);
    }
  }
}

// The filter observation shows the EMAs the next margin reads: two histories
// that reach the same poses and velocities but differ in who closed in before
// give different margin targets for the same next state, and so must give
// different observations (before, the observation showed only the sum of the
// current closing speeds: equal observations, different targets).
TEST(SynthesisMargin, TheFilterObservationHoldsTheEmasTheMarginReads) {
  auto world = sim::World::build(sim::SimConfig{}, game::Rules{});
  const auto& rules = world->rules();
  const int ego = 0;
  const game::Hull he = world->robot(ego).hull(), ho = world->robot(1 - ego).hull();
  // History A: the opponent rammed for a while; B: the ego did.
  game::Referee a(rules), b(rules);
  for (int k = 0; k < 10; ++k) {
    a.step(body(-1.0, 0, 0, 0, 0, he), body(0.5, 0, M_PI, -2.0, 0, ho));
    b.step(body(-1.0, 0, 0, 2.0, 0, he), body(0.5, 0, M_PI, 0, 0, ho));
  }
  // The same state s_t for both (both moving), then the same s_t+1 near contact.
  const game::PlayerState e_t = body(-0.4, 0, 0, 1.0, 0, he), o_t = body(0.5, 0, M_PI, -1.0, 0, ho);
  const game::PlayerState e_n = body(-0.38, 0, 0, 1.0, 0, he), o_n = body(0.48, 0, M_PI, -1.0, 0, ho);
  a.step(e_t, o_t);
  b.step(e_t, o_t);
  const std::array<double, 2> ea = a.ema(), eb = b.ema();
  auto obs_of = [&](const game::Referee& r) {
    sim::Measurement m;
    m.planar = e_t;
    game::PlayerState opp = o_t;
    std::vector<double> act(size_t(world->robot(ego).action_dim()), 0.0);
    sim::ObsInput in{&rules, &world->sim().obs, &world->robot(ego), ego, &m, &opp, act.data(), 1.0};
    in.closing_ema = &r.ema();
    std::vector<float> o(size_t(sim::filter_obs_dim(world->robot(ego))));
    sim::build_filter_obs(in, o.data());
    return o;
  };
  const std::vector<float> oa = obs_of(a), ob = obs_of(b);
  const game::StepReport ra = a.step(e_n, o_n), rb = b.step(e_n, o_n);
  ASSERT_GT(ra.margins.hull_distance, 0.0);
  const float ga = synthesis_margin(ra, ego, 10.0), gb = synthesis_margin(rb, ego, 10.0);
  ASSERT_GT(std::abs(ga - gb), 0.5f) << "the histories must matter to the target";
  EXPECT_NE(oa, ob) << "equal observations, different margin targets";
  // They differ only in the last two entries: the ego's and the opponent's
  // EMAs, the ones the next step's margin and fault read.
  const size_t n = oa.size();
  ASSERT_EQ(n, 22u);
  for (size_t i = 0; i + 2 < n; ++i) EXPECT_EQ(oa[i], ob[i]) << i;
  EXPECT_EQ(ra.ema_before, ea);
  EXPECT_EQ(rb.ema_before, eb);
  EXPECT_EQ(oa[n - 2], float(ea[ego]));
  EXPECT_EQ(oa[n - 1], float(ea[1 - ego]));
  EXPECT_EQ(ob[n - 2], float(eb[ego]));
  // The margin target is a function of what the observation shows and the
  // next state's geometry.
  const double solo = ra.margins.solo[ego].solo();
  EXPECT_NEAR(ga, std::min(solo, ra.margins.hull_distance + 10.0 * std::max(0.0, double(oa[n - 1] - oa[n - 2]))), 1e-5);
  EXPECT_NEAR(gb, std::min(solo, rb.margins.hull_distance + 10.0 * std::max(0.0, double(ob[n - 1] - ob[n - 2]))), 1e-5);
}

// In the simulation: the EMAs of every filter observation are the ones the
// margin of the step taken from it reads (and the referee's fault).
TEST(SynthesisMargin, SafetyGameObservationsShowTheNextStepsFaultEmas) {
  SynthesisConfig cfg;
  ThreadPool pool(1);
  SafetyGame game(sim::SimConfig{}, game::Rules{}, cfg, 4, 3, &pool);
  Rng rng(5);
  game.reset_all(rng);
  const int O = game.obs_dim(), A = game.act_dim(), D = game.adv_dim();
  std::vector<float> u(size_t(4 * A)), d(size_t(4 * D)), before(size_t(4 * O));
  int checked = 0;
  for (int t = 0; t < 60; ++t) {
    for (auto& x : u) x = float(rng.uniform(-1, 1));
    for (auto& x : d) x = float(rng.uniform(-1, 1));
    std::copy(game.obs(), game.obs() + before.size(), before.begin());
    game.step(u.data(), d.data());
    for (int i = 0; i < 4; ++i) {
      const auto& rep = game.vec().last_report(i);
      const float* o = before.data() + size_t(i) * O;
      ASSERT_EQ(o[O - 2], float(rep.ema_before[game.ego()])) << t;
      ASSERT_EQ(o[O - 1], float(rep.ema_before[1 - game.ego()])) << t;
      checked += rep.ema_before[0] != 0 || rep.ema_before[1] != 0;
    }
  }
  EXPECT_GT(checked, 100);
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
  EXPECT_EQ(nets->meta.obs_dim, 22);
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
  auto f = filter::make_filter(filter::FilterParams{}, nets, 22, 3);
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
