#include "hardware/go2/sim_body.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "backend/sim/robots/go2/go2.h"
#include "hardware/go2/dds_robot_port.h"

namespace s2c::go2 {
namespace {

int need(const mjModel* m, int type, const std::string& name) {
  int id = mj_name2id(m, type, name.c_str());
  if (id < 0) throw std::runtime_error("go2 model has no '" + name + "'");
  return id;
}

}  // namespace

void Go2SimBody::bind(const mjModel* m, const std::string& P) {
  const auto& names = sim::go2_joint_names();
  for (int i = 0; i < kJoints; ++i) {
    const std::string& joint = names[size_t(i)];
    int j = need(m, mjOBJ_JOINT, P + joint);
    qadr_[size_t(i)] = m->jnt_qposadr[j];
    dadr_[size_t(i)] = m->jnt_dofadr[j];
    act_[size_t(i)] = need(m, mjOBJ_ACTUATOR, P + joint.substr(0, joint.size() - 6));  // "_joint"
    tau_limit_[size_t(i)] = m->actuator_ctrlrange[2 * act_[size_t(i)] + 1];
  }
  int root = need(m, mjOBJ_JOINT, P + "root");
  qroot_ = m->jnt_qposadr[root];
  vroot_ = m->jnt_dofadr[root];
  const char* legs[4] = {"FL", "FR", "RL", "RR"};
  for (int l = 0; l < 4; ++l) foot_[size_t(l)] = need(m, mjOBJ_GEOM, P + legs[l] + "_foot");
  floor_ = mj_name2id(m, mjOBJ_GEOM, "floor");
}

void Go2SimBody::read_joints(const mjData* d, Joints& q, Joints& dq) const {
  for (int i = 0; i < kJoints; ++i) {
    q[size_t(i)] = float(d->qpos[qadr_[size_t(i)]]);
    dq[size_t(i)] = float(d->qvel[dadr_[size_t(i)]]);
  }
}

Joints Go2SimBody::apply(const JointCommand& cmd, const mjModel* m, mjData* d) const {
  Joints q{}, dq{};
  read_joints(d, q, dq);
  const Joints tau = motor_torque(cmd, q, dq, tau_limit_);
  for (int u = 0; u < m->nu; ++u) d->ctrl[u] = 0;
  for (int i = 0; i < kJoints; ++i) d->ctrl[act_[size_t(i)]] = tau[size_t(i)];
  return tau;
}

void Go2SimBody::measure(const mjModel* m, const mjData* d, const Joints& tau,
                         RobotSample& s) const {
  const double* q = d->qpos + qroot_;
  const double* v = d->qvel + vroot_;
  for (int k = 0; k < 4; ++k) s.quaternion[size_t(k)] = float(q[3 + k]);
  for (int k = 0; k < 3; ++k) s.gyroscope[size_t(k)] = float(v[3 + k]);  // body frame
  double R[9];
  mju_quat2Mat(R, q + 3);
  const double* a = d->qacc + vroot_;
  const double f[3] = {a[0] - m->opt.gravity[0], a[1] - m->opt.gravity[1], a[2] - m->opt.gravity[2]};
  for (int r = 0; r < 3; ++r)
    s.accelerometer[size_t(r)] = float(R[0 + r] * f[0] + R[3 + r] * f[1] + R[6 + r] * f[2]);
  s.rpy[0] = float(std::atan2(R[7], R[8]));
  s.rpy[1] = float(std::asin(std::clamp(-R[6], -1.0, 1.0)));
  s.rpy[2] = float(std::atan2(R[3], R[0]));
  read_joints(d, s.q, s.dq);
  s.tau_est = tau;
  std::array<double, 4> force{};
  for (int c = 0; c < d->ncon; ++c) {
    const mjContact& con = d->contact[c];
    for (int l = 0; l < 4; ++l)
      if ((con.geom1 == foot_[size_t(l)] && con.geom2 == floor_) ||
          (con.geom2 == foot_[size_t(l)] && con.geom1 == floor_)) {
        mjtNum cf[6];
        mj_contactForce(m, d, c, cf);
        force[size_t(l)] += std::fabs(cf[0]);
      }
  }
  for (int l = 0; l < 4; ++l)
    s.foot_force[size_t(l)] = int16_t(std::clamp(std::lround(force[size_t(l)]), 0L, 32767L));
}

}  // namespace s2c::go2
