#include "ui/renderer.h"

#include <algorithm>
#include <cstdarg>
#include <cmath>
#include <cstdio>
#include <cctype>
#include <cstring>
#include <stdexcept>

#include <GL/gl.h>

#include "ui/skin.h"

namespace s2c::ui {
namespace {

using TS = s2c_lcm::trial_state_t;
using FR = s2c_lcm::filter_record_t;
using RE = s2c_lcm::round_event_t;

constexpr float kHumanTrail[4] = {0.95f, 0.6f, 0.2f, 1.f};

std::string fmt(const char* f, ...) __attribute__((format(printf, 1, 2)));
std::string fmt(const char* f, ...) {
  char buf[512];
  va_list ap;
  va_start(ap, f);
  std::vsnprintf(buf, sizeof buf, f, ap);
  va_end(ap);
  return buf;
}

const char* phase_name(int8_t phase) {
  switch (phase) {
    case TS::PHASE_IDLE: return "idle";
    case TS::PHASE_ARMED: return "armed";
    case TS::PHASE_COUNTDOWN: return "countdown";
    case TS::PHASE_RUNNING: return "running";
    case TS::PHASE_FINISHED: return "finished";
    case TS::PHASE_ESTOP: return "E-STOP";
    default: return "?";
  }
}

const char* mode_name(int8_t mode) {
  switch (mode) {
    case FR::MODE_PASS: return "pass";
    case FR::MODE_PROJECTED: return "projected";
    case FR::MODE_FALLBACK: return "fallback";
    default: return "?";
  }
}

void color_of(const std::vector<double>& c, float out[4]) {
  for (int k = 0; k < 4; ++k) out[k] = k < int(c.size()) ? float(c[size_t(k)]) : 1.f;
}

std::string pct(int num, int den) {
  if (den <= 0) return "-";
  return fmt("%.0f%%", 100.0 * num / den);
}

int text_width(const mjrContext& con, const std::string& s, bool big) {
  int w = 0;
  for (unsigned char c : s) w += c < 127 ? (big ? con.charWidthBig[c] : con.charWidth[c]) : 0;
  return w;
}

}  // namespace

mjrRect inset_rect(mjrRect vp, const game::Rules& rules) {
  const double aspect = (rules.field_length + 0.6) / (rules.field_width + 0.6);
  int w = int(0.30 * vp.width);
  int h = int(w / aspect);
  if (h > int(0.36 * vp.height)) {
    h = int(0.36 * vp.height);
    w = int(h * aspect);
  }
  const int pad = std::max(4, vp.height / 80);
  return {vp.left + vp.width - w - pad, vp.bottom + pad, w, h};
}

Renderer::Renderer(FieldScene& scene, const UiConfig& cfg, int width, int height)
    : scene_(scene), cfg_(cfg), width_(width), height_(height) {
  if (width < 16 || height < 16)
    throw std::invalid_argument("Renderer: frame size " + std::to_string(width) + "x" +
                                std::to_string(height) + " is too small");
  // Text grows with the frame, so the overlays keep their share of it.
  const double grow = std::min(width / 640.0, height / 480.0);
  font_scale_ = grow < 1.6 ? mjFONTSCALE_100 : grow < 2.4 ? mjFONTSCALE_150 : mjFONTSCALE_200;
  scene_.set_offscreen_size(width, height);
  mjv_defaultScene(&scn_);
  mjv_defaultOption(&opt_);
  mjr_defaultContext(&con_);
  for (auto& c : cam_) mjv_defaultCamera(&c);
  opt_.geomgroup[kHiddenGroup] = 0;
  for (int k = 0; k < 3; ++k) {
    figs_.push_back(std::make_unique<mjvFigure>());
    mjv_defaultFigure(figs_.back().get());
  }
}

Renderer::~Renderer() {
  if (gl_model_) {
    mjr_freeContext(&con_);
    mjv_freeScene(&scn_);
  }
}

void Renderer::use_window(bool window) {
  window_ = window;
  if (gl_model_) mjr_setBuffer(window_ ? mjFB_WINDOW : mjFB_OFFSCREEN, &con_);
}

void Renderer::rebuild_gl() {
  if (gl_model_) {
    mjr_freeContext(&con_);
    mjv_freeScene(&scn_);
    mjv_defaultScene(&scn_);
    mjr_defaultContext(&con_);
  }
  const mjModel* m = scene_.model();
  // Room for the model's geoms plus trails, markers and decor.
  mjv_makeScene(m, &scn_, m->ngeom + 2000);
  mjr_makeContext(m, &con_, font_scale_);
  gl_model_ = m;
  const char* gl_renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const std::string name = gl_renderer ? gl_renderer : "";
  software_gl_ = name.find("llvmpipe") != std::string::npos ||
                 name.find("softpipe") != std::string::npos || name.find("SWR") != std::string::npos;
  if (!window_ && (con_.offWidth < width_ || con_.offHeight < height_))
    throw std::runtime_error("MuJoCo offscreen buffer is " + std::to_string(con_.offWidth) + "x" +
                             std::to_string(con_.offHeight) + ", smaller than the frame " +
                             std::to_string(width_) + "x" + std::to_string(height_));
  mjr_setBuffer(window_ ? mjFB_WINDOW : mjFB_OFFSCREEN, &con_);
  set_cameras();
  drawn_[0] = drawn_[1] = false;
}

void Renderer::set_cameras() {
  const game::Rules& r = scene_.rules();
  const mjModel* m = scene_.model();
  const double cx = r.center_x();
  mjvCamera& c = cam_[0];
  c.type = mjCAMERA_FREE;
  const auto& cc = cfg_.camera;
  if (cc.lookat.size() == 3) {
    for (int k = 0; k < 3; ++k) c.lookat[k] = cc.lookat[size_t(k)];
  } else {
    // Aim a little behind the centre so the near touchline clears the plots.
    c.lookat[0] = cx;
    c.lookat[1] = -0.08 * r.field_width;
    c.lookat[2] = 0.0;
  }
  c.azimuth = cc.azimuth;
  c.elevation = cc.elevation;
  c.distance =
      cc.distance > 0 ? cc.distance : 1.45 * std::max(r.field_length, 1.6 * r.field_width);

  mjvCamera& t = cam_[1];
  t.type = mjCAMERA_FREE;
  t.lookat[0] = cx;
  t.lookat[1] = 0;
  t.lookat[2] = 0;
  t.azimuth = 90;
  t.elevation = -90;
  const double half_fov = 0.5 * m->vis.global.fovy * M_PI / 180.0;
  const double aspect = (r.field_length + 0.6) / (r.field_width + 0.6);
  const double dy = (0.5 * r.field_width + 0.3) / std::tan(half_fov);
  const double dx = (0.5 * r.field_length + 0.3) / (std::tan(half_fov) * aspect);
  t.distance = std::max(dx, dy) + 1.0;  // the players stand up to ~1.8 m
}

bool Renderer::shadows() const {
  const std::string& s = cfg_.quality.shadows;
  return s == "on" || (s == "auto" && !(realtime_ && software_gl_));
}

void Renderer::set_flags(bool inset) {
  const auto& q = cfg_.quality;
  scn_.flags[mjRND_SHADOW] = shadows() && !inset;
  scn_.flags[mjRND_REFLECTION] = q.reflection && !inset;
  scn_.flags[mjRND_SKYBOX] = q.skybox && !inset;
}

void Renderer::tint_robot(const LiveState& live) {
  const auto& ov = cfg_.overlays;
  float rgba[3][4];
  color_of(cfg_.colors.pass, rgba[0]);
  color_of(cfg_.colors.projected, rgba[1]);
  color_of(cfg_.colors.fallback, rgba[2]);
  auto mode_rgba = [&](int8_t mode) -> const float* {
    return rgba[std::clamp<int>(mode, 0, 2)];
  };

  if (ov.tint && live.has_trial()) {
    const float* c = mode_rgba(live.trial().filter.mode);
    for (int i = 0; i < scn_.ngeom; ++i) {
      mjvGeom& g = scn_.geoms[i];
      if (g.objtype == mjOBJ_GEOM && g.objid >= 0 && scene_.tintable(g.objid))
        for (int k = 0; k < 3; ++k) g.rgba[k] = c[k];
    }
  }
}

// Trails and intervention markers in plain OpenGL over MuJoCo's frame, with
// MuJoCo's camera and depth buffer: one draw call per trail instead of one
// MuJoCo geom per segment (each geom costs a draw call, and software GL
// spends most of its time per call).
void Renderer::draw_trails_gl(const LiveState& live, View view) {
  const auto& ov = cfg_.overlays;
  if (!ov.trails && !ov.markers) return;
  const mjvGLCamera& c = glcam_[int(view)];
  const mjrRect& r = rects_[int(view)];
  float rgba[3][4];
  color_of(cfg_.colors.pass, rgba[0]);
  color_of(cfg_.colors.projected, rgba[1]);
  color_of(cfg_.colors.fallback, rgba[2]);

  glPushAttrib(GL_ALL_ATTRIB_BITS);
  glViewport(r.left, r.bottom, r.width, r.height);
  glEnable(GL_SCISSOR_TEST);
  glScissor(r.left, r.bottom, r.width, r.height);
  glDisable(GL_LIGHTING);
  glDisable(GL_TEXTURE_2D);
  glDisable(GL_CULL_FACE);
  glDisable(GL_BLEND);
  glDisable(GL_FOG);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  glDepthMask(GL_TRUE);
  glEnable(GL_POLYGON_OFFSET_FILL);
  glPolygonOffset(-1.f, -2.f);
  glMatrixMode(GL_PROJECTION);
  glPushMatrix();
  glLoadIdentity();
  const double aspect = double(r.width) / double(r.height);
  const double half_w = 0.5 * aspect * (c.frustum_top - c.frustum_bottom);
  glFrustum(c.frustum_center - half_w, c.frustum_center + half_w, c.frustum_bottom, c.frustum_top,
            c.frustum_near, c.frustum_far);
  glMatrixMode(GL_MODELVIEW);
  glPushMatrix();
  const float* f = c.forward;
  const float* u = c.up;
  const float s[3] = {f[1] * u[2] - f[2] * u[1], f[2] * u[0] - f[0] * u[2], f[0] * u[1] - f[1] * u[0]};
  // Rows: right, up, -forward; column-major for OpenGL.
  GLfloat m[16] = {s[0], u[0], -f[0], 0, s[1], u[1], -f[1], 0, s[2], u[2], -f[2], 0, 0, 0, 0, 1};
  for (int k = 0; k < 3; ++k) {
    m[12 + k] = -(m[k] * c.pos[0] + m[4 + k] * c.pos[1] + m[8 + k] * c.pos[2]);
  }
  glLoadMatrixf(m);

  auto ribbon = [&](const std::vector<TrailPoint>& t, bool robot, float z, float half) {
    if (t.size() < 2) return;
    const size_t stride = std::max<size_t>(1, t.size() / 600);
    glBegin(GL_QUAD_STRIP);
    for (size_t i = 0; i < t.size(); i += stride) {
      const size_t a = i >= stride ? i - stride : i, b = std::min(t.size() - 1, i + stride);
      float dx = t[b].x - t[a].x, dy = t[b].y - t[a].y;
      float n = std::hypot(dx, dy);
      if (n < 1e-6f) dx = 1, dy = 0, n = 1;
      const float nx = -dy / n * half, ny = dx / n * half;
      const float* col = robot ? rgba[std::clamp<int>(t[i].mode, 0, 2)] : kHumanTrail;
      glColor3f(col[0], col[1], col[2]);
      glVertex3f(t[i].x + nx, t[i].y + ny, z);
      glVertex3f(t[i].x - nx, t[i].y - ny, z);
    }
    glEnd();
  };
  if (ov.trails) {
    ribbon(live.robot_trail(), true, 0.012f, 0.02f);
    ribbon(live.human_trail(), false, 0.010f, 0.02f);
  }
  if (ov.markers && !live.interventions().empty()) {
    const auto& mk = live.interventions();
    const size_t stride = std::max<size_t>(1, mk.size() / 300);
    const float d = 0.055f;
    glBegin(GL_QUADS);
    for (size_t i = 0; i < mk.size(); i += stride) {
      const float* col = rgba[std::clamp<int>(mk[i].mode, 0, 2)];
      glColor3f(0.05f, 0.05f, 0.05f);  // a dark rim keeps markers visible on the trail
      glVertex3f(mk[i].x + d + 0.012f, mk[i].y, 0.014f);
      glVertex3f(mk[i].x, mk[i].y + d + 0.012f, 0.014f);
      glVertex3f(mk[i].x - d - 0.012f, mk[i].y, 0.014f);
      glVertex3f(mk[i].x, mk[i].y - d - 0.012f, 0.014f);
      glColor3f(col[0], col[1], col[2]);
      glVertex3f(mk[i].x + d, mk[i].y, 0.016f);
      glVertex3f(mk[i].x, mk[i].y + d, 0.016f);
      glVertex3f(mk[i].x - d, mk[i].y, 0.016f);
      glVertex3f(mk[i].x, mk[i].y - d, 0.016f);
    }
    glEnd();
  }
  glMatrixMode(GL_PROJECTION);
  glPopMatrix();
  glMatrixMode(GL_MODELVIEW);
  glPopMatrix();
  glPopAttrib();
}

void Renderer::render_views(const LiveState& live, mjrRect vp) {
  const mjModel* m = scene_.model();
  mjData* d = scene_.data();
  mjv_updateScene(m, d, &opt_, nullptr, &cam_[0], mjCAT_ALL, &scn_);
  tint_robot(live);
  set_flags(false);
  mjr_render(vp, &scn_, &con_);
  glcam_[0] = scn_.camera[0];
  rects_[0] = vp;
  drawn_[0] = true;
  drawn_[1] = false;
  draw_trails_gl(live, View::main);
  if (cfg_.overlays.inset) {
    mjrRect r = inset_rect(vp, scene_.rules());
    mjrRect border{r.left - 2, r.bottom - 2, r.width + 4, r.height + 4};
    mjr_rectangle(border, 0.9f, 0.9f, 0.9f, 1.f);
    mjv_updateCamera(m, d, &cam_[1], &scn_);
    set_flags(true);
    mjr_render(r, &scn_, &con_);
    glcam_[1] = scn_.camera[0];
    rects_[1] = r;
    drawn_[1] = true;
    draw_trails_gl(live, View::inset);
    // Leave the main camera in the scene (picking, and the next frame's sort).
    scn_.camera[0] = scn_.camera[1] = glcam_[0];
    mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, r, "top view", "", &con_);
  }
}

void Renderer::draw(const LiveState& live, mjrRect vp, const FrameInfo& info) {
  SceneSpec spec = fixed_spec_ ? *fixed_spec_
                   : live.has_trial() ? scene_of_trial(live.trial(), default_spec_)
                                      : default_spec_;
  scene_.ensure(spec);
  if (scene_.model() != gl_model_) rebuild_gl();
  if (live.has_trial()) {
    const auto& t = live.trial();
    const int r = scene_.spec().robot;
    const auto& jr = info.joints[size_t(r)].empty() ? t.joint_position : info.joints[size_t(r)];
    scene_.pose(r, t.robot.position, t.robot.orientation, t.robot.yaw, jr);
    scene_.pose(1 - r, t.human.position, t.human.orientation, t.human.yaw, info.joints[size_t(1 - r)]);
  } else {
    scene_.pose_at_spawns();
  }
  scene_.forward();
  render_views(live, vp);
  draw_overlays(live, vp, info);
}

void Renderer::draw_plain(mjrRect vp) {
  if (!scene_.built()) scene_.ensure(default_spec_);
  if (scene_.model() != gl_model_) rebuild_gl();
  scene_.forward();
  mjv_updateScene(scene_.model(), scene_.data(), &opt_, nullptr, &cam_[0], mjCAT_ALL, &scn_);
  set_flags(false);
  mjr_render(vp, &scn_, &con_);
}

void Renderer::read_rgb(mjrRect vp, std::vector<unsigned char>& rgb) {
  rgb.resize(size_t(vp.width) * size_t(vp.height) * 3);
  mjr_readPixels(rgb.data(), nullptr, vp, &con_);
}

std::optional<Pixel> Renderer::project(View view, const double xyz[3], int frame_height) const {
  const int v = int(view);
  if (!drawn_[v]) return std::nullopt;
  const mjvGLCamera& c = glcam_[v];
  const mjrRect& r = rects_[v];
  double rel[3], right[3];
  for (int k = 0; k < 3; ++k) rel[k] = xyz[k] - c.pos[k];
  // right = forward x up
  right[0] = double(c.forward[1]) * c.up[2] - double(c.forward[2]) * c.up[1];
  right[1] = double(c.forward[2]) * c.up[0] - double(c.forward[0]) * c.up[2];
  right[2] = double(c.forward[0]) * c.up[1] - double(c.forward[1]) * c.up[0];
  double xc = 0, yc = 0, zc = 0;
  for (int k = 0; k < 3; ++k) {
    xc += rel[k] * right[k];
    yc += rel[k] * c.up[k];
    zc += rel[k] * c.forward[k];
  }
  if (zc <= c.frustum_near) return std::nullopt;
  const double xn = xc * c.frustum_near / zc, yn = yc * c.frustum_near / zc;
  const double aspect = double(r.width) / double(r.height);
  const double half_w = 0.5 * aspect * (c.frustum_top - c.frustum_bottom);
  const double u = (xn - (c.frustum_center - half_w)) / (2 * half_w);
  const double w = (yn - c.frustum_bottom) / (c.frustum_top - c.frustum_bottom);
  Pixel p;
  p.col = r.left + u * r.width;
  p.row = frame_height - (r.bottom + w * r.height);
  return p;
}

// ---- 2D overlays ------------------------------------------------------------

void Renderer::draw_overlays(const LiveState& live, mjrRect vp, const FrameInfo& info) {
  const auto& ov = cfg_.overlays;
  const bool has = live.has_trial();
  const TS& t = live.trial();

  if (ov.scoreboard) {
    std::string titles, values;
    auto row = [&](const std::string& a, const std::string& b) {
      titles += (titles.empty() ? "" : "\n") + a;
      values += (values.empty() ? "" : "\n") + b;
    };
    if (has) {
      row(fmt("Round %d", t.round_id), std::string(phase_name(t.phase)) + "  " + t.robot_role +
                                            "  " + t.method + "  " + t.robot_model);
      row("Clock", fmt("%.1f s  (%.1f s left)", t.clock_s, t.time_left_s));
      if (t.rounds_played > 0) {  // a session's score (a replayed sim game has none)
        row("Score", fmt("robot %d  human %d  draws %d", t.robot_wins, t.human_wins, t.draws));
        row("Session", "TD " + pct(t.touchdowns, t.rounds_played) + "  TO " +
                           pct(t.timeouts, t.rounds_played) + "  safe " +
                           pct(t.robot_safe_rounds, t.rounds_played) +
                           fmt(" (%d/%d)", t.robot_safe_rounds, t.rounds_played));
      }
      row("Filter", fmt("%s  %d interventions", mode_name(t.filter.mode), t.interventions));
      row("Human", fmt("%.2f m/s  peak %.2f m/s", t.human_speed, t.human_peak_speed));
    } else {
      row("Console", "waiting for TRIAL_STATE");
      if (!info.source.empty()) row("Source", info.source);
    }
    if (!info.caption.empty()) row("", info.caption);
    mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, vp, titles.c_str(), values.c_str(), &con_);
  }

  if (ov.health) {
    std::string titles, values;
    auto row = [&](const std::string& a, const std::string& b) {
      titles += (titles.empty() ? "" : "\n") + a;
      values += (values.empty() ? "" : "\n") + b;
    };
    // Operator commands come when the operator acts: no rate to keep up.
    auto link = [&](const s2c_lcm::link_health_t& l) {
      std::string age = l.age_ms < 0 ? "never" : fmt("%.0f ms", l.age_ms);
      const bool sporadic = l.channel == "OPERATOR_CMD" || l.channel == "ROUND_EVENT";
      const double limit_ms = l.channel == "CONSOLE_STATUS" ? 2500 : 500;  // 1 Hz vs tick rate
      const bool stale = !sporadic && (l.age_ms < 0 || l.age_ms > limit_ms);
      row(l.channel, fmt("%5.1f Hz %7s%s", l.rate_hz, age.c_str(), stale ? " !" : ""));
    };
    for (const auto& l : live.ui_links(info.now_us))
      if (l.channel != "ROUND_EVENT") link(l);
    if (live.has_status()) {
      const auto& s = live.status();
      for (const auto& l : s.links) link(l);
      row("Loop us", fmt("%.0f/%.0f/%.0f  jit %.0f  late %d", s.tick_median_us, s.tick_p99_us,
                         s.tick_max_us, s.period_jitter_us, s.overruns));
      row("Console", s.state + (s.twin ? " twin" : " hw") +
                         fmt("  cmds %d/%d%s", s.commands_accepted, s.commands_rejected,
                             s.hmac_required ? " HMAC" : ""));
      if (s.io_errors > 0 || s.action_faults > 0)
        row("Faults", fmt("io %d  action %d  %s !", s.io_errors, s.action_faults,
                          s.io_error.substr(0, 40).c_str()));
      for (const auto& j : s.jobs)
        row(fmt("Job %d", j.job_id),
            fmt("%s %s %3.0f%%", j.kind.c_str(), j.state.c_str(), 100.0 * j.progress));
    }
    // Remote clients of bus servers (BUS_CLIENTS): lag = age of the oldest
    // message still queued for the client; "!" past comm::kBusClientLagWarnMs.
    for (const auto& b : live.bus_clients(info.now_us)) {
      if (b.clients.empty()) row(b.server, "no remote clients");
      for (const auto& c : b.clients)
        row(c.peer, fmt("%s lag %4.0f ms%s", b.server.c_str(), c.lag_ms,
                        c.lag_ms > comm::kBusClientLagWarnMs ? " !" : ""));
    }
    mjr_overlay(mjFONT_NORMAL, mjGRID_TOPRIGHT, vp, titles.c_str(), values.c_str(), &con_);
  }

  // Bottom-left area, left of the inset: plots, gauges above them.
  mjrRect inset = cfg_.overlays.inset ? inset_rect(vp, scene_.rules()) : mjrRect{vp.left + vp.width, 0, 0, 0};
  const int pad = std::max(4, vp.height / 80);
  const int left_w = inset.left - vp.left - pad;
  const int plot_h = ov.plots ? int(0.22 * vp.height) : 0;
  if (ov.plots && left_w > 120)
    draw_plots(live, {vp.left + pad, vp.bottom + pad, left_w - pad, plot_h});
  if (ov.gauges && has && left_w > 120) {
    const int gh = 2 * con_.charHeight + 10;
    draw_gauges(live, {vp.left + pad, vp.bottom + pad + plot_h + pad,
                       std::min(left_w - pad, vp.width / 2), gh});
  }
  if (ov.banner) draw_banner(live, vp, info);
  if (info.recording) {
    // Just above the inset (or the bottom-right corner without it).
    const int w = text_width(con_, "REC", false) + 12;
    const int x = ov.inset ? inset.left : vp.left + vp.width - w - pad;
    const int y = ov.inset ? inset.bottom + inset.height + pad : vp.bottom + pad;
    mjr_label({x, y, w, con_.charHeight + 4},
              mjFONT_NORMAL, "REC", 0.8f, 0.05f, 0.05f, 0.9f, 1, 1, 1, &con_);
  }
}

void Renderer::draw_gauges(const LiveState& live, mjrRect area) {
  const auto& f = live.trial().filter;
  const float range = std::max({1.f, std::fabs(f.q_hat), std::fabs(f.value), std::fabs(f.threshold)});
  const int row_h = area.height / 2;
  const int label_w = text_width(con_, "Q^ -00.00", false) + 12;
  auto gauge = [&](int row, const char* name, float v, bool ok, const float* tick) {
    mjrRect r{area.left, area.bottom + (1 - row) * row_h, area.width, row_h - 2};
    std::string label = fmt("%s %+.2f", name, v);
    mjr_label({r.left, r.bottom, label_w, r.height}, mjFONT_NORMAL, label.c_str(), 0.1f, 0.1f, 0.1f,
              0.8f, 1, 1, 1, &con_);
    mjrRect bar{r.left + label_w, r.bottom, r.width - label_w, r.height};
    mjr_rectangle(bar, 0.15f, 0.15f, 0.15f, 0.8f);
    const int zero = bar.left + bar.width / 2;
    const int end = zero + int(0.5 * bar.width * std::clamp(v / range, -1.f, 1.f));
    mjrRect fill{std::min(zero, end), bar.bottom + 3, std::abs(end - zero), bar.height - 6};
    if (fill.width > 0)
      mjr_rectangle(fill, ok ? 0.2f : 0.95f, ok ? 0.85f : 0.2f, ok ? 0.3f : 0.15f, 1.f);
    mjr_rectangle({zero, bar.bottom, 1, bar.height}, 0.8f, 0.8f, 0.8f, 1.f);
    if (tick) {
      const int x = zero + int(0.5 * bar.width * std::clamp(*tick / range, -1.f, 1.f));
      mjr_rectangle({x - 1, bar.bottom, 3, bar.height}, 1.f, 1.f, 1.f, 1.f);
    }
  };
  gauge(0, "Q^", f.q_hat, f.q_hat >= f.threshold, &f.threshold);
  gauge(1, "V ", f.value, f.value >= 0, nullptr);
}

void Renderer::draw_plots(const LiveState& live, mjrRect area) {
  struct Line {
    const Series* s;
    const char* name;
    float rgb[3];
  };
  const std::vector<Line> lines[3] = {
      {{&live.q_hat(), "Q^", {0.3f, 0.6f, 1.f}},
       {&live.value(), "V", {0.3f, 0.95f, 0.4f}},
       {&live.threshold(), "thr", {0.9f, 0.9f, 0.9f}}},
      {{&live.robot_margin(), "robot", {0.3f, 0.6f, 1.f}},
       {&live.human_margin(), "human", {1.f, 0.6f, 0.2f}},
       {&live.hull_distance(), "hull", {0.9f, 0.9f, 0.9f}}},
      {{&live.human_speed(), "speed", {1.f, 0.6f, 0.2f}}}};
  const char* titles[3] = {"Q^ and V", "margins (m)", "human speed (m/s)"};
  const int w = area.width / 3;
  const double now = live.latest_t();
  const double window = cfg_.plot_s;
  for (int k = 0; k < 3; ++k) {
    mjvFigure& f = *figs_[size_t(k)];
    f.flg_extend = 1;
    f.flg_legend = k < 2 ? 1 : 0;
    f.legendrgba[3] = 0.3f;
    f.figurergba[0] = f.figurergba[1] = f.figurergba[2] = 0.05f;
    f.figurergba[3] = 0.6f;
    f.panergba[3] = 0.5f;
    f.gridsize[0] = 3;
    f.gridsize[1] = 3;
    f.linewidth = 2.f;
    f.range[0][0] = float(-window);
    f.range[0][1] = 0.f;
    f.range[1][0] = 0.f;
    f.range[1][1] = k == 2 ? 1.f : 0.f;  // speed starts at 0; the others fit the data
    std::snprintf(f.title, sizeof f.title, "%s", titles[k]);
    std::snprintf(f.xformat, sizeof f.xformat, "%%.0f");
    std::snprintf(f.minwidth, sizeof f.minwidth, "-0.0");
    for (int l = 0; l < mjMAXLINE; ++l) f.linepnt[l] = 0;
    for (size_t l = 0; l < lines[k].size(); ++l) {
      const Line& line = lines[k][l];
      std::snprintf(f.linename[l], sizeof f.linename[l], "%s", line.name);
      for (int c = 0; c < 3; ++c) f.linergb[l][c] = line.rgb[c];
      const auto& pts = line.s->points;
      const size_t stride = std::max<size_t>(1, pts.size() / (mjMAXLINEPNT - 1) + 1);
      int n = 0;
      for (size_t i = 0; i < pts.size() && n < mjMAXLINEPNT; i += stride) {
        f.linedata[l][2 * n] = float(pts[i].first - now);
        f.linedata[l][2 * n + 1] = pts[i].second;
        ++n;
      }
      f.linepnt[l] = n;
    }
    // Enough decimals that the three y ticks read differently (a Q^ trace
    // between 0.30 and 0.40 would otherwise be labelled 0.3, 0.4, 0.4).
    // (range lo >= hi: MuJoCo fits the data alone; otherwise it extends the range.)
    const bool fit = f.range[1][0] >= f.range[1][1];
    float lo = fit ? 1e30f : f.range[1][0], hi = fit ? -1e30f : f.range[1][1];
    for (size_t l = 0; l < lines[k].size(); ++l)
      for (int i = 0; i < f.linepnt[l]; ++i) {
        lo = std::min(lo, f.linedata[l][2 * i + 1]);
        hi = std::max(hi, f.linedata[l][2 * i + 1]);
      }
    const double step = hi > lo ? double(hi - lo) / (f.gridsize[1] - 1) : 0.0;
    const int decimals = step > 0 ? std::clamp(int(std::ceil(-std::log10(step))), 1, 3) : 1;
    std::snprintf(f.yformat, sizeof f.yformat, "%%.%df", decimals);
    mjr_figure({area.left + k * w, area.bottom, w - 4, area.height}, &f, &con_);
  }
}

void Renderer::draw_banner(const LiveState& live, mjrRect vp, const FrameInfo& info) {
  std::string text;
  bool big = true;
  float bg[4] = {0.1f, 0.1f, 0.1f, 0.75f};
  const TS& t = live.trial();
  double age_ms = -1;
  for (const auto& l : live.ui_links(info.now_us))
    if (l.channel == "TRIAL_STATE") age_ms = l.age_ms;
  if (!live.has_trial()) {
    text = "waiting for the console";
    big = false;
  } else if (t.phase == TS::PHASE_ESTOP) {
    text = "E-STOP";
    bg[0] = 0.85f, bg[1] = 0.05f, bg[2] = 0.05f, bg[3] = 0.9f;
  } else if (age_ms > 1000) {
    text = fmt("NO DATA for %.1f s", age_ms / 1000.0);
    bg[0] = 0.8f, bg[1] = 0.45f, bg[2] = 0.05f, bg[3] = 0.9f;
  } else if (t.phase == TS::PHASE_COUNTDOWN) {
    text = fmt("GET READY  %.0f", std::ceil(std::max(0.f, t.countdown_s)));
  } else if (t.phase == TS::PHASE_ARMED) {
    text = "ARMED  " + t.robot_role + "  " + t.method;
    big = false;
  } else if (t.phase == TS::PHASE_FINISHED) {
    text = "ROUND OVER";
    for (auto it = live.events().rbegin(); it != live.events().rend(); ++it)
      if (it->kind == RE::FINISHED && it->round_id == t.round_id) {
        std::string who = it->winner == "draw" ? "draw  "
                          : it->winner.empty()   ? ""
                                                 : it->winner + " wins  ";
        text = who + (it->winner == "draw" && it->cause == "draw" ? "" : it->cause);
        for (auto& c : text) c = char(std::toupper(static_cast<unsigned char>(c)));
        if (text.empty()) text = "ROUND OVER";
        break;
      }
  }
  if (text.empty()) return;
  const int w = text_width(con_, text, big) + 24;
  const int h = (big ? con_.charHeightBig : con_.charHeight) + 12;
  mjrRect r{vp.left + (vp.width - w) / 2, vp.bottom + int(0.62 * vp.height), w, h};
  mjr_label(r, big ? mjFONT_BIG : mjFONT_NORMAL, text.c_str(), bg[0], bg[1], bg[2], bg[3], 1, 1, 1,
            &con_);
}

}  // namespace s2c::ui
