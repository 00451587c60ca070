#include "backend/trial/response.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace s2c::trial {

namespace {

// The command in force at time t (the first one before the first command).
double held(const std::vector<TimedValue>& cmd, double t, size_t& k) {
  while (k + 1 < cmd.size() && cmd[k + 1].t <= t) ++k;
  return cmd[k].v;
}

double wrap(double a) { return std::remainder(a, 2 * M_PI); }

}  // namespace

std::vector<double> simulate_fopdt(const ResponseSegment& s, double latency_s, double tau_s, double dt) {
  std::vector<double> out;
  if (s.cmd.empty() || s.meas.empty()) return out;
  out.reserve(s.meas.size());
  double y = s.meas.front().v, t = s.meas.front().t;
  const double a = 1.0 - std::exp(-dt / std::max(tau_s, 1e-9));
  size_t k = 0;
  for (const auto& m : s.meas) {
    // Fixed steps up to the sample, then the partial step that lands on it.
    while (t + dt <= m.t) {
      y += a * (held(s.cmd, t - latency_s, k) - y);
      t += dt;
    }
    if (m.t > t) {
      const double h = m.t - t;
      y += (1.0 - std::exp(-h / std::max(tau_s, 1e-9))) * (held(s.cmd, t - latency_s, k) - y);
      t = m.t;
    }
    out.push_back(y);
  }
  return out;
}

FopdtFit fit_fopdt(const std::vector<ResponseSegment>& segments, const FopdtGrid& g) {
  FopdtFit best;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo, hold_se = 0;
  for (const auto& s : segments) {
    if (s.cmd.empty() || s.meas.empty()) continue;
    best.samples += int64_t(s.meas.size());
    for (const auto& c : s.cmd) lo = std::min(lo, c.v), hi = std::max(hi, c.v);
    size_t k = 0;
    for (const auto& m : s.meas) {
      const double e = m.v - held(s.cmd, m.t, k);
      hold_se += e * e;
    }
  }
  if (best.samples == 0) return best;
  best.ok = true;
  best.cmd_range = hi - lo;
  best.rms_hold = std::sqrt(hold_se / double(best.samples));
  double best_se = std::numeric_limits<double>::infinity();
  const int nl = int(std::floor(g.latency_max / g.latency_step + 1e-9)) + 1;
  const int nt = int(std::floor((g.tau_max - g.tau_min) / g.tau_step + 1e-9)) + 1;
  for (int i = 0; i < nl; ++i)
    for (int j = 0; j < nt; ++j) {
      const double L = i * g.latency_step, tau = g.tau_min + j * g.tau_step;
      double se = 0;
      for (const auto& s : segments) {
        if (s.cmd.empty() || s.meas.empty()) continue;
        const auto y = simulate_fopdt(s, L, tau, g.dt);
        for (size_t n = 0; n < y.size(); ++n) {
          const double e = s.meas[n].v - y[n];
          se += e * e;
        }
        if (se >= best_se) break;  // cannot win any more
      }
      if (se < best_se) {
        best_se = se;
        best.latency_s = L;
        best.tau_s = tau;
      }
    }
  best.rms = std::sqrt(best_se / double(best.samples));
  return best;
}

std::vector<BodyVelocity> body_velocities(const std::vector<PlanarPose>& p, double half_window_s) {
  std::vector<BodyVelocity> out;
  const size_t n = p.size();
  size_t lo = 0, hi = 0;
  for (size_t i = 0; i < n; ++i) {
    const double t = p[i].t;
    if (t - p.front().t < half_window_s || p.back().t - t < half_window_s) continue;
    while (lo + 1 < n && p[lo + 1].t <= t - half_window_s) ++lo;  // the last sample at or before t - h
    if (hi < i) hi = i;
    while (hi < n && p[hi].t < t + half_window_s) ++hi;  // the first sample at or after t + h
    if (hi >= n) break;
    const PlanarPose &a = p[lo], &b = p[hi];
    const double dt = b.t - a.t;
    if (!(dt > 0)) continue;
    const double vx = (b.x - a.x) / dt, vy = (b.y - a.y) / dt;
    const double c = std::cos(p[i].yaw), s = std::sin(p[i].yaw);
    BodyVelocity v;
    v.t = t;
    v.forward = c * vx + s * vy;
    v.lateral = -s * vx + c * vy;
    v.yaw_rate = wrap(b.yaw - a.yaw) / dt;
    out.push_back(v);
  }
  return out;
}

}  // namespace s2c::trial
