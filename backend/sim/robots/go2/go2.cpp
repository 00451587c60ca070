#include "backend/sim/robots/go2/go2.h"

#include "backend/sim/robots/go2/action_law.h"
#include "backend/sim/robots/go2/go2_body.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "backend/base/error.h"

namespace s2c::sim {
namespace {

constexpr int kJ = 12;
const std::array<const char*, 4> kLegs = {"FL", "FR", "RL", "RR"};

int need(const mjModel* m, int type, const std::string& name) {
  int id = mj_name2id(m, type, name.c_str());
  if (id < 0) throw std::runtime_error("go2 model has no '" + name + "'");
  return id;
}

// Rotation matrix (row-major) of quaternion w, x, y, z.
void quat_to_mat(const double* q, double* R) { mju_quat2Mat(R, q); }


class Go2Robot final : public Robot {
 public:
  Go2Robot(const mjModel* m, const std::string& prefix, const Go2Params& p, game::Hull hull)
      : body_(m, prefix, p, hull), law_(go2_action_law(p, m, prefix)) {}

  void reset(mjModel* mw, const mjModel* base, mjData* d, const game::Pose2& pose,
             const RobotRandomization& rnd) override {
    body_.reset(mw, base, d, pose, rnd);
  }
  void set_action(const double* a) override {
    body_.prev_target = body_.target;
    law_.step(body_.target, a);
  }
  void before_substep(const mjModel*, mjData* d, int substep) override { body_.pd(d, substep); }
  void measure(const mjModel* m, const mjData* d, Measurement& out) const override {
    body_.measure(m, d, out);
  }
  void push(double fx, double fy, int substeps) override { body_.push.start(fx, fy, substeps); }
  void save_state(BlobWriter& w) const override { body_.save(w); }
  void load_state(BlobReader& r) override { body_.load(r); }

 private:
  Go2Body body_;
  Go2ActionLaw law_;
};

class Go2Model final : public RobotModel {
 public:
  explicit Go2Model(const Go2Params& p) : p_(p), default_(go2_default_pose(p)) {}
  std::string name() const override { return "go2"; }
  std::string mjcf_asset() const override { return "robots/go2.xml"; }
  game::Hull hull() const override { return {0.29, 0.193, 0.05, 0.0}; }
  int action_dim() const override { return kJ; }
  int joint_dim() const override { return kJ; }
  // [body angular velocity (3), projected gravity (3), joint positions minus
  //  default (12), joint velocities (12)]
  int policy_proprio_dim() const override { return 30; }
  // [body linear velocity (3), body angular velocity (3), roll, pitch, joint
  //  positions (12), joint velocities (12), foot contacts FL FR RL RR (4)]
  int filter_proprio_dim() const override { return 36; }
  void policy_proprio(const Measurement& m, double* out) const override {
    double R[9];
    quat_to_mat(m.quat, R);
    for (int k = 0; k < 3; ++k) out[k] = m.ang_vel_body[k];
    for (int k = 0; k < 3; ++k) out[3 + k] = -R[6 + k];  // R^T (0, 0, -1)
    for (int i = 0; i < kJ; ++i) {
      out[6 + i] = i < int(m.q.size()) ? m.q[i] - default_[i] : 0.0;
      out[18 + i] = i < int(m.dq.size()) ? m.dq[i] : 0.0;
    }
  }
  void filter_proprio(const Measurement& m, double* out) const override {
    double R[9];
    quat_to_mat(m.quat, R);
    for (int k = 0; k < 3; ++k) {
      out[k] = m.lin_vel_body[k];
      out[3 + k] = m.ang_vel_body[k];
    }
    out[6] = std::atan2(R[7], R[8]);                         // roll
    out[7] = std::asin(std::clamp(-R[6], -1.0, 1.0));        // pitch
    for (int i = 0; i < kJ; ++i) {
      out[8 + i] = i < int(m.q.size()) ? m.q[i] : default_[i];
      out[20 + i] = i < int(m.dq.size()) ? m.dq[i] : 0.0;
    }
    for (int l = 0; l < 4; ++l) out[32 + l] = m.foot_contact[l];
  }
  bool velocity_action(const Measurement&, game::Vec2, double, double*) const override {
    return false;
  }
  std::unique_ptr<Robot> bind(const mjModel* m, const std::string& prefix) const override {
    return std::make_unique<Go2Robot>(m, prefix, p_, hull());
  }
  Actuation actuation() const override { return Actuation::joints; }
  bool runs_on_hardware() const override { return true; }  // hardware/go2: the low-level driver
  bool joint_action_law(const mjModel* m, const std::string& prefix, Go2ActionLaw& out) const override {
    out = go2_action_law(p_, m, prefix);
    return true;
  }
  bool standing_joint_angle(const std::string& joint, double& angle) const override {
    return go2_standing_joint_angle(default_, joint, angle);
  }

 private:
  Go2Params p_;
  std::array<double, kJ> default_;
};

}  // namespace

const std::array<const char*, 12>& go2_joint_names() {
  static const std::array<const char*, 12> names = {
      "FL_hip_joint", "FL_thigh_joint", "FL_calf_joint", "FR_hip_joint", "FR_thigh_joint",
      "FR_calf_joint", "RL_hip_joint", "RL_thigh_joint", "RL_calf_joint", "RR_hip_joint",
      "RR_thigh_joint", "RR_calf_joint"};
  return names;
}

Go2Body::Go2Body(const mjModel* m, const std::string& prefix, const Go2Params& p, game::Hull hull)
    : p_(p), hull_(hull), default_(go2_default_pose(p)) {
  if (p.kp.size() != 3 || p.kd.size() != 3)
    throw InputError("robots.go2.kp/kd: expected 3 values [hip, thigh, calf]");
  trunk_ = need(m, mjOBJ_BODY, prefix + "trunk");
  int root = need(m, mjOBJ_JOINT, prefix + "root");
  qroot_ = m->jnt_qposadr[root];
  vroot_ = m->jnt_dofadr[root];
  for (int l = 0; l < 4; ++l) {
    const char* part[3] = {"hip", "thigh", "calf"};
    for (int k = 0; k < 3; ++k) {
      int j = need(m, mjOBJ_JOINT, prefix + kLegs[size_t(l)] + "_" + part[k] + "_joint");
      int i = 3 * l + k;
      qadr_[size_t(i)] = m->jnt_qposadr[j];
      dadr_[size_t(i)] = m->jnt_dofadr[j];
      act_[size_t(i)] = need(m, mjOBJ_ACTUATOR, prefix + kLegs[size_t(l)] + "_" + part[k]);
      tau_max_[size_t(i)] = m->actuator_ctrlrange[2 * act_[size_t(i)] + 1];
    }
    foot_[size_t(l)] = need(m, mjOBJ_GEOM, prefix + kLegs[size_t(l)] + "_foot");
  }
  floor_ = mj_name2id(m, mjOBJ_GEOM, "floor");
  for (int g = 0; g < m->ngeom; ++g) {
    int b = m->geom_bodyid[g];
    while (b > 0 && b != trunk_) b = m->body_parentid[b];
    if (b == trunk_) geoms_.push_back(g);
  }
}

void Go2Body::reset(mjModel* mw, const mjModel* base, mjData* d, const game::Pose2& pose,
                    const RobotRandomization& rnd) {
  if (mw) {
    for (int g : geoms_) mw->geom_friction[3 * g] = base->geom_friction[3 * g] * rnd.friction_scale;
    mw->body_mass[trunk_] = base->body_mass[trunk_] * rnd.mass_scale;
    for (int k = 0; k < 3; ++k)
      mw->body_inertia[3 * trunk_ + k] = base->body_inertia[3 * trunk_ + k] * rnd.mass_scale;
  }
  kp_scale_ = rnd.kp_scale;
  kd_scale_ = rnd.kd_scale;
  latency_ = rnd.latency_substeps;
  double* q = d->qpos + qroot_;
  q[0] = pose.x;
  q[1] = pose.y;
  q[2] = p_.stand_height + 0.035;
  q[3] = std::cos(0.5 * pose.yaw);
  q[4] = q[5] = 0;
  q[6] = std::sin(0.5 * pose.yaw);
  for (int k = 0; k < 6; ++k) d->qvel[vroot_ + k] = 0;
  for (int i = 0; i < kJ; ++i) {
    d->qpos[qadr_[size_t(i)]] = default_[size_t(i)];
    d->qvel[dadr_[size_t(i)]] = 0;
  }
  target = prev_target = default_;
  push = {};
}

void Go2Body::pd_to(mjData* d, const Go2Joints& t, const Go2Joints* t_dot) {
  for (int i = 0; i < kJ; ++i) {
    int k = i % 3;
    const double v_ref = t_dot ? (*t_dot)[size_t(i)] : 0.0;
    double tau = kp_scale_ * p_.kp[size_t(k)] * (t[size_t(i)] - d->qpos[qadr_[size_t(i)]]) +
                 kd_scale_ * p_.kd[size_t(k)] * (v_ref - d->qvel[dadr_[size_t(i)]]);
    d->ctrl[act_[size_t(i)]] = std::clamp(tau, -tau_max_[size_t(i)], tau_max_[size_t(i)]);
  }
  push.apply(d, trunk_);
}

void Go2Body::measure(const mjModel*, const mjData* d, Measurement& out) const {
  const double* q = d->qpos + qroot_;
  const double* v = d->qvel + vroot_;
  double R[9];
  mju_quat2Mat(R, q + 3);
  for (int k = 0; k < 4; ++k) out.quat[k] = q[3 + k];
  // Free joint: linear velocity in the world frame, angular in the body frame.
  for (int r = 0; r < 3; ++r) {
    out.lin_vel_body[r] = R[0 + r] * v[0] + R[3 + r] * v[1] + R[6 + r] * v[2];
    out.ang_vel_body[r] = v[3 + r];
  }
  auto& p = out.planar;
  p.pos = {q[0], q[1]};
  p.yaw = std::atan2(R[3], R[0]);
  p.vel = {v[0], v[1]};
  p.yaw_rate = R[6] * v[3] + R[7] * v[4] + R[8] * v[5];
  p.cos_tilt = R[8];
  p.height = q[2];
  p.hull = hull_;
  out.q.resize(kJ);
  out.dq.resize(kJ);
  for (int i = 0; i < kJ; ++i) {
    out.q[size_t(i)] = d->qpos[qadr_[size_t(i)]];
    out.dq[size_t(i)] = d->qvel[dadr_[size_t(i)]];
  }
  for (int l = 0; l < 4; ++l) out.foot_contact[l] = 0;
  for (int c = 0; c < d->ncon; ++c) {
    const mjContact& con = d->contact[c];
    for (int l = 0; l < 4; ++l)
      if ((con.geom1 == foot_[size_t(l)] && con.geom2 == floor_) ||
          (con.geom2 == foot_[size_t(l)] && con.geom1 == floor_))
        out.foot_contact[l] = 1;
  }
}

void Go2Body::save(BlobWriter& w) const {
  w.put(target);
  w.put(prev_target);
  w.put(kp_scale_);
  w.put(kd_scale_);
  w.put<int32_t>(latency_);
  push.save(w);
}

void Go2Body::load(BlobReader& r) {
  target = r.get<Go2Joints>();
  prev_target = r.get<Go2Joints>();
  kp_scale_ = r.get<double>();
  kd_scale_ = r.get<double>();
  latency_ = r.get<int32_t>();
  push.load(r);
}

std::unique_ptr<RobotModel> make_go2_model(const Go2Params& p) {
  return std::make_unique<Go2Model>(p);
}

Go2Joints go2_default_pose(const Go2Params& p) {
  Go2Joints q{};
  for (int l = 0; l < 4; ++l) {
    bool left = l == 0 || l == 2, front = l < 2;
    q[3 * l + 0] = left ? p.hip_default : -p.hip_default;
    q[3 * l + 1] = front ? p.front_thigh_default : p.rear_thigh_default;
    q[3 * l + 2] = p.calf_default;
  }
  return q;
}

bool go2_standing_joint_angle(const Go2Joints& pose, const std::string& joint, double& angle) {
  const auto& names = go2_joint_names();
  for (size_t i = 0; i < names.size(); ++i)
    if (joint == names[i]) {
      angle = pose[i];
      return true;
    }
  return false;
}

void Go2ActionLaw::step(Go2Joints& target, const double* a) const {
  for (int i = 0; i < kGo2Joints; ++i) {
    double u = std::isfinite(a[i]) ? std::clamp(a[i], -1.0, 1.0) : 0.0;
    double step = std::clamp(increment_scale * u, -max_step, max_step);
    double cand = std::clamp(target[i] + step, soft_lo[i], soft_hi[i]);
    target[i] += smoothing * (cand - target[i]);
  }
}

Go2ActionLaw go2_action_law(const Go2Params& p, const mjModel* m, const std::string& prefix) {
  Go2ActionLaw law;
  law.increment_scale = p.increment_scale;
  law.max_step = p.max_step;
  law.smoothing = p.smoothing;
  law.default_pose = go2_default_pose(p);
  const auto& names = go2_joint_names();
  for (int i = 0; i < kGo2Joints; ++i) {
    int j = need(m, mjOBJ_JOINT, prefix + names[size_t(i)]);
    double lo = m->jnt_range[2 * j], hi = m->jnt_range[2 * j + 1];
    double mid = 0.5 * (lo + hi), half = 0.5 * (hi - lo) * p.soft_limit;
    law.soft_lo[size_t(i)] = mid - half;
    law.soft_hi[size_t(i)] = mid + half;
  }
  return law;
}

}  // namespace s2c::sim
