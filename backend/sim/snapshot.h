// Pieces of exact-state snapshots shared by the environments (sim::Env,
// the walker's training environment): MuJoCo's integration state, a robot's
// randomization draws and its measurement, written field by field (no struct
// padding in the bytes: equal states, equal blobs).
#pragma once

#include <mujoco/mujoco.h>

#include "backend/base/blob.h"
#include "backend/sim/robot.h"

namespace s2c::sim {

// time, qpos, qvel, act, qacc_warmstart, ctrl, xfrc_applied.
void put_mj_state(BlobWriter& w, const mjModel* m, const mjData* d);
void get_mj_state(BlobReader& r, const mjModel* m, mjData* d);
void put_draws(BlobWriter& w, const RobotRandomization& d);
RobotRandomization get_draws(BlobReader& r);
void put_measurement(BlobWriter& w, const Measurement& m);
void get_measurement(BlobReader& r, Measurement& m);

}  // namespace s2c::sim
