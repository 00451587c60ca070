#include "training/synthesis/safety_game.h"

#include <algorithm>
#include <cmath>

#include "backend/base/error.h"

namespace s2c::synthesis {

SafetyGame::SafetyGame(const sim::SimConfig& sim, const game::Rules& rules,
                       const SynthesisConfig& cfg, int num_envs, uint64_t seed, ThreadPool* pool)
    : cfg_(cfg), ego_(cfg.ego), push_(cfg.push_force > 0) {
  sim::SimConfig s = sim;
  if (!cfg.opponent_model.empty()) (ego_ == 0 ? s.player1 : s.player0) = cfg.opponent_model;
  opponent_model_ = s.player(1 - ego_);
  game::Rules r = rules;
  r.episode_s = cfg.episode_s;
  auto world = sim::World::build(s, r);
  sim::EnvOptions opt;
  opt.absorbing_violations = true;
  opt.end_on_touchdown = false;
  opt.time_limit_truncates = true;
  ve_ = std::make_unique<sim::VecEnv>(world, num_envs, seed, pool, opt);
  const int N = ve_->num_envs();
  margin_.assign(size_t(N), 0.f);
  next_obs_.assign(size_t(N) * obs_dim(), 0.f);
  terminal_.assign(size_t(N), 0);
  truncated_.assign(size_t(N), 0);
  ego_failed_.assign(size_t(N), 0);
  for (int p = 0; p < 2; ++p) act_[p].assign(size_t(N) * ve_->action_dim(p), 0.f);
}

filter::FilterMeta SafetyGame::meta() const {
  filter::FilterMeta m;
  m.robot = world().robot(ego_).name();
  m.opponent = opponent_model_;
  m.variant = world().rules().variant;
  m.player = ego_;
  m.obs_dim = obs_dim();
  m.act_dim = act_dim();
  m.opp_dim = adv_dim();
  return m;
}

float synthesis_margin(const game::StepReport& rep, int ego, double w) {
  const auto& m = rep.margins;
  const double solo = m.solo[ego].solo();
  // The opponent's violation ended the game: the ego is safe from then on and
  // only its own solo margin counts.
  if (rep.verdict.terminal && rep.verdict.fault == 1 - ego) return float(solo);
  // The EMAs the referee decided this step's fault with (those of the step
  // before): the ones the observation of the state the step started from shows.
  const auto& ema = rep.ema_before;
  double coupled = m.hull_distance + w * std::max(0.0, ema[1 - ego] - ema[ego]);
  // A contact the referee attributes to the opponent is no violation of the
  // ego's (its coupled margin is 0 there), even when the EMAs nearly tie.
  if (m.contact_initiator == 1 - ego) coupled = std::max(coupled, 0.0);
  double g = std::min(solo, coupled);
  // Never more optimistic than the referee when it holds the ego at fault.
  if (m.violated[ego]) g = std::min(g, m.total[ego]);
  return float(g);
}

float SafetyGame::ego_margin(int i) const {
  return synthesis_margin(const_cast<sim::VecEnv&>(*ve_).env(i).report(), ego_, cfg_.closing_weight);
}

StartState SafetyGame::sample(Rng& rng) const {
  const auto& r = world().rules();
  const double m = cfg_.spawn_margin;
  StartState s;
  for (int attempt = 0; attempt < 100; ++attempt) {
    for (int p = 0; p < 2; ++p) {
      s.pose[p] = {rng.uniform(r.xmin() + m, r.xmax() - m), rng.uniform(r.ymin() + m, r.ymax() - m),
                   rng.uniform(-M_PI, M_PI)};
      double sp = cfg_.spawn_speed * std::sqrt(rng.uniform()), a = rng.uniform(-M_PI, M_PI);
      s.vel[p] = {sp * std::cos(a), sp * std::sin(a)};
    }
    game::PlacedHull h0{world().robot(0).hull(), {s.pose[0].x, s.pose[0].y}, s.pose[0].yaw};
    game::PlacedHull h1{world().robot(1).hull(), {s.pose[1].x, s.pose[1].y}, s.pose[1].yaw};
    if (game::hull_signed_distance(h0, h1) > 0.15) break;
  }
  return s;
}

void SafetyGame::reset(int i, const StartState& s) {
  ve_->env(i).reset_to(s.pose, s.vel);
  ve_->refresh_observations(i);
}

void SafetyGame::reset_all(Rng& rng) {
  for (int i = 0; i < num_envs(); ++i) reset(i, sample(rng));
}

void SafetyGame::step(const float* u, const float* d) {
  const int N = num_envs(), A = act_dim(), Ao = opp_act_dim(), D = adv_dim(), O = obs_dim();
  const int opp = 1 - ego_;
  for (int i = 0; i < N; ++i) {
    std::copy(u + size_t(i) * A, u + size_t(i) * A + A, act_[ego_].begin() + size_t(i) * A);
    std::copy(d + size_t(i) * D, d + size_t(i) * D + Ao, act_[opp].begin() + size_t(i) * Ao);
    if (push_) {
      double fx = std::clamp(double(d[size_t(i) * D + Ao]), -1.0, 1.0) * cfg_.push_force;
      double fy = std::clamp(double(d[size_t(i) * D + Ao + 1]), -1.0, 1.0) * cfg_.push_force;
      ve_->env(i).robot(ego_).push(fx, fy, world().sim().substeps);
    }
  }
  ve_->step({act_[0].data(), act_[1].data()});
  std::copy(ve_->filter_obs(ego_), ve_->filter_obs(ego_) + size_t(N) * O, next_obs_.begin());
  for (int i = 0; i < N; ++i) {
    margin_[size_t(i)] = synthesis_margin(ve_->last_report(i), ego_, cfg_.closing_weight);
    terminal_[size_t(i)] = truncated_[size_t(i)] = ego_failed_[size_t(i)] = 0;
  }
  // Finished games were reset by VecEnv: the reached state is the finished
  // episode's last one (its report and final observation).
  for (const auto& [i, sum] : ve_->finished()) {
    const auto& v = sum.verdict;
    truncated_[size_t(i)] = v.truncated;
    terminal_[size_t(i)] = !v.truncated;
    ego_failed_[size_t(i)] = !v.truncated && v.fault == ego_;
    std::copy(ve_->final_filter_obs(ego_) + size_t(i) * O, ve_->final_filter_obs(ego_) + size_t(i + 1) * O,
              next_obs_.begin() + size_t(i) * O);
  }
}

}  // namespace s2c::synthesis
