// A compiled touchdown world: the field from assets/world/field.xml, its lines
// and boundary drawn from the game rules, and one robot per player merged in
// from assets/robots/NAME.xml (names prefixed "p0_" / "p1_"). Immutable once
// built and shared by every game and thread (one mjData per game).
#pragma once

#include <mujoco/mujoco.h>

#include <array>
#include <memory>
#include <string>

#include "backend/game/rules.h"
#include "backend/sim/config.h"
#include "backend/sim/robot.h"

namespace s2c::sim {

class World {
 public:
  // Throws InputError for a missing or malformed asset (naming the file) and
  // for settings that do not fit together (e.g. control periods that differ).
  // `assets_root` empty: the assets folder found by assets_dir().
  static std::shared_ptr<const World> build(const SimConfig& sim, const game::Rules& rules,
                                            const std::string& assets_root = "");
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  const mjModel* model() const { return model_; }
  const RobotModel& robot(int p) const { return *robots_[p]; }
  static std::string prefix(int p) { return p == 0 ? "p0_" : "p1_"; }
  const SimConfig& sim() const { return sim_; }
  const game::Rules& rules() const { return rules_; }
  // The assembled MJCF text (what MuJoCo compiled).
  const std::string& xml() const { return xml_; }

 private:
  World() = default;
  mjModel* model_ = nullptr;
  std::array<std::unique_ptr<RobotModel>, 2> robots_;
  SimConfig sim_;
  game::Rules rules_;
  std::string xml_;
};

// Assembles the MJCF text of a world (exposed for tests and `s2c sim --dump-xml`).
std::string assemble_world_xml(const SimConfig& sim, const game::Rules& rules,
                               const std::array<const RobotModel*, 2>& robots,
                               const std::string& assets_root);

}  // namespace s2c::sim
