#include "training/walker/walker_env.h"

#include <algorithm>
#include <cmath>

#include "backend/base/blob.h"
#include "backend/base/error.h"
#include "backend/sim/robots/go2walk/go2walk.h"
#include "backend/sim/snapshot.h"

namespace s2c::walker {

namespace {
constexpr uint64_t kSnapshotV1 = 0x53324357'4B450001ull;  // "S2CWKE" v1

double draw(Rng& rng, const std::vector<double>& range) {
  return rng.uniform(range.front(), range.back());
}
}  // namespace

std::shared_ptr<const sim::World> walker_world(const WalkerTrainConfig& c) {
  sim::SimConfig s = c.sim;
  if (s.player0 != "go2walk")
    throw InputError(bad_value("config", "sim.player0", s.player0, "go2walk (the walker trains on it)"));
  s.player1 = "human";
  game::Rules r;
  r.variant = "symmetric";
  r.field_length = 90;
  r.field_width = 90;
  r.symmetric.spawn_x = 20;
  r.episode_s = std::max(70.0, c.walker.episode_s + 1);
  return sim::World::build(s, r);
}

WalkerEnv::WalkerEnv(std::shared_ptr<const sim::World> world, const TaskConfig& task, uint64_t seed)
    : world_(std::move(world)), task_(task), walk_(world_->sim().robots.go2walk), rng_(seed) {
  const mjModel* base = world_->model();
  model_ = mj_copyModel(nullptr, base);
  data_ = mj_makeData(model_);
  sim::Go2Params body = world_->sim().robots.go2;
  body.kp = walk_.kp;  // the walker's PD gains (as robots/go2walk)
  body.kd = walk_.kd;
  body_ = std::make_unique<sim::Go2Body>(model_, sim::World::prefix(0), body, world_->robot(0).hull());
  walker_ = std::make_unique<sim::Walker>(walk_, model_->opt.timestep);
  human_ = world_->robot(1).bind(model_, sim::World::prefix(1));
  episode_steps_ = std::max(1, int(std::lround(task_.episode_s / world_->sim().control_dt())));
  reset();
}

WalkerEnv::~WalkerEnv() {
  if (data_) mj_deleteData(data_);
  if (model_) mj_deleteModel(model_);
}

void WalkerEnv::reset() {
  const auto& rz = world_->sim().randomization;
  mj_resetData(model_, data_);
  draw_ = {};
  if (rz.enabled) {
    draw_.friction_scale = rng_.uniform(rz.friction[0], rz.friction.back());
    draw_.mass_scale = rng_.uniform(rz.mass[0], rz.mass.back());
    draw_.kp_scale = rng_.uniform(rz.kp[0], rz.kp.back());
    draw_.kd_scale = rng_.uniform(rz.kd[0], rz.kd.back());
    draw_.latency_substeps = int(rng_.below(uint64_t(rz.max_latency_substeps) + 1));
  }
  game::Pose2 pose;
  pose.x = -10;
  pose.y = 0;
  pose.yaw = rng_.uniform(-M_PI, M_PI);
  body_->reset(model_, world_->model(), data_, pose, draw_);
  game::Pose2 far;
  far.x = 30;
  human_->reset(nullptr, world_->model(), data_, far, {});
  walker_->reset();
  have_last_ = false;
  last_ = {};
  prev_r_ = {};
  step_ = 0;
  mj_forward(model_, data_);
  body_->measure(model_, data_, meas_);
  const auto& pu = task_.pushes;
  push_in_ = pu.enabled ? std::max(1, int(draw(rng_, pu.every_s) / world_->sim().control_dt())) : -1;
  new_segment();
  observe(obs_.data());
}

void WalkerEnv::new_segment() {
  const auto& c = task_.commands;
  segment_left_ = std::max(1, int(draw(rng_, c.segment_s) / world_->sim().control_dt()));
  since_change_ = 0;
  const double u = rng_.uniform();
  want_ = {0, 0, 0};
  if (u < c.p_zero) return;
  if (u < c.p_zero + c.p_top) {
    switch (rng_.below(6)) {
      case 0: want_[0] = walk_.max_forward; break;
      case 1: want_[0] = -walk_.max_backward; break;
      case 2: want_[1] = walk_.max_lateral; break;
      case 3: want_[1] = -walk_.max_lateral; break;
      case 4: want_[2] = walk_.max_yaw_rate; break;
      default: want_[2] = -walk_.max_yaw_rate; break;
    }
    return;
  }
  // A uniform draw inside the limits; each axis is left at 0 a third of the time.
  want_[0] = rng_.uniform(-walk_.max_backward, walk_.max_forward);
  want_[1] = rng_.uniform(-walk_.max_lateral, walk_.max_lateral);
  want_[2] = rng_.uniform(-walk_.max_yaw_rate, walk_.max_yaw_rate);
  for (double& x : want_)
    if (rng_.uniform() < 1.0 / 3.0) x = 0;
}

void WalkerEnv::observe(float* out) { walker_->begin_step(meas_, want_.data(), out); }

StepInfo WalkerEnv::step(const float* r_in) {
  const auto& sc = world_->sim();
  std::array<float, sim::kWalkerActDim> r;
  for (int i = 0; i < sim::kWalkerActDim; ++i)
    r[size_t(i)] = std::isfinite(r_in[i]) ? std::clamp(r_in[i], -1.0f, 1.0f) : 0.0f;
  walker_->set_residual(r.data());
  if (push_in_ > 0 && --push_in_ == 0) {
    const auto& pu = task_.pushes;
    const double f = draw(rng_, pu.force), ang = rng_.uniform(-M_PI, M_PI);
    body_->push.start(f * std::cos(ang), f * std::sin(ang),
                      std::max(1, int(std::lround(pu.duration_s / model_->opt.timestep))));
    push_in_ = std::max(1, int(draw(rng_, pu.every_s) / sc.control_dt()));
  }
  for (int s = 0; s < sc.substeps; ++s) {
    sim::walker_pd_substep(*walker_, *body_, data_, model_->opt.timestep, last_, have_last_);
    if (ctrl_log_) ctrl_log_->insert(ctrl_log_->end(), data_->ctrl, data_->ctrl + model_->nu);
    mj_step(model_, data_);
  }
  body_->measure(model_, data_, meas_);

  // Reward on the ramped command the walker follows (what it observes).
  const auto& rw = task_.reward;
  const auto& cmd = walker_->command();
  const auto& p = meas_.planar;
  const double c = std::cos(p.yaw), s = std::sin(p.yaw);
  const double vx = c * p.vel.x + s * p.vel.y, vy = -s * p.vel.x + c * p.vel.y;
  const double ex = vx - cmd[0], ey = vy - cmd[1], ew = p.yaw_rate - cmd[2];
  double mag = 0, rate = 0;
  for (int i = 0; i < sim::kWalkerActDim; ++i) {
    mag += double(r[size_t(i)]) * r[size_t(i)];
    const double d = double(r[size_t(i)]) - prev_r_[size_t(i)];
    rate += d * d;
  }
  prev_r_ = r;
  double R[9];
  mju_quat2Mat(R, meas_.quat);
  const double tilt2 = R[6] * R[6] + R[7] * R[7];
  StepInfo info;
  info.reward = rw.lin * std::exp(-(ex * ex + ey * ey) / rw.sigma) +
                rw.yaw * std::exp(-ew * ew / rw.sigma) - rw.residual * mag / sim::kWalkerActDim -
                rw.rate * rate / sim::kWalkerActDim - rw.tilt * tilt2;
  // The error against the command asked for (what the schedule evaluation measures).
  info.lin_error = std::hypot(vx - want_[0], vy - want_[1]);
  info.yaw_error = std::abs(p.yaw_rate - want_[2]);
  info.settled = ++since_change_ > 50;
  info.fell = p.cos_tilt < std::cos(rw.fall_tilt_deg * M_PI / 180.0) || p.height < rw.fall_height ||
              !std::isfinite(p.height);
  if (info.fell) info.reward -= rw.fall;
  info.truncated = !info.fell && ++step_ >= episode_steps_;
  if (info.fell || info.truncated) {
    observe(final_obs_.data());
    reset();
    return info;
  }
  if (--segment_left_ <= 0) new_segment();
  observe(obs_.data());
  return info;
}

std::string WalkerEnv::snapshot() const {
  BlobWriter w;
  const mjModel* m = model_;
  w.put<uint64_t>(kSnapshotV1);
  sim::put_mj_state(w, m, data_);
  sim::put_draws(w, draw_);
  body_->save(w);
  walker_->save(w);
  human_->save_state(w);
  sim::put_measurement(w, meas_);
  w.put(obs_);
  w.put(final_obs_);
  w.put(prev_r_);
  w.put(want_);
  w.put(last_);
  w.put<uint8_t>(have_last_);
  for (int x : {step_, segment_left_, since_change_, push_in_}) w.put<int32_t>(x);
  w.put(rng_.state());
  return w.take();
}

void WalkerEnv::restore(const std::string& blob) {
  BlobReader r(blob);
  if (r.get<uint64_t>() != kSnapshotV1) throw std::runtime_error("walker snapshot: not a walker environment");
  const mjModel* m = model_;
  sim::get_mj_state(r, m, data_);
  std::vector<double> qpos(data_->qpos, data_->qpos + m->nq), qvel(data_->qvel, data_->qvel + m->nv);
  draw_ = sim::get_draws(r);
  // Re-applies the episode's model randomization (it re-places the robot too;
  // the saved positions are written back below).
  body_->reset(model_, world_->model(), data_, game::Pose2{}, draw_);
  body_->load(r);
  walker_->load(r);
  human_->load_state(r);
  std::copy(qpos.begin(), qpos.end(), data_->qpos);
  std::copy(qvel.begin(), qvel.end(), data_->qvel);
  sim::get_measurement(r, meas_);
  obs_ = r.get<decltype(obs_)>();
  final_obs_ = r.get<decltype(final_obs_)>();
  prev_r_ = r.get<decltype(prev_r_)>();
  want_ = r.get<std::array<double, 3>>();
  last_ = r.get<sim::Go2Joints>();
  have_last_ = r.get<uint8_t>() != 0;
  step_ = r.get<int32_t>();
  segment_left_ = r.get<int32_t>();
  since_change_ = r.get<int32_t>();
  push_in_ = r.get<int32_t>();
  rng_.set_state(r.get<Rng::State>());
  if (!r.done()) throw std::runtime_error("walker snapshot: trailing bytes (another world?)");
}

}  // namespace s2c::walker
