// N touchdown games stepped in parallel over a thread pool, with auto-reset.
//
// Each game has its own mjData and random stream (seeded from (seed, index)),
// so results do not depend on the number of threads. Buffers are row-major
// [N x dim] floats, ready to map into Eigen matrices. After step(), where
// done[i] is set the observations already belong to the next episode, the
// finished one's last observation is in final_policy_obs and its summary in
// finished().
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "backend/base/thread_pool.h"
#include "backend/sim/env.h"

namespace s2c::sim {

// Maps a player's proposed action to the executed one inside the dynamics
// (the stage-2 safety filter wrapper). Called from worker threads, never twice
// at once for the same env; `worker` indexes per-thread scratch space.
class ActionHook {
 public:
  virtual ~ActionHook() = default;
  virtual ActionDecision apply(int env, int player, int worker, const float* filter_obs,
                               const float* proposed, float* executed) = 0;
  // All N games of one step at once (row-major [N x dim] buffers): VecEnv
  // calls this, once per step and player. The default runs apply() on the
  // pool; a hook that can decide many games in one call (the batched safety
  // filter) overrides it. Results must not depend on the pool's size.
  virtual void apply_all(int n, int player, int obs_dim, int act_dim, const float* filter_obs,
                         const float* proposed, float* executed, ActionDecision* out,
                         ThreadPool* pool);
  virtual void on_episode_start(int /*env*/, int /*player*/) {}
};

class VecEnv {
 public:
  VecEnv(std::shared_ptr<const World> world, int num_envs, uint64_t seed, ThreadPool* pool,
         EnvOptions options = {});

  int num_envs() const { return static_cast<int>(envs_.size()); }
  int action_dim(int p) const { return act_dim_[p]; }
  int policy_obs_dim(int p) const { return pol_dim_[p]; }
  int filter_obs_dim(int p) const { return fil_dim_[p]; }

  void reset();
  // Rewrites the observation buffers from the games (after Env::restore).
  void refresh_observations();
  // Rewrites one game's observation rows (after resetting it by hand).
  void refresh_observations(int i) { write_obs(i); }
  // actions[p]: [N x action_dim(p)] proposed actions of player p; hooks[p] may
  // be null (identity).
  void step(const std::array<const float*, 2>& actions,
            const std::array<ActionHook*, 2>& hooks = {nullptr, nullptr});

  const float* policy_obs(int p) const { return pol_[p].data(); }
  const float* filter_obs(int p) const { return fil_[p].data(); }
  const float* final_policy_obs(int p) const { return final_pol_[p].data(); }
  const float* final_filter_obs(int p) const { return final_fil_[p].data(); }
  // The referee's report of the last step of game i (for a finished game: of
  // the finished episode's last step, before the reset).
  const game::StepReport& last_report(int i) const { return last_report_[size_t(i)]; }
  const float* executed(int p) const { return exec_[p].data(); }
  const float* reward(int p) const { return reward_[p].data(); }
  const float* cost(int p) const { return cost_[p].data(); }        // 1: g_tot < 0 this step
  const float* margin(int p) const { return margin_[p].data(); }    // g_tot this step
  const float* progress(int p) const { return progress_[p].data(); }
  const std::vector<int>& decision_mode(int p) const { return mode_[p]; }
  const uint8_t* done() const { return done_.data(); }
  const uint8_t* truncated() const { return trunc_.data(); }
  // Episodes that ended in the last step: (env index, summary).
  const std::vector<std::pair<int, EpisodeSummary>>& finished() const { return finished_; }

  Env& env(int i) { return *envs_[i]; }
  const World& world() const { return *world_; }
  ThreadPool* pool() const { return pool_; }

 private:
  void write_obs(int i);
  std::shared_ptr<const World> world_;
  ThreadPool* pool_;
  std::vector<std::unique_ptr<Env>> envs_;
  std::array<int, 2> act_dim_{}, pol_dim_{}, fil_dim_{};
  std::array<std::vector<float>, 2> pol_, fil_, final_pol_, final_fil_, exec_, reward_, cost_,
      margin_, progress_;
  std::vector<game::StepReport> last_report_;
  std::array<std::vector<int>, 2> mode_;
  std::array<std::vector<ActionDecision>, 2> decision_;
  std::vector<uint8_t> done_, trunc_;
  std::vector<std::pair<int, EpisodeSummary>> finished_;
  std::vector<std::vector<std::pair<int, EpisodeSummary>>> finished_by_worker_;
};

}  // namespace s2c::sim
