#include "hardware/go2/sim_port.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

#include "backend/base/error.h"
#include "backend/sim/robots/go2/go2.h"

namespace s2c::go2 {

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

  body_.bind(m, sim::World::prefix(0));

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
  height_ = d_->qpos[body_.qroot() + 2];
}

Go2SimPort::~Go2SimPort() {
  if (d_) mj_deleteData(d_);
}

void Go2SimPort::measure(RobotSample& s, const Joints& tau) const {
  body_.measure(world_->model(), d_, tau, s);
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
  const Joints tau = body_.apply(cmd, m, d_);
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
  height_ = d_->qpos[body_.qroot() + 2];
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
