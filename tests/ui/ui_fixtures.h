// Shared helpers of the UI tests: a process-wide headless GL context, TRIAL_STATE
// and CONSOLE_STATUS builders, and pixel access on OpenGL-order RGB frames.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "backend/comm/messages.h"
#include "ui/gl_context.h"

namespace s2c::test {

// One EGL context for the whole test process (EGL displays are per process).
inline ui::HeadlessGl& gl() {
  static ui::HeadlessGl ctx;
  ctx.make_current();
  return ctx;
}

inline s2c_lcm::player_state_t player(float x, float y, float yaw, float z) {
  s2c_lcm::player_state_t p{};
  p.position[0] = x;
  p.position[1] = y;
  p.position[2] = z;
  p.orientation[0] = std::cos(0.5f * yaw);
  p.orientation[3] = std::sin(0.5f * yaw);
  p.yaw = yaw;
  p.margin_solo = 0.5f;
  p.margin_coupled = 0.8f;
  p.hull_distance = 1.0f;
  return p;
}

// A running round: planar robot (attacker) at (rx, ry), human at (hx, hy).
inline s2c_lcm::trial_state_t trial(float rx, float ry, float hx, float hy, int8_t mode = 0,
                                    int64_t utime = 1'700'000'000'000'000) {
  s2c_lcm::trial_state_t m{};
  m.utime = utime;
  m.session_id = 42;
  m.round_id = 3;
  m.phase = s2c_lcm::trial_state_t::PHASE_RUNNING;
  m.clock_s = 2.5f;
  m.time_left_s = 7.5f;
  m.game = "asymmetric";
  m.method = "s2c";
  m.robot_role = "attacker";
  m.robot_model = "planar";
  m.robot = player(rx, ry, 0.f, 0.30f);
  m.human = player(hx, hy, 3.14159f, 0.90f);
  m.filter.mode = mode;
  m.filter.q_hat = 0.4f;
  m.filter.value = 0.6f;
  m.filter.threshold = 0.3f;
  m.rounds_played = 2;
  m.robot_wins = 1;
  m.human_wins = 1;
  m.robot_safe_rounds = 2;
  m.touchdowns = 1;
  m.timeouts = 1;
  m.human_speed = 1.2f;
  return m;
}

// A bus server's report with `n` clients, lags 100, 900, 100, ... ms.
inline s2c_lcm::bus_clients_t bus_clients(int n, const std::string& server = "relay") {
  s2c_lcm::bus_clients_t m{};
  m.server = server;
  m.listen = "127.0.0.1:7700";
  for (int i = 0; i < n; ++i) {
    s2c_lcm::bus_client_t c{};
    c.id = i + 1;
    c.peer = "127.0.0.1:" + std::to_string(50000 + i);
    c.channels = {"TRIAL_STATE"};
    c.queue_limit = 4 << 20;
    c.lag_ms = i % 2 == 1 ? 900.f : 100.f;
    m.clients.push_back(c);
  }
  return m;
}

inline s2c_lcm::console_status_t status(int64_t session = 42) {
  s2c_lcm::console_status_t s{};
  s.utime = 1'700'000'000'000'000;
  s.session_id = session;
  s.state = "idle";
  s.game = "asymmetric";
  s.robot_model = "planar";
  s.methods = {"s2c", "ppo_lag"};
  s.twin = true;
  return s;
}

struct Rgb {
  int r = 0, g = 0, b = 0;
};

// Pixel (col, row) with row 0 at the top of an OpenGL-order (bottom-up) frame.
inline Rgb at(const std::vector<unsigned char>& rgb, int width, int height, int col, int row) {
  const size_t i = (size_t(height - 1 - row) * size_t(width) + size_t(col)) * 3;
  return {rgb[i], rgb[i + 1], rgb[i + 2]};
}

// Mean colour over a (2r+1)^2 window.
inline Rgb mean_at(const std::vector<unsigned char>& rgb, int width, int height, int col, int row,
                   int r = 2) {
  long s[3] = {0, 0, 0};
  int n = 0;
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx) {
      int c = col + dx, w = row + dy;
      if (c < 0 || w < 0 || c >= width || w >= height) continue;
      Rgb p = at(rgb, width, height, c, w);
      s[0] += p.r, s[1] += p.g, s[2] += p.b, ++n;
    }
  return {int(s[0] / n), int(s[1] / n), int(s[2] / n)};
}

}  // namespace s2c::test
