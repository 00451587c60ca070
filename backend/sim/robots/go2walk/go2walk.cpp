#include "backend/sim/robots/go2walk/go2walk.h"

#include <algorithm>
#include <cmath>

#include "backend/sim/robots/go2/go2_body.h"

namespace s2c::sim {
namespace {

// The go2's parameters with the walker's PD gains.
Go2Params walker_body(Go2Params body, const Go2WalkParams& walk) {
  body.kp = walk.kp;
  body.kd = walk.kd;
  return body;
}

class Go2WalkRobot final : public Robot {
 public:
  Go2WalkRobot(const mjModel* m, const std::string& prefix, const Go2Params& body,
               const Go2WalkParams& walk, game::Hull hull,
               std::shared_ptr<const policy::TaskPolicy> residual)
      : body_(m, prefix, walker_body(body, walk), hull),
        walker_(walk, m->opt.timestep),
        limits_(go2walk_limits(walk)),
        residual_(std::move(residual)) {}

  void reset(mjModel* mw, const mjModel* base, mjData* d, const game::Pose2& pose,
             const RobotRandomization& rnd) override {
    body_.reset(mw, base, d, pose, rnd);
    walker_.reset();
    request_ = {};
    pending_ = overdue_ = false;
    have_last_ = false;
  }

  void set_action(const double* a) override {
    overdue_ = pending_;  // the last one never took effect (latency past the period)
    pending_ = true;
    PlanarCommand c = planar_command(limits_, a);
    request_ = {c.forward, c.lateral, c.yaw_rate};
  }

  void before_substep(const mjModel* m, mjData* d, int substep) override {
    // The walker's control step runs when the action takes effect (after the
    // drawn latency), on the state of that instant.
    if (pending_ && (substep >= body_.latency_substeps() || overdue_)) {
      control_step(m, d);
      pending_ = overdue_ = false;
    }
    walker_pd_substep(walker_, body_, d, m->opt.timestep, last_, have_last_);
  }

  void measure(const mjModel* m, const mjData* d, Measurement& out) const override {
    body_.measure(m, d, out);
  }
  void push(double fx, double fy, int substeps) override { body_.push.start(fx, fy, substeps); }
  void save_state(BlobWriter& w) const override {
    body_.save(w);
    walker_.save(w);
    w.put(request_);
    w.put<uint8_t>(uint8_t(pending_) | uint8_t(overdue_ << 1) | uint8_t(have_last_ << 2));
    w.put(last_);
  }
  void load_state(BlobReader& r) override {
    body_.load(r);
    walker_.load(r);
    request_ = r.get<std::array<double, 3>>();
    const uint8_t f = r.get<uint8_t>();
    pending_ = f & 1;
    overdue_ = f & 2;
    have_last_ = f & 4;
    last_ = r.get<Go2Joints>();
  }

 private:
  void control_step(const mjModel* m, const mjData* d) {
    body_.measure(m, d, meas_);
    float obs[kWalkerObsDim];
    walker_.begin_step(meas_, request_.data(), obs);
    if (residual_) {
      float r[kWalkerActDim];
      residual_->act1(obs, r, scratch_);
      walker_.set_residual(r);
    }
  }

  Go2Body body_;
  Walker walker_;
  PlanarParams limits_;
  std::shared_ptr<const policy::TaskPolicy> residual_;
  policy::TaskPolicy::Scratch scratch_;
  Measurement meas_;
  std::array<double, 3> request_{};
  bool pending_ = false, overdue_ = false, have_last_ = false;
  Go2Joints last_{};
};

class Go2WalkModel final : public PlanarLikeModel {
 public:
  Go2WalkModel(const Go2Params& body, const Go2WalkParams& walk)
      : PlanarLikeModel(go2walk_limits(walk)), body_(body), walk_(walk),
        residual_(load_walker_policy(walk)) {}
  std::string name() const override { return "go2walk"; }
  std::string trained_as() const override { return "planar"; }
  std::string mjcf_asset() const override { return "robots/go2.xml"; }
  int joint_dim() const override { return 12; }
  std::unique_ptr<Robot> bind(const mjModel* m, const std::string& prefix) const override {
    return std::make_unique<Go2WalkRobot>(m, prefix, body_, walk_, hull(), residual_);
  }
  bool standing_joint_angle(const std::string& joint, double& angle) const override {
    return go2_standing_joint_angle(go2_default_pose(body_), joint, angle);
  }

 private:
  Go2Params body_;
  Go2WalkParams walk_;
  std::shared_ptr<const policy::TaskPolicy> residual_;
};

}  // namespace

void walker_pd_substep(Walker& walker, Go2Body& body, mjData* d, double dt, Go2Joints& last, bool& have_last) {
  const Go2Joints t = walker.substep_targets();
  Go2Joints t_dot{};
  if (have_last)
    for (int i = 0; i < 12; ++i) t_dot[size_t(i)] = (t[size_t(i)] - last[size_t(i)]) / dt;
  last = t;
  have_last = true;
  body.pd_to(d, t, &t_dot);
}

PlanarParams go2walk_limits(const Go2WalkParams& w) {
  PlanarParams p;
  p.max_forward = w.max_forward;
  p.max_backward = w.max_backward;
  p.max_lateral = w.max_lateral;
  p.max_yaw_rate = w.max_yaw_rate;
  p.max_accel = w.max_accel;
  p.max_yaw_accel = w.max_yaw_accel;
  return p;
}

std::unique_ptr<RobotModel> make_go2walk_model(const Go2Params& body, const Go2WalkParams& walk) {
  return std::make_unique<Go2WalkModel>(body, walk);
}

}  // namespace s2c::sim
