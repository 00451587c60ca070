// Shared mechanics of the rigid planar bodies (robots/planar and robots/human):
// slide x, slide y and hinge yaw joints driven by force/torque motors that track
// a velocity command under acceleration limits.
#pragma once

#include <mujoco/mujoco.h>

#include <array>
#include <string>
#include <vector>

#include "backend/sim/robot.h"

namespace s2c::sim {

struct PlanarBody {
  int body = -1;
  int qx = -1, qy = -1, qyaw = -1;  // qpos addresses
  int vx = -1, vy = -1, vyaw = -1;  // qvel addresses
  int ax = -1, ay = -1, atz = -1;   // actuators
  std::vector<int> geoms;           // the body's geoms (friction randomization)
  double height = 0;                // trunk centre height (m)

  // Resolves the ids of prefix+"trunk", "x", "y", "yaw", "fx", "fy", "tz".
  void bind(const mjModel* m, const std::string& prefix);
  void place(const mjModel* m, mjData* d, const game::Pose2& pose) const;
  // World-frame planar state.
  void measure(const mjModel* m, const mjData* d, const game::Hull& hull, Measurement& out) const;
  // Motor forces that move the body's velocity toward v_ref (world) and its yaw
  // rate toward w_ref within the acceleration limits; tau: tracking time constant.
  void track(const mjModel* m, mjData* d, game::Vec2 v_ref, double w_ref, double max_accel,
             double max_yaw_accel, double tau) const;
  void apply_randomization(mjModel* mw, const mjModel* base, const RobotRandomization& r) const;
};

// The proprioceptive block both planar bodies observe (policy and filter):
// [forward velocity, lateral velocity (body frame), yaw rate].
constexpr int kPlanarProprioDim = 3;
inline void planar_proprio(const Measurement& m, double* out) {
  out[0] = m.lin_vel_body[0];
  out[1] = m.lin_vel_body[1];
  out[2] = m.planar.yaw_rate;
}

// A planar body as a Robot: the command of N numbers taken from each action,
// held back for the drawn latency, pushes, measurement and snapshots. A model
// says how an action becomes its command (command) and how a command drives
// the body for one substep (drive, usually through PlanarBody::track).
template <int N>
class PlanarBodyRobot : public Robot {
 public:
  using Command = std::array<double, N>;
  PlanarBodyRobot(const mjModel* m, const std::string& prefix, game::Hull hull) : hull_(hull) {
    body_.bind(m, prefix);
  }
  void reset(mjModel* mw, const mjModel* base, mjData* d, const game::Pose2& pose,
             const RobotRandomization& rnd) final {
    body_.apply_randomization(mw, base, rnd);
    body_.place(base, d, pose);
    cmd_ = prev_cmd_ = Command{};
    latency_ = rnd.latency_substeps;
    push_ = {};
  }
  void set_action(const double* a) final {
    prev_cmd_ = cmd_;
    cmd_ = command(a);
  }
  void before_substep(const mjModel* m, mjData* d, int substep) final {
    drive(m, d, substep < latency_ ? prev_cmd_ : cmd_);
    push_.apply(d, body_.body);
  }
  void measure(const mjModel* m, const mjData* d, Measurement& out) const final {
    body_.measure(m, d, hull_, out);
  }
  void push(double fx, double fy, int substeps) final { push_.start(fx, fy, substeps); }
  void save_state(BlobWriter& w) const final {
    w.put(cmd_);
    w.put(prev_cmd_);
    w.put<int32_t>(latency_);
    push_.save(w);
  }
  void load_state(BlobReader& r) final {
    cmd_ = r.get<Command>();
    prev_cmd_ = r.get<Command>();
    latency_ = r.get<int32_t>();
    push_.load(r);
  }

 protected:
  // The command for a (possibly non-finite, unclipped) action.
  virtual Command command(const double* a) const = 0;
  virtual void drive(const mjModel* m, mjData* d, const Command& c) const = 0;
  PlanarBody body_;

 private:
  game::Hull hull_;
  Command cmd_{}, prev_cmd_{};
  int latency_ = 0;
  Push push_;
};

}  // namespace s2c::sim
