// The stage-2 trainer behind ppo::train (trainer.h), shared by its two
// sources: trainer.cpp (setup, the iteration loop: rollout -> advantages ->
// update -> log, and the final selection) and checkpointing.cpp (snapshots,
// DIR/state.ckpt and resuming from it). Not an interface: include trainer.h.
#pragma once

#include <array>
#include <cstdio>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "backend/base/blob.h"
#include "backend/base/csv.h"
#include "backend/base/progress.h"
#include "backend/base/rng.h"
#include "backend/base/thread_pool.h"
#include "backend/dist/shards.h"
#include "backend/nn/normalizer.h"
#include "backend/sim/controllers.h"
#include "backend/sim/vec_env.h"
#include "training/arena/arena.h"
#include "training/ppo/agent.h"
#include "training/ppo/filter_hook.h"
#include "training/ppo/pool.h"
#include "training/ppo/trainer.h"
#include "training/ppo/update.h"
#include "training/safe/method.h"

namespace s2c::ppo::detail {

// Which seat of a game a pool member plays (-1: both seats are current learners).
struct EnvMode {
  int pool_seat = -1;
  int64_t member = 0;
};

// Per-seat sums over the episodes of one window (an iteration, or the span
// between two snapshots).
struct SeatStats {
  double episodes = 0, ret = 0, score = 0, pool_episodes = 0, pool_score = 0, self_episodes = 0,
         self_payoff = 0, safe = 0, cost = 0, steps = 0, interventions = 0;
  void clear() { *this = SeatStats{}; }
  double mean(double s, double n, double empty = 0) const { return n > 0 ? s / n : empty; }
};

// "iter_000012.ckpt": the snapshot file of an iteration.
inline std::string iter_name(int64_t iteration) {
  char b[32];
  std::snprintf(b, sizeof b, "iter_%06lld.ckpt", (long long)iteration);
  return b;
}

// A number as the CSV files write it.
inline std::string fmt(double x) { return Progress::num(x, 4); }

// One shard's rollout buffers (rollout_steps x n samples of one seat).
struct RolloutBuffer {
  std::vector<float> obs, raw, act, logp, val, cval, rew, cost, done, mask;
};

// One shard of the games with everything that is per game or per shard:
// its VecEnv, scripted and filter state, random streams and rollout buffers.
struct Shard {
  int id = 0;      // j in 0 .. shards-1
  int first = 0;   // the run's index of its first game
  int n = 0;       // games
  std::unique_ptr<sim::VecEnv> envs;
  std::array<std::unique_ptr<sim::Controller>, 2> scripted;
  std::array<std::unique_ptr<FilterHook>, 2> hook;
  std::array<RolloutBuffer, 2> rollout;
  // This step's (clipped) actions, discounted returns, bootstrap values per game.
  std::array<std::vector<float>, 2> actions, disc_ret_sample, bootstrap;
  std::array<std::vector<double>, 2> ep_ret, disc_ret;
  std::array<Rng, 2> rng_act, rng_update;
  Rng rng_pool;
  std::vector<Rng> rng_mode;
  std::vector<EnvMode> mode;
};

class Trainer {
 public:
  explicit Trainer(const TrainSetup& setup);
  TrainSummary run();

 private:
  // ------------------------------------------------------------ setup (trainer.cpp)
  void check_players();
  void make_shards();
  void make_agents();
  void seed_shards();
  void load_filters();
  void load_frozen(int p);
  void alloc_buffers(Shard& sh, int p);
  void fresh_start();

  // ------------------------------------------------------------ one iteration (trainer.cpp)
  void iterate();
  void begin_iteration();
  void collect_rollout();
  void choose_actions(Shard& sh, int t);
  void act_learner(Shard& sh, int p, int t);
  void act_frozen(Shard& sh, int p);
  void act_pool(Shard& sh, int seat);
  void update_normalizers();
  void record_step(int t);
  void record_rewards(Shard& sh, int t, BlobWriter& w);
  void put_finished(const Shard& sh, BlobWriter& w) const;
  void scale_rewards(int t, std::vector<BlobReader>& rd);
  void add_bootstraps(int t);
  void record_finished(std::vector<BlobReader>& rd);
  double value_of(int p, const float* raw_obs, bool cost);
  bool controls(const Shard& sh, int p, int i) const;
  void new_mode(Shard& sh, int i);
  std::vector<Batch> advantage_batches(int p);
  void update(int p, const std::vector<Batch>& batches);
  void grow_pool();

  // ------------------------------------------------------------ outputs (trainer.cpp)
  policy::PolicyMeta meta(int p, int64_t iteration) const;
  std::vector<std::string> log_header() const;
  // This iteration's return, win rate, safe rate and intervention rate,
  // averaged over the learning seats.
  struct Summary {
    double ret = 0, win = 0, safe = 0, interv = 0;
  };
  Summary summary() const;
  void log_row();
  std::vector<std::pair<std::string, std::string>> progress_metrics() const;
  double pool_win() const;
  void fill_dist(TrainSummary& s) const;
  TrainSummary stopped_early() const;
  TrainSummary finish();
  nlohmann::json select_checkpoints(nn::Checkpoint& sel);

  // ------------------------------------------------------------ checkpointing.cpp
  void start_or_resume();
  void checkpoint(int64_t completed, bool stopping);
  void snapshot(int64_t iteration);
  void save_state(int64_t completed);
  void resume(std::string_view bytes);
  void save_shard(const Shard& sh, nn::Checkpoint& ck) const;
  void load_shard(Shard& sh, const nn::Checkpoint& ck, const std::string& path);

  const TrainSetup& setup_;
  const TrainConfig& config_;
  const PpoConfig& ppo_config_;
  std::string out_dir_;
  ThreadPool threads_;
  OpponentPool opponent_pool_;
  dist::ShardGroup shard_group_;
  int num_shards_ = 1;
  std::vector<std::unique_ptr<Shard>> shards_;  // this rank's, in shard order
  std::shared_ptr<const sim::World> world_;
  int64_t num_envs_ = 0, rollout_steps_ = 0;
  std::array<bool, 2> learner_{}, frozen_seat_{};
  std::array<arena::Player, 2> frozen_;
  std::array<int, 2> obs_dim_{}, act_dim_{};
  std::array<std::unique_ptr<safe::SafeMethod>, 2> method_;
  std::array<Agent, 2> agent_;
  std::array<std::shared_ptr<const filter::SafetyFilter>, 2> filter_;
  std::array<nn::RunningNormalizer, 2> return_norm_{nn::RunningNormalizer(1), nn::RunningNormalizer(1)};
  bool use_pool_ = false;
  std::array<SeatStats, 2> iter_stats_, window_stats_;
  std::array<UpdateStats, 2> update_stats_;
  nn::Mlp::Workspace workspace_;
  std::unique_ptr<CsvAppender> log_csv_;
  int64_t iteration_ = 0, env_steps_ = 0, env_steps_at_start_ = 0;
  double elapsed_ = 0, elapsed_at_start_ = 0, learning_rate_ = 0, shaping_factor_ = 0;
};

}  // namespace s2c::ppo::detail
