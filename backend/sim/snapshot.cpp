#include "backend/sim/snapshot.h"

namespace s2c::sim {

void put_mj_state(BlobWriter& w, const mjModel* m, const mjData* d) {
  w.put(d->time);
  w.put_array(d->qpos, size_t(m->nq));
  w.put_array(d->qvel, size_t(m->nv));
  w.put_array(d->act, size_t(m->na));
  w.put_array(d->qacc_warmstart, size_t(m->nv));
  w.put_array(d->ctrl, size_t(m->nu));
  w.put_array(d->xfrc_applied, size_t(6 * m->nbody));
}

void get_mj_state(BlobReader& r, const mjModel* m, mjData* d) {
  d->time = r.get<double>();
  r.get_array(d->qpos, size_t(m->nq));
  r.get_array(d->qvel, size_t(m->nv));
  r.get_array(d->act, size_t(m->na));
  r.get_array(d->qacc_warmstart, size_t(m->nv));
  r.get_array(d->ctrl, size_t(m->nu));
  r.get_array(d->xfrc_applied, size_t(6 * m->nbody));
}

void put_draws(BlobWriter& w, const RobotRandomization& d) {
  w.put(d.friction_scale);
  w.put(d.mass_scale);
  w.put(d.kp_scale);
  w.put(d.kd_scale);
  w.put<int32_t>(d.latency_substeps);
}

RobotRandomization get_draws(BlobReader& r) {
  RobotRandomization d;
  d.friction_scale = r.get<double>();
  d.mass_scale = r.get<double>();
  d.kp_scale = r.get<double>();
  d.kd_scale = r.get<double>();
  d.latency_substeps = r.get<int32_t>();
  return d;
}

void put_measurement(BlobWriter& w, const Measurement& m) {
  w.put(m.planar);
  w.put_array(m.quat, 4);
  w.put_array(m.lin_vel_body, 3);
  w.put_array(m.ang_vel_body, 3);
  w.put_vector(m.q);
  w.put_vector(m.dq);
  w.put_array(m.foot_contact, 4);
}

void get_measurement(BlobReader& r, Measurement& m) {
  m.planar = r.get<game::PlayerState>();
  r.get_array(m.quat, 4);
  r.get_array(m.lin_vel_body, 3);
  r.get_array(m.ang_vel_body, 3);
  r.get_vector(m.q);
  r.get_vector(m.dq);
  r.get_array(m.foot_contact, 4);
}

}  // namespace s2c::sim
