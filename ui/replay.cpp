#include "ui/replay.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "backend/base/csv.h"
#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "backend/comm/log.h"
#include "ui/gl_context.h"
#include "ui/live_state.h"
#include "ui/renderer.h"
#include "ui/video.h"

namespace s2c::ui {
namespace {

using TS = s2c_lcm::trial_state_t;

double frame_rate(const RenderOptions& o) { return o.fps > 0 ? o.fps : o.ui.fps; }

std::string base_name(const std::string& path) {
  return std::filesystem::path(path).filename().string();
}

LiveOptions live_options(const UiConfig& ui) {
  LiveOptions lo;
  lo.trail_s = ui.trail_s;
  lo.plot_s = ui.plot_s;
  return lo;
}

// The frame loop both sources share: `feed(t_us)` hands LiveState every
// message up to frame time t_us and returns the per-player joint overrides.
RenderResult render_frames(const std::string& out, const RenderOptions& o, const SceneSpec& spec,
                           bool fixed_spec, UiConfig ui, int64_t t0_us, int frames,
                           const std::string& caption,
                           const std::function<void(int64_t, LiveState&, FrameInfo&)>& feed) {
  const double fps = frame_rate(o);
  HeadlessGl gl;
  FieldScene scene(o.rules, o.sim, ui);
  Renderer r(scene, ui, o.width, o.height);
  r.set_default_spec(spec);
  if (fixed_spec) r.set_fixed_spec(spec);
  LiveState live(live_options(ui));
  VideoRecorder rec(out, o.width, o.height, fps);
  std::vector<unsigned char> rgb;
  const mjrRect vp{0, 0, o.width, o.height};
  try {
    for (int k = 0; k < frames; ++k) {
      const int64_t t_us = t0_us + int64_t(std::llround(k * 1e6 / fps));
      FrameInfo info;
      info.now_us = t_us;
      feed(t_us, live, info);
      char buf[64];
      std::snprintf(buf, sizeof buf, "  t %.2f s", (t_us - t0_us) * 1e-6);
      info.caption = caption + buf;
      r.draw(live, vp, info);
      r.read_rgb(vp, rgb);
      rec.add_gl_rgb(rgb);
      if (o.progress) o.progress(k + 1, frames);
    }
  } catch (...) {
    rec.discard();
    throw;
  }
  rec.close();
  RenderResult res;
  res.frames = rec.frames();
  res.duration_s = rec.frames() / fps;
  res.codec = rec.codec();
  res.out = out;
  return res;
}

SceneSpec config_spec(const RenderOptions& o) {
  SceneSpec s;
  s.game = o.rules.variant;
  s.models = {o.sim.player0, o.sim.player1};
  s.robot = 0;
  return s;
}

}  // namespace

RenderResult render_log_video(const std::string& log_path, const std::string& out_mp4,
                              const RenderOptions& o) {
  comm::LogReader reader(log_path);
  struct Item {
    int64_t t;
    int kind;  // 0 trial, 1 status, 2 event
    size_t index;
  };
  std::vector<TS> states;
  std::vector<s2c_lcm::console_status_t> statuses;
  std::vector<s2c_lcm::round_event_t> events;
  std::vector<Item> items;
  int64_t skipped = 0;
  while (auto ev = reader.next()) {
    if (ev->channel == comm::channel::kTrialState) {
      TS m{};
      if (ev->decode_as(m) != comm::DecodeStatus::ok) { ++skipped; continue; }
      items.push_back({m.utime ? m.utime : ev->utime, 0, states.size()});
      states.push_back(std::move(m));
    } else if (ev->channel == comm::channel::kConsoleStatus) {
      s2c_lcm::console_status_t m{};
      if (ev->decode_as(m) != comm::DecodeStatus::ok) { ++skipped; continue; }
      items.push_back({m.utime ? m.utime : ev->utime, 1, statuses.size()});
      statuses.push_back(std::move(m));
    } else if (ev->channel == comm::channel::kRoundEvent) {
      s2c_lcm::round_event_t m{};
      if (ev->decode_as(m) != comm::DecodeStatus::ok) { ++skipped; continue; }
      items.push_back({m.utime ? m.utime : ev->utime, 2, events.size()});
      events.push_back(std::move(m));
    }
  }
  if (states.empty())
    throw InputError(log_path + ": no TRIAL_STATE messages in the log" +
                     (skipped ? " (" + std::to_string(skipped) + " did not decode)" : ""));
  std::stable_sort(items.begin(), items.end(), [](const Item& a, const Item& b) { return a.t < b.t; });
  int64_t t0 = INT64_MAX, t1 = INT64_MIN;
  for (const Item& it : items)
    if (it.kind == 0) t0 = std::min(t0, it.t), t1 = std::max(t1, it.t);
  const double fps = frame_rate(o);
  const int frames = int(std::floor((t1 - t0) * 1e-6 * fps + 1e-6)) + 1;

  SceneSpec dflt = config_spec(o);
  dflt.models[1] = "human";
  size_t next = 0;
  const std::string caption = o.caption.empty() ? "replay " + base_name(log_path) : o.caption;
  return render_frames(out_mp4, o, dflt, false, o.ui, t0, frames, caption,
                       [&](int64_t t_us, LiveState& live, FrameInfo&) {
                         while (next < items.size() && items[next].t <= t_us) {
                           const Item& it = items[next++];
                           if (it.kind == 0) live.on_trial_state(states[it.index], it.t);
                           else if (it.kind == 1) live.on_console_status(statuses[it.index], it.t);
                           else live.on_round_event(events[it.index], it.t);
                         }
                       });
}

Trajectory load_trajectory(const std::string& csv_path, const RenderOptions& o) {
  if (!file_exists(csv_path)) throw InputError(csv_path + ": trajectory file not found");
  auto rows = csv_parse(read_file(csv_path));
  if (rows.empty()) throw InputError(csv_path + ": empty trajectory file (expected a header row)");
  std::map<std::string, size_t> col;
  for (size_t i = 0; i < rows[0].size(); ++i) col[rows[0][i]] = i;
  for (const char* need : {"episode", "t", "p0_x", "p0_y", "p0_yaw", "p1_x", "p1_y", "p1_yaw"})
    if (!col.count(need))
      throw InputError(csv_path + ": column '" + need +
                       "' missing (expected a trajectory written by s2c sim --record)");
  auto has = [&](const std::string& c) { return col.count(c) > 0; };

  Trajectory tr;
  tr.spec.game = o.rules.variant;
  tr.spec.models = {o.sim.player0, o.sim.player1};
  tr.spec.robot = 0;
  tr.has_filter = has("p0_filter_mode");

  int episode = o.episode;
  int row_no = 0;
  auto cell = [&](const std::vector<std::string>& r, const std::string& c) -> const std::string& {
    static const std::string empty;
    auto it = col.find(c);
    return it == col.end() || it->second >= r.size() ? empty : r[it->second];
  };
  auto number = [&](const std::vector<std::string>& r, const std::string& c, double dflt) {
    const std::string& s = cell(r, c);
    if (s.empty()) return dflt;
    try {
      size_t used = 0;
      double v = std::stod(s, &used);
      if (used != s.size()) throw std::invalid_argument(s);
      return v;
    } catch (const std::exception&) {
      throw_input(csv_path + ":" + std::to_string(row_no + 1), c, s, "expected a number");
    }
  };

  bool spec_read = false;
  float peak_speed = 0;
  for (size_t i = 1; i < rows.size(); ++i) {
    row_no = int(i);
    const auto& r = rows[i];
    if (r.size() == 1 && r[0].empty()) continue;
    const int ep = int(number(r, "episode", -1));
    if (episode < 0) episode = ep;
    if (ep != episode) {
      if (!tr.states.empty()) break;
      continue;
    }
    if (!spec_read) {
      if (has("game") && !cell(r, "game").empty()) tr.spec.game = cell(r, "game");
      if (has("p0_model") && !cell(r, "p0_model").empty()) tr.spec.models[0] = cell(r, "p0_model");
      if (has("p1_model") && !cell(r, "p1_model").empty()) tr.spec.models[1] = cell(r, "p1_model");
      spec_read = true;
    }
    const double t = number(r, "t", 0);
    const bool ended = cell(r, "p0_x").empty();
    if (ended) {
      tr.outcome = cell(r, "event");
      if (!tr.states.empty()) {
        TS last = tr.states.back();
        last.phase = TS::PHASE_FINISHED;
        last.utime = int64_t(std::llround(t * 1e6));
        last.clock_s = float(t);
        tr.states.push_back(last);
        tr.joints.push_back(tr.joints.back());
      }
      break;
    }
    TS m{};
    m.utime = int64_t(std::llround(t * 1e6));
    m.session_id = 0;
    m.round_id = ep + 1;
    m.phase = TS::PHASE_RUNNING;
    m.tick = int64_t(number(r, "step", 0));
    m.clock_s = float(t);
    m.time_left_s = float(std::max(0.0, o.rules.episode_s - t));
    m.game = tr.spec.game;
    m.method = o.method;
    m.robot_role = tr.spec.game == "asymmetric" ? "attacker" : "player0";
    m.robot_model = tr.spec.models[0];
    std::array<std::vector<float>, 2> joints;
    for (int p = 0; p < 2; ++p) {
      const std::string P = "p" + std::to_string(p) + "_";
      s2c_lcm::player_state_t& s = p == 0 ? m.robot : m.human;
      s.position[0] = float(number(r, P + "x", 0));
      s.position[1] = float(number(r, P + "y", 0));
      s.position[2] = float(number(r, P + "height", 0));
      s.yaw = float(number(r, P + "yaw", 0));
      const char* qn[4] = {"qw", "qx", "qy", "qz"};
      for (int k = 0; k < 4; ++k) s.orientation[k] = float(number(r, P + qn[k], 0));
      s.velocity[0] = float(number(r, P + "vx", 0));
      s.velocity[1] = float(number(r, P + "vy", 0));
      s.margin_solo = float(number(r, P + "g_solo", 0));
      s.margin_coupled = float(number(r, P + "g_coupled", 0));
      s.hull_distance = float(number(r, "hull_distance", 0));
      for (int k = 0; has(P + "j" + std::to_string(k)); ++k)
        joints[size_t(p)].push_back(float(number(r, P + "j" + std::to_string(k), 0)));
    }
    m.joint_position = joints[0];
    m.njoint = int16_t(m.joint_position.size());
    m.human_speed = std::hypot(m.human.velocity[0], m.human.velocity[1]);
    peak_speed = std::max(peak_speed, m.human_speed);
    m.human_peak_speed = peak_speed;
    if (tr.has_filter) {
      m.filter.mode = int8_t(std::clamp(int(number(r, "p0_filter_mode", 0)), 0, 2));
      m.filter.q_hat = float(number(r, "p0_q_hat", 0));
      m.filter.value = float(number(r, "p0_value", 0));
      m.filter.threshold = float(number(r, "p0_threshold", 0));
      m.filter.correction = float(number(r, "p0_correction", 0));
      m.interventions = (tr.states.empty() ? 0 : tr.states.back().interventions) +
                        (m.filter.mode != 0);
    }
    tr.states.push_back(std::move(m));
    tr.joints.push_back(std::move(joints));
  }
  if (tr.states.empty()) {
    if (o.episode >= 0)
      throw_input(csv_path, "episode", std::to_string(o.episode), "no rows with that episode");
    throw InputError(csv_path + ": no trajectory rows");
  }
  return tr;
}

RenderResult render_trajectory_video(const std::string& csv_path, const std::string& out_mp4,
                                     const RenderOptions& o) {
  Trajectory tr = load_trajectory(csv_path, o);
  UiConfig ui = o.ui;
  if (!tr.has_filter) ui.overlays.gauges = false;  // nothing to show
  ui.overlays.health = false;  // a simulated game has no links to a console
  const double fps = frame_rate(o);
  const int64_t t_last = tr.states.back().utime;
  const int frames = int(std::floor(t_last * 1e-6 * fps + 1e-6)) + 1;

  // The outcome as the banner's round event.
  s2c_lcm::round_event_t finished{};
  finished.kind = s2c_lcm::round_event_t::FINISHED;
  finished.round_id = tr.states.back().round_id;
  finished.cause = tr.outcome;
  if (tr.outcome == "touchdown") {
    game::Rules rules = o.rules;
    rules.variant = tr.spec.game;
    const auto& last = tr.states.back();
    for (int p = 0; p < 2; ++p) {
      const auto& s = p == 0 ? last.robot : last.human;
      if (rules.crossed_goal(p, {s.position[0], s.position[1]}))
        finished.winner = rules.kind() == game::Variant::Asymmetric
                              ? (p == 0 ? "attacker" : "defender")
                              : "player " + std::to_string(p);
    }
  }
  size_t next = 0;
  const std::string caption = o.caption.empty() ? base_name(csv_path) : o.caption;
  return render_frames(out_mp4, o, tr.spec, true, ui, 0, frames, caption,
                       [&](int64_t t_us, LiveState& live, FrameInfo& info) {
                         while (next < tr.states.size() && tr.states[next].utime <= t_us) {
                           live.on_trial_state(tr.states[next], t_us);
                           if (tr.states[next].phase == TS::PHASE_FINISHED)
                             live.on_round_event(finished, t_us);
                           ++next;
                         }
                         if (next > 0) info.joints = tr.joints[next - 1];
                       });
}

}  // namespace s2c::ui
