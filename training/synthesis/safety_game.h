// The safety game of stage 1: the ego (the seat whose filter is synthesized)
// against an adversary that moves the opponent within its robot model's limits
// and may push the ego. No task reward: only the ego's fault-attributed margin
//   g = min(g_solo, hull distance + w max(0, closing_opp - closing_ego))
// with closing speeds the referee's EMAs (the fault rule's quantities, at its
// timing: those of the step before, StepReport::ema_before, which the filter
// observation of the step's start state shows; see sim/observation.h). The
// coupled term is the hull distance only while the ego closes at least as fast
// as the opponent; whenever the opponent is the faster one to close, it is
// raised by w times the difference (w = 10 s by default: a contact the
// opponent initiates is no violation of the ego's). So the ego can keep
// g >= 0 alone, whatever the opponent does, by never being the faster one to
// close and staying inside the field; a plain hull distance would instead ask
// it to escape a rammer, which nothing can guarantee. When the referee holds
// the ego at fault g is at most the referee's total margin, when it holds the
// opponent the coupled term is at least 0 (they never disagree), and when the
// opponent's violation ends the game only the ego's solo margin counts (it is
// safe from then on). The target of the transition from o_t, g(s_t+1), thus
// reads the EMAs o_t shows (the referee's after step t) and the geometry of
// s_t+1: no hidden state.
// Episodes start from states sampled over the whole field, end when either
// player violates (the game would end there: the target is then g itself),
// and are truncated at the horizon.
#pragma once

#include <memory>
#include <vector>

#include "backend/base/thread_pool.h"
#include "backend/filter/networks.h"
#include "backend/sim/vec_env.h"
#include "training/synthesis/config.h"

namespace s2c::synthesis {

// The synthesis margin of the ego after a step (see above).
float synthesis_margin(const game::StepReport& rep, int ego, double closing_weight);

struct StartState {
  std::array<game::Pose2, 2> pose;
  std::array<game::Vec2, 2> vel;
};

class SafetyGame {
 public:
  SafetyGame(const sim::SimConfig& sim, const game::Rules& rules, const SynthesisConfig& cfg,
             int num_envs, uint64_t seed, ThreadPool* pool);

  int num_envs() const { return ve_->num_envs(); }
  int obs_dim() const { return ve_->filter_obs_dim(ego_); }
  int act_dim() const { return ve_->action_dim(ego_); }
  int opp_act_dim() const { return ve_->action_dim(1 - ego_); }
  int adv_dim() const { return opp_act_dim() + (push_ ? 2 : 0); }
  int ego() const { return ego_; }

  // The ego's filter observation of every game (N x obs_dim, row-major).
  const float* obs() const { return ve_->filter_obs(ego_); }
  // One control step: u (N x act_dim) for the ego, d (N x adv_dim) for the
  // adversary (opponent action, then the push as a fraction of push_force).
  void step(const float* u, const float* d);
  // After step(): the ego's margin at the reached state, whether the
  // transition is terminal (a violation) or truncated (horizon), and the
  // observation the transition reached (before any reset).
  const std::vector<float>& margin() const { return margin_; }
  const std::vector<uint8_t>& terminal() const { return terminal_; }
  const std::vector<uint8_t>& truncated() const { return truncated_; }
  const std::vector<float>& next_obs() const { return next_obs_; }
  // True when the ego's violation ended the episode.
  const std::vector<uint8_t>& ego_failed() const { return ego_failed_; }

  // Start states: sampled (training), or given (evaluation).
  StartState sample(Rng& rng) const;
  void reset(int i, const StartState& s);
  void reset_all(Rng& rng);

  // The ego's margin in a game's current state.
  float ego_margin(int i) const;

  filter::FilterMeta meta() const;
  sim::VecEnv& vec() { return *ve_; }
  const sim::World& world() const { return ve_->world(); }
  const SynthesisConfig& config() const { return cfg_; }

 private:
  SynthesisConfig cfg_;
  int ego_;
  bool push_;
  std::unique_ptr<sim::VecEnv> ve_;
  std::vector<float> margin_, next_obs_;
  std::vector<uint8_t> terminal_, truncated_, ego_failed_;
  std::array<std::vector<float>, 2> act_;
  std::string opponent_model_;
};

}  // namespace s2c::synthesis
