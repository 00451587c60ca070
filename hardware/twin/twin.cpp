#include "hardware/twin/twin.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "backend/base/error.h"
#include "backend/comm/messages.h"
#include "backend/console/console.h"
#include "backend/sim/robots/go2/go2.h"
#include "backend/sim/robots/go2walk/go2walk.h"
#include "backend/sim/robots/planar/planar.h"
#include "backend/sim/robots/registry.h"
#include "hardware/go2/dds_robot_port.h"
#include "hardware/go2/limits.h"
#include "hardware/go2/sport_dds.h"
#include "hardware/go2/sport_service.h"

namespace s2c::twin {
namespace {

int64_t wall_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

std::vector<std::array<double, 3>> read_track(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot read the replay track");
  std::vector<std::array<double, 3>> t;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream ss(line);
    std::array<double, 3> r{};
    if (!(ss >> r[0] >> r[1] >> r[2])) {
      if (t.empty() && n == 1) continue;  // header
      throw_input(path, "line " + std::to_string(n), line, "expected three numbers t, x, y");
    }
    std::string extra;
    if (ss >> extra) throw_input(path, "line " + std::to_string(n), line, "expected three columns t, x, y");
    if (!std::isfinite(r[0]) || !std::isfinite(r[1]) || !std::isfinite(r[2]))
      throw_input(path, "line " + std::to_string(n), line, "expected finite numbers");
    if (!t.empty() && r[0] <= t.back()[0])
      throw_input(path, "line " + std::to_string(n), line, "time must increase");
    t.push_back(r);
  }
  if (t.size() < 2) throw_input(path, "rows", std::to_string(t.size()), "expected at least two samples");
  return t;
}

Twin::Twin(const TwinSetup& s, comm::Bus& bus) : s_(s), bus_(bus), rng_(uint64_t(s.twin.seed)) {
  const auto model = sim::make_robot_model(s_.robot, s_.sim.robots);  // InputError for an unknown name
  if (!model->joint_level() && !model->velocity_limits())
    throw_input("config", "console.robot", s_.robot,
                "the twin simulates a robot the console drives (joint-level like go2, or velocity-commanded "
                "like go2walk and planar)");
  if (s_.sport && !s_.dds) throw_input("--sport", "sport", "true", "--sport needs --dds");
  if (s_.sport && s_.robot != "planar")
    throw_input("--sport", "console.robot", s_.robot,
                "in sport mode the console sends velocity commands (console.robot=planar); the "
                "twin's body is twin.sport_body");
  if (s_.dds && !s_.sport && !model->runs_on_hardware())
    throw_input("--dds", "console.robot", s_.robot, "the DDS interface is the Go2's (robot go2)");
  go2_ = model->joint_level();  // the Go2's low-level interface: joint targets, damping, stand-up
  if (s_.twin.human == "replay") {
    if (s_.twin.replay_file.empty())
      throw_input("config", "twin.replay_file", "", "human = replay needs a CSV track");
    track_ = read_track(s_.twin.replay_file);
  }
  strategy_ = make_human_strategy(s_.twin.human_strategy);

  sim::SimConfig sc = s_.sim;
  sc.player0 = s_.sport ? s_.twin.sport_body : s_.robot;
  walker_body_ = sc.player0 == "go2walk";
  // Move's velocity goes to the body, scaled by its limits.
  velocity_limits_ = walker_body_ ? sim::go2walk_limits(sc.robots.go2walk) : sc.robots.planar;
  sc.player1 = "human";
  sc.randomization.enabled = false;
  world_ = sim::World::build(sc, s_.rules);
  m_ = world_->model();
  d_ = mj_makeData(m_);
  if (!d_) throw std::runtime_error("twin: MuJoCo could not allocate mjData");
  dt_ = m_->opt.timestep;
  substeps_ = sc.substeps;
  robot_ = world_->robot(0).bind(m_, sim::World::prefix(0));
  human_ = world_->robot(1).bind(m_, sim::World::prefix(1));

  if (go2_) {
    go2_body_.bind(m_, sim::World::prefix(0));
    joint_cmd_ = go2::passive_command();
    if (s_.dds) {
      port_ = std::make_unique<go2::DdsRobotPort>(s_.dds_options);
    } else {
      core_ = std::make_unique<go2::Go2BridgeCore>(s_.go2_bridge, go2::go2_model_limits(sc, s_.rules));
    }
  }

  if (s_.sport) {
    sport_port_ = std::make_unique<go2::SportRobotPort>(s_.dds_options);
    // The walking body brings its own response; the planar one gets the
    // measured robot's lag and dead time.
    sport_ = std::make_unique<go2::SportService>(
        walker_body_ ? go2::SportServiceParams{0.0, 0.0}
                     : go2::SportServiceParams{s_.go2_bridge.sport.sim_latency_s,
                                               s_.go2_bridge.sport.sim_tau_s});
  }

  mj_resetData(m_, d_);
  place(0);
  mode_ = go2_ ? "damping" : "stopped";

  // With --dds the robot's commands come over DDS (the bridge turns ROBOT_CMD into rt/lowcmd).
  for (const char* ch : {comm::channel::kRobotCmd, comm::channel::kRoundEvent, comm::channel::kOperatorCmd})
    if (!((port_ || sport_port_) && std::string(ch) == comm::channel::kRobotCmd))
      subs_.push_back(bus_.subscribe_raw(ch, [this](const comm::RawMessage& m) { handle_raw(m); }));
}

Twin::~Twin() {
  stop();
  for (auto id : subs_) bus_.unsubscribe(id);
  if (d_) mj_deleteData(d_);
}

void Twin::handle_raw(const comm::RawMessage& m) {
  std::lock_guard<std::mutex> lock(in_mu_);
  if (m.channel == comm::channel::kRobotCmd) {
    s2c_lcm::robot_cmd_t c{};
    std::lock_guard<std::mutex> sl(stat_mu_);
    ++stats_.commands;
    if (comm::decode(m.data, m.size, c) != comm::DecodeStatus::ok) {
      ++stats_.commands_refused;
      return;
    }
    if (cmd_queue_.size() < 64) cmd_queue_.push_back(c);
  } else if (m.channel == comm::channel::kRoundEvent) {
    s2c_lcm::round_event_t e{};
    if (comm::decode(m.data, m.size, e) != comm::DecodeStatus::ok) return;
    if (e.kind == s2c_lcm::round_event_t::ARMED) {
      int seat = game::role_seat(e.robot_role, s_.rules.kind());
      if (seat >= 0 && s_.twin.place_on_arm) pending_place_ = seat;
      pending_active_ = false;
    } else if (e.kind == s2c_lcm::round_event_t::STARTED) {
      pending_active_ = true;
    } else if (e.kind == s2c_lcm::round_event_t::FINISHED || e.kind == s2c_lcm::round_event_t::ABORTED ||
               e.kind == s2c_lcm::round_event_t::ESTOP) {
      pending_active_ = false;
    }
  } else if (m.channel == comm::channel::kOperatorCmd) {
    s2c_lcm::operator_cmd_t c{};
    if (comm::decode(m.data, m.size, c) != comm::DecodeStatus::ok) return;
    if (c.command != s2c_lcm::operator_cmd_t::HUMAN_INPUT) return;
    if (!std::isfinite(c.human_cmd[0]) || !std::isfinite(c.human_cmd[1])) return;
    key_cmd_[0] = c.human_cmd[0];
    key_cmd_[1] = c.human_cmd[1];
    key_at_ = comm::Bus::monotonic_us();
    std::lock_guard<std::mutex> sl(stat_mu_);
    ++stats_.human_inputs;
  }
}

void Twin::place(int robot_seat) {
  robot_seat_ = robot_seat;
  human_seat_ = 1 - robot_seat;
  game::Pose2 rp = s_.rules.spawn(robot_seat_), hp = s_.rules.spawn(human_seat_);
  if (!track_.empty()) {
    hp.x = track_[0][1];
    hp.y = track_[0][2];
  }
  robot_->reset(nullptr, m_, d_, rp, {});
  human_->reset(nullptr, m_, d_, hp, {});
  for (int i = 0; i < m_->nv; ++i) d_->qvel[i] = 0;
  mj_forward(m_, d_);
  human_action_[0] = human_action_[1] = 0;
  planar_cmd_ = {0, 0, 0};
  strategy_->reset(rng_);
  robot_->measure(m_, d_, robot_meas_);
  human_->measure(m_, d_, human_meas_);
  std::lock_guard<std::mutex> sl(stat_mu_);
  ++stats_.resets;
}

void Twin::apply_robot(int64_t now) {
  std::vector<s2c_lcm::robot_cmd_t> cmds;
  {
    std::lock_guard<std::mutex> lock(in_mu_);
    cmds.swap(cmd_queue_);
  }
  int64_t refused = 0;
  // A velocity body takes its command once per control step, as in the
  // simulator it was trained in (the walker runs its gait controller and its
  // residual policy at each new command: 50 Hz, not at every physics step).
  const bool control_step = steps_ % substeps_ == 0;
  if (go2_) {
    go2::Joints q{}, dq{};
    go2_body_.read_joints(d_, q, dq);
    if (port_) {
      if (auto c = port_->poll_command()) joint_cmd_ = *c;
    } else {
      core_->on_state(q, dq, now);
      for (const auto& c : cmds)
        if (!core_->on_command(c, now)) ++refused;
      if (auto f = core_->tick(now)) joint_cmd_ = *f;
    }
    tau_ = go2_body_.apply(joint_cmd_, m_, d_);
  } else if (sport_port_) {
    // The sport service: calls answered, Move -> the velocity the body follows.
    const double t = double(steps_) * dt_;
    std::vector<go2::SportCall> calls = sport_port_->poll();
    for (const auto& c : calls)
      if (auto code = sport_->on_call(c, t)) sport_port_->respond(c, *code);
    const go2::SportVelocity v = sport_->velocity(t);
    sim::PlanarCommand pc{v.vx, v.vy, v.vyaw};
    double a[3];
    sim::planar_action(velocity_limits_, pc, a);
    if (control_step) robot_->set_action(a);
    std::lock_guard<std::mutex> sl(stat_mu_);
    stats_.commands += int64_t(calls.size());
    for (auto& c : calls) sport_log_.push_back(std::move(c));
    sport_v_ = {v.vx, v.vy, v.vyaw};
  } else {
    for (const auto& c : cmds) {
      bool finite = std::isfinite(c.dq[0]) && std::isfinite(c.dq[1]) && std::isfinite(c.dq[2]);
      if (c.mode == s2c_lcm::robot_cmd_t::MODE_VELOCITY && finite) {
        planar_cmd_ = {c.dq[0], c.dq[1], c.dq[2]};
      } else if (c.mode == s2c_lcm::robot_cmd_t::MODE_DAMPING || c.mode == s2c_lcm::robot_cmd_t::MODE_STOP) {
        planar_cmd_ = {0, 0, 0};
      } else {
        ++refused;
        planar_cmd_ = {0, 0, 0};
      }
      planar_cmd_at_ = now;
    }
    if (planar_cmd_at_ < 0 || double(now - planar_cmd_at_) * 1e-6 > s_.twin.cmd_timeout_s)
      planar_cmd_ = {0, 0, 0};
    sim::PlanarCommand pc{planar_cmd_[0], planar_cmd_[1], planar_cmd_[2]};
    double a[3];
    sim::planar_action(velocity_limits_, pc, a);
    if (control_step) robot_->set_action(a);
  }
  if (refused || !cmds.empty()) {
    std::lock_guard<std::mutex> sl(stat_mu_);
    stats_.commands_refused += refused;
  }
}

void Twin::human_action(double t) {
  double a[2] = {0, 0};
  const double vmax = s_.sim.robots.human.max_speed;
  if (s_.twin.human == "keyboard") {
    std::lock_guard<std::mutex> lock(in_mu_);
    if (key_at_ >= 0 && double(comm::Bus::monotonic_us() - key_at_) * 1e-6 <= s_.twin.keyboard_timeout_s) {
      a[0] = key_cmd_[0] / vmax;
      a[1] = key_cmd_[1] / vmax;
    }
  } else if (human_active_ && s_.twin.human == "scripted") {
    sim::StrategyInput in{&s_.rules, human_seat_, &human_meas_.planar, &robot_meas_.planar, t,
                          std::min(s_.twin.human_speed, vmax)};
    sim::StrategyOutput out = strategy_->act(in, rng_);
    sim::strategy_action(world_->robot(1), human_meas_, out, a);
  } else if (human_active_ && s_.twin.human == "replay") {
    auto at = [&](double tt, double* p) {
      if (tt <= track_.front()[0]) {
        p[0] = track_.front()[1];
        p[1] = track_.front()[2];
        return;
      }
      if (tt >= track_.back()[0]) {
        p[0] = track_.back()[1];
        p[1] = track_.back()[2];
        return;
      }
      auto it = std::upper_bound(track_.begin(), track_.end(), tt,
                                 [](double v, const std::array<double, 3>& r) { return v < r[0]; });
      const auto& b = *it;
      const auto& q = *(it - 1);
      double w = (tt - q[0]) / (b[0] - q[0]);
      p[0] = q[1] + w * (b[1] - q[1]);
      p[1] = q[2] + w * (b[2] - q[2]);
    };
    const double h = s_.rules.control_dt;
    double t_rel = t + track_.front()[0];
    double p0[2], p1[2];
    at(t_rel, p0);
    at(t_rel + h, p1);
    double vx = (p1[0] - p0[0]) / h + s_.twin.replay_gain * (p0[0] - human_meas_.planar.pos.x);
    double vy = (p1[1] - p0[1]) / h + s_.twin.replay_gain * (p0[1] - human_meas_.planar.pos.y);
    a[0] = vx / vmax;
    a[1] = vy / vmax;
  }
  human_->set_action(a);
  human_action_[0] = a[0];
  human_action_[1] = a[1];
}

void Twin::step() {
  const int64_t now = comm::Bus::monotonic_us();
  {
    std::optional<int> place_seat;
    std::optional<bool> active;
    {
      std::lock_guard<std::mutex> lock(in_mu_);
      place_seat.swap(pending_place_);
      active.swap(pending_active_);
    }
    if (place_seat) place(*place_seat);
    if (active) {
      human_active_ = *active;
      if (human_active_) {
        human_t0_ = steps_;
        strategy_->reset(rng_);
      }
    }
  }
  const int sub = int(steps_ % substeps_);
  if (sub == 0) {
    robot_->measure(m_, d_, robot_meas_);
    human_->measure(m_, d_, human_meas_);
    human_action(double(steps_ - human_t0_) * dt_);
  }
  apply_robot(now);
  if (!go2_) robot_->before_substep(m_, d_, sub);
  human_->before_substep(m_, d_, sub);
  mj_step(m_, d_);
  ++steps_;

  const double t = double(steps_) * dt_;
  const int64_t wall = wall_us();
  // ROBOT_STATE / rt/lowstate and TRACKER_POSE when due (rates by accumulation).
  const double robot_period = 1.0 / s_.twin.robot_hz, tracker_period = 1.0 / s_.twin.tracker_hz;
  if (t + 1e-9 >= robot_next_) {
    robot_next_ += robot_period;
    if (robot_next_ < t) robot_next_ = t + robot_period;
    publish_robot_state(now, wall);
  }
  if (t + 1e-9 >= tracker_next_) {
    tracker_next_ += tracker_period;
    if (tracker_next_ < t) tracker_next_ = t + tracker_period;
    publish_trackers(now, wall);
  }
  flush(now);

  robot_->measure(m_, d_, robot_meas_);
  human_->measure(m_, d_, human_meas_);
  std::lock_guard<std::mutex> sl(stat_mu_);
  stats_.steps = steps_;
  stats_.sim_time = t;
  robot_truth_ = robot_meas_.planar;
  human_truth_ = human_meas_.planar;
  if (go2_) {
    mode_ = core_ ? go2::mode_name(core_->mode()) : "dds";
  } else if (sport_) {
    mode_ = "sport " + std::to_string(int(sport_->mode_code()));
  } else {
    mode_ = planar_cmd_[0] == 0 && planar_cmd_[1] == 0 && planar_cmd_[2] == 0 ? "stopped" : "velocity";
  }
}

void Twin::publish_robot_state(int64_t now, int64_t wall) {
  const bool drop = !robot_stream_.load() || rng_.uniform() < s_.twin.robot_dropout;
  if (drop) {
    std::lock_guard<std::mutex> sl(stat_mu_);
    ++stats_.dropped;
    return;
  }
  sim::Measurement& rm = robot_meas_;
  robot_->measure(m_, d_, rm);
  go2::RobotSample smp;
  if (go2_) {
    go2_body_.measure(m_, d_, tau_, smp);
  } else {  // a planar stand-in: its pose as the IMU would see it, no joints
    for (int k = 0; k < 4; ++k) smp.quaternion[size_t(k)] = float(rm.quat[k]);
    for (int k = 0; k < 3; ++k) smp.gyroscope[size_t(k)] = float(rm.ang_vel_body[k]);
    double R[9];
    mju_quat2Mat(R, rm.quat);
    const double f[3] = {-m_->opt.gravity[0], -m_->opt.gravity[1], -m_->opt.gravity[2]};
    for (int r = 0; r < 3; ++r)
      smp.accelerometer[size_t(r)] = float(R[0 + r] * f[0] + R[3 + r] * f[1] + R[6 + r] * f[2]);
    smp.rpy[0] = float(std::atan2(R[7], R[8]));
    smp.rpy[1] = float(std::asin(std::clamp(-R[6], -1.0, 1.0)));
    smp.rpy[2] = float(std::atan2(R[3], R[0]));
  }
  smp.tick = uint32_t(steps_);
  smp.power_v = float(s_.go2_bridge.sim_port.power_v);
  {
    std::lock_guard<std::mutex> sl(stat_mu_);
    ++stats_.robot_states;
  }
  if (port_) {  // --dds: the robot's own interface, no latency queue (the driver adds its own)
    port_->publish_state(smp);
    return;
  }
  if (sport_port_) {  // --sport: the service's state, odometry = world frame
    go2::SportModeState st{};
    const double t = double(steps_) * dt_;
    st.stamp.sec = int32_t(t);
    st.stamp.nanosec = uint32_t((t - std::floor(t)) * 1e9);
    for (int k = 0; k < 4; ++k) st.imu_state.quaternion[k] = smp.quaternion[size_t(k)];
    for (int k = 0; k < 3; ++k) {
      st.imu_state.gyroscope[k] = smp.gyroscope[size_t(k)];
      st.imu_state.accelerometer[k] = smp.accelerometer[size_t(k)];
      st.imu_state.rpy[k] = smp.rpy[size_t(k)];
    }
    st.mode = sport_->mode_code();
    st.position[0] = float(rm.planar.pos.x);
    st.position[1] = float(rm.planar.pos.y);
    st.position[2] = float(rm.planar.height);
    st.body_height = float(rm.planar.height);
    st.velocity[0] = float(rm.planar.vel.x);
    st.velocity[1] = float(rm.planar.vel.y);
    st.yaw_speed = float(rm.planar.yaw_rate);
    sport_port_->publish_state(st);
    return;
  }
  s2c_lcm::robot_state_t st{};
  st.utime = wall;
  st.tick = int64_t(smp.tick);
  for (int i = 0; i < 12; ++i) {
    st.q[i] = smp.q[size_t(i)];
    st.dq[i] = smp.dq[size_t(i)];
    st.tau_est[i] = smp.tau_est[size_t(i)];
  }
  for (int k = 0; k < 4; ++k) st.quaternion[k] = smp.quaternion[size_t(k)];
  for (int k = 0; k < 3; ++k) {
    st.gyroscope[k] = smp.gyroscope[size_t(k)];
    st.accelerometer[k] = smp.accelerometer[size_t(k)];
  }
  for (int l = 0; l < 4; ++l) st.foot_force[l] = smp.foot_force[size_t(l)];
  st.battery_voltage = smp.power_v;
  st.mode = core_ ? core_->robot_state_mode() : int8_t(0);
  out_robot_.push_back({now + int64_t(s_.twin.robot_latency_ms * 1e3), comm::channel::kRobotState,
                        comm::encode(st)});
}

void Twin::publish_trackers(int64_t now, int64_t wall) {
  const int64_t due = now + int64_t(s_.twin.tracker_latency_ms * 1e3);
  const struct {
    const sim::Measurement* m;
    const std::string* id;
  } trackers[2] = {{&robot_meas_, &s_.robot_tracker}, {&human_meas_, &s_.human_tracker}};
  robot_->measure(m_, d_, robot_meas_);
  human_->measure(m_, d_, human_meas_);
  for (const auto& tr : trackers) {
    if (!tracker_stream_.load() || rng_.uniform() < s_.twin.tracker_dropout) {
      std::lock_guard<std::mutex> sl(stat_mu_);
      ++stats_.dropped;
      continue;
    }
    s2c_lcm::tracker_pose_t p{};
    p.utime = wall;
    p.tracker_id = *tr.id;
    const double sn = s_.twin.tracker_noise_m;
    p.position[0] = float(tr.m->planar.pos.x + sn * rng_.normal());
    p.position[1] = float(tr.m->planar.pos.y + sn * rng_.normal());
    p.position[2] = float(tr.m->planar.height + sn * rng_.normal());
    // Heading noise: a small extra rotation about world z.
    double noise[4], q[4];
    double yaw_n = s_.twin.tracker_noise_rad * rng_.normal();
    noise[0] = std::cos(0.5 * yaw_n);
    noise[1] = noise[2] = 0;
    noise[3] = std::sin(0.5 * yaw_n);
    mju_mulQuat(q, noise, tr.m->quat);
    mju_normalize4(q);
    for (int k = 0; k < 4; ++k) p.orientation[k] = float(q[k]);
    p.valid = true;
    out_tracker_.push_back({due, comm::channel::kTrackerPose, comm::encode(p)});
    std::lock_guard<std::mutex> sl(stat_mu_);
    ++stats_.tracker_poses;
  }
}

void Twin::flush(int64_t now, bool all) {
  for (auto* q : {&out_robot_, &out_tracker_}) {
    while (!q->empty() && (all || q->front().due <= now)) {
      bus_.publish_raw(q->front().channel, q->front().bytes.data(), q->front().bytes.size());
      q->pop_front();
    }
  }
}

void Twin::run(const std::atomic<bool>& stop, double duration_s) {
  using clock = std::chrono::steady_clock;
  const auto dt = std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(dt_));
  auto next = clock::now();
  const int64_t end = duration_s > 0 ? steps_ + std::llround(duration_s / dt_)
                                     : std::numeric_limits<int64_t>::max();
  while (!stop.load() && steps_ < end) {
    step();
    next += dt;
    auto now = clock::now();
    if (now - next > std::chrono::milliseconds(50)) next = now;  // fell behind: do not burst
    std::this_thread::sleep_until(next);
  }
}

void Twin::start() {
  if (thread_.joinable()) return;
  thread_stop_.store(false);
  thread_ = std::thread([this] { run(thread_stop_); });
}

void Twin::stop() {
  thread_stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

TwinStats Twin::stats() const {
  std::lock_guard<std::mutex> sl(stat_mu_);
  return stats_;
}

game::PlayerState Twin::robot_truth() const {
  std::lock_guard<std::mutex> sl(stat_mu_);
  return robot_truth_;
}

game::PlayerState Twin::human_truth() const {
  std::lock_guard<std::mutex> sl(stat_mu_);
  return human_truth_;
}

std::vector<go2::SportCall> Twin::sport_calls() const {
  std::lock_guard<std::mutex> sl(stat_mu_);
  return sport_log_;
}

std::array<double, 3> Twin::sport_velocity() const {
  std::lock_guard<std::mutex> sl(stat_mu_);
  return sport_v_;
}

std::string Twin::robot_mode() const {
  std::lock_guard<std::mutex> sl(stat_mu_);
  return mode_;
}

}  // namespace s2c::twin
