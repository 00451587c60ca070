// go2walk: the go2 model driven by velocity commands through the walker
// (walker.h). Action = 3 normalized numbers, body-frame forward, lateral and
// yaw rate, scaled like the planar model's (max_forward ahead, max_backward
// behind, max_lateral, max_yaw_rate of robots.go2walk); the walker turns them
// into joint targets each control step, tracked by the go2's PD law
// (robots.go2: gains, default pose) at every substep.
//
// Observations are the planar model's (forward and lateral velocity, yaw
// rate), so policies and filters trained on the planar stand-in run on the
// walking go2 unchanged (the tournament's planar -> go2 transfer table).
#pragma once

#include "backend/sim/robot.h"
#include "backend/sim/robots/go2/go2.h"
#include "backend/sim/robots/go2walk/walker.h"
#include "backend/sim/robots/planar/planar.h"

namespace s2c::sim {

std::unique_ptr<RobotModel> make_go2walk_model(const Go2Params& body, const Go2WalkParams& walk);

// The command limits a normalized go2walk action is scaled by (as planar's).
PlanarParams go2walk_limits(const Go2WalkParams& walk);

class Go2Body;
// One physics substep of the walker under the go2's PD law: the walker's
// targets for the substep, with their velocity feed-forward (the change from
// the previous substep's targets over dt; zero on the first substep after a
// reset). `last` and `have_last` carry that state; they belong to the
// caller's snapshot.
void walker_pd_substep(Walker& walker, Go2Body& body, mjData* d, double dt, Go2Joints& last, bool& have_last);

}  // namespace s2c::sim
