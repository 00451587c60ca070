// The robot's side of the Go2 low-level contract, for anything that stands
// in for the robot (the MuJoCo twin's --dds mode, Go2SimPort, tests): serves
// rt/lowstate and consumes rt/lowcmd exactly as the Go2 does, checking every
// frame's CRC and dropping (and counting) frames whose CRC is wrong.
//
// How a twin uses it, once per physics step:
//
//   go2::DdsRobotPort port({.iface = "lo", .domain = 0});
//   go2::JointCommand cmd = go2::passive_command();   // until a frame arrives
//   ...
//   if (auto c = port.poll_command()) cmd = *c;      // newest good frame, model order
//   tau = go2::motor_torque(cmd, q, dq, tau_limit);  // the Go2's motor law
//   ... step the physics ...
//   port.publish_state(sample);                      // model order in, SDK order out
//
// Go2SimPort (sim_port.h) is exactly this around the backend/sim go2 model.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>

#include "hardware/go2/dds.h"
#include "hardware/go2/frames.h"
#include "hardware/go2/unitree_types.h"

namespace s2c::go2 {

struct PortStats {
  int64_t frames_received = 0;  // every rt/lowcmd sample taken
  int64_t frames_accepted = 0;  // CRC right
  int64_t rejected_crc = 0;     // CRC wrong: dropped, as the firmware does
  int64_t states_published = 0;
};

// The Go2 motor law per joint, clamped to +-tau_limit:
//   tau = tau_ff + kp (q - q_meas) + kd (dq - dq_meas).
// Slots carrying the "no loop" sentinels (|q| >= 2.146e9 or |dq| >= 16000)
// drop that term, as the motors do.
Joints motor_torque(const JointCommand& c, const Joints& q_meas, const Joints& dq_meas,
                    const std::array<double, kJoints>& tau_limit);
// A command that applies no torque (what a released motor does).
JointCommand passive_command();

class DdsRobotPort {
 public:
  explicit DdsRobotPort(const DdsOptions& o, const JointMap& map = JointMap::standard());
  ~DdsRobotPort();

  // Takes every rt/lowcmd frame that arrived since the last call; frames with
  // a wrong CRC are counted and dropped. Returns the newest good frame in
  // model order, or nullopt when none arrived.
  std::optional<JointCommand> poll_command();
  // The newest good frame as it came off the wire (valid after poll_command
  // returned a command).
  const LowCmd& last_frame() const { return last_frame_; }
  // Publishes one rt/lowstate frame from a model-order sample.
  void publish_state(const RobotSample& s);

  PortStats stats() const;  // any thread
  int commanders() const;   // rt/lowcmd writers matched
  int listeners() const;    // rt/lowstate readers matched
  const JointMap& joints() const { return map_; }

 private:
  const JointMap& map_;
  DdsParticipant participant_;
  std::unique_ptr<DdsReader<LowCmd>> cmd_reader_;
  std::unique_ptr<DdsWriter<LowState>> state_writer_;
  LowCmd last_frame_{};
  std::atomic<int64_t> received_{0}, accepted_{0}, rejected_crc_{0}, published_{0};
};

}  // namespace s2c::go2
