// `s2c walker train`: PPO (the project's ppo::Agent, compute_gae, ppo_update)
// on the walker's learned residual. N walker environments (walker_env.h) are
// stepped in parallel over the thread pool; the policy sees the walker
// observation (walker-obs-v1, 50 floats) and outputs the residual
// (12 joint offsets in [-1, 1], times robots.go2walk.residual_scale). The
// actor's output layer starts at zero, so the untrained policy is the gait.
//
// A run writes into its folder:
//   DIR/config.yaml                the resolved configuration
//   DIR/log.csv                    one row per iteration: env steps, mean reward
//                                  per step, tracking errors, falls, PPO statistics
//   DIR/checkpoints/iter_N.ckpt    the policy every walker.checkpoint_every iterations
//   DIR/state.ckpt                 everything needed to resume bit for bit
//   DIR/walker.ckpt                the last policy (a TaskPolicy under "walker":
//                                  what robots.go2walk.policy loads)
//   DIR/train.json                 summary (written last: the run is complete)
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "backend/policy/task_policy.h"
#include "training/walker/config.h"

namespace s2c::walker {

inline constexpr const char* kWalkerPrefix = "walker";

struct WalkerTrainSetup {
  WalkerTrainConfig cfg;
  std::string out_dir;
  bool resume = false;
  std::string config_yaml;  // written to DIR/config.yaml (its hash guards --resume)
  // Stop after this many iterations with the resume state saved (as an
  // interruption would); -1: run to the end.
  int64_t stop_after = -1;
};

struct WalkerTrainSummary {
  int64_t iterations = 0, env_steps = 0;
  double seconds = 0, steps_per_second = 0;
  bool complete = false;
  std::string policy;  // DIR/walker.ckpt
};

// InputError for settings that do not fit (naming the field), runtime_error for I/O.
WalkerTrainSummary train_walker(const WalkerTrainSetup& setup);

// Checks the parts of the config the visitor's ranges cannot (range pairs,
// the robot); `where` names the file.
void validate(const WalkerTrainConfig& c, const std::string& where);

// The training reward per step of a policy (nullptr: the gait alone,
// r = 0) acting deterministically, averaged over one episode of `steps`
// control steps from each seed (falls end an episode early and count their
// penalty). What the learning test compares.
struct RewardEval {
  double reward_per_step = 0, lin_error = 0;
  int falls = 0;
};
RewardEval evaluate_training_reward(const WalkerTrainConfig& c, const policy::TaskPolicy* pol,
                                    const std::vector<uint64_t>& seeds, int steps);

}  // namespace s2c::walker
