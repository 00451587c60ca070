// `s2c experiment`: stage 1 once (the filter), stage 2 for every (game,
// method, seed), the dagger variants, checkpoint selection by best self-play
// payoff, the round-robin tournament, ratings and the report. Every stage is
// cached by a hash of its inputs (DIR/.../inputs.sha): rerunning skips
// finished work, an interrupted stage resumes, and changing one method's
// settings retrains only that method.
//   DIR/config.yaml                        resolved configuration
//   DIR/stage1/                            s2c synthesize output (filter/)
//   DIR/stage2/GAME/METHOD/seedK/          s2c train output (selected.ckpt, log.csv)
//   DIR/tournament/GAME/jobs/*.csv         one file per (pair, seat) job
//   DIR/tournament/GAME/games.csv          all games (training/eval games format)
//   DIR/report/                            report.md, table.csv, table.tex, figures/
//   DIR/deploy/GAME/                       console deploy folder (manifest.json)
//   DIR/videos/s2c_GAME.csv                one S2C game's trajectory (for the video)
//   DIR/experiment.json                    what ran, how long each stage took
//
// Under MPI (`mpirun -np K s2c experiment ...`, backend/dist) every rank runs
// this with the same setup. Rank 0 owns DIR and the cache; the independent
// items of a stage (the stage-1 syntheses: the filter and each ablation's
// own; the stage-2 runs of every game; the tournament's (pair, seat) cells;
// the trained best responses, one per pool member) that are not cached go
// round robin to the ranks in a fixed order, and their results travel to
// rank 0 as bytes (no shared filesystem: a rank works in a folder of its own
// under `scratch`). A single synthesis with synthesis.shards a multiple of K
// (> 1) is made by every rank together instead, data-parallel (the filter is
// the bytes of one process with those shards). Every item is seeded by what it is, never by the rank
// that runs it, so DIR's results are those of one process. The ablation,
// transfer and unseen games and the report run on rank 0. An item that fails
// stops every rank with one error naming the stage, the item and the rank;
// the items that finished are in the cache, and a rerun (any K) resumes.
#pragma once

#include <string>
#include <vector>

#include "backend/filter/filter.h"
#include "backend/game/rules.h"
#include "backend/sim/config.h"
#include "training/experiment/config.h"
#include "training/ppo/config.h"
#include "training/synthesis/config.h"

namespace s2c::experiment {

struct ExperimentSetup {
  game::Rules game;
  sim::SimConfig sim;
  synthesis::SynthesisConfig synthesis;
  filter::FilterParams filter;
  ppo::TrainConfig train;
  ExperimentConfig experiment;
  std::string out_dir;
  std::string config_yaml;  // the whole resolved configuration (DIR/config.yaml)
  std::string command;      // the command line, for the report
  std::string scratch;      // ranks other than 0 work under this folder (empty: the system's temporary folder)
};

struct StageTime {
  std::string stage;
  double seconds = 0;
  bool cached = false;
};

struct ExperimentResult {
  std::string report_dir;
  std::vector<std::string> trajectories;  // one S2C game per game variant (videos/*.csv)
  std::vector<std::string> deploy_dirs;
  std::vector<StageTime> stages;
  double seconds = 0;
};

ExperimentResult run_experiment(const ExperimentSetup& setup);

}  // namespace s2c::experiment
