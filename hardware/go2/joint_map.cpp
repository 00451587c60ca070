#include "hardware/go2/joint_map.h"

#include <stdexcept>

#include "backend/sim/robots/go2/go2.h"

namespace s2c::go2 {

const std::array<const char*, kJoints>& sdk_joint_names() {
  static const std::array<const char*, kJoints> names = {
      "FR_hip_joint", "FR_thigh_joint", "FR_calf_joint", "FL_hip_joint", "FL_thigh_joint",
      "FL_calf_joint", "RR_hip_joint", "RR_thigh_joint", "RR_calf_joint", "RL_hip_joint",
      "RL_thigh_joint", "RL_calf_joint"};
  return names;
}

JointMap::JointMap(const std::array<const char*, kJoints>& model_names,
                   const std::array<const char*, kJoints>& sdk_names) {
  model_of_sdk_.fill(-1);
  for (int i = 0; i < kJoints; ++i) {
    const std::string name = model_names[size_t(i)];
    int found = -1;
    for (int j = 0; j < kJoints; ++j)
      if (name == sdk_names[size_t(j)]) {
        if (found >= 0) throw std::invalid_argument("Go2 joint map: SDK names '" + name + "' twice");
        found = j;
      }
    if (found < 0) throw std::invalid_argument("Go2 joint map: model joint '" + name +
                                               "' has no SDK motor of that name");
    if (model_of_sdk_[size_t(found)] >= 0)
      throw std::invalid_argument("Go2 joint map: model names '" + name + "' twice");
    sdk_of_model_[size_t(i)] = found;
    model_of_sdk_[size_t(found)] = i;
    names_[size_t(i)] = name;
  }
}

const JointMap& JointMap::standard() {
  static const JointMap map(sim::go2_joint_names(), sdk_joint_names());
  return map;
}

}  // namespace s2c::go2
