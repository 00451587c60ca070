#include "hardware/go2/sport_bridge.h"

#include <chrono>
#include <cmath>
#include <thread>

namespace s2c::go2 {
namespace {

int64_t wall_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}
int64_t mono_us() { return comm::Bus::monotonic_us(); }

}  // namespace

s2c_lcm::robot_state_t robot_state_from_sport(const SportModeState& s, int64_t utime, int8_t mode) {
  s2c_lcm::robot_state_t m{};
  m.utime = utime;
  m.tick = int64_t(s.stamp.sec) * 1000 + int64_t(s.stamp.nanosec / 1000000u);
  const auto& imu = s.imu_state;
  for (int k = 0; k < 4; ++k) m.quaternion[k] = imu.quaternion[k];
  for (int k = 0; k < 3; ++k) {
    m.gyroscope[k] = imu.gyroscope[k];
    m.accelerometer[k] = imu.accelerometer[k];
  }
  for (int l = 0; l < 4; ++l) m.foot_force[l] = s.foot_force[l];
  // The service's velocity is in its odometry frame: into the body frame by
  // the IMU's yaw.
  const double yaw = imu.rpy[2], c = std::cos(yaw), sn = std::sin(yaw);
  m.dq[0] = float(c * s.velocity[0] + sn * s.velocity[1]);
  m.dq[1] = float(-sn * s.velocity[0] + c * s.velocity[1]);
  m.dq[2] = s.yaw_speed;
  m.mode = mode;
  return m;
}

SportBridge::SportBridge(const Go2BridgeOptions& o, const Go2BridgeConfig& cfg, comm::Bus& bus)
    : opt_(o), cfg_(cfg), bus_(bus), core_(cfg, wall_us()) {
  port_ = std::make_unique<SportClientPort>(o.dds, !o.dry_run);
  sub_ = bus_.subscribe<s2c_lcm::robot_cmd_t>(
      comm::channel::kRobotCmd, [this](const s2c_lcm::robot_cmd_t& m, const comm::MessageInfo&) {
        std::lock_guard<std::mutex> lock(core_mu_);
        return core_.on_command(m, mono_us(), wall_us());
      });
}

SportBridge::~SportBridge() {
  bus_.unsubscribe(sub_);
  port_.reset();
}

void SportBridge::take_states(int64_t now_us) {
  SportModeState newest{};
  bool good = false;
  int n = port_->take_states([&](const SportModeState& s) {
    std::lock_guard<std::mutex> lock(core_mu_);
    if (core_.on_state(s, now_us)) {
      newest = s;
      good = true;
    }
  });
  if (n == 0) return;
  int64_t published = 0;
  if (good && (last_state_pub_us_ < 0 ||
               double(now_us - last_state_pub_us_) >= 1e6 / cfg_.state_hz - 100.0)) {
    int8_t mode;
    {
      std::lock_guard<std::mutex> lock(core_mu_);
      mode = core_.robot_state_mode();
    }
    if (bus_.publish(comm::channel::kRobotState, robot_state_from_sport(newest, wall_us(), mode)))
      published = 1;
    last_state_pub_us_ = now_us;
  }
  std::lock_guard<std::mutex> lock(mu_);
  report_.states_received += n;
  report_.states_published += published;
}

bool SportBridge::wait_for_state(const std::atomic<bool>& stop) {
  const int64_t t0 = mono_us();
  const int64_t limit = int64_t(cfg_.startup_wait_s * 1e6);
  auto has = [&] {
    std::lock_guard<std::mutex> lock(core_mu_);
    return core_.has_state();
  };
  while (!stop.load() && mono_us() - t0 <= limit) {
    take_states(mono_us());
    if (has()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return has();
}

void SportBridge::one_tick(int64_t now_us, std::FILE* dry_out) {
  bus_.drain();
  take_states(now_us);
  std::vector<SportCall> calls;
  SportStats stats;
  SportMode mode;
  SportStopCause cause;
  {
    std::lock_guard<std::mutex> lock(core_mu_);
    calls = core_.tick(now_us);
    stats = core_.stats();
    mode = core_.mode();
    cause = core_.cause();
  }
  int64_t sent = 0, failed = 0, printed = 0;
  for (const SportCall& c : calls) {
    if (opt_.dry_run) {
      if (dry_out) {
        std::fprintf(dry_out, "dry-run call %s (api %lld, id %lld) %s\n", sport_api_name(c.api_id).c_str(),
                     (long long)c.api_id, (long long)c.id, c.parameter.c_str());
        ++printed;
      }
    } else if (port_->send(c)) {
      ++sent;
    } else {
      ++failed;
    }
  }
  if (dry_out && printed) std::fflush(dry_out);
  int64_t errors = 0;
  const auto replies = port_->take_replies();
  for (const auto& r : replies) {
    if (r.code == 0) continue;
    ++errors;
    if (reply_lines_.allow(now_us))
      std::fprintf(stderr, "s2c go2-bridge: sport call %s (id %lld) answered code %d\n",
                   sport_api_name(r.api_id).c_str(), (long long)r.id, int(r.code));
  }
  std::lock_guard<std::mutex> lock(mu_);
  report_.core = stats;
  report_.mode = mode;
  report_.cause = cause;
  report_.calls_sent += sent;
  report_.write_failures += failed;
  report_.calls_printed += printed;
  report_.replies += int64_t(replies.size());
  report_.reply_errors += errors;
}

void SportBridge::run(const std::atomic<bool>& stop, std::FILE* dry_out) {
  using clock = std::chrono::steady_clock;
  const auto period = std::chrono::duration_cast<clock::duration>(
      std::chrono::duration<double>(1.0 / cfg_.sport.tick_hz));
  const int64_t start = mono_us();
  auto loop = [&](auto keep_going) {
    auto next = clock::now();
    while (keep_going()) {
      one_tick(mono_us(), dry_out);
      next += period;
      auto now = clock::now();
      if (now - next > period) {
        next = now;
        std::lock_guard<std::mutex> lock(mu_);
        ++report_.overruns;
      }
      std::this_thread::sleep_until(next);
    }
  };
  const int64_t end = opt_.duration_s > 0 ? start + int64_t(opt_.duration_s * 1e6) : INT64_MAX;
  loop([&] { return !stop.load() && mono_us() < end; });
  // Leaving: StopMove, then Damp, whatever the console last asked.
  {
    std::lock_guard<std::mutex> lock(core_mu_);
    core_.shutdown(mono_us());
  }
  const int64_t exit_end =
      mono_us() + int64_t((cfg_.sport.damp_delay_s + std::max(cfg_.exit_damping_s, 0.05)) * 1e6);
  loop([&] {
    std::lock_guard<std::mutex> lock(core_mu_);
    return !core_.idle_queue() && mono_us() < exit_end;
  });
  one_tick(mono_us(), dry_out);  // replies to the last calls, the final counters
}

SportBridgeReport SportBridge::report() const {
  std::lock_guard<std::mutex> lock(mu_);
  return report_;
}

int SportBridge::listeners() const { return port_->listeners(); }

}  // namespace s2c::go2
