#include "backend/sim/robots/human/human.h"

#include <algorithm>
#include <cmath>

#include "backend/sim/robots/planar_body.h"

namespace s2c::sim {
namespace {

constexpr int kAction = 2;

class HumanBody final : public PlanarBodyRobot<kAction> {
 public:
  HumanBody(const mjModel* m, const std::string& prefix, const HumanParams& p, game::Hull hull)
      : PlanarBodyRobot(m, prefix, hull), p_(p) {}

 private:
  // A world-frame velocity direction, its norm clipped to 1.
  Command command(const double* a) const override {
    double x = std::isfinite(a[0]) ? a[0] : 0.0, y = std::isfinite(a[1]) ? a[1] : 0.0;
    double n = std::hypot(x, y);
    if (n > 1.0) x /= n, y /= n;
    return {x, y};
  }
  // Runs at the commanded velocity and turns to face where it is going.
  void drive(const mjModel* m, mjData* d, const Command& c) const override {
    game::Vec2 v_ref{c[0] * p_.max_speed, c[1] * p_.max_speed};
    game::Vec2 v{d->qvel[body_.vx], d->qvel[body_.vy]};
    double w_ref = 0;
    if (v.norm() > 0.3) {
      double err = game::wrap_angle(std::atan2(v.y, v.x) - d->qpos[body_.qyaw]);
      w_ref = std::clamp(8.0 * err, -p_.max_yaw_rate, p_.max_yaw_rate);
    }
    body_.track(m, d, v_ref, w_ref, p_.max_accel, 60.0, p_.track_tau);
  }
  HumanParams p_;
};

class HumanModel final : public RobotModel {
 public:
  explicit HumanModel(const HumanParams& p) : p_(p) {}
  std::string name() const override { return "human"; }
  std::string mjcf_asset() const override { return "robots/human.xml"; }
  std::vector<std::pair<std::string, std::string>> mjcf_substitutions() const override {
    return {{"{R}", std::to_string(p_.radius)}};
  }
  game::Hull hull() const override { return {0.0, 0.0, 0.0, p_.radius}; }
  int action_dim() const override { return kAction; }
  int policy_proprio_dim() const override { return kPlanarProprioDim; }
  int filter_proprio_dim() const override { return kPlanarProprioDim; }
  void policy_proprio(const Measurement& m, double* out) const override { planar_proprio(m, out); }
  void filter_proprio(const Measurement& m, double* out) const override { planar_proprio(m, out); }
  bool velocity_action(const Measurement&, game::Vec2 v_world, double, double* a) const override {
    a[0] = v_world.x / p_.max_speed;
    a[1] = v_world.y / p_.max_speed;
    double n = std::hypot(a[0], a[1]);
    if (n > 1.0) a[0] /= n, a[1] /= n;
    return true;
  }
  std::unique_ptr<Robot> bind(const mjModel* m, const std::string& prefix) const override {
    return std::make_unique<HumanBody>(m, prefix, p_, hull());
  }

 private:
  HumanParams p_;
};

}  // namespace

std::unique_ptr<RobotModel> make_human_model(const HumanParams& p) {
  return std::make_unique<HumanModel>(p);
}

}  // namespace s2c::sim
