#include "backend/sim/robots/planar_body.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace s2c::sim {

static int need(const mjModel* m, int type, const std::string& name) {
  int id = mj_name2id(m, type, name.c_str());
  if (id < 0) throw std::runtime_error("model has no '" + name + "' (robot template mismatch)");
  return id;
}

void PlanarBody::bind(const mjModel* m, const std::string& p) {
  body = need(m, mjOBJ_BODY, p + "trunk");
  int jx = need(m, mjOBJ_JOINT, p + "x"), jy = need(m, mjOBJ_JOINT, p + "y"),
      jw = need(m, mjOBJ_JOINT, p + "yaw");
  qx = m->jnt_qposadr[jx];
  qy = m->jnt_qposadr[jy];
  qyaw = m->jnt_qposadr[jw];
  vx = m->jnt_dofadr[jx];
  vy = m->jnt_dofadr[jy];
  vyaw = m->jnt_dofadr[jw];
  ax = need(m, mjOBJ_ACTUATOR, p + "fx");
  ay = need(m, mjOBJ_ACTUATOR, p + "fy");
  atz = need(m, mjOBJ_ACTUATOR, p + "tz");
  geoms.clear();
  for (int g = 0; g < m->ngeom; ++g)
    if (m->geom_bodyid[g] == body) geoms.push_back(g);
  height = m->body_pos[3 * body + 2];
}

void PlanarBody::place(const mjModel*, mjData* d, const game::Pose2& pose) const {
  d->qpos[qx] = pose.x;
  d->qpos[qy] = pose.y;
  d->qpos[qyaw] = pose.yaw;
  d->qvel[vx] = d->qvel[vy] = d->qvel[vyaw] = 0;
}

void PlanarBody::measure(const mjModel*, const mjData* d, const game::Hull& hull,
                         Measurement& out) const {
  auto& p = out.planar;
  p.pos = {d->qpos[qx], d->qpos[qy]};
  p.yaw = d->qpos[qyaw];
  p.vel = {d->qvel[vx], d->qvel[vy]};
  p.yaw_rate = d->qvel[vyaw];
  p.cos_tilt = 1.0;
  p.height = height;
  p.can_fall = false;
  p.hull = hull;
  out.quat[0] = std::cos(0.5 * p.yaw);
  out.quat[1] = out.quat[2] = 0;
  out.quat[3] = std::sin(0.5 * p.yaw);
  game::Vec2 vb = game::to_body(p.vel, p.yaw);
  out.lin_vel_body[0] = vb.x;
  out.lin_vel_body[1] = vb.y;
  out.lin_vel_body[2] = 0;
  out.ang_vel_body[0] = out.ang_vel_body[1] = 0;
  out.ang_vel_body[2] = p.yaw_rate;
  out.q.clear();
  out.dq.clear();
  for (double& c : out.foot_contact) c = 0;
}

void PlanarBody::track(const mjModel* m, mjData* d, game::Vec2 v_ref, double w_ref,
                       double max_accel, double max_yaw_accel, double tau) const {
  game::Vec2 v{d->qvel[vx], d->qvel[vy]};
  game::Vec2 a = (v_ref - v) * (1.0 / tau);
  double an = a.norm();
  if (an > max_accel) a = a * (max_accel / an);
  double alpha = std::clamp((w_ref - d->qvel[vyaw]) / tau, -max_yaw_accel, max_yaw_accel);
  double mass = m->body_mass[body];
  double izz = m->body_inertia[3 * body + 2];
  d->ctrl[ax] = mass * a.x;
  d->ctrl[ay] = mass * a.y;
  d->ctrl[atz] = izz * alpha;
}

void PlanarBody::apply_randomization(mjModel* mw, const mjModel* base,
                                     const RobotRandomization& r) const {
  if (!mw) return;
  for (int g : geoms) mw->geom_friction[3 * g] = base->geom_friction[3 * g] * r.friction_scale;
  mw->body_mass[body] = base->body_mass[body] * r.mass_scale;
  for (int k = 0; k < 3; ++k)
    mw->body_inertia[3 * body + k] = base->body_inertia[3 * body + k] * r.mass_scale;
}

}  // namespace s2c::sim
