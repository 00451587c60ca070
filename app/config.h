// The one configuration schema of s2c: every config file (experiment, console,
// sim) is this struct, section by section, and every command reads the parts
// it needs. Each section is defined next to the code it configures; adding a
// section is one member and one line in visit().
#pragma once

#include "backend/base/config.h"
#include "backend/game/rules.h"
#include "backend/filter/filter.h"
#include "backend/sim/config.h"
#include "hardware/go2/config.h"
#include "backend/console/config.h"
#include "hardware/twin/config.h"

namespace s2c::app {

struct Config {
  game::Rules game;
  sim::SimConfig sim;
  filter::FilterParams filter;
  go2::Go2BridgeConfig go2_bridge;
  console::ConsoleConfig console;
  twin::TwinConfig twin;
  void visit(config::Visitor& v) {
    config::section(v, "game", game, "the touchdown game: field, lines, spawns, rules");
    config::section(v, "sim", sim, "MuJoCo simulation: robots, physics, randomization");
    config::section(v, "filter", filter, "the deployed safety filter (stage 2, tournament, console)");
    config::section(v, "go2_bridge", go2_bridge, "Unitree Go2 low-level driver and its sim port");
    config::section(v, "console", console, "the live console: rounds at the control rate over LCM");
    config::section(v, "twin", twin, "the simulated twin: robot, trackers and human over LCM");
  }
};

}  // namespace s2c::app
