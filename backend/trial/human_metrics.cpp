#include "backend/trial/human_metrics.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace s2c::trial {

namespace {

// Wide priors for what one position sample cannot tell.
constexpr double kInitSpeedStd = 5.0;   // m/s
constexpr double kInitAccelStd = 10.0;  // m/s^2

void transition(double dt, double F[3][3]) {
  F[0][0] = 1; F[0][1] = dt; F[0][2] = 0.5 * dt * dt;
  F[1][0] = 0; F[1][1] = 1;  F[1][2] = dt;
  F[2][0] = 0; F[2][1] = 0;  F[2][2] = 1;
}

// Process noise of the white-noise-jerk model over dt (continuous spectral density q).
void process_noise(double dt, double q, double Q[3][3]) {
  double d2 = dt * dt, d3 = d2 * dt, d4 = d3 * dt, d5 = d4 * dt;
  Q[0][0] = q * d5 / 20; Q[0][1] = q * d4 / 8; Q[0][2] = q * d3 / 6;
  Q[1][0] = Q[0][1];     Q[1][1] = q * d3 / 3; Q[1][2] = q * d2 / 2;
  Q[2][0] = Q[0][2];     Q[2][1] = Q[1][2];    Q[2][2] = q * dt;
}

void matmul(const double A[3][3], const double B[3][3], double C[3][3]) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double s = 0;
      for (int k = 0; k < 3; ++k) s += A[i][k] * B[k][j];
      C[i][j] = s;
    }
}

void symmetrize(double P[3][3]) {
  for (int i = 0; i < 3; ++i)
    for (int j = i + 1; j < 3; ++j) P[i][j] = P[j][i] = 0.5 * (P[i][j] + P[j][i]);
}

// Solves A X = B for symmetric positive definite A (Cholesky); false when A is not.
bool spd_solve(const double A[3][3], const double B[3][3], double X[3][3]) {
  double L[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j <= i; ++j) {
      double s = A[i][j];
      for (int k = 0; k < j; ++k) s -= L[i][k] * L[j][k];
      if (i == j) {
        if (!(s > 0)) return false;
        L[i][i] = std::sqrt(s);
      } else {
        L[i][j] = s / L[j][j];
      }
    }
  for (int c = 0; c < 3; ++c) {
    double y[3];
    for (int i = 0; i < 3; ++i) {
      double s = B[i][c];
      for (int k = 0; k < i; ++k) s -= L[i][k] * y[k];
      y[i] = s / L[i][i];
    }
    for (int i = 2; i >= 0; --i) {
      double s = y[i];
      for (int k = i + 1; k < 3; ++k) s -= L[k][i] * X[k][c];
      X[i][c] = s / L[i][i];
    }
  }
  return true;
}

struct Step {
  double t = 0;
  bool measured = true;
  HumanKinematics::Axis fx, fy;  // filtered at t
  HumanKinematics::Axis px, py;  // predicted at t from the previous step (unused at a segment start)
  double F[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};  // transition from the previous step
};

// x_s(k) = x_f(k) + C (x_s(k+1) - x_p(k+1)),  C = P_f(k) F' P_p(k+1)^-1.
void rts_axis(const HumanKinematics::Axis& f, const HumanKinematics::Axis& p_next,
              const double F_next[3][3], const double xs_next[3], double xs[3]) {
  // C' = P_p^-1 F P_f (P_f, P_p symmetric).
  double FP[3][3], Ct[3][3];
  matmul(F_next, f.P, FP);
  if (!spd_solve(p_next.P, FP, Ct)) {
    for (int i = 0; i < 3; ++i) xs[i] = f.x[i];
    return;
  }
  double d[3];
  for (int i = 0; i < 3; ++i) d[i] = xs_next[i] - p_next.x[i];
  for (int i = 0; i < 3; ++i) {
    double s = f.x[i];
    for (int k = 0; k < 3; ++k) s += Ct[k][i] * d[k];
    xs[i] = s;
  }
}

bool finite_sample(const TrackSample& s) {
  return s.valid && std::isfinite(s.t) && std::isfinite(s.x) && std::isfinite(s.y);
}

}  // namespace

// ---- one axis ----------------------------------------------------------------

void HumanKinematics::Axis::init(double z, double pos_var) {
  x[0] = z;
  x[1] = 0;
  x[2] = 0;
  for (auto& row : P)
    for (double& v : row) v = 0;
  P[0][0] = pos_var;
  P[1][1] = kInitSpeedStd * kInitSpeedStd;
  P[2][2] = kInitAccelStd * kInitAccelStd;
}

void HumanKinematics::Axis::predict(double dt, double jerk_psd) {
  double F[3][3], Q[3][3], FP[3][3], FPFt[3][3], Ft[3][3];
  transition(dt, F);
  process_noise(dt, jerk_psd, Q);
  double nx[3];
  for (int i = 0; i < 3; ++i) nx[i] = F[i][0] * x[0] + F[i][1] * x[1] + F[i][2] * x[2];
  for (int i = 0; i < 3; ++i) x[i] = nx[i];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) Ft[i][j] = F[j][i];
  matmul(F, P, FP);
  matmul(FP, Ft, FPFt);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) P[i][j] = FPFt[i][j] + Q[i][j];
  symmetrize(P);
}

void HumanKinematics::Axis::correct(double z, double r) {
  double S = P[0][0] + r;
  double K[3] = {P[0][0] / S, P[1][0] / S, P[2][0] / S};
  double nu = z - x[0];
  for (int i = 0; i < 3; ++i) x[i] += K[i] * nu;
  // Joseph form: P = (I - K H) P (I - K H)' + K r K'.
  double A[3][3], AP[3][3], At[3][3], NP[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) A[i][j] = (i == j ? 1.0 : 0.0) - (j == 0 ? K[i] : 0.0);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) At[i][j] = A[j][i];
  matmul(A, P, AP);
  matmul(AP, At, NP);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) P[i][j] = NP[i][j] + K[i] * r * K[j];
  symmetrize(P);
}

// ---- offline: filter + smoother ----------------------------------------------

SmoothedTrack smooth_track(const std::vector<TrackSample>& track, const KinematicsParams& p) {
  SmoothedTrack out;
  std::vector<TrackSample> in;
  in.reserve(track.size());
  for (const auto& s : track)
    if (finite_sample(s)) in.push_back(s);
  out.dropped = static_cast<int>(track.size() - in.size());
  std::stable_sort(in.begin(), in.end(),
                   [](const TrackSample& a, const TrackSample& b) { return a.t < b.t; });
  {
    std::vector<TrackSample> uniq;
    uniq.reserve(in.size());
    for (const auto& s : in) {
      if (!uniq.empty() && s.t <= uniq.back().t) {
        out.dropped++;
        continue;
      }
      uniq.push_back(s);
    }
    in.swap(uniq);
  }
  if (in.empty()) return out;

  const double r = p.position_noise_m * p.position_noise_m;
  const double gate2 = p.gate_sigma * p.gate_sigma;

  // Forward pass, cutting segments as we go.
  std::vector<std::vector<Step>> segments;
  int rejects = 0;
  for (const auto& s : in) {
    bool restart = segments.empty() || s.t - segments.back().back().t > p.max_gap_s;
    Step st;
    st.t = s.t;
    if (!restart) {
      const Step& prev = segments.back().back();
      double dt = s.t - prev.t;
      st.px = prev.fx;
      st.py = prev.fy;
      st.px.predict(dt, p.jerk_psd);
      st.py.predict(dt, p.jerk_psd);
      transition(dt, st.F);
      double nx = st.px.innovation(s.x), ny = st.py.innovation(s.y);
      double d2 = nx * nx / st.px.innovation_var(r) + ny * ny / st.py.innovation_var(r);
      st.fx = st.px;
      st.fy = st.py;
      if (d2 > gate2) {
        if (++rejects >= p.max_rejects) {
          restart = true;  // it keeps disagreeing: believe the tracker, start over here
        } else {
          st.measured = false;
          out.outliers++;
          segments.back().push_back(st);
          continue;
        }
      } else {
        rejects = 0;
        st.fx.correct(s.x, r);
        st.fy.correct(s.y, r);
      }
    }
    if (restart) {
      rejects = 0;
      st.fx.init(s.x, r);
      st.fy.init(s.y, r);
      st.px = st.fx;
      st.py = st.fy;
      segments.emplace_back();
    }
    segments.back().push_back(st);
  }

  // Backward pass per segment.
  for (size_t si = 0; si < segments.size(); ++si) {
    const auto& seg = segments[si];
    size_t n = seg.size();
    std::vector<std::array<double, 3>> sx(n), sy(n);
    for (int i = 0; i < 3; ++i) {
      sx[n - 1][i] = seg[n - 1].fx.x[i];
      sy[n - 1][i] = seg[n - 1].fy.x[i];
    }
    for (size_t k = n - 1; k-- > 0;) {
      rts_axis(seg[k].fx, seg[k + 1].px, seg[k + 1].F, sx[k + 1].data(), sx[k].data());
      rts_axis(seg[k].fy, seg[k + 1].py, seg[k + 1].F, sy[k + 1].data(), sy[k].data());
    }
    for (size_t k = 0; k < n; ++k) {
      SmoothedSample o;
      o.t = seg[k].t;
      o.x = sx[k][0];
      o.vx = sx[k][1];
      o.ax = sx[k][2];
      o.y = sy[k][0];
      o.vy = sy[k][1];
      o.ay = sy[k][2];
      o.speed = std::hypot(o.vx, o.vy);
      o.accel = std::hypot(o.ax, o.ay);
      o.segment = static_cast<int>(si);
      o.measured = seg[k].measured;
      out.samples.push_back(o);
    }
  }
  out.segments = static_cast<int>(segments.size());
  return out;
}

HumanPeaks peaks(const SmoothedTrack& s, const KinematicsParams& p) {
  HumanPeaks h;
  double best_v = -1, best_a = -1;
  size_t i = 0;
  while (i < s.samples.size()) {
    size_t j = i;
    while (j < s.samples.size() && s.samples[j].segment == s.samples[i].segment) ++j;
    double t0 = s.samples[i].t, t1 = s.samples[j - 1].t;
    if (t1 - t0 >= p.min_segment_s) {
      for (size_t k = i; k < j; ++k) {
        const auto& q = s.samples[k];
        if (q.t < t0 + p.edge_s || q.t > t1 - p.edge_s) continue;
        best_v = std::max(best_v, q.speed);
        best_a = std::max(best_a, q.accel);
        h.samples_used++;
      }
    }
    i = j;
  }
  if (h.samples_used > 0) {
    h.hps = best_v;
    h.hpa = best_a;
  }
  return h;
}

HumanPeaks human_peaks(const std::vector<TrackSample>& track, const KinematicsParams& p) {
  return peaks(smooth_track(track, p), p);
}

// ---- online ------------------------------------------------------------------

void HumanKinematics::reset() {
  init_ = false;
  rejects_ = 0;
  peak_speed_ = 0;
  peak_accel_ = 0;
}

double HumanKinematics::speed() const { return init_ ? std::hypot(ax_.x[1], ay_.x[1]) : 0.0; }
double HumanKinematics::accel() const { return init_ ? std::hypot(ax_.x[2], ay_.x[2]) : 0.0; }

bool HumanKinematics::update(const TrackSample& s) {
  if (!finite_sample(s)) return false;
  const double r = p_.position_noise_m * p_.position_noise_m;
  auto start = [&] {
    ax_.init(s.x, r);
    ay_.init(s.y, r);
    init_ = true;
    t_ = seg_start_ = s.t;
    rejects_ = 0;
  };
  if (!init_) {
    start();
    return true;
  }
  double dt = s.t - t_;
  if (dt <= 0) {
    // Out of order, or the filter's clock is ahead of the tracker's (one
    // future-dated sample, a clock stepped back): drop a few, then restart
    // here, so no single sample can stall the estimate.
    if (++rejects_ >= p_.max_rejects) {
      start();
      return true;
    }
    return false;
  }
  if (dt > p_.max_gap_s) {
    start();
    return true;
  }
  ax_.predict(dt, p_.jerk_psd);
  ay_.predict(dt, p_.jerk_psd);
  t_ = s.t;
  double nx = ax_.innovation(s.x), ny = ay_.innovation(s.y);
  double d2 = nx * nx / ax_.innovation_var(r) + ny * ny / ay_.innovation_var(r);
  if (d2 > p_.gate_sigma * p_.gate_sigma) {
    if (++rejects_ >= p_.max_rejects) {
      start();
      return true;
    }
    return false;
  }
  rejects_ = 0;
  ax_.correct(s.x, r);
  ay_.correct(s.y, r);
  if (s.t - seg_start_ >= p_.warmup_s) {
    peak_speed_ = std::max(peak_speed_, speed());
    peak_accel_ = std::max(peak_accel_, accel());
  }
  return true;
}

}  // namespace s2c::trial
