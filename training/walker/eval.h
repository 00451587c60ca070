// The walker's tracking check (`s2c walker eval`, tests/training/test_walker_train.cpp):
// the 60 s command schedule of tests/sim/test_go2walk.cpp (stand, 0.5 and
// 0.8 m/s forward, diagonal, sideways, turning at +-1 rad/s, backward) played
// through the deployed go2walk robot (sim::Env; the residual loaded from
// robots.go2walk.policy as any session would), under the go2's domain
// randomization and a 60 N push every 4 s in a random direction.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "backend/sim/config.h"

namespace s2c::walker {

struct Segment {
  double vx = 0, vy = 0, wz = 0, seconds = 0;
};
const std::vector<Segment>& schedule_60s();

struct SegmentResult {
  Segment command;
  double error = 0, yaw_error = 0;  // mean |v_xy - c_xy| (m/s), mean |wz - c_wz| (rad/s)
  double turn_error = 0;            // |segment mean turn rate - command| (rad/s)
};

struct ScheduleResult {
  double mean_error = 0, mean_yaw_error = 0;  // over every step 1 s or more after a change
  bool fell = false;
  double seconds = 0;                         // simulated time reached
  std::vector<SegmentResult> segments;        // the segments reached
};

// `policy`: a walker checkpoint (absolute, or relative to assets/); "": the gait alone.
ScheduleResult run_schedule(const sim::SimConfig& sim, const std::string& policy,
                            const std::vector<Segment>& plan, uint64_t seed, bool randomize,
                            bool pushes);

// From the standing reset straight into 0.5 m/s forward: the forward speed
// and the distance walked after 2 s.
struct StartResult {
  double speed = 0, distance = 0;
  bool fell = false;
};
StartResult standing_start(const sim::SimConfig& sim, const std::string& policy, uint64_t seed);

}  // namespace s2c::walker
