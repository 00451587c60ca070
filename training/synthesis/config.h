// Stage-1 settings (config section `synthesis`): the safety game, the
// two-player soft actor-critic (ISAACS line, ALGORITHMS.md section 3), the
// leaderboard and the ratchet that decides convergence.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "backend/base/config.h"

namespace s2c::synthesis {

struct SynthesisConfig {
  // The safety game.
  int ego = 0;                     // seat whose filter is synthesized (the filter serves both seats
                                   // when the robot models are the same: it sees only ego-centric input)
  std::string opponent_model = "";  // robot model the adversary moves ("" : sim.player of the other
                                   // seat; a go2 opponent may be replaced by "planar")
  double push_force = 0.0;         // largest adversarial push on the ego's trunk (N); 0: none
  double closing_weight = 10.0;    // coupled margin: hull distance + w max(0, closing_opp - closing_ego) (s)
  double episode_s = 6.0;          // safety-game horizon before truncation (s)
  double spawn_margin = 0.3;       // sampled start states keep this far inside the field (m)
  double spawn_speed = 1.5;        // sampled start speeds up to this (m/s)
  // Soft actor-critic.
  int64_t env_steps = 200000;      // environment steps in all
  int num_envs = 32;
  int warmup_steps = 5000;         // random actions before learning
  int updates_per_step = 1;        // gradient steps per vector-env step
  int batch = 256;
  int64_t replay = 200000;         // replay capacity (transitions)
  double lr = 3e-4;
  double tau = 0.01;               // Polyak factor of the target critics
  int target_every = 2;            // target update period (gradient steps)
  std::vector<double> gammas{0.99, 0.999, 0.9999};   // discount schedule of the avoid backup
  std::vector<double> gamma_at{0.0, 0.2, 0.4};       // ... switching at these fractions of training
  double init_alpha = 0.1;         // initial temperatures
  double alpha_floor = 1e-3;
  std::vector<int> critic_hidden{128, 128, 128};
  std::vector<int> actor_hidden{64, 64, 64};
  std::string activation = "elu";
  // Leaderboard and ratchet.
  int eval_every = 20000;          // environment steps between evaluations
  int eval_states = 200;           // fixed start states of every evaluation
  double eval_horizon_s = 3.0;     // rollout length of an evaluation (s)
  int leaderboard = 4;             // adversary snapshots kept
  double leaderboard_prob = 0.3;   // share of games against a leaderboard adversary
  double leaderboard_beta = 3.0;   // sampling weight exp(-beta * safe rate against it)
  std::vector<std::string> scripted{"ram", "herd"};  // scripted attackers in every evaluation
  int patience = 0;                // stop after this many evaluations without a ratchet step (0: never)
  int threads = 0;
  // Data-parallel shards (docs/CLUSTER.md, "Run level"): the games are split
  // into this many shards, each with its own random streams, and `mpirun -np K
  // s2c synthesize` gives each rank shards/K of them. The run depends on
  // shards, not on K; 1 is the single-process synthesizer of before, bit for bit.
  int shards = 1;
  int64_t seed = 1;

  void visit(config::Visitor& v) {
    v.value("ego", ego, 0, 1, "seat whose filter is synthesized");
    v.value("opponent_model", opponent_model, {}, "robot model the adversary moves (empty: the other seat's)");
    v.value("push_force", push_force, 0, 1e4, "largest adversarial push on the ego (N), 0: none");
    v.value("closing_weight", closing_weight, 0, 1000,
            "coupled margin: hull distance + w max(0, closing_opp - closing_ego) (s)");
    v.value("episode_s", episode_s, 0.1, 3600, "safety-game horizon before truncation (s)");
    v.value("spawn_margin", spawn_margin, 0, 10, "sampled start states keep this far inside (m)");
    v.value("spawn_speed", spawn_speed, 0, 20, "largest sampled start speed (m/s)");
    v.value("env_steps", env_steps, int64_t(1), int64_t(1) << 40, "environment steps in all");
    v.value("num_envs", num_envs, 1, 1 << 20, "parallel games");
    v.value("warmup_steps", warmup_steps, 0, 1 << 30, "random actions before learning");
    v.value("updates_per_step", updates_per_step, 1, 1000, "gradient steps per vector-env step");
    v.value("batch", batch, 1, 1 << 20, "minibatch size");
    v.value("replay", replay, int64_t(1), int64_t(1) << 32, "replay buffer capacity");
    v.value("lr", lr, 0, 1, "Adam learning rate of all networks");
    v.value("tau", tau, 0, 1, "Polyak factor of the target critics");
    v.value("target_every", target_every, 1, 1000, "gradient steps between target updates");
    v.value("gammas", gammas, 0, 1, "discounts of the avoid backup, in order");
    v.value("gamma_at", gamma_at, 0, 1, "fraction of training at which each discount starts");
    v.value("init_alpha", init_alpha, 1e-6, 100, "initial temperatures");
    v.value("alpha_floor", alpha_floor, 0, 100, "smallest temperature");
    v.value("critic_hidden", critic_hidden, 1, 1 << 16, "safety critic hidden widths");
    v.value("actor_hidden", actor_hidden, 1, 1 << 16, "fallback and adversary hidden widths");
    v.value("activation", activation, {"elu", "tanh", "relu", "sin"}, "hidden activation");
    v.value("eval_every", eval_every, 1, 1 << 30, "environment steps between evaluations");
    v.value("eval_states", eval_states, 1, 1 << 20, "fixed start states of every evaluation");
    v.value("eval_horizon_s", eval_horizon_s, 0.02, 3600, "evaluation rollout length (s)");
    v.value("leaderboard", leaderboard, 0, 1000, "adversary snapshots kept");
    v.value("leaderboard_prob", leaderboard_prob, 0, 1, "share of games against a leaderboard adversary");
    v.value("leaderboard_beta", leaderboard_beta, 0, 100, "sampling weight exp(-beta * safe rate)");
    v.value("scripted", scripted, {}, "scripted attackers in every evaluation (strategy names)");
    v.value("patience", patience, 0, 1 << 20, "stop after this many evaluations without progress (0: never)");
    v.value("threads", threads, 0, 1024, "worker threads (0: one per core)");
    v.value("shards", shards, 1, 1 << 16,
            "data-parallel shards of the games (mpirun -np K s2c synthesize: K must divide it); 1: one process");
    v.value("seed", seed, int64_t(0), int64_t(1) << 62, "random seed");
  }
};

// A YAML text as stage-1 runs are keyed (the experiment's stage hash, the
// synthesizer's resume check): synthesis.shards, added after syntheses were
// cached, is left out while at its default 1, so filters cached or runs
// interrupted before the key existed stay valid. Both forms are handled: a
// whole configuration (the line "  shards: 1" inside its "synthesis:"
// section; the other sections' shards keys stay) and the synthesis section
// alone (the line "shards: 1" at the top level).
inline std::string without_new_defaults(const std::string& yaml) {
  std::string out;
  size_t at = 0;
  bool in_synthesis = false;
  while (at < yaml.size()) {
    size_t end = yaml.find('\n', at);
    end = end == std::string::npos ? yaml.size() : end + 1;
    const std::string_view line(yaml.data() + at, end - at);
    const size_t ind = line.find_first_not_of(' ');
    const bool top = ind == 0 && line[0] != '#' && line[0] != '\n';
    if (top) in_synthesis = line.substr(0, 10) == "synthesis:";
    auto is = [&](size_t indent, std::string_view key_value) {
      if (ind != indent || line.compare(ind, key_value.size(), key_value) != 0) return false;
      const size_t after = ind + key_value.size();
      return after == line.size() || line[after] == ' ' || line[after] == '\n' || line[after] == '#';
    };
    const bool drop = is(0, "shards: 1") || (in_synthesis && is(2, "shards: 1"));
    if (!drop) out.append(line);
    at = end;
  }
  return out;
}

}  // namespace s2c::synthesis
