// Joint order between the Go2 SDK and the s2c model, matched by NAME.
//
// The SDK (rt/lowcmd, rt/lowstate) numbers motors FR, FL, RR, RL legs, each
// hip, thigh, calf; the model (backend/sim/robots/go2, robot_state_t,
// robot_cmd_t) orders legs FL, FR, RL, RR. Nothing here assumes either order:
// the map is built by looking every model joint name up in the SDK's list.
//
//   const go2::JointMap& map = go2::JointMap::standard();
//   int slot = map.sdk_of_model(0);   // FL_hip_joint -> SDK slot 3
#pragma once

#include <array>
#include <string>

#include "hardware/go2/unitree_types.h"

namespace s2c::go2 {

// The SDK's motor names, slot 0..11.
const std::array<const char*, kJoints>& sdk_joint_names();

class JointMap {
 public:
  // Throws std::invalid_argument naming a model joint that has no SDK slot
  // (or a name given twice).
  JointMap(const std::array<const char*, kJoints>& model_names,
           const std::array<const char*, kJoints>& sdk_names);
  // Model order from backend/sim (go2_joint_names) against sdk_joint_names().
  static const JointMap& standard();

  int sdk_of_model(int model_index) const { return sdk_of_model_[size_t(model_index)]; }
  int model_of_sdk(int sdk_slot) const { return model_of_sdk_[size_t(sdk_slot)]; }
  // Legs (0..3) follow the joints: the leg of a joint is index / 3.
  int sdk_leg_of_model_leg(int leg) const { return sdk_of_model_[size_t(3 * leg)] / 3; }
  const std::string& model_name(int model_index) const { return names_[size_t(model_index)]; }

 private:
  std::array<int, kJoints> sdk_of_model_{}, model_of_sdk_{};
  std::array<std::string, kJoints> names_;
};

}  // namespace s2c::go2
