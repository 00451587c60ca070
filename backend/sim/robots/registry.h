// The robot registry: every robot type's parameters (config section
// `sim.robots`) and its factory; the only list of robot names (config
// validation of sim.player0/1, experiment.transfer and the CLI choices come
// from it). Adding a robot: a folder under robots/, a member here and one
// line in registry.cpp; a program (or a test) may also register a model at
// run time with register_robot before reading any config.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "backend/sim/robot.h"
#include "backend/sim/robots/go2/go2.h"
#include "backend/sim/robots/go2walk/walker.h"
#include "backend/sim/robots/human/human.h"
#include "backend/sim/robots/planar/planar.h"

namespace s2c::sim {

struct RobotsConfig {
  Go2Params go2;
  Go2WalkParams go2walk;
  PlanarParams planar;
  HumanParams human;
  void visit(config::Visitor& v) {
    config::section(v, "go2", go2, "Go2-class quadruped (12 joints, PD control)");
    config::section(v, "go2walk", go2walk,
                    "the go2 under velocity commands through the walker (gait + learned residual)");
    config::section(v, "planar", planar, "planar rigid-body stand-in (velocity commands)");
    config::section(v, "human", human, "human opponent (planar body, human limits)");
  }
};

const std::vector<std::string>& robot_names();
// The registered robots a policy acts for (all but those only scripted
// players drive, e.g. human): the choices of `s2c sim --robot`.
std::vector<std::string> policy_robot_names();
// Adds a model after the built-in ones; `scripted_only`: only scripted
// players drive it (like human). InputError when the name is taken or not a
// plain name of a-z, 0-9 and _.
using RobotFactory = std::function<std::unique_ptr<RobotModel>(const RobotsConfig&)>;
void register_robot(const std::string& name, RobotFactory make, bool scripted_only = false);
// Throws InputError for an unknown name.
std::unique_ptr<RobotModel> make_robot_model(const std::string& name, const RobotsConfig& cfg);

}  // namespace s2c::sim
