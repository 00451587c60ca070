// The one configuration schema of s2c: every config file (experiment, console,
// sim) is this struct, section by section, and every command reads the parts
// it needs. Each section is defined next to the code it configures; adding a
// section is one member and one line in visit().
#pragma once

#include "backend/base/config.h"
#include "backend/game/rules.h"
#include "backend/sim/config.h"
#include "hardware/go2/config.h"

namespace s2c::app {

struct Config {
  game::Rules game;
  sim::SimConfig sim;
  go2::Go2BridgeConfig go2_bridge;
  void visit(config::Visitor& v) {
    config::section(v, "game", game, "the touchdown game: field, lines, spawns, rules");
    config::section(v, "sim", sim, "MuJoCo simulation: robots, physics, randomization");
    config::section(v, "go2_bridge", go2_bridge, "Unitree Go2 low-level driver and its sim port");
  }
};

}  // namespace s2c::app
