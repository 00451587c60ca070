// Leg kinematics of the go2 model and a trot gait generator, as pure
// functions (no MuJoCo): what the walker (robots/go2walk) puts under its
// learned residual.
//
// Geometry (assets/robots/go2.xml): hip joints at (+-0.1934, +-0.0465, 0) in
// the trunk frame, abduction about x; the thigh joint 0.0955 m outward
// (+y left legs, -y right), thigh and calf 0.213 m, pitch joints about y; the
// foot sphere (radius 0.022) at the end of the calf. Angles are model joint
// angles: thigh q1 > 0 swings the knee backward, knee q2 < 0.
//
// Trot: diagonal pairs (FL, RR) and (FR, RL) half a cycle apart. Each leg's
// phase s in [0, 1): stance for s < duty, swing after. Over a stance the foot
// moves backward in the trunk frame at the leg's commanded velocity
// v_leg = (vx - wz * y0, vy + wz * x0) (so the body moves at (vx, vy) and
// turns at wz); a swing carries it to the mirror point ahead, lifted by
// swing_height * sin(pi * swing fraction), plus the Raibert correction
// raibert_gain * (v_measured - v_command) (a faster-than-commanded body steps
// further ahead to brake). Two feedback terms keep the open-loop pattern
// upright and on speed: the stance sweep runs at
// v_cmd + velocity_gain * (v_cmd - v_measured) + bias, and each foot's height moves by
// -attitude_gain * (g_x x_foot + g_y y_foot), g the gravity direction in the
// trunk frame (a nose-up trunk shortens the front legs and extends the rear).
#pragma once

#include <array>

namespace s2c::sim::gait {

inline constexpr double kHipX = 0.1934, kHipY = 0.0465, kThighOffset = 0.0955;
inline constexpr double kThigh = 0.213, kCalf = 0.213, kFootRadius = 0.022;

using Vec3 = std::array<double, 3>;
using Leg3 = std::array<double, 3>;        // hip, thigh, calf angles
using Joints = std::array<double, 12>;     // FL, FR, RL, RR legs

// Leg l (0 FL, 1 FR, 2 RL, 3 RR): +1 for left legs, -1 for right; +1 front.
inline double side(int l) { return (l == 0 || l == 2) ? 1.0 : -1.0; }
inline double front(int l) { return l < 2 ? 1.0 : -1.0; }
Vec3 hip_position(int l);

// Foot centre in the trunk frame from the leg's joint angles.
Vec3 foot_position(int l, const Leg3& q);
// Joint angles that put the foot centre at p (trunk frame). Unreachable
// targets are moved onto the nearest reachable point; the knee stays bent
// backward (q2 < 0).
Leg3 leg_ik(int l, const Vec3& p);

struct TrotParams {
  double period_s = 0.36;       // one gait cycle
  double duty = 0.5;            // stance fraction of a cycle
  double swing_height = 0.07;   // foot lift at mid-swing (m)
  double foot_height = -0.29;   // foot centre below the hip joints in stance (m)
  double lateral_out = 0.0;     // extra outward foot offset (m)
  double forward_shift = 0.0;   // nominal feet shifted forward of the hips (m)
  double raibert_gain = 0.05;   // s: step further by gain * (v - v_cmd)
  double max_reach = 0.16;      // largest foot excursion from its nominal point (m)
  double velocity_gain = 0.5;   // stance sweep per m/s of velocity shortfall
  double attitude_gain = 1.0;   // foot height per unit of tilt x lever arm
};

// What the feedback terms read: the trunk's body-frame velocity (vx, vy, wz)
// and the gravity direction in the trunk frame (0, 0, -1 when level).
struct GaitFeedback {
  Vec3 velocity{0, 0, 0};
  Vec3 gravity{0, 0, -1};
  Vec3 bias{0, 0, 0};  // added to the stance sweep (the walker's integral term)
};

// Nominal (mid-stance) foot point of leg l.
Vec3 nominal_foot(int l, const TrotParams& p);

// The phase of leg l when the gait clock reads `clock` (cycles, any real).
double leg_phase(int l, double clock);

// Foot targets (trunk frame) of all legs at gait clock `clock` for body
// command (vx, vy, wz) and the feedback.
std::array<Vec3, 4> foot_targets(const TrotParams& p, double clock, const Vec3& cmd,
                                 const GaitFeedback& fb);

// Joint targets of all legs (IK of foot_targets).
Joints joint_targets(const TrotParams& p, double clock, const Vec3& cmd, const GaitFeedback& fb);

}  // namespace s2c::sim::gait
