#include "backend/sim/env.h"

#include <algorithm>
#include <cmath>

#include "backend/sim/observation.h"
#include "backend/sim/snapshot.h"

namespace s2c::sim {

Env::Env(std::shared_ptr<const World> world, uint64_t seed, EnvOptions options)
    : world_(std::move(world)), options_(options), referee_(world_->rules()), rng_(seed) {
  const mjModel* base = world_->model();
  if (world_->sim().randomization.enabled) {
    own_model_ = mj_copyModel(nullptr, base);
    model_ = own_model_;
  } else {
    model_ = base;
  }
  data_ = mj_makeData(model_);
  for (int p = 0; p < 2; ++p) {
    robots_[p] = world_->robot(p).bind(model_, World::prefix(p));
    executed_[p].assign(world_->robot(p).action_dim(), 0.0);
    proposed_[p].assign(world_->robot(p).action_dim(), 0.0);
  }
  reset();
}

Env::~Env() {
  if (data_) mj_deleteData(data_);
  if (own_model_) mj_deleteModel(own_model_);
}

void Env::reset() {
  const auto& rules = world_->rules();
  const auto& rz = world_->sim().randomization;
  std::array<game::Pose2, 2> poses = {rules.spawn(0), rules.spawn(1)};
  if (rz.enabled)
    for (auto& p : poses) {
      p.x += rng_.uniform(-rz.spawn_xy, rz.spawn_xy);
      p.y += rng_.uniform(-rz.spawn_xy, rz.spawn_xy);
      p.yaw += rng_.uniform(-rz.spawn_yaw, rz.spawn_yaw);
    }
  begin_episode(poses, {});
}

void Env::reset_to(const std::array<game::Pose2, 2>& poses,
                   const std::array<game::Vec2, 2>& velocities) {
  begin_episode(poses, velocities);
}

void Env::begin_episode(const std::array<game::Pose2, 2>& poses,
                        const std::array<game::Vec2, 2>& velocities) {
  const auto& rz = world_->sim().randomization;
  mj_resetData(model_, data_);
  for (int p = 0; p < 2; ++p) {
    RobotRandomization draw;
    if (rz.enabled) {
      draw.friction_scale = rng_.uniform(rz.friction[0], rz.friction.back());
      draw.mass_scale = rng_.uniform(rz.mass[0], rz.mass.back());
      draw.kp_scale = rng_.uniform(rz.kp[0], rz.kp.back());
      draw.kd_scale = rng_.uniform(rz.kd[0], rz.kd.back());
      draw.latency_substeps = static_cast<int>(rng_.below(uint64_t(rz.max_latency_substeps) + 1));
    }
    draws_[p] = draw;
    robots_[p]->reset(own_model_, world_->model(), data_, poses[p], draw);
    std::fill(executed_[p].begin(), executed_[p].end(), 0.0);
    std::fill(proposed_[p].begin(), proposed_[p].end(), 0.0);
  }
  // Initial planar velocities: written into the root's qvel through the measurement
  // convention of each robot (x, y are the first two velocity dofs of every model).
  for (int p = 0; p < 2; ++p) {
    if (velocities[p].x == 0 && velocities[p].y == 0) continue;
    int body = mj_name2id(model_, mjOBJ_BODY, (World::prefix(p) + "trunk").c_str());
    int jnt = model_->body_jntadr[body];
    int dof = model_->jnt_dofadr[jnt];
    data_->qvel[dof] = velocities[p].x;
    data_->qvel[dof + 1] = velocities[p].y;
  }
  mj_forward(model_, data_);
  referee_.reset();
  summary_ = EpisodeSummary{};
  progress_ = {0, 0};
  done_ = false;
  refresh_measurements();
  report_ = game::StepReport{};
  report_.margins = referee_.margins(meas_[0].planar, meas_[1].planar);
}

void Env::refresh_measurements() {
  for (int p = 0; p < 2; ++p) robots_[p]->measure(model_, data_, meas_[p]);
}

void Env::step(const std::array<const double*, 2>& executed,
               const std::array<const double*, 2>& proposed) {
  const auto& rules = world_->rules();
  std::array<double, 2> before;
  for (int p = 0; p < 2; ++p) {
    const int A = world_->robot(p).action_dim();
    for (int i = 0; i < A; ++i) {
      double e = executed[p][i];
      executed_[p][i] = std::isfinite(e) ? std::clamp(e, -1.0, 1.0) : 0.0;
      double q = proposed[p] ? proposed[p][i] : e;
      proposed_[p][i] = std::isfinite(q) ? std::clamp(q, -1.0, 1.0) : 0.0;
    }
    robots_[p]->set_action(executed_[p].data());
    before[p] = rules.distance_to_goal(p, meas_[p].planar.pos);
  }
  const int substeps = world_->sim().substeps;
  for (int s = 0; s < substeps; ++s) {
    for (int p = 0; p < 2; ++p) robots_[p]->before_substep(model_, data_, s);
    mj_step(model_, data_);
  }
  refresh_measurements();
  for (int p = 0; p < 2; ++p)
    progress_[p] = before[p] - rules.distance_to_goal(p, meas_[p].planar.pos);

  report_ = referee_.step(meas_[0].planar, meas_[1].planar);
  game::Verdict& v = report_.verdict;
  // Variants of the game used in training: see EnvOptions.
  if (v.terminal && v.fault >= 0 && !options_.absorbing_violations) {
    bool time_up = referee_.steps() >= rules.episode_steps();
    std::array<bool, 2> crossed = {rules.crossed_goal(0, meas_[0].planar.pos),
                                   rules.crossed_goal(1, meas_[1].planar.pos)};
    game::StepMargins no_violation = report_.margins;
    no_violation.violated = {false, false};
    v = game::adjudicate(rules, no_violation, crossed, time_up);
  }
  if (v.terminal && v.cause == game::Cause::Touchdown && !options_.end_on_touchdown) {
    bool time_up = referee_.steps() >= rules.episode_steps();
    v = game::Verdict{};
    if (time_up) v = game::adjudicate(rules, game::StepMargins{}, {false, false}, true);
  }
  if (v.terminal && v.cause == game::Cause::TimeOut && options_.time_limit_truncates)
    v.truncated = true;
  summary_.steps = referee_.steps();
  for (int p = 0; p < 2; ++p) {
    if (report_.margins.violated[p]) {
      summary_.violated[p] = true;
      summary_.violation_steps[p]++;
    }
  }
  auto r = report_.reward();
  summary_.reward_sum[0] += r[0];
  summary_.reward_sum[1] += r[1];
  if (v.terminal) {
    done_ = true;
    summary_.verdict = v;
  }
}

void Env::set_clock(int steps) {
  referee_.set_steps(std::clamp(steps, 0, world_->rules().episode_steps() - 1));
}

void Env::note_decision(int player, const ActionDecision& d) {
  if (d.mode != 0) summary_.interventions[player]++;
  summary_.correction_sum[player] += d.correction;
}

double Env::time() const { return referee_.steps() * world_->rules().control_dt; }

double Env::time_left_frac() const {
  int total = world_->rules().episode_steps();
  return std::max(0.0, double(total - referee_.steps()) / total);
}

int Env::policy_obs_dim(int p) const { return sim::policy_obs_dim(world_->robot(p)); }
int Env::filter_obs_dim(int p) const { return sim::filter_obs_dim(world_->robot(p)); }

void Env::policy_obs(int p, float* out) const {
  ObsInput in{&world_->rules(), &world_->sim().obs, &world_->robot(p), p, &meas_[p],
              &meas_[1 - p].planar, proposed_[p].data(), time_left_frac(),
              report_.margins.hull_distance};
  build_policy_obs(in, out);
}

void Env::filter_obs(int p, float* out) const {
  ObsInput in{&world_->rules(), &world_->sim().obs, &world_->robot(p), p, &meas_[p],
              &meas_[1 - p].planar, executed_[p].data(), time_left_frac(),
              report_.margins.hull_distance, &referee_.ema()};
  build_filter_obs(in, out);
}

namespace {
constexpr uint64_t kSnapshotV1 = 0x53324345'4E560001ull;  // "S2CENV" v1
// v2: the report's fault EMAs (ema_before) follow its closing speeds.
constexpr uint64_t kSnapshotV2 = 0x53324345'4E560002ull;
// Field by field (no struct padding in the bytes: equal states, equal blobs).
void put_verdict(BlobWriter& w, const game::Verdict& v) {
  w.put<uint8_t>(v.terminal);
  w.put<int32_t>(v.winner);
  w.put<int32_t>(v.fault);
  w.put<int32_t>(int(v.cause));
  w.put<uint8_t>(v.truncated);
  w.put(v.reward0);
}
game::Verdict get_verdict(BlobReader& r) {
  game::Verdict v;
  v.terminal = r.get<uint8_t>();
  v.winner = r.get<int32_t>();
  v.fault = r.get<int32_t>();
  v.cause = game::Cause(r.get<int32_t>());
  v.truncated = r.get<uint8_t>();
  v.reward0 = r.get<double>();
  return v;
}
void put_summary(BlobWriter& w, const EpisodeSummary& s) {
  put_verdict(w, s.verdict);
  w.put<int32_t>(s.steps);
  for (int p = 0; p < 2; ++p) {
    w.put<uint8_t>(s.violated[p]);
    w.put<int32_t>(s.violation_steps[p]);
    w.put<int32_t>(s.interventions[p]);
    w.put(s.correction_sum[p]);
    w.put(s.reward_sum[p]);
  }
}
EpisodeSummary get_summary(BlobReader& r) {
  EpisodeSummary s;
  s.verdict = get_verdict(r);
  s.steps = r.get<int32_t>();
  for (int p = 0; p < 2; ++p) {
    s.violated[p] = r.get<uint8_t>();
    s.violation_steps[p] = r.get<int32_t>();
    s.interventions[p] = r.get<int32_t>();
    s.correction_sum[p] = r.get<double>();
    s.reward_sum[p] = r.get<double>();
  }
  return s;
}
}  // namespace

std::string Env::snapshot() const {
  BlobWriter w;
  const mjModel* m = model_;
  w.put<uint64_t>(kSnapshotV2);
  put_mj_state(w, m, data_);
  for (int p = 0; p < 2; ++p) {
    put_draws(w, draws_[p]);
    robots_[p]->save_state(w);
    put_measurement(w, meas_[p]);
    w.put_vector(executed_[p]);
    w.put_vector(proposed_[p]);
  }
  w.put(referee_.ema());
  w.put<int>(referee_.steps());
  w.put(progress_);
  put_summary(w, summary_);
  put_verdict(w, report_.verdict);
  w.put(report_.ema);
  w.put(report_.closing);
  w.put(report_.ema_before);
  w.put<uint8_t>(done_);
  w.put(rng_.state());
  return w.take();
}

void Env::restore(const std::string& blob) {
  BlobReader r(blob);
  const uint64_t version = r.get<uint64_t>();
  if (version != kSnapshotV1 && version != kSnapshotV2)
    throw std::runtime_error("snapshot: not an environment snapshot");
  const mjModel* m = model_;
  get_mj_state(r, m, data_);
  std::vector<double> qpos(data_->qpos, data_->qpos + m->nq), qvel(data_->qvel, data_->qvel + m->nv);
  for (int p = 0; p < 2; ++p) {
    draws_[p] = get_draws(r);
    // Re-applies the episode's model randomization (it also re-places the
    // robot; the saved positions are written back below).
    robots_[p]->reset(own_model_, world_->model(), data_, game::Pose2{}, draws_[p]);
    robots_[p]->load_state(r);
    get_measurement(r, meas_[p]);
    r.get_vector(executed_[p]);
    r.get_vector(proposed_[p]);
  }
  std::copy(qpos.begin(), qpos.end(), data_->qpos);
  std::copy(qvel.begin(), qvel.end(), data_->qvel);
  auto ema = r.get<std::array<double, 2>>();
  int steps = r.get<int>();
  referee_.restore(ema, steps);
  progress_ = r.get<std::array<double, 2>>();
  summary_ = get_summary(r);
  report_.verdict = get_verdict(r);
  report_.ema = r.get<std::array<double, 2>>();
  report_.closing = r.get<std::array<double, 2>>();
  // v1 kept no fault EMAs: its report is re-derived with the current ones, as
  // v1 restored it.
  report_.ema_before = version == kSnapshotV2 ? r.get<std::array<double, 2>>() : ema;
  report_.margins = referee_.margins(meas_[0].planar, meas_[1].planar, report_.ema_before);
  done_ = r.get<uint8_t>() != 0;
  rng_.set_state(r.get<Rng::State>());
  if (!r.done()) throw std::runtime_error("snapshot: trailing bytes (another world?)");
}

}  // namespace s2c::sim
