#include "hardware/go2/limits.h"

#include <stdexcept>
#include <string>

#include "backend/sim/world.h"

namespace s2c::go2 {

Go2Limits go2_model_limits(const sim::SimConfig& sim_cfg, const game::Rules& rules) {
  sim::SimConfig s = sim_cfg;
  s.player0 = "go2";
  auto world = sim::World::build(s, rules);
  const mjModel* m = world->model();
  const double soft = s.robots.go2.soft_limit;
  const auto& names = sim::go2_joint_names();
  Go2Limits L;
  for (int i = 0; i < kJoints; ++i) {
    const std::string joint = sim::World::prefix(0) + names[size_t(i)];
    int j = mj_name2id(m, mjOBJ_JOINT, joint.c_str());
    if (j < 0) throw std::runtime_error("go2 model has no joint '" + joint + "'");
    const double lo = m->jnt_range[2 * j], hi = m->jnt_range[2 * j + 1];
    const double mid = 0.5 * (lo + hi), half = 0.5 * (hi - lo) * soft;
    L.q_lo[size_t(i)] = mid - half;
    L.q_hi[size_t(i)] = mid + half;
    int a = -1;
    for (int k = 0; k < m->nu; ++k)
      if (m->actuator_trntype[k] == mjTRN_JOINT && m->actuator_trnid[2 * k] == j) a = k;
    if (a < 0) throw std::runtime_error("go2 model has no motor on '" + joint + "'");
    L.tau_max[size_t(i)] = m->actuator_ctrlrange[2 * a + 1];
  }
  return L;
}

}  // namespace s2c::go2
