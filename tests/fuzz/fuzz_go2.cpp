// The Go2 frame decoders and the driver's logic (hardware/go2/frames.h,
// crc.h, bridge_core.h). Input: byte 0 picks what the rest is:
//   even: raw wire frames. The rest fills an rt/lowcmd frame (812 bytes) and
//         an rt/lowstate frame (1180 bytes), zero-padded: CRC check, natural
//         images, read_lowcmd / read_lowstate / robot_state_from_lowstate.
//   odd:  a driver program for Go2BridgeCore, ops (op % 4):
//         0 lowstate: 12 x (q, dq) bytes       1 ROBOT_CMD: u16 n, n encoded bytes
//         2 ROBOT_CMD: mode, 60 raw floats     3 ticks: 1 + k % 16 ticks of 2 ms
// Every frame the core emits must respect its documented limits (finite,
// q within the soft limits, |kp| <= kp_max, |kd| <= kd_max).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>

#include "backend/comm/messages.h"
#include "backend/game/rules.h"
#include "backend/sim/config.h"
#include "hardware/go2/bridge_core.h"
#include "hardware/go2/crc.h"
#include "hardware/go2/frames.h"
#include "hardware/go2/limits.h"
#include "tests/fuzz/fuzz_util.h"

using namespace s2c;
using namespace s2c::go2;

namespace {

void frames(fuzz::Reader& in) {
  LowCmd cmd;
  LowState st;
  std::memset(&cmd, 0, sizeof cmd);
  std::memset(&st, 0, sizeof st);
  auto c = in.bytes(sizeof cmd);
  std::memcpy(&cmd, c.data(), c.size());
  auto s = in.bytes(sizeof st);
  std::memcpy(&st, s.data(), s.size());
  const JointMap& map = JointMap::standard();
  (void)crc_ok(cmd);
  (void)natural_image(cmd);
  (void)natural_image(st);
  (void)frame_crc(st);
  JointCommand jc = read_lowcmd(cmd, map);
  RobotSample rs = read_lowstate(st, map);
  auto msg = robot_state_from_lowstate(st, map, 1, int8_t(st.level_flag % 3));
  (void)comm::encode(msg);
  // Round trips through the driver-side writers.
  LowCmd back;
  fill_lowcmd(jc, map, back);
  if (!crc_ok(back)) {
    std::fprintf(stderr, "fuzz_go2: fill_lowcmd produced a frame whose CRC does not check\n");
    std::abort();
  }
  LowState sback;
  fill_lowstate(rs, map, sback);
  if (sback.crc != frame_crc(sback)) {
    std::fprintf(stderr, "fuzz_go2: fill_lowstate produced a frame whose CRC does not check\n");
    std::abort();
  }
}

void check_frame(const JointCommand& f, const Go2BridgeConfig& cfg, const Go2Limits& lim) {
  for (int j = 0; j < kJoints; ++j) {
    bool ok = std::isfinite(f.q[j]) && std::isfinite(f.dq[j]) && std::isfinite(f.kp[j]) &&
              std::isfinite(f.kd[j]) && std::isfinite(f.tau[j]) &&
              f.q[j] >= lim.q_lo[j] - 1e-4 && f.q[j] <= lim.q_hi[j] + 1e-4 && f.kp[j] >= 0 &&
              f.kp[j] <= cfg.kp_max + 1e-4 && f.kd[j] >= 0 && f.kd[j] <= cfg.kd_max + 1e-4;
    if (!ok) {
      std::fprintf(stderr, "fuzz_go2: frame joint %d out of limits: q %g [%g, %g] dq %g kp %g kd %g tau %g\n", j,
                   double(f.q[j]), lim.q_lo[j], lim.q_hi[j], double(f.dq[j]), double(f.kp[j]),
                   double(f.kd[j]), double(f.tau[j]));
      std::abort();
    }
  }
}

void driver(fuzz::Reader& in) {
  static const Go2Limits model = go2_model_limits(sim::SimConfig{}, game::Rules{});
  const Go2BridgeConfig cfg;
  Go2BridgeCore core(cfg, model);
  int64_t now = 1'000'000;
  int64_t seq = 0;
  int ticks = 0;
  for (int ops = 0; !in.empty() && ops < 500 && ticks < 4000; ++ops) {
    const uint8_t op = in.u8();
    switch (op % 4) {
      case 0: {
        Joints q{}, dq{};
        for (int j = 0; j < kJoints; ++j) {
          q[j] = float(int8_t(in.u8())) * 0.03f;
          dq[j] = float(int8_t(in.u8())) * 0.2f;
        }
        core.on_state(q, dq, now);
        break;
      }
      case 1: {
        auto b = in.chunk();
        s2c_lcm::robot_cmd_t m{};
        if (comm::decode(b.data(), b.size(), m) == comm::DecodeStatus::ok) (void)core.on_command(m, now);
        break;
      }
      case 2: {
        s2c_lcm::robot_cmd_t m{};
        m.utime = now;
        m.seq = ++seq;
        m.mode = int8_t(in.u8() % 7);
        for (float* a : {m.q, m.dq, m.kp, m.kd, m.tau_ff})
          for (int j = 0; j < kJoints; ++j) a[j] = in.f32();
        (void)core.on_command(m, now);
        break;
      }
      case 3: {
        const int k = 1 + in.u8() % 16;
        for (int i = 0; i < k; ++i, ++ticks) {
          now += 2000;
          if (auto f = core.tick(now)) check_frame(*f, cfg, core.limits());
        }
        break;
      }
    }
  }
  core.shutdown();
  if (auto f = core.tick(now + 2000)) check_frame(*f, cfg, core.limits());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::Reader in(data, size);
  if (in.u8() % 2 == 0)
    frames(in);
  else
    driver(in);
  return 0;
}
