#include "hardware/go2/sim_port.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

#include "backend/base/error.h"
#include "backend/sim/robots/go2/go2.h"

namespace s2c::go2 {
namespace {

int need(const mjModel* m, int type, const std::string& name) {
  int id = mj_name2id(m, type, name.c_str());
  if (id < 0) throw std::runtime_error("go2 sim port: model has no '" + name + "'");
  return id;
}

}  // namespace

Go2SimPortConfig Go2SimPort::checked(const Go2SimPortConfig& cfg, const game::Rules& rules) {
  const double ratio = rules.control_dt / cfg.physics_dt;
  if (std::fabs(ratio - std::round(ratio)) > 1e-6 || std::round(ratio) < 1)
    throw_input("config", "go2_bridge.sim_port.physics_dt", std::to_string(cfg.physics_dt),
                "expected a divisor of game.control_dt = " + std::to_string(rules.control_dt));
  return cfg;
}

std::shared_ptr<const sim::World> Go2SimPort::build_world(const Go2SimPortConfig& cfg,
                                                          sim::SimConfig s,
                                                          const game::Rules& rules) {
  s.player0 = "go2";
  s.physics_dt = cfg.physics_dt;
  s.substeps = int(std::round(rules.control_dt / cfg.physics_dt));
  s.randomization.enabled = false;
  return sim::World::build(s, rules);
}

// Every input is checked (config, world) before port_ opens DDS.
Go2SimPort::Go2SimPort(const DdsOptions& dds, const Go2SimPortConfig& cfg, sim::SimConfig s,
                       const game::Rules& rules)
    : cfg_(checked(cfg, rules)), world_(build_world(cfg_, s, rules)), port_(dds) {
  const mjModel* m = world_->model();
  d_ = mj_makeData(m);
  if (!d_) throw std::runtime_error("go2 sim port: MuJoCo could not allocate mjData");

  const std::string P = sim::World::prefix(0);
  const auto& names = sim::go2_joint_names();
  for (int i = 0; i < kJoints; ++i) {
    int j = need(m, mjOBJ_JOINT, P + names[size_t(i)]);
    qadr_[size_t(i)] = m->jnt_qposadr[j];
    dadr_[size_t(i)] = m->jnt_dofadr[j];
    std::string joint = names[size_t(i)];
    act_[size_t(i)] = need(m, mjOBJ_ACTUATOR, P + joint.substr(0, joint.size() - 6));  // "_joint"
    tau_limit_[size_t(i)] = m->actuator_ctrlrange[2 * act_[size_t(i)] + 1];
  }
  int root = need(m, mjOBJ_JOINT, P + "root");
  qroot_ = m->jnt_qposadr[root];
  vroot_ = m->jnt_dofadr[root];
  const char* legs[4] = {"FL", "FR", "RL", "RR"};
  for (int l = 0; l < 4; ++l) foot_[size_t(l)] = need(m, mjOBJ_GEOM, P + legs[l] + "_foot");
  floor_ = mj_name2id(m, mjOBJ_GEOM, "floor");

  // Place both players with their own reset (player 1 parked out of the way).
  mj_resetData(m, d_);
  for (int p = 0; p < 2; ++p) {
    auto robot = world_->robot(p).bind(m, sim::World::prefix(p));
    game::Pose2 pose{cfg.spawn_x + (p == 0 ? 0.0 : 3.0), cfg.spawn_y, cfg.spawn_yaw};
    robot->reset(nullptr, m, d_, pose, sim::RobotRandomization{});
  }
  mj_forward(m, d_);
  // Passive pre-roll: a released Go2 lies down.
  const int64_t settle = int64_t(std::llround(cfg.settle_s / cfg.physics_dt));
  for (int64_t k = 0; k < settle; ++k) {
    for (int u = 0; u < m->nu; ++u) d_->ctrl[u] = 0;
    mj_step(m, d_);
  }
  state_every_ = std::max<int64_t>(1, std::llround(1.0 / (cfg.state_hz * cfg.physics_dt)));
  applied_ = passive_command();
  height_ = d_->qpos[qroot_ + 2];
}

Go2SimPort::~Go2SimPort() {
  if (d_) mj_deleteData(d_);
}

void Go2SimPort::measure(RobotSample& s, const Joints& tau) const {
  const mjModel* m = world_->model();
  const double* q = d_->qpos + qroot_;
  const double* v = d_->qvel + vroot_;
  for (int k = 0; k < 4; ++k) s.quaternion[size_t(k)] = float(q[3 + k]);
  for (int k = 0; k < 3; ++k) s.gyroscope[size_t(k)] = float(v[3 + k]);  // body frame
  double R[9];
  mju_quat2Mat(R, q + 3);
  // Specific force in the body frame: R^T (a_world - g).
  const double* a = d_->qacc + vroot_;
  const double f[3] = {a[0] - m->opt.gravity[0], a[1] - m->opt.gravity[1], a[2] - m->opt.gravity[2]};
  for (int r = 0; r < 3; ++r)
    s.accelerometer[size_t(r)] = float(R[0 + r] * f[0] + R[3 + r] * f[1] + R[6 + r] * f[2]);
  s.rpy[0] = float(std::atan2(R[7], R[8]));
  s.rpy[1] = float(std::asin(std::clamp(-R[6], -1.0, 1.0)));
  s.rpy[2] = float(std::atan2(R[3], R[0]));
  for (int i = 0; i < kJoints; ++i) {
    s.q[size_t(i)] = float(d_->qpos[qadr_[size_t(i)]]);
    s.dq[size_t(i)] = float(d_->qvel[dadr_[size_t(i)]]);
    s.tau_est[size_t(i)] = tau[size_t(i)];
  }
  std::array<double, 4> force{};
  for (int c = 0; c < d_->ncon; ++c) {
    const mjContact& con = d_->contact[c];
    for (int l = 0; l < 4; ++l)
      if ((con.geom1 == foot_[size_t(l)] && con.geom2 == floor_) ||
          (con.geom2 == foot_[size_t(l)] && con.geom1 == floor_)) {
        mjtNum cf[6];
        mj_contactForce(m, d_, c, cf);
        force[size_t(l)] += std::fabs(cf[0]);
      }
  }
  for (int l = 0; l < 4; ++l)
    s.foot_force[size_t(l)] = int16_t(std::clamp(std::lround(force[size_t(l)]), 0L, 32767L));
  s.tick = tick_;
  s.power_v = float(cfg_.power_v);
}

void Go2SimPort::step() {
  const mjModel* m = world_->model();
  JointCommand cmd;
  bool commanded;
  {
    std::lock_guard<std::mutex> lock(mu_);
    cmd = applied_;
    commanded = commanded_;
  }
  if (auto c = port_.poll_command()) {
    cmd = *c;
    commanded = true;
    last_cmd_step_ = steps_;
  } else if (cfg_.cmd_timeout_s > 0 && last_cmd_step_ >= 0 &&
             double(steps_ - last_cmd_step_) * cfg_.physics_dt > cfg_.cmd_timeout_s) {
    cmd = passive_command();
  }
  Joints q{}, dq{};
  for (int i = 0; i < kJoints; ++i) {
    q[size_t(i)] = float(d_->qpos[qadr_[size_t(i)]]);
    dq[size_t(i)] = float(d_->qvel[dadr_[size_t(i)]]);
  }
  const Joints tau = motor_torque(cmd, q, dq, tau_limit_);
  for (int u = 0; u < m->nu; ++u) d_->ctrl[u] = 0;
  for (int i = 0; i < kJoints; ++i) d_->ctrl[act_[size_t(i)]] = tau[size_t(i)];
  mj_step(m, d_);
  ++steps_;
  ++tick_;
  RobotSample s;
  const bool publish = steps_ % state_every_ == 0;
  if (publish) {
    measure(s, tau);
    port_.publish_state(s);
  }
  std::lock_guard<std::mutex> lock(mu_);
  applied_ = cmd;
  commanded_ = commanded;
  if (publish) sample_ = s;
  height_ = d_->qpos[qroot_ + 2];
  time_ = double(steps_) * cfg_.physics_dt;
}

void Go2SimPort::run(const std::atomic<bool>& stop, double duration_s) {
  using clock = std::chrono::steady_clock;
  const auto dt = std::chrono::duration_cast<clock::duration>(
      std::chrono::duration<double>(cfg_.physics_dt));
  auto next = clock::now();
  const int64_t end = duration_s > 0 ? steps_ + std::llround(duration_s / cfg_.physics_dt)
                                     : std::numeric_limits<int64_t>::max();
  while (!stop.load() && steps_ < end) {
    step();
    next += dt;
    auto now = clock::now();
    if (now - next > std::chrono::milliseconds(50)) next = now;  // fell behind: do not burst
    std::this_thread::sleep_until(next);
  }
}

double Go2SimPort::time() const {
  std::lock_guard<std::mutex> lock(mu_);
  return time_;
}
double Go2SimPort::trunk_height() const {
  std::lock_guard<std::mutex> lock(mu_);
  return height_;
}
JointCommand Go2SimPort::applied() const {
  std::lock_guard<std::mutex> lock(mu_);
  return applied_;
}
bool Go2SimPort::commanded() const {
  std::lock_guard<std::mutex> lock(mu_);
  return commanded_;
}
RobotSample Go2SimPort::sample() const {
  std::lock_guard<std::mutex> lock(mu_);
  return sample_;
}

}  // namespace s2c::go2
