// The paper's experiment in one command (config section `experiment`): which
// games, methods, filtered variants and seeds; tournament size; outputs.
#pragma once

#include <string>
#include <vector>

#include "backend/base/config.h"
#include "backend/sim/robots/registry.h"
#include "training/safe/registry.h"
#include "backend/sim/scripted.h"

namespace s2c::experiment {

struct ExperimentConfig {
  std::string title = "S2C experiment";
  std::vector<std::string> variants{"symmetric"};              // games to run
  std::vector<std::string> methods = safe::default_methods();    // the paper's five
  std::vector<std::string> filtered = safe::default_filtered();  // baselines also deployed behind the filter
  std::vector<int> seeds{1};
  int games_per_cell = 10;        // games per (player pair, seat)
  int64_t tournament_seed = 7;    // seeds the start states, the same for every pairing
  // How tournament players act: "mean" (each policy's mean action, as
  // deployed) or "sampled" (a draw from its Gaussian, from a stream seeded per
  // game and seat, so a cell's games are not one-sided by construction).
  std::string tournament_actions = "mean";
  // Extra spawn jitter in the tournament, uniform +- this in x and y (m) and
  // yaw (rad), added to sim.randomization's spawn ranges; 0: none.
  double start_jitter = 0;
  int parallel_games = 32;        // games simulated at once in the tournament
  int bootstrap = 500;            // Elo bootstrap replicates
  bool figures = true;            // PNG figures (needs gnuplot)
  bool render = true;             // render one S2C game to video
  bool deploy = true;             // write a console deploy folder per game
  // Bodies the trained policies are also evaluated on (training/eval/transfer.h),
  // e.g. go2walk for planar-trained ones; [] none.
  std::vector<std::string> transfer;
  int transfer_games = 16;        // games per (player, seat, body)
  // Scripted strategies every pool member also plays on its training body,
  // outside the Elo pool (training/eval/transfer.h, unseen_table); [] none.
  std::vector<std::string> unseen;
  int unseen_games = 8;           // games per (player, seat, strategy)
  // A trained best response per (method, seed) of the pool (training/exploit,
  // docs/EVALUATION.md "Trained best response"): 0 off.
  int64_t exploit_budget = 0;     // training iterations per exploiter seat
  int exploit_games = 64;         // evaluation games per exploiter seat
  std::string exploit_method = "et";  // the exploiter's training method
  // S2C's ablations (training/experiment/ablations.h, docs/EVALUATION.md
  // "Ablations"): registered names, each trained for every seed and played
  // against the main pool; [] none.
  std::vector<std::string> ablations;
  // Stage-2 runs and best responses one process trains at once, each with
  // its own train.ppo.threads threads (the results do not depend on it: a
  // run's bytes are the same alone or beside others). Under mpirun each rank
  // trains one at a time.
  int jobs = 1;
  void visit(config::Visitor& v) {
    v.value("title", title, {}, "report title");
    v.value("variants", variants, {"symmetric", "asymmetric"}, "games to run (the game section's layouts)");
    v.value("methods", methods, safe::method_names(), "methods trained in stage 2");
    v.value("filtered", filtered, safe::baseline_names(),
            "baselines also deployed behind the S2C filter (the dagger variants)");
    v.value("seeds", seeds, 0, 1 << 30, "training seeds of every method");
    v.value("games_per_cell", games_per_cell, 1, 1 << 20, "tournament games per (pair, seat)");
    v.value("tournament_seed", tournament_seed, int64_t(0), int64_t(1) << 62, "seed of the start states");
    v.value("tournament_actions", tournament_actions, {"mean", "sampled"},
            "tournament actions: each policy's mean, or a sample from its Gaussian (seeded per game)");
    v.value("start_jitter", start_jitter, 0.0, 5.0,
            "extra tournament spawn jitter, uniform +- (m in x and y, rad in yaw), on top of sim.randomization");
    v.value("parallel_games", parallel_games, 1, 1 << 16, "tournament games simulated at once");
    v.value("bootstrap", bootstrap, 0, 1 << 20, "Elo bootstrap replicates");
    v.value("figures", figures, "write PNG figures (gnuplot)");
    v.value("render", render, "render one S2C tournament game to MP4");
    v.value("deploy", deploy, "write a console deploy folder per game");
    v.value("transfer", transfer, sim::robot_names(),
            "robot models the trained policies are also evaluated on, against scripted opponents (each must run "
            "what sim.player0 trains, e.g. go2walk for planar); [] none");
    v.value("transfer_games", transfer_games, 1, 1 << 20, "transfer games per (player, seat, body)");
    v.value("unseen", unseen, sim::strategy_names(),
            "scripted strategies every trained policy also plays, each seat, outside the Elo pool (the "
            "unseen-opponent table; the opponent's robot model must follow velocities: planar or human); [] none");
    v.value("unseen_games", unseen_games, 1, 1 << 20, "unseen-opponent games per (player, seat, strategy)");
    v.value("exploit_budget", exploit_budget, int64_t(0), int64_t(1) << 40,
            "training iterations of a best response per (method, seed) and seat, after the tournament; 0 off");
    v.value("exploit_games", exploit_games, 1, 1 << 20, "evaluation games per best response and seat");
    v.value("exploit_method", exploit_method, safe::method_names(),
            "the best responses' training method (et: plain PPO on the game itself)");
    v.value("ablations", ablations, {},
            "S2C ablations, each trained per seed and played against the main pool (no_pool | uniform_pool | "
            "shield | kappa=X | hull_margin); [] none");
    v.value("jobs", jobs, 1, 1024,
            "stage-2 runs and best responses one process trains at once, each on train.ppo.threads threads (the "
            "results do not depend on it; under mpirun each rank trains one at a time)");
  }
};

}  // namespace s2c::experiment
