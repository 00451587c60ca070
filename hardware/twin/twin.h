// The simulated twin: a MuJoCo stand-in for the robot, the trackers and the
// human that speaks exactly the hardware messages, so every console path runs
// without hardware (`s2c twin`, or in-process with `s2c console --twin`).
//
//   robot   consumes ROBOT_CMD, publishes ROBOT_STATE at robot_hz.
//           go2: the Go2 driver's own logic (hardware/go2 Go2BridgeCore:
//           modes, stand-up, watchdogs, limits) feeding the Go2 motor law;
//           planar: MODE_VELOCITY commands (robot_cmd_t.lcm), anything else
//           or silence for cmd_timeout_s stops it.
//           --dds (go2): instead serves rt/lowstate and consumes rt/lowcmd
//           (CRC-checked) through go2::DdsRobotPort, as the real robot does;
//           `s2c go2-bridge` then carries ROBOT_CMD / ROBOT_STATE.
//           --dds --sport (console robot planar): serves the Go2's sport
//           mode instead (go2::SportRobotPort, go2::SportService): answers
//           the calls on rt/api/sport/request and publishes
//           rt/sportmodestate at robot_hz. Move drives twin.sport_body: the
//           walking go2 (go2walk, the default: the walker's own response)
//           or the planar stand-in through a first-order lag with a dead
//           time (go2_bridge.sport.sim_tau_s, sim_latency_s);
//           `s2c go2-bridge --mode sport` carries ROBOT_CMD / ROBOT_STATE.
//   trackers publishes TRACKER_POSE for the robot's and the human's tracker
//           at tracker_hz, with position/heading noise, dropout and latency.
//   human   a planar body with human limits (sim/robots/human), driven by a
//           scripted strategy (sim/scripted.h), by keyboard/gamepad
//           (OPERATOR_CMD HUMAN_INPUT, world-frame m/s), or by replaying a
//           CSV track (t, x, y).
//
// It listens to ROUND_EVENT: ARMED puts both players at their spawns for the
// armed role (a replayed human at its track's start) and holds the human
// still; STARTED sets the scripted/replayed human going; FINISHED, ABORTED and
// ESTOP stop it. Inputs are raw subscriptions decoded here (not counted in the
// bus's link health, so an in-process twin never shows in the console's).
//
// Threads: step() / run() on one thread; the bus handlers (any thread) only
// queue what arrived.
#pragma once

#include <mujoco/mujoco.h>

#include <atomic>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "backend/base/config.h"
#include "backend/base/rng.h"
#include "backend/comm/bus.h"
#include "backend/game/rules.h"
#include "backend/sim/config.h"
#include "backend/sim/robots/planar/planar.h"
#include "backend/sim/scripted.h"
#include "backend/sim/world.h"
#include "hardware/go2/bridge_core.h"
#include "hardware/go2/config.h"
#include "hardware/go2/dds.h"
#include "hardware/go2/sim_body.h"
#include "hardware/go2/sport_types.h"
#include "hardware/twin/config.h"

namespace s2c::go2 {
class DdsRobotPort;
class SportRobotPort;
class SportService;
}

namespace s2c::twin {

struct TwinSetup {
  TwinConfig twin;
  game::Rules rules;
  sim::SimConfig sim;
  std::string robot = "go2";          // the console's robot model (console.robot)
  std::string robot_tracker = "robot";  // tracker ids (console.robot_tracker / human_tracker)
  std::string human_tracker = "human";
  go2::Go2BridgeConfig go2_bridge;    // go2 over LCM: the driver logic built in
  bool dds = false;                   // go2: serve the robot's DDS interface instead
  bool sport = false;                 // with dds: serve sport mode (body: twin.sport_body)
  go2::DdsOptions dds_options;
};

struct TwinStats {
  int64_t steps = 0;                // physics steps
  int64_t robot_states = 0;         // ROBOT_STATE (or rt/lowstate) published
  int64_t tracker_poses = 0;        // TRACKER_POSE published
  int64_t dropped = 0;              // samples lost on purpose (dropout, cut streams)
  int64_t commands = 0;             // ROBOT_CMD received (none with --dds: the driver's frames come over DDS)
  int64_t commands_refused = 0;     // malformed, or refused by the robot's logic
  int64_t human_inputs = 0;         // HUMAN_INPUT received
  int64_t resets = 0;               // placements on ARMED
  double sim_time = 0;              // simulated seconds
};

// Reads a replay track: CSV with columns t, x, y (a header line allowed, time
// strictly increasing). InputError naming the file and line.
std::vector<std::array<double, 3>> read_track(const std::string& path);

class Twin {
 public:
  // InputError for bad settings (unknown strategy, unreadable replay file, a
  // robot the twin cannot simulate, --dds with a planar robot).
  Twin(const TwinSetup& s, comm::Bus& bus);
  ~Twin();
  Twin(const Twin&) = delete;
  Twin& operator=(const Twin&) = delete;

  // One physics step (and whatever messages fall due).
  void step();
  // Steps in real time until `stop` (or duration_s of simulated time, > 0).
  void run(const std::atomic<bool>& stop, double duration_s = 0);
  // run() on a thread of its own / stop it.
  void start();
  void stop();

  // Test hooks: cut or restore the robot's state stream or the trackers.
  void set_robot_stream(bool on) { robot_stream_.store(on); }
  void set_tracker_stream(bool on) { tracker_stream_.store(on); }

  TwinStats stats() const;
  // Ground truth (any thread).
  game::PlayerState robot_truth() const;
  game::PlayerState human_truth() const;
  std::string robot_mode() const;  // go2 driver mode name, or "velocity" / "stopped"
  // --sport: every call the sport service received, in order (any thread).
  std::vector<go2::SportCall> sport_calls() const;
  // --sport: the velocity the service asks of the body now (body frame).
  std::array<double, 3> sport_velocity() const;

 private:
  struct Outgoing {
    int64_t due;
    const char* channel;
    std::vector<uint8_t> bytes;
  };
  void handle_raw(const comm::RawMessage& m);
  void place(int robot_seat);
  void apply_robot(int64_t now_mono);
  void human_action(double t);
  void publish_robot_state(int64_t now_mono, int64_t now_wall);
  void publish_trackers(int64_t now_mono, int64_t now_wall);
  void flush(int64_t now_mono, bool all = false);
  void measure_go2(int64_t now_wall);

  TwinSetup s_;
  comm::Bus& bus_;
  std::shared_ptr<const sim::World> world_;
  const mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
  std::unique_ptr<sim::Robot> robot_, human_;
  bool go2_ = false;
  bool walker_body_ = false;         // --sport on the walking go2
  sim::PlanarParams velocity_limits_;  // what a velocity command is scaled by
  int substeps_ = 4;
  double dt_ = 0.005;
  Rng rng_;

  // go2
  std::unique_ptr<go2::Go2BridgeCore> core_;
  std::unique_ptr<go2::DdsRobotPort> port_;
  go2::JointCommand joint_cmd_{};
  go2::Go2SimBody go2_body_;  // when the robot is a go2
  std::array<float, 12> tau_{};
  // sport (planar body)
  std::unique_ptr<go2::SportRobotPort> sport_port_;
  std::unique_ptr<go2::SportService> sport_;
  std::vector<go2::SportCall> sport_log_;  // guarded by stat_mu_
  std::array<double, 3> sport_v_{};        // guarded by stat_mu_
  // planar
  std::array<double, 3> planar_cmd_{};
  int64_t planar_cmd_at_ = -1;

  // human
  std::unique_ptr<sim::Strategy> strategy_;
  std::vector<std::array<double, 3>> track_;
  double human_action_[2] = {0, 0};
  bool human_active_ = false;
  int64_t human_t0_ = 0;
  int human_seat_ = 1, robot_seat_ = 0;
  sim::Measurement robot_meas_, human_meas_;

  // inputs (queued by handlers)
  mutable std::mutex in_mu_;
  std::vector<s2c_lcm::robot_cmd_t> cmd_queue_;
  std::optional<int> pending_place_;
  std::optional<bool> pending_active_;
  double key_cmd_[2] = {0, 0};
  int64_t key_at_ = -1;

  // outputs
  std::deque<Outgoing> out_robot_, out_tracker_;
  int64_t steps_ = 0;
  double robot_next_ = 0, tracker_next_ = 0;  // simulated time of the next sample
  std::atomic<bool> robot_stream_{true}, tracker_stream_{true};

  mutable std::mutex stat_mu_;
  TwinStats stats_;
  game::PlayerState robot_truth_, human_truth_;
  std::string mode_;

  std::vector<comm::Bus::SubscriptionId> subs_;
  std::atomic<bool> thread_stop_{false};
  std::thread thread_;
};

}  // namespace s2c::twin
