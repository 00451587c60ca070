// Stage 2: IPPO for both players with an opponent pool, for every method
// (S2C inside its filter, the baselines through their plug-ins). One call
// trains one (method, seed) run into a folder:
//   DIR/config.yaml          the resolved configuration
//   DIR/log.csv              one row per iteration (metrics named below)
//   DIR/checkpoints/iter_N.ckpt  policy snapshots of the learning seats
//   DIR/checkpoints/index.csv    iteration, seat, self-play payoff, ... per snapshot
//   DIR/state.ckpt           everything needed to resume bit for bit
//   DIR/checkpoints/selection.csv  each snapshot's payoff against the fixed
//                            reference set (train.select), per reference
//   DIR/final.ckpt           the last policies;  DIR/selected.ckpt per seat the
//                            snapshot with the best payoff against that set
//   DIR/train.json           summary (written last: the run is complete)
// Policies in .ckpt files live under "seat0" / "seat1" (policy::TaskPolicy).
#pragma once

#include <array>
#include <string>

#include "backend/filter/filter.h"
#include "backend/game/rules.h"
#include "backend/sim/config.h"
#include "training/ppo/config.h"

namespace s2c::ppo {

// A seat that plays a frozen task policy (train.players entry "frozen"), e.g.
// the opponent `s2c exploit` trains a best response against: the policy of
// that seat in `checkpoint` (policy::TaskPolicy under "seatK"), behind the
// stage-1 filter folder `filter` when not empty (applied with the setup's
// filter section, as the tournament applies it), its mean action or a sample.
struct FrozenSeat {
  std::string checkpoint;
  std::string filter;
  bool deterministic = true;
};

struct TrainSetup {
  game::Rules rules;
  sim::SimConfig sim;
  TrainConfig train;
  filter::FilterParams filter;  // how the stage-1 filter is applied (method s2c)
  std::string out_dir;
  bool resume = false;
  std::string config_yaml;      // written to DIR/config.yaml
  // Stop after this many iterations with the resume state saved, as an
  // interruption would (tests, schedulers that run in slices); -1: run to the end.
  int64_t stop_after = -1;
  std::array<FrozenSeat, 2> frozen;  // for the seats whose train.players entry is "frozen"
  bool save_initial = false;         // also write DIR/initial.ckpt: the learners before any update
  // Train one run over the MPI ranks (`mpirun -np K s2c train`): rank r holds
  // train.ppo.shards / K of the shards, the ranks exchange what the shards
  // share (docs/CLUSTER.md, "Run level"), and rank 0 alone writes out_dir. K
  // must divide the shards. false (the experiment's runs, one per rank): every
  // shard in this process, no MPI call.
  bool data_parallel = false;
};

struct TrainSummary {
  int64_t iterations = 0;
  int64_t env_steps = 0;
  double seconds = 0;
  double steps_per_second = 0;
  std::string selected;         // DIR/selected.ckpt
  bool complete = false;        // false when stopped early (stop_after)
  int ranks = 1, shards = 1;     // processes of a data-parallel run, train.ppo.shards
  double exchange_seconds = 0;  // this rank's time in the exchanges between ranks (waiting included)
};

// Runs (or resumes) a training run. InputError for bad settings (e.g. s2c
// without a filter), std::runtime_error for I/O failures.
TrainSummary train(const TrainSetup& setup);

// Reads DIR/train.json when the run completed (false if absent).
bool read_summary(const std::string& dir, TrainSummary& out);

}  // namespace s2c::ppo
