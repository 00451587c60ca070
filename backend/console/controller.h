// The robot's side of one control tick: observation (sim/observation.h, from
// the estimated Measurement) -> task policy, script or stand -> the safety
// filter the method was trained with -> the robot command. The robot model
// turns the executed normalized action into ROBOT_CMD:
//   go2     MODE_POSITION: joint targets from the shared increment law
//           (sim/robots/go2/action_law.h), kp/kd of sim.robots.go2, dq = tau_ff = 0
//   planar  MODE_VELOCITY: dq[0..2] = forward, lateral (m/s), yaw rate (rad/s)
//           (sim::planar_command)
// and supplies the commands outside a round (stand up, hold, damping, stop).
// Allocation-free per step after begin().
//
// Non-finite actions (a policy whose weights overflow, a broken filter): a
// proposal with a NaN/Inf entry is counted; behind a learned filter it goes to
// the filter's fallback (filter.h: non-finite input never passes); behind the
// identity filter (no fallback) the controller halts. If the executed action
// itself is not finite, it halts too. Halted: every command of the rest of
// the round is MODE_DAMPING (the watchdog's safe stop; a go2 driver then needs
// a stand-up before it obeys positions again), until the next begin(). The
// NaN never reaches the next observation (the action history gets 0).
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "backend/base/rng.h"
#include "backend/comm/messages.h"
#include "backend/console/methods.h"
#include "backend/filter/filter.h"
#include "backend/game/rules.h"
#include "backend/sim/config.h"
#include "backend/sim/robots/go2/action_law.h"
#include "backend/sim/scripted.h"

namespace s2c::console {

struct ControlSetup {
  game::Rules rules;
  sim::ObsConfig obs;
  std::shared_ptr<const sim::RobotModel> robot;  // the robot's model
  sim::Go2Params go2;
  sim::PlanarParams planar;
  sim::Go2ActionLaw law;  // joint-level robots (RobotModel::joint_action_law: soft limits from the compiled model)
};

class RobotController {
 public:
  explicit RobotController(const ControlSetup& s);

  // A round starts: the robot plays `seat` with method `m` behind filter `f`.
  void begin(const Method& m, int seat, std::shared_ptr<const filter::SafetyFilter> f, uint64_t seed);
  // One control step while running: proposes, filters, and writes the command.
  // `t`: seconds since the round started; `time_left_frac`: 1 at start, 0 at time out.
  // `closing_ema`: both seats' closing-speed EMAs that decide the fault of the
  // referee's step on this state's successor (Referee::ema_after of this
  // state, by seat), as the filter observation shows them in simulation.
  void step(const sim::Measurement& robot, const game::PlayerState& human, double t,
            double time_left_frac, const std::array<double, 2>& closing_ema,
            s2c_lcm::robot_cmd_t& cmd);

  // Commands outside a round (mode and arrays; utime and seq are the caller's).
  void stand_up(s2c_lcm::robot_cmd_t& cmd) const;  // go2: MODE_STAND_UP; planar: stop
  void stand(s2c_lcm::robot_cmd_t& cmd);           // go2: hold the default pose; planar: stop
  void hold(s2c_lcm::robot_cmd_t& cmd) const;      // go2: hold the current targets; planar: stop
  static void damping(s2c_lcm::robot_cmd_t& cmd);  // MODE_DAMPING (the watchdog's safe stop)
  static void stop(s2c_lcm::robot_cmd_t& cmd);     // MODE_STOP (e-stop)

  int action_dim() const { return A_; }
  const std::vector<float>& proposed() const { return proposed_; }
  const std::vector<float>& executed() const { return executed_; }
  const filter::Decision& decision() const { return decision_; }
  const sim::Go2Joints& targets() const { return target_; }
  bool joint_level() const { return joint_level_; }

  // Non-finite actions since construction (all rounds; see the file comment).
  struct NonFiniteStats {
    int64_t proposals = 0;  // steps whose proposal had a NaN/Inf entry
    int64_t executed = 0;   // steps whose filter output had a NaN/Inf entry
    int64_t halts = 0;      // rounds halted (damping for the rest of the round)
  };
  const NonFiniteStats& nonfinite() const { return nonfinite_; }
  // This round was halted by a non-finite action: step() now writes damping.
  bool halted() const { return halted_; }

  // The bare policy (or script) and filter calls of step(), on the
  // observations step() built last (for `s2c bench console`'s reference).
  void propose_and_filter();

 private:
  void command_from_executed(s2c_lcm::robot_cmd_t& cmd);

  ControlSetup s_;
  bool joint_level_;  // the robot model acts through joint targets (RobotModel::joint_level)
  int A_, P_, F_;
  const Method* method_ = nullptr;  // owned by the MethodSet
  int seat_ = 0;
  std::shared_ptr<const filter::SafetyFilter> filter_;
  std::unique_ptr<filter::Scratch> fscratch_;
  std::unique_ptr<filter::StreamState> fstate_;
  policy::TaskPolicy::Scratch pscratch_;
  std::unique_ptr<sim::Strategy> strategy_;
  Rng rng_{1};
  std::vector<float> pobs_, fobs_, proposed_, executed_;
  std::vector<double> last_proposed_, last_executed_, action_d_;
  filter::Decision decision_;
  NonFiniteStats nonfinite_;
  bool halted_ = false;
  sim::Go2Joints target_{};
  // scripted
  const sim::Measurement* robot_m_ = nullptr;
  const game::PlayerState* human_ = nullptr;
  double t_ = 0;
};

}  // namespace s2c::console
