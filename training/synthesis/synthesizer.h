// Stage 1 in one call: train the safety critic, fallback and adversary on the
// safety game, evaluate periodically from fixed start states against the
// strongest adversaries, and keep the filter only when the certified set does
// not shrink (the ratchet). Output folder:
//   DIR/filter/        the filter (filter::SafetyNetworks), loadable everywhere
//   DIR/synth.csv      one row per evaluation (losses, gamma, certified share,
//                      worst-case safe rate per adversary, kept or not)
//   DIR/leaderboard.csv  the adversaries kept and their scores
//   DIR/state.ckpt     resume state;  DIR/synthesis.json  summary (complete run)
#pragma once

#include <string>

#include "backend/game/rules.h"
#include "backend/sim/config.h"
#include "training/synthesis/config.h"

namespace s2c::synthesis {

struct SynthesisSetup {
  game::Rules rules;
  sim::SimConfig sim;
  SynthesisConfig cfg;
  std::string out_dir;
  bool resume = false;
  std::string config_yaml;
  int64_t stop_after_steps = -1;  // stop (state saved) once this many env steps are done
  // Synthesize one filter over the MPI ranks (`mpirun -np K s2c synthesize`):
  // rank r holds synthesis.shards / K of the shards, the ranks exchange what
  // the shards share, and rank 0 alone writes out_dir (docs/CLUSTER.md, "Run
  // level"). Off (or without MPI): this process holds every shard.
  bool data_parallel = false;
};

struct SynthesisSummary {
  int64_t env_steps = 0, updates = 0, evaluations = 0;
  double seconds = 0;
  double certified_share = 0, false_safe_share = 0, worst_safe_rate = 0;
  std::string filter_dir;
  bool complete = false;
  int ranks = 1, shards = 1;
  double exchange_seconds = 0;  // this rank's time in exchanges during the steps that `seconds` counts
                                // (waiting included; this process's steps, not those before a resume)
};

SynthesisSummary synthesize(const SynthesisSetup& setup);

}  // namespace s2c::synthesis
