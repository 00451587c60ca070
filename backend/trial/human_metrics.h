// Human kinematics from a tracker track: smoothed speed and acceleration, and
// the paper's Table II numbers per round — human peak speed (HPS, m/s) and
// human peak acceleration (HPA, m/s^2).
//
// Filter: a constant-acceleration Kalman filter per axis (state p, v, a;
// white-noise jerk of spectral density `jerk_psd`), followed offline by a
// Rauch–Tung–Striebel smoother. Why this and not Savitzky–Golay: tracker
// samples arrive at irregular intervals with dropouts (occlusion, radio
// loss), which a Kalman filter handles natively — each step uses its own dt,
// a missing sample is just a prediction, and a glitch is gated out by its
// innovation — while Savitzky–Golay assumes a uniform grid. The same model runs
// causally in the console (HumanKinematics, for the live display) and
// smoothed over the whole round (human_peaks, for the stored HPS/HPA), so the
// two differ only by the smoother's use of future samples.
//
// The track is split into segments at gaps longer than `max_gap_s` and where
// several samples in a row fail the gate (the person really moved that way, or
// the tracker re-acquired elsewhere); the filter restarts in each. Peaks skip
// `edge_s` at both ends of a segment, where velocity and acceleration are not
// yet observable, and segments shorter than `min_segment_s`.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "backend/base/config.h"

namespace s2c::trial {

struct TrackSample {
  double t = 0;  // seconds (any origin; tracker utime * 1e-6)
  double x = 0;  // world frame (m)
  double y = 0;
  bool valid = true;  // false while the tracker has lost tracking
};

struct KinematicsParams {
  double position_noise_m = 0.01;  // measurement std of one tracker sample (m)
  double jerk_psd = 20.0;          // white-jerk spectral density (m^2/s^5): higher follows faster, noisier
  double gate_sigma = 5.0;         // reject a sample whose innovation exceeds this many std (2-D Mahalanobis)
  int max_rejects = 3;             // this many gated samples in a row restart the filter there
  double max_gap_s = 0.3;          // a gap longer than this restarts the filter
  double edge_s = 0.1;             // ignored at each segment end when taking peaks
  double min_segment_s = 0.3;      // shorter segments give no peaks
  double warmup_s = 0.5;           // HumanKinematics: running peaks start this long into a segment

  // For embedding in a config (e.g. the console's `human_metrics:` section).
  void visit(config::Visitor& v) {
    v.value("position_noise_m", position_noise_m, 1e-4, 1.0, "tracker position noise, one sample (m)");
    v.value("jerk_psd", jerk_psd, 0.01, 1e5, "white-jerk spectral density (m^2/s^5); higher follows faster, noisier");
    v.value("gate_sigma", gate_sigma, 1.0, 100.0, "gate out samples whose innovation exceeds this many std");
    v.value("max_rejects", max_rejects, 1, 1000, "gated samples in a row that restart the filter");
    v.value("max_gap_s", max_gap_s, 0.01, 10.0, "a tracking gap longer than this restarts the filter (s)");
    v.value("edge_s", edge_s, 0.0, 5.0, "ignored at both ends of a segment when taking peaks (s)");
    v.value("min_segment_s", min_segment_s, 0.0, 60.0, "shorter segments give no peaks (s)");
    v.value("warmup_s", warmup_s, 0.0, 10.0, "live filter: running peaks start this long into a segment (s)");
  }
};

struct SmoothedSample {
  double t = 0;
  double x = 0, y = 0;    // smoothed position
  double vx = 0, vy = 0;  // velocity (m/s)
  double ax = 0, ay = 0;  // acceleration (m/s^2)
  double speed = 0;       // |v|
  double accel = 0;       // |a|
  int segment = 0;
  bool measured = true;   // false: the sample was gated out as an outlier
};

struct SmoothedTrack {
  std::vector<SmoothedSample> samples;  // one per usable input sample, in time order
  int segments = 0;
  int outliers = 0;  // samples gated out
  int dropped = 0;   // invalid, non-finite or out-of-order samples
};

struct HumanPeaks {
  double hps = std::numeric_limits<double>::quiet_NaN();  // peak speed (m/s); NaN when not measurable
  double hpa = std::numeric_limits<double>::quiet_NaN();  // peak acceleration (m/s^2)
  int samples_used = 0;                                   // samples that took part in the peaks
  bool valid() const { return samples_used > 0; }
};

// Forward Kalman filter + RTS smoother over the whole track. Samples may come
// in any order (sorted here; repeated times keep the first).
SmoothedTrack smooth_track(const std::vector<TrackSample>& track, const KinematicsParams& p = {});
// Peaks of a smoothed track (edges and short segments skipped).
HumanPeaks peaks(const SmoothedTrack& s, const KinematicsParams& p = {});
// smooth_track + peaks: the stored HPS/HPA of a round.
HumanPeaks human_peaks(const std::vector<TrackSample>& track, const KinematicsParams& p = {});

// The causal filter for the live console: feed samples as they arrive, read
// the current estimate and running peaks (taken once a segment is older than
// warmup_s: a causal filter needs longer than the smoother to settle). Time
// must not go backwards; older samples are ignored.
class HumanKinematics {
 public:
  explicit HumanKinematics(const KinematicsParams& p = {}) : p_(p) {}
  // Returns false when the sample was dropped (invalid, stale) or gated out.
  bool update(const TrackSample& s);
  void reset();  // a new round

  bool initialized() const { return init_; }
  double speed() const;  // current filtered |v| (0 before the first sample)
  double accel() const;  // current filtered |a|
  double vx() const { return init_ ? ax_.x[1] : 0.0; }
  double vy() const { return init_ ? ay_.x[1] : 0.0; }
  double peak_speed() const { return peak_speed_; }
  double peak_accel() const { return peak_accel_; }

  // One axis of the constant-acceleration model (public for smooth_track).
  struct Axis {
    double x[3] = {0, 0, 0};                         // p, v, a
    double P[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
    void init(double z, double pos_var);
    void predict(double dt, double jerk_psd);
    double innovation(double z) const { return z - x[0]; }
    double innovation_var(double r) const { return P[0][0] + r; }
    void correct(double z, double r);
  };

 private:
  KinematicsParams p_;
  bool init_ = false;
  double t_ = 0, seg_start_ = 0;
  int rejects_ = 0;
  Axis ax_, ay_;
  double peak_speed_ = 0, peak_accel_ = 0;
};

}  // namespace s2c::trial
