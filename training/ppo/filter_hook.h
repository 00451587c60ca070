// Puts a SafetyFilter inside a VecEnv's dynamics (the filtered game of the
// paper's Definition 3): each proposed action of one seat goes through the
// filter before the physics. Used by stage-2 training, the tournament's
// filtered players and the filter evaluation.
#pragma once

#include <memory>
#include <vector>

#include "backend/filter/filter.h"
#include "backend/sim/vec_env.h"

namespace s2c::ppo {

class FilterHook final : public sim::ActionHook {
 public:
  FilterHook(std::shared_ptr<const filter::SafetyFilter> f, int num_envs, int workers);
  sim::ActionDecision apply(int env, int player, int worker, const float* filter_obs,
                            const float* proposed, float* executed) override;
  // One batched filter call per block of kFilterBlock games (filter::apply_blocks).
  void apply_all(int n, int player, int obs_dim, int act_dim, const float* filter_obs,
                 const float* proposed, float* executed, sim::ActionDecision* out,
                 ThreadPool* pool) override;
  void on_episode_start(int env, int player) override;
  // The last decision in each game.
  const filter::Decision& last(int env) const { return last_[size_t(env)]; }
  const filter::SafetyFilter& filter() const { return *f_; }

 private:
  std::shared_ptr<const filter::SafetyFilter> f_;
  std::vector<std::unique_ptr<filter::Scratch>> scratch_;
  std::vector<std::unique_ptr<filter::StreamState>> state_;
  std::vector<filter::StreamState*> state_ptr_;
  std::vector<filter::Decision> last_;
};

}  // namespace s2c::ppo
