#include "backend/sim/robots/go2/gait.h"

#include <algorithm>
#include <cmath>

namespace s2c::sim::gait {

Vec3 hip_position(int l) { return {front(l) * kHipX, side(l) * kHipY, 0.0}; }

Vec3 foot_position(int l, const Leg3& q) {
  // In the hip frame before abduction: thigh joint at (0, s * offset, 0), the
  // two links in the x-z plane.
  const double xs = -kThigh * std::sin(q[1]) - kCalf * std::sin(q[1] + q[2]);
  const double zs = -kThigh * std::cos(q[1]) - kCalf * std::cos(q[1] + q[2]);
  const double ys = side(l) * kThighOffset;
  const double c = std::cos(q[0]), s = std::sin(q[0]);
  const Vec3 h = hip_position(l);
  return {h[0] + xs, h[1] + c * ys - s * zs, h[2] + s * ys + c * zs};
}

Leg3 leg_ik(int l, const Vec3& p) {
  const Vec3 h = hip_position(l);
  const double px = p[0] - h[0], py = p[1] - h[1], pz = p[2] - h[2];
  const double off = side(l) * kThighOffset;
  // Abduction: the leg plane's length h_leg below the thigh joint.
  const double d2 = py * py + pz * pz;
  const double hl = std::sqrt(std::max(d2 - off * off, 1e-6));
  const double q0 = std::atan2(pz, py) - std::atan2(-hl, off);
  // Sagittal two-link IK on (px, -hl).
  const double rmin = std::abs(kThigh - kCalf) + 0.02, rmax = kThigh + kCalf - 1e-3;
  double x = px, z = -hl;
  double r = std::hypot(x, z);
  if (r > rmax || r < rmin) {
    const double rr = std::clamp(r, rmin, rmax);
    x *= rr / std::max(r, 1e-9);
    z *= rr / std::max(r, 1e-9);
    r = rr;
  }
  const double c2 = std::clamp((r * r - kThigh * kThigh - kCalf * kCalf) / (2 * kThigh * kCalf), -1.0, 1.0);
  const double q2 = -std::acos(c2);
  const double q1 = std::atan2(-x, -z) + std::atan2(-kCalf * std::sin(q2), kThigh + kCalf * std::cos(q2));
  auto wrap = [](double a) { return std::remainder(a, 2 * M_PI); };
  return {wrap(q0), q1, q2};
}

Vec3 nominal_foot(int l, const TrotParams& p) {
  const Vec3 h = hip_position(l);
  return {h[0] + p.forward_shift, h[1] + side(l) * (kThighOffset + p.lateral_out), p.foot_height};
}

double leg_phase(int l, double clock) {
  // FL and RR together, FR and RL half a cycle later.
  const double offset = (l == 0 || l == 3) ? 0.0 : 0.5;
  double s = clock + offset;
  return s - std::floor(s);
}

std::array<Vec3, 4> foot_targets(const TrotParams& p, double clock, const Vec3& cmd,
                                 const GaitFeedback& fb) {
  std::array<Vec3, 4> out{};
  const double t_stance = p.duty * p.period_s;
  const Vec3& vm = fb.velocity;
  // The sweep's velocity: the command plus a share of the shortfall (bounded).
  Vec3 v{};
  for (int k = 0; k < 3; ++k)
    v[size_t(k)] = cmd[size_t(k)] + fb.bias[size_t(k)] +
                   std::clamp(p.velocity_gain * (cmd[size_t(k)] - vm[size_t(k)]), -0.5, 0.5);
  for (int l = 0; l < 4; ++l) {
    const Vec3 n = nominal_foot(l, p);
    // The leg's ground velocity relative to the trunk.
    const double vx = v[0] - v[2] * n[1], vy = v[1] + v[2] * n[0];
    double hx = 0.5 * vx * t_stance, hy = 0.5 * vy * t_stance;  // half stride
    const double reach = std::hypot(hx, hy);
    if (reach > p.max_reach) {
      hx *= p.max_reach / reach;
      hy *= p.max_reach / reach;
    }
    const double s = leg_phase(l, clock);
    Vec3 f = n;
    f[2] -= std::clamp(p.attitude_gain * (fb.gravity[0] * n[0] + fb.gravity[1] * n[1]), -0.05, 0.05);
    if (s < p.duty) {
      const double u = s / p.duty;  // 0 at touchdown, 1 at lift-off
      f[0] += hx * (1 - 2 * u);
      f[1] += hy * (1 - 2 * u);
    } else {
      const double u = (s - p.duty) / (1 - p.duty);  // 0 at lift-off, 1 at touchdown
      const double ex = std::clamp(p.raibert_gain * (vm[0] - cmd[0]), -0.08, 0.08);
      const double ey = std::clamp(p.raibert_gain * (vm[1] - cmd[1]), -0.08, 0.08);
      const double w = 0.5 - 0.5 * std::cos(M_PI * u);  // smooth 0 -> 1
      f[0] += -hx + w * (2 * hx + ex);
      f[1] += -hy + w * (2 * hy + ey);
      f[2] += p.swing_height * std::sin(M_PI * u);
    }
    out[size_t(l)] = f;
  }
  return out;
}

Joints joint_targets(const TrotParams& p, double clock, const Vec3& cmd, const GaitFeedback& fb) {
  const auto feet = foot_targets(p, clock, cmd, fb);
  Joints q{};
  for (int l = 0; l < 4; ++l) {
    const Leg3 a = leg_ik(l, feet[size_t(l)]);
    for (int k = 0; k < 3; ++k) q[size_t(3 * l + k)] = a[size_t(k)];
  }
  return q;
}

}  // namespace s2c::sim::gait
