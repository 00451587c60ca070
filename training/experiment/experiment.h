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
