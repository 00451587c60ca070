#include "hardware/go2/dds_robot_port.h"

#include <algorithm>
#include <cmath>

#include "hardware/go2/crc.h"

namespace s2c::go2 {

Joints motor_torque(const JointCommand& c, const Joints& q_meas, const Joints& dq_meas,
                    const std::array<double, kJoints>& tau_limit) {
  Joints tau{};
  for (int i = 0; i < kJoints; ++i) {
    const size_t k = size_t(i);
    double t = c.tau[k];
    if (std::fabs(c.q[k]) < kPosStop) t += double(c.kp[k]) * (double(c.q[k]) - q_meas[k]);
    if (std::fabs(c.dq[k]) < kVelStop) t += double(c.kd[k]) * (double(c.dq[k]) - dq_meas[k]);
    if (!std::isfinite(t)) t = 0;
    tau[k] = float(std::clamp(t, -tau_limit[k], tau_limit[k]));
  }
  return tau;
}

JointCommand passive_command() {
  JointCommand c;
  c.q.fill(kPosStop);
  c.dq.fill(kVelStop);
  return c;
}

DdsRobotPort::DdsRobotPort(const DdsOptions& o, const JointMap& map)
    : map_(map), participant_(o) {
  cmd_reader_ = std::make_unique<DdsReader<LowCmd>>(participant_, lowcmd_descriptor(), kLowCmdTopic);
  state_writer_ =
      std::make_unique<DdsWriter<LowState>>(participant_, lowstate_descriptor(), kLowStateTopic);
}

DdsRobotPort::~DdsRobotPort() {
  cmd_reader_.reset();
  state_writer_.reset();
}

std::optional<JointCommand> DdsRobotPort::poll_command() {
  bool got = false;
  cmd_reader_->take([&](const LowCmd& f, const dds_sample_info_t&) {
    received_.fetch_add(1);
    if (!crc_ok(f)) {
      rejected_crc_.fetch_add(1);
      return;
    }
    accepted_.fetch_add(1);
    last_frame_ = f;
    got = true;
  });
  if (!got) return std::nullopt;
  return read_lowcmd(last_frame_, map_);
}

void DdsRobotPort::publish_state(const RobotSample& s) {
  LowState st;
  fill_lowstate(s, map_, st);
  if (state_writer_->write(st)) published_.fetch_add(1);
}

PortStats DdsRobotPort::stats() const {
  PortStats p;
  p.frames_received = received_.load();
  p.frames_accepted = accepted_.load();
  p.rejected_crc = rejected_crc_.load();
  p.states_published = published_.load();
  return p;
}

int DdsRobotPort::commanders() const { return cmd_reader_->matched(); }
int DdsRobotPort::listeners() const { return state_writer_->matched(); }

}  // namespace s2c::go2
