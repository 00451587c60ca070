// The console's handlers in-process: a console::Console (twin mode, planar
// robot, asymmetric game, memq:// bus, a trial store in the scratch folder)
// fed a program decoded from the input: raw or structured ROBOT_STATE /
// TRACKER_POSE / OPERATOR_CMD messages through the Bus, interleaved with
// tick() calls at advancing times. Building a console (its MuJoCo world, the
// store) costs far more than an input, so one console serves kInputsPerConsole
// inputs in a row (its state carries over, as it would on the field), then a
// fresh one is built; each console ends with shutdown().
//
// Program: a sequence of ops, each one byte (op % 8) and its operands:
//   0 raw ROBOT_STATE   u16 n, n bytes        1 raw TRACKER_POSE   u16 n, n bytes
//   2 raw OPERATOR_CMD  u16 n, n bytes
//   3 command           command, role, method, text, override, round, flags, 2 floats
//   4 robot state       mode, 12 x (q, dq) bytes, flags
//   5 tracker pose      which, 3 position bytes, yaw byte, valid
//   6 ticks             k: 1 + k % 8 ticks of one control period each
//   7 stall             time jumps by 10-12.5 s without a tick (the watchdog trips)
// Rejected commands and messages are normal; an exception escaping the bus
// dispatch or a tick, a crash or a sanitizer report is a finding.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "backend/base/error.h"
#include "backend/comm/bus.h"
#include "backend/console/console.h"
#include "backend/trial/store.h"
#include "tests/fuzz/fuzz_util.h"

using namespace s2c;
namespace fs = std::filesystem;

namespace {

console::ConsoleSetup make_setup(const std::string& store) {
  console::ConsoleSetup s;
  s.rules.variant = "asymmetric";
  s.rules.episode_s = 3.0;
  s.console.robot = "planar";
  s.console.countdown_s = 0.2;
  s.console.finished_hold_s = 0.3;
  // Inputs are stamped on arrival with the real monotonic clock while the
  // ticks run on the input's clock, which runs ahead (a tick every 20 ms of
  // input time, as fast as the machine goes). A 10 s watchdog stays quiet
  // over the at most kMaxTicks ticks of an input; op 7 jumps past it.
  s.console.watchdog_ms = 10000;
  s.console.s2c_exe = "/bin/true";  // JOB commands must not start this fuzzer again
  s.console.max_jobs = 1;
  s.store_path = store;
  s.config_text = "fuzz";
  s.twin = true;
  return s;
}

std::string no_nul(std::string_view v) {
  std::string s(v);
  for (char& c : s)
    if (c == '\0') c = '?';
  return s;
}

int64_t wall_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

[[noreturn]] void finding(const char* where, const std::exception& e) {
  std::fprintf(stderr, "fuzz_console: exception escaped %s: %s\n", where, e.what());
  std::abort();
}

constexpr int kInputsPerConsole = 500;
// Ticks one input may run (1.3 s of console time; a round spans inputs,
// since the console's state carries over from one input to the next).
constexpr int kMaxTicks = 64;

// One console and what it runs on (destroyed in reverse: console, store, bus).
struct Rig {
  std::string dir;
  comm::Bus bus{"memq://"};
  std::unique_ptr<trial::TrialStore> store;
  std::unique_ptr<console::Console> con;
  std::vector<std::string> methods;
  int64_t now = 0, seq = 0, utime = 1;
  int inputs = 0;

  explicit Rig(std::string d) : dir(std::move(d)) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    fuzz::write_bytes(dir + "/job.yaml", "seed: 1\n");
    store = std::make_unique<trial::TrialStore>(dir + "/trials.db");
    con = std::make_unique<console::Console>(make_setup(dir + "/trials.db"), bus, *store);
    methods = con->methods().names();
    now = comm::Bus::monotonic_us();
  }
  ~Rig() {
    try {
      con->shutdown("fuzz console done");
      bus.drain();
    } catch (const std::exception& e) {
      finding("Console::shutdown", e);
    }
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static std::unique_ptr<Rig> rig;
  if (!rig || rig->inputs >= kInputsPerConsole) {
    rig.reset();
    rig = std::make_unique<Rig>(fuzz::scratch_dir() + "/console");
  }
  ++rig->inputs;
  const std::string& dir = rig->dir;
  comm::Bus& bus = rig->bus;
  console::Console& con = *rig->con;
  const std::vector<std::string>& methods = rig->methods;
  const int64_t period = 20000;  // 1 / control_hz, microseconds
  // The console stamps arrivals with the real monotonic clock, and an input's
  // ticks run ahead of it (kMaxTicks periods, as fast as the machine goes), so
  // each input starts from the real clock again: its messages stay fresh for
  // the watchdog. (Time then steps back by at most kMaxTicks periods between
  // inputs; the console only compares such times.)
  int64_t& now = rig->now;
  now = comm::Bus::monotonic_us();
  int64_t& seq = rig->seq;
  int64_t& utime = rig->utime;
  int ticks = 0;

  auto dispatch = [&] {
    try {
      bus.drain();
    } catch (const std::exception& e) {
      finding("Bus::drain (a console handler)", e);
    }
  };
  auto publish = [&](const char* channel, const auto& msg) {
    try {
      bus.publish(channel, msg);
    } catch (const std::exception&) {  // the harness built something encode() refuses
      return;
    }
    dispatch();
  };

  fuzz::Reader in(data, size);
  for (int op_count = 0; !in.empty() && op_count < 2000 && ticks < kMaxTicks; ++op_count) {
    const uint8_t op = in.u8();
    switch (op % 8) {
      case 0:
      case 1:
      case 2: {
        static const char* const ch[] = {comm::channel::kRobotState, comm::channel::kTrackerPose,
                                         comm::channel::kOperatorCmd};
        auto b = in.chunk();
        bus.publish_raw(ch[op % 8], b.data(), b.size());
        dispatch();
        break;
      }
      case 3: {
        static const char* const roles[] = {"attacker", "defender", "player0", "player1", ""};
        static const char* const overrides[] = {"", "robot", "human", "draw", "void", "nobody"};
        s2c_lcm::operator_cmd_t c{};
        c.command = int8_t(in.u8() % 10);
        c.role = roles[in.u8() % 5];
        const uint8_t mi = in.u8();
        c.method = mi < methods.size() ? methods[mi] : mi % 4 == 0 ? "synthesize" : mi % 4 == 1 ? "train" : "nope";
        const uint8_t ti = in.u8();
        switch (ti % 6) {
          case 0: c.text = ""; break;
          case 1: c.text = "csv"; break;
          case 2: c.text = "json"; break;
          case 3: c.text = "report"; break;
          case 4: c.text = dir + "/job.yaml"; break;
          default: c.text = no_nul(in.bytes(ti / 6)); break;
        }
        c.outcome_override = overrides[in.u8() % 6];
        c.round_id = int32_t(in.u8()) - 2;
        const uint8_t flags = in.u8();
        // Wall-clock microseconds (the authenticator's freshness window), now and then an hour old.
        c.utime = wall_us() - ((flags & 8) ? 3'600'000'000LL : 0);
        c.session_id = (flags & 1) ? int64_t(flags) : con.session_id();
        c.seq = (flags & 2) ? seq : ++seq;  // a replayed seq now and then
        c.sender = (flags & 4) ? "fuzz-ui-2" : "fuzz-ui";
        c.human_cmd[0] = in.f32();
        c.human_cmd[1] = in.f32();
        publish(comm::channel::kOperatorCmd, c);
        break;
      }
      case 4: {
        s2c_lcm::robot_state_t m{};
        m.utime = utime++;
        m.tick = utime;
        m.mode = int8_t(in.u8() % 4);
        for (int j = 0; j < 12; ++j) {
          m.q[j] = float(int8_t(in.u8())) * 0.05f;
          m.dq[j] = float(int8_t(in.u8())) * 0.5f;
        }
        m.quaternion[0] = 1.0f;
        const uint8_t flags = in.u8();
        if (flags & 1) m.quaternion[0] = float(flags) / 128.0f;  // sometimes not a unit quaternion
        for (int k = 0; k < 4; ++k) m.foot_force[k] = int16_t(flags & 2 ? 100 : 0);
        m.battery_voltage = 25.0f;
        publish(comm::channel::kRobotState, m);
        break;
      }
      case 5: {
        s2c_lcm::tracker_pose_t m{};
        const uint8_t which = in.u8();
        m.utime = utime++;
        m.tracker_id = which % 3 == 0 ? "robot" : which % 3 == 1 ? "human" : "other";
        for (int k = 0; k < 3; ++k) m.position[k] = float(int8_t(in.u8())) * 0.05f;
        m.position[2] = std::fabs(m.position[2]);
        const float yaw = float(in.u8()) * 0.025f;
        m.orientation[0] = std::cos(yaw / 2);
        m.orientation[3] = std::sin(yaw / 2);
        m.valid = (in.u8() & 3) != 0;
        publish(comm::channel::kTrackerPose, m);
        break;
      }
      case 6: {
        const int k = 1 + in.u8() % 8;
        for (int i = 0; i < k; ++i, ++ticks) {
          now += period;
          dispatch();
          try {
            con.tick(now);
          } catch (const std::exception& e) {
            finding("Console::tick", e);
          }
        }
        break;
      }
      case 7: now += 10'000'000 + int64_t(in.u8()) * 10000; break;
    }
  }
  if (std::getenv("S2C_FUZZ_VERBOSE")) {  // for checking what a seed reaches
    const auto& k = con.counters();
    std::fprintf(stderr, "fuzz_console: %d ticks, phase %s, round %lld, commands %lld accepted %lld rejected, "
                         "states rejected %lld, poses rejected %lld, watchdog trips %lld, e-stops %lld\n",
                 ticks, console::phase_name(con.phase()), (long long)con.round_id(), (long long)k.commands_accepted,
                 (long long)k.commands_rejected, (long long)k.robot_states_rejected,
                 (long long)k.tracker_poses_rejected, (long long)k.watchdog_trips, (long long)k.estops);
  }
  return 0;
}
