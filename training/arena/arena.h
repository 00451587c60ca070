// Plays games between two players, each a task policy (optionally behind a
// safety filter) or a scripted controller. Game k starts from the state drawn
// with seed derive_seed(seed, k), so every pairing sees the same start states;
// games run in parallel over a VecEnv and results come back in game order,
// independent of the thread count. Used by the tournament, filter evaluation,
// learning tests and `s2c render --run`.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "backend/base/thread_pool.h"
#include "backend/filter/filter.h"
#include "backend/policy/task_policy.h"
#include "backend/sim/env.h"
#include "backend/sim/world.h"

namespace s2c::arena {

struct Player {
  std::string label;
  std::shared_ptr<const policy::TaskPolicy> policy;     // a learned player, or
  std::string scripted = "still";                       // a strategy name / "random"
  std::shared_ptr<const filter::SafetyFilter> filter;   // null: unfiltered
  bool deterministic = true;                            // policy mean instead of a sample
};

struct GameResult {
  int game = 0;
  uint64_t start_seed = 0;
  sim::EpisodeSummary summary;
};

// Called after every control step of game `game` (for recording a
// trajectory): the game's state, the executed actions of both seats, and seat
// 0's filter decision (null when seat 0 is unfiltered).
using StepObserver = std::function<void(int game, const sim::Env& env, const float* executed0,
                                        const float* executed1, const filter::Decision* decision0)>;
using EndObserver = std::function<void(int game, const sim::EpisodeSummary& summary)>;

struct MatchOptions {
  int games = 10;
  uint64_t seed = 1;
  int parallel = 32;   // games simulated at once
  sim::EnvOptions env;
  StepObserver observer;  // optional; called from the calling thread
  EndObserver on_end;     // optional; when a game ends
};

std::vector<GameResult> play(std::shared_ptr<const sim::World> world, const Player& seat0,
                             const Player& seat1, const MatchOptions& opt, ThreadPool* pool);

}  // namespace s2c::arena
