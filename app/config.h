// The one configuration schema of s2c: every config file (experiment, console,
// sim) is this struct, section by section, and every command reads the parts
// it needs. Each section is defined next to the code it configures; adding a
// section is one member and one line in visit().
#pragma once

#include "backend/base/config.h"
#include "backend/game/rules.h"
#include "backend/filter/filter.h"
#include "backend/sim/config.h"
#include "training/experiment/config.h"
#include "training/experiment/experiment.h"
#include "training/ppo/config.h"
#include "training/synthesis/config.h"
#include "hardware/go2/config.h"
#include "backend/console/config.h"
#include "hardware/twin/config.h"
#include "ui/config.h"

namespace s2c::app {

struct Config {
  game::Rules game;
  sim::SimConfig sim;
  synthesis::SynthesisConfig synthesis;
  filter::FilterParams filter;
  ppo::TrainConfig train;
  experiment::ExperimentConfig experiment;
  go2::Go2BridgeConfig go2_bridge;
  console::ConsoleConfig console;
  twin::TwinConfig twin;
  ui::UiConfig ui;
  void visit(config::Visitor& v) {
    config::section(v, "game", game, "the touchdown game: field, lines, spawns, rules");
    config::section(v, "sim", sim, "MuJoCo simulation: robots, physics, randomization");
    config::section(v, "synthesis", synthesis, "stage 1: robust safety filter synthesis (adversarial SAC)");
    config::section(v, "filter", filter, "the deployed safety filter (stage 2, tournament, console)");
    config::section(v, "train", train, "stage 2: IPPO task policies and safe-RL baselines");
    config::section(v, "experiment", experiment, "the paper's experiment: methods, seeds, tournament, report");
    config::section(v, "go2_bridge", go2_bridge, "Unitree Go2 low-level driver and its sim port");
    config::section(v, "console", console, "the live console: rounds at the control rate over LCM");
    config::section(v, "twin", twin, "the simulated twin: robot, trackers and human over LCM");
    config::section(v, "ui", ui, "operator UI and videos: camera, quality, overlays, colours");
  }
};

// The experiment's part of a loaded configuration (s2c experiment, s2c plan);
// its config_yaml is the whole resolved configuration, headed `what`.
inline experiment::ExperimentSetup experiment_setup(Config& c, const std::string& what) {
  experiment::ExperimentSetup s;
  s.game = c.game;
  s.sim = c.sim;
  s.synthesis = c.synthesis;
  s.filter = c.filter;
  s.train = c.train;
  s.experiment = c.experiment;
  s.config_yaml = config::to_yaml(c, what);
  return s;
}

}  // namespace s2c::app
