// The raw-MuJoCo reference of the environment benchmarks (`s2c bench env`,
// `s2c bench walker`): one mjData per game, restored to a state the
// environment itself visited (qpos, qvel, act, warm start, time and the ctrl
// each of its physics substeps received, recorded beforehand) and stepped
// with mj_step, so the reference integrates the same physics from the same
// states and the difference is what the environment adds around MuJoCo.
#pragma once

#include <benchmark/benchmark.h>
#include <mujoco/mujoco.h>

#include <functional>
#include <string>
#include <vector>

#include "app/bench.h"
#include "backend/base/thread_pool.h"

namespace s2c::app {

// Recorded control periods: per (step, game) the physics state at the start
// of the period followed by substeps x nu ctrl values.
class RawRecording {
 public:
  RawRecording(int steps, int games, const mjModel* m, int substeps);
  int steps() const { return steps_; }
  int games() const { return games_; }
  int substeps() const { return substeps_; }
  double* state(int step, int game);
  const double* state(int step, int game) const;
  double* ctrl(int step, int game) { return state(step, game) + base_; }
  // The state part (not the ctrl) from d.
  void save(int step, int game, const mjModel* m, const mjData* d);

  // Counts of periods whose replay reproduced the environment's qpos.
  long replay_checked = 0, replay_exact = 0;

 private:
  int steps_, games_, substeps_, base_, size_;
  std::vector<double> data_;
};

// One recorded control period replayed into d (state, then per substep the
// recorded ctrl and mj_step). m must be the model the environment stepped.
void raw_period(const mjModel* m, mjData* d, const RawRecording& rec, int step, int game);

// The reference over all games: model(i) is game i's model (the same
// compiled model for every game, or each game's randomized copy).
class RawGames {
 public:
  RawGames(const RawRecording& rec, std::function<const mjModel*(int)> model);
  ~RawGames();
  RawGames(const RawGames&) = delete;
  RawGames& operator=(const RawGames&) = delete;
  // One control period of every game (the next recorded step, cycling).
  void step(ThreadPool& pool);

 private:
  const RawRecording& rec_;
  std::function<const mjModel*(int)> model_;
  std::vector<mjData*> data_;
  int k_ = 0;
  std::function<void(int, int, int)> body_;
};

double thread_cpu_seconds();
double wall_seconds();

// One benchmark iteration = env_step() (the reported, manual time), then
// raw_step() on the same pool: alternating at this grain, both see the same
// machine load. Sets the counters env_ctrl_steps/s (ctrl_steps control steps
// per env_step), raw_mj_steps/s (mj_steps per raw_step), overhead_% (wall)
// and env_cpu_ms, raw_cpu_ms, cpu_overhead_% (the calling thread's CPU time,
// which other processes do not inflate).
void time_against_raw(benchmark::State& st, const std::function<void()>& env_step,
                      const std::function<void()>& raw_step, double ctrl_steps, double mj_steps);

// The summary rows of time_against_raw benchmarks named NAME/threads:1 and
// NAME/threads:T: per row the control steps/s, the environment's and the
// reference's mj_step/s, the wall and CPU overheads against the goal
// (<= 10 %), then the T-thread speed-up (goal >= 1.8x at T = 2) and a note
// when the machine is busy.
void print_against_raw(const BenchResults& res, const std::string& name, int threads, int substeps);

// Registers NAME/threads:1 and, when T != 1, NAME/threads:T, each running
// fn(state, threads) (manual time, milliseconds): the rows print_against_raw reads.
void register_thread_rows(const std::string& name, int threads,
                          const std::function<void(benchmark::State&, int)>& fn);

}  // namespace s2c::app
