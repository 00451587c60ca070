// Shared helpers for the simulation tests.
#pragma once

#include "backend/game/rules.h"
#include "backend/sim/config.h"
#include "backend/sim/env.h"
#include "backend/sim/world.h"

namespace s2c::test {

inline std::shared_ptr<const sim::World> world(const std::string& p0, const std::string& p1,
                                               const std::string& variant = "symmetric",
                                               bool randomize = false) {
  sim::SimConfig s;
  s.player0 = p0;
  s.player1 = p1;
  s.randomization.enabled = randomize;
  game::Rules r;
  r.variant = variant;
  return sim::World::build(s, r);
}

}  // namespace s2c::test
