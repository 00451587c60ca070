// A simulated Go2 behind the robot's own DDS interface: the backend/sim go2
// model (assets/robots/go2.xml) stepped in real time at the port's physics
// rate, driven by rt/lowcmd through the Go2 motor law
//   tau = tau_ff + kp (q - q_meas) + kd (dq - dq_meas)   (clamped to the motor limits)
// and reporting rt/lowstate — so `s2c go2-bridge` (and everything above it)
// runs end to end without hardware. `s2c go2-sim-port` runs one; the twin's
// --dds mode can embed one or use DdsRobotPort directly (dds_robot_port.h).
//
//   go2::Go2SimPort port(dds, cfg.go2_bridge.sim_port, cfg.sim, cfg.game);
//   std::thread t([&] { port.run(stop); });
//   ... port.trunk_height(), port.applied(), port.stats() ...
#pragma once

#include <mujoco/mujoco.h>

#include <atomic>
#include <memory>
#include <mutex>

#include "backend/game/rules.h"
#include "backend/sim/config.h"
#include "backend/sim/world.h"
#include "hardware/go2/config.h"
#include "hardware/go2/dds_robot_port.h"
#include "hardware/go2/sim_body.h"

namespace s2c::go2 {

class Go2SimPort {
 public:
  // Builds the world with player 0 = go2 at the spawn pose (player 1, if any,
  // parked 3 m away) and lets it settle passively for settle_s. Throws
  // InputError for a physics_dt that does not divide game.control_dt.
  Go2SimPort(const DdsOptions& dds, const Go2SimPortConfig& cfg, sim::SimConfig sim,
             const game::Rules& rules);
  ~Go2SimPort();
  Go2SimPort(const Go2SimPort&) = delete;
  Go2SimPort& operator=(const Go2SimPort&) = delete;

  // One physics step: the newest good rt/lowcmd frame, the motor law, mj_step,
  // and an rt/lowstate frame when one is due.
  void step();
  // Steps in real time until `stop` is set or `duration_s` (> 0) of
  // simulated time has passed.
  void run(const std::atomic<bool>& stop, double duration_s = 0);

  // Snapshots, safe from any thread.
  double time() const;          // simulated seconds since serving started
  double trunk_height() const;  // m
  JointCommand applied() const; // the command in force (model order)
  bool commanded() const;       // a good frame has arrived
  RobotSample sample() const;   // the last state published
  PortStats stats() const { return port_.stats(); }
  DdsRobotPort& port() { return port_; }

 private:
  static Go2SimPortConfig checked(const Go2SimPortConfig& cfg, const game::Rules& rules);
  static std::shared_ptr<const sim::World> build_world(const Go2SimPortConfig& cfg,
                                                       sim::SimConfig s, const game::Rules& rules);
  void measure(RobotSample& s, const Joints& tau) const;

  Go2SimPortConfig cfg_;
  std::shared_ptr<const sim::World> world_;
  mjData* d_ = nullptr;
  DdsRobotPort port_;
  Go2SimBody body_;
  int64_t steps_ = 0, state_every_ = 1;
  int64_t last_cmd_step_ = -1;
  uint32_t tick_ = 0;

  mutable std::mutex mu_;
  JointCommand applied_;
  bool commanded_ = false;
  RobotSample sample_;
  double height_ = 0, time_ = 0;
};

}  // namespace s2c::go2
