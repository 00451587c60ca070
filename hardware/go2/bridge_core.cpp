#include "hardware/go2/bridge_core.h"

#include <algorithm>
#include <cmath>

#include "hardware/go2/crc.h"

namespace s2c::go2 {

const char* mode_name(BridgeMode m) {
  switch (m) {
    case BridgeMode::damping: return "damping";
    case BridgeMode::stopped: return "stopped";
    case BridgeMode::stand_up: return "stand_up";
    case BridgeMode::stand_hold: return "stand_hold";
    case BridgeMode::sit_down: return "sit_down";
    case BridgeMode::sit_hold: return "sit_hold";
    case BridgeMode::position: return "position";
  }
  return "?";
}

const char* cause_name(DampingCause c) {
  switch (c) {
    case DampingCause::startup: return "startup";
    case DampingCause::commanded: return "commanded";
    case DampingCause::cmd_timeout: return "ROBOT_CMD timeout";
    case DampingCause::state_timeout: return "rt/lowstate timeout";
    case DampingCause::shutdown: return "shutdown";
  }
  return "?";
}

namespace {
int64_t us_of(double seconds) { return int64_t(std::llround(seconds * 1e6)); }

template <class A>
bool all_finite(const A& a) {
  for (float x : a)
    if (!std::isfinite(x)) return false;
  return true;
}
}  // namespace

Go2BridgeCore::Go2BridgeCore(const Go2BridgeConfig& cfg, const Go2Limits& model)
    : cfg_(cfg), lim_(model) {
  cfg_.validate("config");
  for (int i = 0; i < kJoints; ++i)
    lim_.tau_max[size_t(i)] = std::min(model.tau_max[size_t(i)], cfg_.tau_max[size_t(i % 3)]);
}

Joints Go2BridgeCore::uniform(double v) {
  Joints j;
  j.fill(float(v));
  return j;
}

Joints Go2BridgeCore::per_leg(const std::vector<double>& t) const {
  Joints j{};
  for (int i = 0; i < kJoints; ++i) j[size_t(i)] = float(t[size_t(i % 3)]);
  return j;
}

int8_t Go2BridgeCore::robot_state_mode() const {
  if (mode_ == BridgeMode::stopped) return 2;
  if (mode_ == BridgeMode::damping) return 1;
  return 0;
}

bool Go2BridgeCore::on_lowstate(const LowState& f, int64_t now_us) {
  if (cfg_.check_lowstate) {
    if (f.head[0] != kHead0 || f.head[1] != kHead1) {
      ++stats_.lowstate_bad_header;
      return false;
    }
    if (!crc_ok(f)) {
      ++stats_.lowstate_bad_crc;
      return false;
    }
  }
  const RobotSample s = read_lowstate(f, JointMap::standard());
  return on_state(s.q, s.dq, now_us);
}

bool Go2BridgeCore::on_state(const Joints& q, const Joints& dq, int64_t now_us) {
  if (!all_finite(q) || !all_finite(dq)) {  // a broken sample is no news
    ++stats_.lowstate_nonfinite;
    return false;
  }
  meas_q_ = q;
  meas_dq_ = dq;
  state_us_ = now_us;
  return true;
}

bool Go2BridgeCore::state_fresh(int64_t now_us) const {
  return state_us_ >= 0 && now_us - state_us_ <= us_of(cfg_.state_timeout_s);
}

Joints Go2BridgeCore::current_q() const { return last_out_ ? last_out_->q : meas_q_; }

void Go2BridgeCore::enter_damping(DampingCause why) {
  if (mode_ != BridgeMode::damping || why == DampingCause::shutdown) cause_ = why;
  mode_ = BridgeMode::damping;
  stood_ = false;
}

void Go2BridgeCore::shutdown() {
  shut_ = true;
  enter_damping(DampingCause::shutdown);
}

void Go2BridgeCore::start_ramp(BridgeMode m, const Joints& q1, const Joints& kp1,
                               const Joints& kd1, bool from_rest_gains, double kp_rest,
                               double seconds, int64_t now_us) {
  ramp_.q0 = current_q();
  const bool resting = mode_ == BridgeMode::damping || mode_ == BridgeMode::stopped || !last_out_;
  if (resting) ramp_.q0 = meas_q_;
  ramp_.kp0 = (resting || from_rest_gains) ? uniform(kp_rest) : last_out_->kp;
  ramp_.kd0 = resting ? kd1 : last_out_->kd;
  ramp_.q1 = q1;
  ramp_.kp1 = kp1;
  ramp_.kd1 = kd1;
  ramp_.t0 = now_us;
  ramp_.dur = us_of(seconds);
  mode_ = m;
}

double Go2BridgeCore::alpha(int64_t now_us) const {
  if (ramp_.dur <= 0) return 1.0;
  return std::clamp(double(now_us - ramp_.t0) / double(ramp_.dur), 0.0, 1.0);
}

bool Go2BridgeCore::on_command(const s2c_lcm::robot_cmd_t& c, int64_t now_us,
                               std::optional<int64_t> wall_us) {
  using M = s2c_lcm::robot_cmd_t;
  const bool known = c.mode == M::MODE_POSITION || c.mode == M::MODE_DAMPING ||
                     c.mode == M::MODE_STOP || c.mode == M::MODE_STAND_UP ||
                     c.mode == M::MODE_SIT_DOWN;
  if (!known || !all_finite(c.q) || !all_finite(c.dq) || !all_finite(c.kp) ||
      !all_finite(c.kd) || !all_finite(c.tau_ff)) {
    ++stats_.refused_invalid;
    return false;
  }
  if (shut_) {  // exiting: nothing moves the robot any more
    ++stats_.refused_stopped;
    return false;
  }
  const bool motion = c.mode == M::MODE_POSITION || c.mode == M::MODE_STAND_UP ||
                      c.mode == M::MODE_SIT_DOWN;
  // Replays and reordering: the last accepted command is still in force.
  const bool cmd_fresh = cmd_us_ >= 0 && now_us - cmd_us_ <= us_of(cfg_.cmd_timeout_s);
  const bool newer = !any_seq_ || c.seq > last_seq_ || !cmd_fresh;
  if (motion && !newer) {
    ++stats_.refused_out_of_order;
    return false;
  }
  if (motion && wall_us) {
    const double age = double(*wall_us) - double(c.utime);  // double: no overflow for any utime
    if (age > 1e6 * cfg_.cmd_max_age_s || -age > 1e6 * cfg_.cmd_max_future_s) {
      ++stats_.refused_stale;
      return false;
    }
  }
  if (motion && !state_fresh(now_us)) {
    ++stats_.refused_no_state;
    return false;
  }
  switch (c.mode) {
    case M::MODE_DAMPING:
      if (mode_ != BridgeMode::stopped) enter_damping(DampingCause::commanded);
      break;
    case M::MODE_STOP:
      mode_ = BridgeMode::stopped;
      stood_ = false;
      break;
    case M::MODE_STAND_UP:
      if (mode_ != BridgeMode::stand_up && mode_ != BridgeMode::stand_hold)
        start_ramp(BridgeMode::stand_up, per_leg(cfg_.stand_pose), uniform(cfg_.stand_kp),
                   uniform(cfg_.stand_kd), false, cfg_.stand_kp_start, cfg_.stand_up_s, now_us);
      break;
    case M::MODE_SIT_DOWN:
      if (mode_ != BridgeMode::sit_down && mode_ != BridgeMode::sit_hold) {
        start_ramp(BridgeMode::sit_down, per_leg(cfg_.sit_pose), uniform(cfg_.sit_kp),
                   uniform(cfg_.sit_kd), false, cfg_.stand_kp_start, cfg_.sit_down_s, now_us);
        stood_ = false;
      }
      break;
    case M::MODE_POSITION: {
      if (mode_ == BridgeMode::stopped) {
        ++stats_.refused_stopped;
        return false;
      }
      if (cfg_.position_requires_stand && !stood_) {
        ++stats_.refused_not_standing;
        return false;
      }
      Joints from = (mode_ == BridgeMode::damping || !last_out_) ? meas_q_ : current_q();
      for (int i = 0; i < kJoints; ++i) {
        cmd_.q[size_t(i)] = c.q[i];
        cmd_.dq[size_t(i)] = c.dq[i];
        cmd_.kp[size_t(i)] = c.kp[i];
        cmd_.kd[size_t(i)] = c.kd[i];
        cmd_.tau[size_t(i)] = c.tau_ff[i];
      }
      ramp_.q0 = from;
      ramp_.q1 = cmd_.q;
      ramp_.t0 = now_us;
      ramp_.dur = cfg_.interpolate ? us_of(cfg_.interp_s) : 0;
      mode_ = BridgeMode::position;
      break;
    }
  }
  cmd_us_ = now_us;
  if (newer) {
    last_seq_ = c.seq;
    any_seq_ = true;
    stats_.last_seq = c.seq;
  }
  ++stats_.commands_accepted;
  return true;
}

std::optional<JointCommand> Go2BridgeCore::tick(int64_t now_us) {
  if (!has_state()) return std::nullopt;
  // Watchdogs first: a silent console or a silent robot means damping.
  const bool active = mode_ != BridgeMode::damping && mode_ != BridgeMode::stopped;
  if (active && !state_fresh(now_us)) {
    ++stats_.state_timeouts;
    enter_damping(DampingCause::state_timeout);
  } else if (active && (cmd_us_ < 0 || now_us - cmd_us_ > us_of(cfg_.cmd_timeout_s))) {
    ++stats_.cmd_timeouts;
    enter_damping(DampingCause::cmd_timeout);
  }

  JointCommand out{};
  const double a = alpha(now_us);
  auto lerp = [a](const Joints& x0, const Joints& x1) {
    Joints r{};
    for (int i = 0; i < kJoints; ++i)
      r[size_t(i)] = float(double(x0[size_t(i)]) + a * (double(x1[size_t(i)]) - double(x0[size_t(i)])));
    return r;
  };
  switch (mode_) {
    case BridgeMode::damping:
    case BridgeMode::stopped:
      out.q = meas_q_;
      out.kd = uniform(cfg_.damping_kd);
      break;
    case BridgeMode::stand_up:
    case BridgeMode::sit_down:
    case BridgeMode::stand_hold:
    case BridgeMode::sit_hold:
      out.q = lerp(ramp_.q0, ramp_.q1);
      out.kp = lerp(ramp_.kp0, ramp_.kp1);
      out.kd = lerp(ramp_.kd0, ramp_.kd1);
      if (a >= 1.0 && mode_ == BridgeMode::stand_up) {
        mode_ = BridgeMode::stand_hold;
        stood_ = true;
      } else if (a >= 1.0 && mode_ == BridgeMode::sit_down) {
        mode_ = BridgeMode::sit_hold;
      }
      break;
    case BridgeMode::position:
      out = cmd_;
      out.q = lerp(ramp_.q0, ramp_.q1);
      break;
  }
  apply_limits(out);
  last_out_ = out;
  ++stats_.frames;
  return out;
}

void Go2BridgeCore::apply_limits(JointCommand& c) {
  bool other = false, moved = false;
  auto clampf = [&other](float& x, double lo, double hi) {
    float y = float(std::clamp(double(x), lo, hi));
    if (y != x) other = true;
    x = y;
  };
  for (int i = 0; i < kJoints; ++i) {
    const size_t k = size_t(i);
    clampf(c.kp[k], 0.0, cfg_.kp_max);
    clampf(c.kd[k], 0.0, cfg_.kd_max);
    clampf(c.dq[k], -cfg_.dq_max, cfg_.dq_max);
    const double tmax = lim_.tau_max[k];
    clampf(c.tau[k], -tmax, tmax);
    double q = c.q[k];
    if (c.kp[k] > 0) {
      // |tau_ff + kp (q - q_meas)| <= tau_max at the measured position.
      const double lo = meas_q_[k] + (-tmax - c.tau[k]) / c.kp[k];
      const double hi = meas_q_[k] + (tmax - c.tau[k]) / c.kp[k];
      q = std::clamp(q, lo, hi);
    }
    q = std::clamp(q, lim_.q_lo[k], lim_.q_hi[k]);  // soft limits win over everything
    // Damping frames carry the measured pose: moving it is no news.
    if (float(q) != c.q[k] && c.kp[k] > 0) moved = true;
    c.q[k] = float(q);
  }
  if (moved) ++stats_.clamped_q;
  if (other) ++stats_.clamped_other;
}

}  // namespace s2c::go2
