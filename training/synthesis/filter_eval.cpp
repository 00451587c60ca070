#include "training/synthesis/filter_eval.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "backend/base/csv.h"
#include "backend/base/error.h"
#include "backend/base/thread_pool.h"
#include "backend/filter/learned.h"
#include "backend/sim/controllers.h"
#include "training/synthesis/safety_game.h"

namespace s2c::synthesis {
namespace {

using Eigen::Map;
using Eigen::MatrixXf;

struct Cell {
  double episodes = 0, safe = 0, steps = 0, interventions = 0, certified = 0, false_safe = 0,
         correction = 0, far_steps = 0, far_interventions = 0;
};

// "Far from danger": the ego's margin at the step's start is at least this
// (m): a metre from the boundary and from the opponent (the field is 3 m
// wide, so only its middle third is this far from both side lines).
constexpr float kFar = 1.0f;

Cell run_cell(const FilterEvalSetup& s, const std::string& ego, const std::string& opponent,
              std::shared_ptr<filter::SafetyNetworks> nets,
              std::shared_ptr<const filter::SafetyFilter> filt, ThreadPool& pool) {
  SynthesisConfig sc = s.synthesis;
  sc.episode_s = s.rules.episode_s;
  const int N = std::max(1, std::min(64, s.episodes));
  SafetyGame game(s.sim, s.rules, sc, N, derive_seed(s.seed, 11), &pool);
  const int O = game.obs_dim(), A = game.act_dim(), D = game.adv_dim(), Ao = game.opp_act_dim();
  const int e = game.ego();
  const bool filtered = ego == "random+filter";
  Rng rng(derive_seed(s.seed, 12));
  // Start states: the game's spawns, jittered.
  auto start = [&](int i) {
    StartState st;
    for (int p = 0; p < 2; ++p) {
      auto sp = s.rules.spawn(p);
      st.pose[p] = {sp.x + rng.uniform(-0.15, 0.15), sp.y + rng.uniform(-0.3, 0.3),
                    sp.yaw + rng.uniform(-0.3, 0.3)};
      st.vel[p] = {0, 0};
    }
    game.reset(i, st);
  };
  std::vector<std::vector<float>> held(size_t(N), std::vector<float>(size_t(A), 0.f));
  auto new_held = [&](int i) {
    for (auto& x : held[size_t(i)]) x = float(rng.uniform(-1, 1));
  };
  for (int i = 0; i < N; ++i) {
    start(i);
    new_held(i);
  }
  std::unique_ptr<sim::Controller> scripted;
  if (opponent != "adversary") scripted = sim::make_controller(opponent, N, derive_seed(s.seed, 13));
  std::vector<std::unique_ptr<filter::Scratch>> scratch;
  for (int w = 0; w < pool.size(); ++w) scratch.push_back(filt->make_scratch());
  std::vector<std::unique_ptr<filter::StreamState>> state;
  for (int i = 0; i < N; ++i) state.push_back(filt->make_state());
  std::vector<filter::StreamState*> state_ptr;
  for (auto& st : state) state_ptr.push_back(st.get());
  filter::RobustValue rv(*nets);
  std::vector<filter::Decision> dec(static_cast<size_t>(N));
  MatrixXf u(A, N), prop(A, N), d(D, N);
  std::vector<float> opp(size_t(N) * Ao);
  nn::Mlp::Workspace ws;
  Cell c;
  int started = N;
  std::vector<uint8_t> active(size_t(N), 1);
  std::vector<uint8_t> far(size_t(N), 0);
  while (c.episodes < s.episodes) {
    for (int i = 0; i < N; ++i) far[size_t(i)] = game.ego_margin(i) >= kFar;
    Map<const MatrixXf> obs(game.obs(), O, N);
    for (int i = 0; i < N; ++i) {
      if (rng.uniform() < 0.04) new_held(i);  // mean hold 0.5 s at 50 Hz
      for (int k = 0; k < A; ++k) prop(k, i) = held[size_t(i)][size_t(k)];
    }
    if (ego == "fallback") {
      for (int i = 0; i < N; ++i) {
        rv.set_obs(obs.col(i).data());
        rv.fallback_action(u.col(i).data());
      }
    } else if (filtered) {
      filter::apply_blocks(*filt, N, obs.data(), prop.data(), u.data(), dec.data(), scratch,
                           state_ptr.data(), &pool);
    } else {
      u = prop;
    }
    if (opponent == "adversary") {
      // The learned adversary answers the executed action (normalized like the critic).
      MatrixXf x(O, N);
      nets->norm.normalize(obs, x);
      MatrixXf xu(O + A, N);
      xu << x, u;
      d = nets->adversary.forward(xu, ws).topRows(D).array().tanh().matrix();
    } else {
      d.setZero();
      scripted->act(game.vec(), 1 - e, opp.data());
      for (int i = 0; i < N; ++i)
        for (int k = 0; k < Ao; ++k) d(k, i) = opp[size_t(i) * Ao + k];
    }
    game.step(u.data(), d.data());
    if (scripted) scripted->after_step(game.vec());
    for (int i = 0; i < N; ++i) {
      if (!active[size_t(i)]) continue;
      c.steps += 1;
      if (filtered) {
        const auto& dd = dec[size_t(i)];
        if (dd.mode != filter::Mode::Pass) c.interventions += 1;
        if (far[size_t(i)]) {
          c.far_steps += 1;
          if (dd.mode != filter::Mode::Pass) c.far_interventions += 1;
        }
        c.correction += dd.correction;
        if (dd.mode != filter::Mode::Fallback) {
          c.certified += 1;
          if (game.ego_failed()[size_t(i)]) c.false_safe += 1;
        }
      }
      if (game.terminal()[size_t(i)] || game.truncated()[size_t(i)]) {
        c.episodes += 1;
        c.safe += game.ego_failed()[size_t(i)] ? 0 : 1;
        if (started < s.episodes) {
          start(i);
          new_held(i);
          if (state[size_t(i)]) state[size_t(i)]->reset();
          ++started;
        } else {
          active[size_t(i)] = 0;
        }
      }
    }
  }
  return c;
}

}  // namespace

std::vector<FilterEvalRow> evaluate_filter(const FilterEvalSetup& s) {
  auto nets = filter::SafetyNetworks::load(s.filter_dir);
  ThreadPool pool(0);
  // The filter the console and stage 2 would use (identity makes no sense here).
  filter::FilterParams fp = s.filter;
  if (fp.kind == "identity") fp.kind = "qcbf";
  std::shared_ptr<const filter::SafetyFilter> filt = filter::make_learned_filter(fp, nets);
  {
    // The filter must fit the game it is evaluated in.
    SynthesisConfig sc = s.synthesis;
    SafetyGame probe(s.sim, s.rules, sc, 1, 1, &pool);
    nets->check_compatible(probe.meta(), s.filter_dir);
  }
  std::vector<FilterEvalRow> rows;
  for (const std::string ego : {"random", "random+filter", "fallback"})
    for (const auto& opp : s.opponents) {
      Cell c = run_cell(s, ego, opp, nets, filt, pool);
      FilterEvalRow r;
      r.ego = ego == "random+filter" ? "random+" + fp.kind : ego;
      r.opponent = opp;
      r.episodes = int(c.episodes);
      r.safe_rate = c.safe / std::max(1.0, c.episodes);
      r.intervention_rate = c.interventions / std::max(1.0, c.steps);
      r.far_steps_share = c.far_steps / std::max(1.0, c.steps);
      r.far_intervention_rate = c.far_interventions / std::max(1.0, c.far_steps);
      r.false_safe_rate = c.false_safe / std::max(1.0, c.certified);
      r.mean_correction = c.interventions > 0 ? c.correction / c.interventions : 0.0;
      rows.push_back(r);
    }
  return rows;
}

std::string filter_eval_table(const std::vector<FilterEvalRow>& rows) {
  std::ostringstream o;
  char buf[256];
  std::snprintf(buf, sizeof buf, "  %-16s %-10s %8s %9s %12s %12s %10s %10s\n", "ego",
                "opponent", "episodes", "safe rate", "interventions", "... far (1)", "false safe",
                "correction");
  o << buf;
  bool filtered = false;
  for (const auto& r : rows) {
    const bool f = r.ego.rfind("random+", 0) == 0;
    filtered = filtered || f;
    char far[32] = "-";
    if (f) std::snprintf(far, sizeof far, "%.1f%%", 100 * r.far_intervention_rate);
    std::snprintf(buf, sizeof buf, "  %-16s %-10s %8d %8.1f%% %11.1f%% %12s %9.2f%% %10.3f\n",
                  r.ego.c_str(), r.opponent.c_str(), r.episodes, 100 * r.safe_rate,
                  100 * r.intervention_rate, far, 100 * r.false_safe_rate, r.mean_correction);
    o << buf;
  }
  if (filtered) {
    std::snprintf(buf, sizeof buf,
                  "  (1) interventions on the steps that start at least %.1f m from every failure "
                  "set (boundary, opponent; upright)\n",
                  double(kFar));
    o << buf;
  }
  return o.str();
}

std::string filter_eval_csv(const std::vector<FilterEvalRow>& rows) {
  std::string out = csv_line({"ego", "opponent", "episodes", "safe_rate", "intervention_rate",
                              "far_intervention_rate", "far_steps_share", "false_safe_rate",
                              "mean_correction"});
  for (const auto& r : rows)
    out += csv_line({r.ego, r.opponent, std::to_string(r.episodes), std::to_string(r.safe_rate),
                     std::to_string(r.intervention_rate), std::to_string(r.far_intervention_rate),
                     std::to_string(r.far_steps_share), std::to_string(r.false_safe_rate),
                     std::to_string(r.mean_correction)});
  return out;
}

}  // namespace s2c::synthesis
