#include "hardware/go2/bridge.h"

#include <chrono>
#include <cinttypes>
#include <thread>

#include "hardware/go2/frames.h"

namespace s2c::go2 {
namespace {

int64_t wall_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}
int64_t mono_us() { return comm::Bus::monotonic_us(); }

}  // namespace

Go2Bridge::Go2Bridge(const Go2BridgeOptions& o, const Go2BridgeConfig& cfg,
                     const Go2Limits& limits, comm::Bus& bus)
    : opt_(o), cfg_(cfg), bus_(bus), core_(cfg, limits) {
  participant_ = std::make_unique<DdsParticipant>(o.dds);
  states_ = std::make_unique<DdsReader<LowState>>(*participant_, lowstate_descriptor(),
                                                  kLowStateTopic, 8);
  if (!o.dry_run)
    writer_ = std::make_unique<DdsWriter<LowCmd>>(*participant_, lowcmd_descriptor(), kLowCmdTopic);
  sub_ = bus_.subscribe<s2c_lcm::robot_cmd_t>(
      comm::channel::kRobotCmd,
      [this](const s2c_lcm::robot_cmd_t& m, const comm::MessageInfo&) {
        std::lock_guard<std::mutex> lock(core_mu_);
        return core_.on_command(m, mono_us(), wall_us());
      });
}

Go2Bridge::~Go2Bridge() {
  bus_.unsubscribe(sub_);
  writer_.reset();
  states_.reset();
  participant_.reset();
}

void Go2Bridge::take_states(int64_t now_us) {
  // Every sample is checked (head, CRC, finite joints); the newest good one
  // is published. Bad ones are dropped and counted (BridgeStats::lowstate_*).
  LowState newest{};
  bool good = false;
  int64_t dropped = 0;
  int n = states_->take([&](const LowState& s, const dds_sample_info_t&) {
    std::lock_guard<std::mutex> lock(core_mu_);
    if (core_.on_lowstate(s, now_us)) {
      newest = s;
      good = true;
    } else {
      ++dropped;
    }
  });
  if (n == 0) return;
  if (dropped > 0 && drop_lines_.allow(now_us)) {
    BridgeStats st;
    {
      std::lock_guard<std::mutex> lock(core_mu_);
      st = core_.stats();
    }
    std::fprintf(stderr,
                 "s2c go2-bridge: dropping rt/lowstate frames: %lld so far (bad head %lld, bad CRC "
                 "%lld, non-finite %lld)\n",
                 (long long)st.lowstate_dropped(), (long long)st.lowstate_bad_header,
                 (long long)st.lowstate_bad_crc, (long long)st.lowstate_nonfinite);
  }
  if (!good) {
    BridgeStats st;
    {
      std::lock_guard<std::mutex> lock(core_mu_);
      st = core_.stats();
    }
    std::lock_guard<std::mutex> lock(mu_);
    report_.states_received += n;
    report_.core = st;  // the drop counters are visible before run() too
    return;
  }
  int8_t mode;
  {
    std::lock_guard<std::mutex> lock(core_mu_);
    mode = core_.robot_state_mode();
  }
  bool publish = last_state_pub_us_ < 0 ||
                 double(now_us - last_state_pub_us_) >= 1e6 / cfg_.state_hz - 100.0;
  int64_t published = 0;
  if (publish) {
    auto msg = robot_state_from_lowstate(newest, JointMap::standard(), wall_us(), mode);
    if (bus_.publish(comm::channel::kRobotState, msg)) published = 1;
    last_state_pub_us_ = now_us;
  }
  std::lock_guard<std::mutex> lock(mu_);
  report_.states_received += n;
  report_.states_published += published;
}

bool Go2Bridge::wait_for_state(const std::atomic<bool>& stop) {
  const int64_t t0 = mono_us();
  const int64_t limit = int64_t(cfg_.startup_wait_s * 1e6);
  while (!stop.load() && mono_us() - t0 <= limit) {
    take_states(mono_us());
    if (has_state()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return has_state();
}

bool Go2Bridge::has_state() const {
  std::lock_guard<std::mutex> lock(core_mu_);
  return core_.has_state();
}

void Go2Bridge::print_frame(std::FILE* out, const LowCmd& f, BridgeMode mode, int64_t now_us) {
  std::fprintf(out, "dry-run t=%.3f mode=%s crc=0x%08" PRIX32, double(now_us - start_us_) * 1e-6,
               mode_name(mode), f.crc);
  const char* fields[5] = {"q", "dq", "kp", "kd", "tau"};
  for (int k = 0; k < 5; ++k) {
    std::fprintf(out, " %s=[", fields[k]);
    for (int s = 0; s < kJoints; ++s) {
      const MotorCmd& m = f.motor_cmd[s];
      const float v[5] = {m.q, m.dq, m.kp, m.kd, m.tau};
      std::fprintf(out, s ? " %.3f" : "%.3f", double(v[k]));
    }
    std::fputc(']', out);
  }
  std::fputc('\n', out);
  std::fflush(out);
}

void Go2Bridge::one_tick(int64_t now_us, std::FILE* dry_out) {
  bus_.drain();
  take_states(now_us);
  std::optional<JointCommand> joints;
  BridgeStats stats;
  BridgeMode mode;
  DampingCause cause;
  {
    std::lock_guard<std::mutex> lock(core_mu_);
    joints = core_.tick(now_us);
    stats = core_.stats();
    mode = core_.mode();
    cause = core_.damping_cause();
  }
  int64_t sent = 0, failed = 0, printed = 0;
  if (joints) {
    LowCmd frame;
    fill_lowcmd(*joints, JointMap::standard(), frame);
    if (writer_) {
      if (writer_->write(frame)) sent = 1;
      else failed = 1;
    } else if (dry_out && (last_print_us_ < 0 || double(now_us - last_print_us_) >=
                                                     1e6 / cfg_.dry_run_print_hz - 100.0)) {
      print_frame(dry_out, frame, mode, now_us);
      last_print_us_ = now_us;
      printed = 1;
    }
  }
  std::lock_guard<std::mutex> lock(mu_);
  report_.core = stats;
  report_.mode = mode;
  report_.cause = cause;
  report_.frames_sent += sent;
  report_.write_failures += failed;
  report_.frames_printed += printed;
}

void Go2Bridge::run(const std::atomic<bool>& stop, std::FILE* dry_out) {
  using clock = std::chrono::steady_clock;
  const auto period = std::chrono::duration_cast<clock::duration>(
      std::chrono::duration<double>(1.0 / cfg_.command_hz));
  start_us_ = mono_us();
  if (opt_.dry_run && dry_out) {
    std::fprintf(dry_out, "dry-run: rt/lowcmd frames NOT published; joints in SDK slot order");
    for (const char* n : sdk_joint_names()) std::fprintf(dry_out, " %s", n);
    std::fprintf(dry_out, "; slots 12-19 idle (q 2.146e9, dq 16000, gains 0)\n");
  }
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
  const int64_t end_us =
      opt_.duration_s > 0 ? start_us_ + int64_t(opt_.duration_s * 1e6) : INT64_MAX;
  loop([&] { return !stop.load() && mono_us() < end_us; });
  // Leaving: the robot is left damped, whatever the console last asked.
  {
    std::lock_guard<std::mutex> lock(core_mu_);
    core_.shutdown();
  }
  const int64_t exit_end = mono_us() + int64_t(cfg_.exit_damping_s * 1e6);
  loop([&] { return mono_us() < exit_end; });
}

BridgeReport Go2Bridge::report() const {
  std::lock_guard<std::mutex> lock(mu_);
  return report_;
}

int Go2Bridge::listeners() const { return writer_ ? writer_->matched() : 0; }

}  // namespace s2c::go2
