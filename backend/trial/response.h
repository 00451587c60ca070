// The robot's velocity response, identified from a round's log: a
// first-order-plus-dead-time model per axis,
//
//   y'(t) = (u(t - L) - y(t)) / tau,
//
// u the commanded velocity (ROBOT_CMD MODE_VELOCITY, held between commands),
// y the measured one (the robot tracker's poses differentiated and turned
// into the body frame). L (dead time) and tau (lag) are fitted by grid
// search for the least squared error over every running segment; each
// segment's model starts at the measured velocity. What the fit is for:
// setting the twin's sport-mode response and the planar model's
// randomization ranges (docs/HARDWARE.md, "Identifying the velocity response").
#pragma once

#include <cstdint>
#include <vector>

namespace s2c::trial {

struct TimedValue {
  double t = 0;  // s
  double v = 0;
};

// One running stretch: the commands (held until the next) and the measured
// samples over the same time, both sorted by time.
struct ResponseSegment {
  std::vector<TimedValue> cmd, meas;
};

struct FopdtGrid {
  double latency_max = 0.4, latency_step = 0.01;        // s
  double tau_min = 0.02, tau_max = 1.0, tau_step = 0.01;  // s
  double dt = 0.005;                                     // simulation step (s)
};

struct FopdtFit {
  bool ok = false;         // false: no samples to fit
  double latency_s = 0, tau_s = 0;
  double rms = 0;          // RMS of measured minus model (units of v)
  double rms_hold = 0;     // RMS of measured minus the command itself (no lag, no delay): the baseline
  int64_t samples = 0;
  double cmd_range = 0;    // largest minus smallest command (a fit of a constant command says nothing)
};

// The model's output at the measured samples of one segment.
std::vector<double> simulate_fopdt(const ResponseSegment& s, double latency_s, double tau_s, double dt);
FopdtFit fit_fopdt(const std::vector<ResponseSegment>& segments, const FopdtGrid& g = {});

struct PlanarPose {
  double t = 0, x = 0, y = 0, yaw = 0;  // s, m, m, rad
};
struct BodyVelocity {
  double t = 0, forward = 0, lateral = 0, yaw_rate = 0;  // s, m/s, m/s, rad/s
};
// Central differences between the samples half_window_s before and after
// each sample (a symmetric window: no lag; it averages the tracker's noise
// over 2 half_window_s), the world velocity turned into the body frame by the
// heading. Samples without a full window on both sides are left out.
std::vector<BodyVelocity> body_velocities(const std::vector<PlanarPose>& poses, double half_window_s = 0.05);

}  // namespace s2c::trial
