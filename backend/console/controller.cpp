#include "backend/console/controller.h"

#include <algorithm>
#include <cmath>

#include "backend/sim/observation.h"
#include "backend/sim/robots/planar/planar.h"

namespace s2c::console {

RobotController::RobotController(const ControlSetup& s)
    : s_(s),
      joint_level_(s.robot->joint_level()),
      A_(s.robot->action_dim()),
      P_(sim::policy_obs_dim(*s.robot)),
      F_(sim::filter_obs_dim(*s.robot)) {
  pobs_.assign(size_t(P_), 0.f);
  fobs_.assign(size_t(F_), 0.f);
  proposed_.assign(size_t(A_), 0.f);
  executed_.assign(size_t(A_), 0.f);
  last_proposed_.assign(size_t(A_), 0.0);
  last_executed_.assign(size_t(A_), 0.0);
  action_d_.assign(size_t(A_), 0.0);
  target_ = s_.law.default_pose;
}

void RobotController::begin(const Method& m, int seat, std::shared_ptr<const filter::SafetyFilter> f,
                            uint64_t seed) {
  method_ = &m;
  seat_ = seat;
  filter_ = std::move(f);
  fscratch_ = filter_->make_scratch();
  fstate_ = filter_->make_state();
  if (fstate_) fstate_->reset();
  rng_.reseed(seed);
  strategy_.reset();
  if (m.kind == MethodKind::scripted) {
    strategy_ = sim::make_strategy(m.strategy);
    strategy_->reset(rng_);
  }
  std::fill(proposed_.begin(), proposed_.end(), 0.f);
  std::fill(executed_.begin(), executed_.end(), 0.f);
  std::fill(last_proposed_.begin(), last_proposed_.end(), 0.0);
  std::fill(last_executed_.begin(), last_executed_.end(), 0.0);
  decision_ = {};
  target_ = s_.law.default_pose;
  halted_ = false;
}

namespace {
bool finite(const std::vector<float>& v) {
  for (float x : v)
    if (!std::isfinite(x)) return false;
  return true;
}
}  // namespace

void RobotController::step(const sim::Measurement& robot, const game::PlayerState& human, double t,
                           double time_left_frac, const std::array<double, 2>& closing_ema,
                           s2c_lcm::robot_cmd_t& cmd) {
  sim::ObsInput in{&s_.rules, &s_.obs, s_.robot.get(), seat_, &robot, &human,
                   last_proposed_.data(), time_left_frac};
  in.closing_ema = &closing_ema;
  sim::build_policy_obs(in, pobs_.data());
  in.action = last_executed_.data();
  sim::build_filter_obs(in, fobs_.data());
  robot_m_ = &robot;
  human_ = &human;
  t_ = t;
  propose_and_filter();
  const bool proposal_ok = finite(proposed_), executed_ok = finite(executed_);
  if (!proposal_ok) ++nonfinite_.proposals;
  if (!executed_ok) ++nonfinite_.executed;
  // No fallback to catch a broken proposal (identity filter), or a broken
  // filter output: stop for the rest of the round.
  const bool has_fallback = filter_ && filter_->kind() != "identity";
  if (!halted_ && (!executed_ok || (!proposal_ok && !has_fallback))) {
    halted_ = true;
    ++nonfinite_.halts;
  }
  for (int i = 0; i < A_; ++i) {
    const float p = proposed_[size_t(i)], e = executed_[size_t(i)];
    last_proposed_[size_t(i)] = std::isfinite(p) ? p : 0.0;
    last_executed_[size_t(i)] = std::isfinite(e) && !halted_ ? e : 0.0;
  }
  if (halted_) {
    damping(cmd);
    return;
  }
  command_from_executed(cmd);
}

void RobotController::propose_and_filter() {
  if (!method_) return;
  switch (method_->kind) {
    case MethodKind::policy:
      method_->seat[size_t(seat_)]->act1(pobs_.data(), proposed_.data(), pscratch_);
      break;
    case MethodKind::scripted: {
      if (!robot_m_ || !human_) break;
      sim::StrategyInput si{&s_.rules, seat_, &robot_m_->planar, human_, t_, s_.planar.max_forward};
      sim::StrategyOutput so = strategy_->act(si, rng_);
      sim::strategy_action(*s_.robot, *robot_m_, so, action_d_.data());
      for (int i = 0; i < A_; ++i) proposed_[size_t(i)] = float(action_d_[size_t(i)]);
      break;
    }
    case MethodKind::stand:
      std::fill(proposed_.begin(), proposed_.end(), 0.f);
      break;
  }
  decision_ = filter_->apply(fobs_.data(), proposed_.data(), executed_.data(), fscratch_.get(),
                             fstate_.get());
}

namespace {
void clear(s2c_lcm::robot_cmd_t& c, int8_t mode) {
  c.mode = mode;
  for (int i = 0; i < 12; ++i) c.q[i] = c.dq[i] = c.kp[i] = c.kd[i] = c.tau_ff[i] = 0.f;
}
}  // namespace

void RobotController::command_from_executed(s2c_lcm::robot_cmd_t& cmd) {
  for (int i = 0; i < A_; ++i) action_d_[size_t(i)] = executed_[size_t(i)];
  if (joint_level_) {
    s_.law.step(target_, action_d_.data());
    hold(cmd);
  } else {
    clear(cmd, s2c_lcm::robot_cmd_t::MODE_VELOCITY);
    sim::PlanarCommand pc = sim::planar_command(s_.planar, action_d_.data());
    cmd.dq[0] = float(pc.forward);
    cmd.dq[1] = float(pc.lateral);
    cmd.dq[2] = float(pc.yaw_rate);
  }
}

void RobotController::stand_up(s2c_lcm::robot_cmd_t& cmd) const {
  clear(cmd, joint_level_ ? s2c_lcm::robot_cmd_t::MODE_STAND_UP : s2c_lcm::robot_cmd_t::MODE_VELOCITY);
}

void RobotController::stand(s2c_lcm::robot_cmd_t& cmd) {
  target_ = s_.law.default_pose;
  hold(cmd);
}

void RobotController::hold(s2c_lcm::robot_cmd_t& cmd) const {
  if (!joint_level_) {
    clear(cmd, s2c_lcm::robot_cmd_t::MODE_VELOCITY);
    return;
  }
  clear(cmd, s2c_lcm::robot_cmd_t::MODE_POSITION);
  for (int i = 0; i < 12; ++i) {
    int k = i % 3;
    cmd.q[i] = float(target_[size_t(i)]);
    cmd.kp[i] = float(s_.go2.kp[size_t(k)]);
    cmd.kd[i] = float(s_.go2.kd[size_t(k)]);
  }
}

void RobotController::damping(s2c_lcm::robot_cmd_t& cmd) { clear(cmd, s2c_lcm::robot_cmd_t::MODE_DAMPING); }
void RobotController::stop(s2c_lcm::robot_cmd_t& cmd) { clear(cmd, s2c_lcm::robot_cmd_t::MODE_STOP); }

}  // namespace s2c::console
