#include "backend/sim/robots/planar/planar.h"

#include <algorithm>
#include <cmath>

#include "backend/sim/robots/planar_body.h"

namespace s2c::sim {
namespace {

constexpr int kAction = 3;

class PlanarRobot final : public PlanarBodyRobot<kAction> {
 public:
  PlanarRobot(const mjModel* m, const std::string& prefix, const PlanarParams& p, game::Hull hull)
      : PlanarBodyRobot(m, prefix, hull), p_(p) {}

 private:
  Command command(const double* a) const override {
    Command c;
    for (int i = 0; i < kAction; ++i) c[i] = std::clamp(std::isfinite(a[i]) ? a[i] : 0.0, -1.0, 1.0);
    return c;
  }
  void drive(const mjModel* m, mjData* d, const Command& c) const override {
    double yaw = d->qpos[body_.qyaw];
    PlanarCommand pc = planar_command(p_, c.data());
    game::Vec2 v_ref = game::rotate({pc.forward, pc.lateral}, yaw);
    body_.track(m, d, v_ref, pc.yaw_rate, p_.max_accel, p_.max_yaw_accel, p_.track_tau);
  }
  PlanarParams p_;
};

class PlanarModel final : public PlanarLikeModel {
 public:
  explicit PlanarModel(const PlanarParams& p) : PlanarLikeModel(p) {}
  std::string name() const override { return "planar"; }
  std::string mjcf_asset() const override { return "robots/planar.xml"; }
  std::unique_ptr<Robot> bind(const mjModel* m, const std::string& prefix) const override {
    return std::make_unique<PlanarRobot>(m, prefix, limits(), hull());
  }
};

}  // namespace

int PlanarLikeModel::policy_proprio_dim() const { return kPlanarProprioDim; }
int PlanarLikeModel::filter_proprio_dim() const { return kPlanarProprioDim; }
void PlanarLikeModel::policy_proprio(const Measurement& m, double* out) const { planar_proprio(m, out); }
void PlanarLikeModel::filter_proprio(const Measurement& m, double* out) const { planar_proprio(m, out); }
bool PlanarLikeModel::velocity_action(const Measurement& m, game::Vec2 v_world, double desired_yaw,
                                      double* a) const {
  planar_velocity_action(limits_, m, v_world, desired_yaw, a);
  return true;
}

std::unique_ptr<RobotModel> make_planar_model(const PlanarParams& p) {
  return std::make_unique<PlanarModel>(p);
}

PlanarCommand planar_command(const PlanarParams& p, const double* a) {
  double u[3];
  for (int i = 0; i < 3; ++i) u[i] = std::isfinite(a[i]) ? std::clamp(a[i], -1.0, 1.0) : 0.0;
  PlanarCommand c;
  c.forward = u[0] >= 0 ? u[0] * p.max_forward : u[0] * p.max_backward;
  c.lateral = u[1] * p.max_lateral;
  c.yaw_rate = u[2] * p.max_yaw_rate;
  return c;
}

void planar_velocity_action(const PlanarParams& p, const Measurement& m, game::Vec2 v_world,
                            double desired_yaw, double* a) {
  game::Vec2 vb = game::to_body(v_world, m.planar.yaw);
  a[0] = vb.x >= 0 ? vb.x / p.max_forward : (p.max_backward > 0 ? vb.x / p.max_backward : 0);
  a[1] = p.max_lateral > 0 ? vb.y / p.max_lateral : 0;
  a[2] = 3.0 * game::wrap_angle(desired_yaw - m.planar.yaw) / p.max_yaw_rate;
  for (int i = 0; i < 3; ++i) a[i] = std::clamp(a[i], -1.0, 1.0);
}

void planar_action(const PlanarParams& p, const PlanarCommand& c, double* a) {
  auto ratio = [](double x, double scale) { return scale > 0 && std::isfinite(x) ? x / scale : 0.0; };
  a[0] = c.forward >= 0 ? ratio(c.forward, p.max_forward) : ratio(c.forward, p.max_backward);
  a[1] = ratio(c.lateral, p.max_lateral);
  a[2] = ratio(c.yaw_rate, p.max_yaw_rate);
  for (int i = 0; i < 3; ++i) a[i] = std::clamp(a[i], -1.0, 1.0);
}

}  // namespace s2c::sim
