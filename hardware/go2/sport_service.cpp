#include "hardware/go2/sport_service.h"

#include <cmath>

namespace s2c::go2 {

SportService::SportService(const SportServiceParams& p) : p_(p) {}

bool SportService::standing() const { return state_ == State::locked || state_ == State::balance; }

uint8_t SportService::mode_code() const {
  switch (state_) {
    case State::damped: return sport_mode_code::kDamping;
    case State::locked: return sport_mode_code::kLockedStand;
    case State::lying: return sport_mode_code::kLying;
    case State::balance: {
      const bool moving = target_.vx != 0 || target_.vy != 0 || target_.vyaw != 0;
      return moving ? sport_mode_code::kLocomotion : sport_mode_code::kBalanceStand;
    }
  }
  return 0;
}

void SportService::set_target(const SportVelocity& v, double t_s) {
  target_ = v;
  queue_.emplace_back(t_s + p_.latency_s, v);
}

std::optional<int32_t> SportService::on_call(const SportCall& c, double t_s) {
  ++stats_.calls;
  received_.push_back(c);
  int32_t code = 0;
  switch (c.api_id) {
    case sport_api::kDamp:
      state_ = State::damped;
      target_ = v_ = effective_ = {};
      queue_.clear();
      break;
    case sport_api::kStandUp:
    case sport_api::kRecoveryStand:
      state_ = State::locked;
      set_target({}, t_s);
      break;
    case sport_api::kBalanceStand:
      state_ = State::balance;
      break;
    case sport_api::kStopMove:
      set_target({}, t_s);
      break;
    case sport_api::kStandDown:
      state_ = State::lying;
      set_target({}, t_s);
      break;
    case sport_api::kMove: {
      ++stats_.moves;
      auto v = parse_move_parameter(c.parameter);
      if (!v || state_ != State::balance) {
        ++stats_.moves_ignored;
        break;
      }
      set_target(*v, t_s);
      break;
    }
    default:
      ++stats_.unknown;
      code = kSportCodeUnknownApi;
      break;
  }
  if (c.noreply) return std::nullopt;
  return code;
}

SportVelocity SportService::velocity(double t_s) {
  while (!queue_.empty() && queue_.front().first <= t_s + 1e-12) {
    effective_ = queue_.front().second;
    queue_.pop_front();
  }
  const double dt = t_ < 0 ? 0.0 : std::max(0.0, t_s - t_);
  t_ = t_s;
  if (state_ != State::balance && state_ != State::locked) effective_ = {};
  const double a = p_.tau_s <= 0 ? 1.0 : 1.0 - std::exp(-dt / p_.tau_s);
  v_.vx += a * (effective_.vx - v_.vx);
  v_.vy += a * (effective_.vy - v_.vy);
  v_.vyaw += a * (effective_.vyaw - v_.vyaw);
  if (state_ == State::damped) v_ = {};
  return v_;
}

}  // namespace s2c::go2
