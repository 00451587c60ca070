#include "hardware/go2/sport_core.h"

#include <algorithm>
#include <cmath>

#include "backend/base/error.h"

namespace s2c::go2 {

const char* sport_mode_name(SportMode m) {
  switch (m) {
    case SportMode::idle: return "idle";
    case SportMode::standing_up: return "standing_up";
    case SportMode::ready: return "ready";
    case SportMode::damping: return "damping";
    case SportMode::stopped: return "stopped";
    case SportMode::lying: return "lying";
  }
  return "?";
}

const char* sport_cause_name(SportStopCause c) {
  switch (c) {
    case SportStopCause::none: return "none";
    case SportStopCause::commanded: return "commanded";
    case SportStopCause::cmd_timeout: return "ROBOT_CMD timeout";
    case SportStopCause::state_timeout: return "rt/sportmodestate timeout";
    case SportStopCause::stale_command: return "stale ROBOT_CMD";
    case SportStopCause::estop: return "e-stop";
    case SportStopCause::shutdown: return "shutdown";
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

SportCore::SportCore(const Go2BridgeConfig& cfg, int64_t first_id)
    : cfg_(cfg), sc_(cfg.sport), next_id_(first_id) {
  cfg_.validate("config");
}

int8_t SportCore::robot_state_mode() const {
  if (mode_ == SportMode::stopped) return 2;
  return standing() ? 0 : 1;
}

bool SportCore::on_state(const SportModeState& s, int64_t now_us) {
  const auto& imu = s.imu_state;
  if (!all_finite(imu.quaternion) || !all_finite(imu.gyroscope) || !all_finite(imu.accelerometer) ||
      !all_finite(s.velocity) || !all_finite(s.position) || !std::isfinite(s.yaw_speed)) {
    ++stats_.states_bad;
    return false;
  }
  state_us_ = now_us;
  return true;
}

bool SportCore::state_fresh(int64_t now_us) const {
  return state_us_ >= 0 && now_us - state_us_ <= us_of(cfg_.state_timeout_s);
}

void SportCore::call(int64_t api, std::string param, bool noreply) {
  SportCall c;
  c.id = next_id_++;
  c.api_id = api;
  c.parameter = std::move(param);
  c.noreply = noreply;
  pending_.push_back(std::move(c));
}

void SportCore::stop(SportMode to, SportStopCause why, int64_t now_us) {
  // StopMove now, Damp damp_delay_s later; once per stop (already damping or
  // stopped: the pair is out or on its way).
  if (mode_ != SportMode::damping && mode_ != SportMode::stopped) {
    call(sport_api::kStopMove);
    last_v_ = {};
    damp_at_ = now_us + us_of(sc_.damp_delay_s);
  }
  move_.reset();
  mode_ = to;
  cause_ = why;
}

void SportCore::stand_up(int64_t now_us) {
  call(sport_api::kStandUp);
  mode_ = SportMode::standing_up;
  balance_at_ = now_us + us_of(sc_.stand_up_s);
  cause_ = SportStopCause::none;
}

bool SportCore::on_command(const s2c_lcm::robot_cmd_t& c, int64_t now_us,
                           std::optional<int64_t> wall_us) {
  using M = s2c_lcm::robot_cmd_t;
  const bool known = c.mode == M::MODE_VELOCITY || c.mode == M::MODE_DAMPING ||
                     c.mode == M::MODE_STOP || c.mode == M::MODE_STAND_UP ||
                     c.mode == M::MODE_SIT_DOWN || c.mode == M::MODE_POSITION;
  if (!known || !all_finite(c.dq)) {
    ++stats_.refused_invalid;
    return false;
  }
  if (c.mode == M::MODE_POSITION) {
    ++stats_.refused_wrong_mode;
    return false;
  }
  if (shut_) {
    ++stats_.refused_invalid;
    return false;
  }
  const bool motion = c.mode == M::MODE_VELOCITY || c.mode == M::MODE_STAND_UP ||
                      c.mode == M::MODE_SIT_DOWN;
  const bool cmd_fresh = cmd_us_ >= 0 && now_us - cmd_us_ <= us_of(cfg_.cmd_timeout_s);
  const bool newer = !any_seq_ || c.seq > last_seq_ || !cmd_fresh;
  if (motion && !newer) {
    ++stats_.refused_out_of_order;
    return false;
  }
  if (motion && wall_us) {
    const double age = double(*wall_us) - double(c.utime);
    if (age > 1e6 * cfg_.cmd_max_age_s || -age > 1e6 * cfg_.cmd_max_future_s) {
      ++stats_.refused_stale;
      // The console's commands arrive late (or from a wrong clock): whatever
      // the robot is doing rests on old news. Stop it.
      if (standing()) {
        ++stats_.stale_stops;
        stop(SportMode::damping, SportStopCause::stale_command, now_us);
      }
      return false;
    }
  }
  if (motion && !state_fresh(now_us)) {
    ++stats_.refused_no_state;
    return false;
  }
  switch (c.mode) {
    case M::MODE_DAMPING:
      if (mode_ != SportMode::stopped && mode_ != SportMode::damping)
        stop(SportMode::damping, SportStopCause::commanded, now_us);
      break;
    case M::MODE_STOP:
      if (mode_ != SportMode::stopped) stop(SportMode::stopped, SportStopCause::estop, now_us);
      break;
    case M::MODE_STAND_UP:
      if (damp_at_) {  // StopMove went out, Damp not yet: finish stopping first
        ++stats_.refused_not_standing;
        return false;
      }
      if (!standing()) stand_up(now_us);
      break;
    case M::MODE_SIT_DOWN:
      if (damp_at_) {
        ++stats_.refused_not_standing;
        return false;
      }
      if (mode_ != SportMode::lying) {
        call(sport_api::kStopMove);
        call(sport_api::kStandDown);
        last_v_ = {};
        move_.reset();
        mode_ = SportMode::lying;
      }
      break;
    case M::MODE_VELOCITY: {
      SportVelocity v{c.dq[0], c.dq[1], c.dq[2]};
      const bool zero = v.vx == 0 && v.vy == 0 && v.vyaw == 0;
      if (!standing()) {
        if (!zero || !sc_.zero_velocity_stands || damp_at_) {
          ++stats_.refused_not_standing;
          return false;
        }
        stand_up(now_us);
        break;
      }
      SportVelocity lim{std::clamp(v.vx, -sc_.max_vx_back, sc_.max_vx),
                        std::clamp(v.vy, -sc_.max_vy, sc_.max_vy),
                        std::clamp(v.vyaw, -sc_.max_vyaw, sc_.max_vyaw)};
      if (lim.vx != v.vx || lim.vy != v.vy || lim.vyaw != v.vyaw) ++stats_.clamped;
      if (mode_ == SportMode::ready) move_ = lim;
      break;
    }
    default:
      break;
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

std::vector<SportCall> SportCore::tick(int64_t now_us) {
  // Watchdogs first: a silent console or a silent robot means stop.
  if (standing() && !state_fresh(now_us)) {
    ++stats_.state_timeouts;
    stop(SportMode::damping, SportStopCause::state_timeout, now_us);
  } else if (standing() && (cmd_us_ < 0 || now_us - cmd_us_ > us_of(cfg_.cmd_timeout_s))) {
    ++stats_.cmd_timeouts;
    stop(SportMode::damping, SportStopCause::cmd_timeout, now_us);
  }
  if (mode_ == SportMode::standing_up && now_us >= balance_at_) {
    call(sport_api::kBalanceStand);
    mode_ = SportMode::ready;
  }
  if (damp_at_ && now_us >= *damp_at_) {
    call(sport_api::kDamp);
    damp_at_.reset();
  }
  if (move_ && mode_ == SportMode::ready) {
    call(sport_api::kMove, move_parameter(*move_), /*noreply=*/true);
    last_v_ = *move_;
    ++stats_.moves;
    move_.reset();
  }
  std::vector<SportCall> out;
  out.swap(pending_);
  stats_.calls += int64_t(out.size());
  return out;
}

void SportCore::shutdown(int64_t now_us) {
  if (!shut_ && mode_ != SportMode::idle && mode_ != SportMode::damping && mode_ != SportMode::stopped)
    stop(SportMode::damping, SportStopCause::shutdown, now_us);
  shut_ = true;
}

}  // namespace s2c::go2
