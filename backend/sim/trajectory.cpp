#include "backend/sim/trajectory.h"

#include <cstdio>

#include "backend/base/fileio.h"

namespace s2c::sim {

TrajectoryCsv::TrajectoryCsv(const std::string& path, const World& world, bool filter_columns)
    : world_(world), path_(path), filter_(filter_columns) {
  std::vector<std::string> h = {"episode", "step", "t"};
  for (int p = 0; p < 2; ++p)
    for (auto f : {"x", "y", "yaw", "vx", "vy", "cos_tilt", "height", "g_solo", "g_coupled", "g_total"})
      h.push_back("p" + std::to_string(p) + "_" + f);
  h.push_back("hull_distance");
  for (int p = 0; p < 2; ++p)
    for (int k = 0; k < world.robot(p).action_dim(); ++k)
      h.push_back("a" + std::to_string(p) + "_" + std::to_string(k));
  h.push_back("event");
  for (int p = 0; p < 2; ++p) {
    for (auto f : {"qw", "qx", "qy", "qz"}) h.push_back("p" + std::to_string(p) + "_" + f);
    for (int k = 0; k < world.robot(p).joint_dim(); ++k)
      h.push_back("p" + std::to_string(p) + "_j" + std::to_string(k));
  }
  for (auto f : {"game", "p0_model", "p1_model"}) h.push_back(f);
  if (filter_)
    for (auto f : {"p0_filter_mode", "p0_q_hat", "p0_value", "p0_threshold", "p0_correction"})
      h.push_back(f);
  if (file_exists(path)) std::remove(path.c_str());
  out_ = std::make_unique<CsvAppender>(path, h);
}

static std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

void TrajectoryCsv::step(int episode, const Env& e, const float* x0, const float* x1,
                         const FilterColumns* f) {
  const double dt = world_.rules().control_dt;
  std::vector<std::string> r = {std::to_string(episode), std::to_string(e.step_count()),
                                num(e.step_count() * dt)};
  const auto& m = e.report().margins;
  for (int p = 0; p < 2; ++p) {
    const auto& s = e.player(p);
    for (double v : {s.pos.x, s.pos.y, s.yaw, s.vel.x, s.vel.y, s.cos_tilt, s.height,
                     m.solo[p].solo(), m.coupled[p], m.total[p]})
      r.push_back(num(v));
  }
  r.push_back(num(m.hull_distance));
  const float* x[2] = {x0, x1};
  for (int p = 0; p < 2; ++p)
    for (int k = 0; k < world_.robot(p).action_dim(); ++k) r.push_back(num(x[p][k]));
  r.push_back("");
  for (int p = 0; p < 2; ++p) {
    const auto& ms = e.measurement(p);
    for (double q : ms.quat) r.push_back(num(q));
    for (int k = 0; k < world_.robot(p).joint_dim(); ++k)
      r.push_back(size_t(k) < ms.q.size() ? num(ms.q[size_t(k)]) : "");
  }
  for (const std::string& s : {world_.rules().variant, world_.sim().player0, world_.sim().player1})
    r.push_back(s);
  if (filter_) {
    FilterColumns none;
    const FilterColumns& c = f ? *f : none;
    for (double v : {double(c.mode), c.q_hat, c.value, c.threshold, c.correction}) r.push_back(num(v));
  }
  out_->row(r);
}

void TrajectoryCsv::end(int episode, const EpisodeSummary& s) {
  const double dt = world_.rules().control_dt;
  std::vector<std::string> r = {std::to_string(episode), std::to_string(s.steps), num(s.steps * dt)};
  for (int p = 0; p < 2; ++p)
    for (int k = 0; k < 10; ++k) r.push_back("");
  r.push_back("");
  for (int p = 0; p < 2; ++p)
    for (int k = 0; k < world_.robot(p).action_dim(); ++k) r.push_back("");
  r.push_back(game::cause_name(s.verdict.cause));
  for (int p = 0; p < 2; ++p)
    for (int k = 0; k < 4 + world_.robot(p).joint_dim(); ++k) r.push_back("");
  for (const std::string& v : {world_.rules().variant, world_.sim().player0, world_.sim().player1})
    r.push_back(v);
  if (filter_)
    for (int k = 0; k < 5; ++k) r.push_back("");
  out_->row(r);
}

}  // namespace s2c::sim
