// Robot models. A robot type is a folder backend/sim/robots/NAME/ with its
// C++ (a RobotModel and its per-game Robot instances) and its MJCF template
// assets/robots/NAME.xml, plus one line in robots/registry.cpp.
//
// Actions are normalized to [-1, 1]^n; scaling to joint targets or velocities
// lives here, in the robot model.
#pragma once

#include <mujoco/mujoco.h>

#include <memory>
#include <string>
#include <vector>

#include "backend/base/blob.h"
#include "backend/base/config.h"
#include "backend/base/rng.h"
#include "backend/game/referee.h"

namespace s2c::sim {

struct PlanarParams;  // robots/planar/planar.h
struct Go2ActionLaw;  // robots/go2/action_law.h

// Per-episode domain randomization draws a Robot applies (scales are 1 and
// latency 0 when randomization is off).
struct RobotRandomization {
  double friction_scale = 1.0;            // contact friction of the robot's geoms
  double mass_scale = 1.0;                // trunk mass (payload)
  double kp_scale = 1.0, kd_scale = 1.0;  // PD gains (legged robots)
  int latency_substeps = 0;  // a new action takes effect after this many physics substeps
};

// What a robot's sensors and the tracker report about it. The simulation fills
// it from mjData; the console fills it from ROBOT_STATE and TRACKER_POSE. Every
// observation is computed from a Measurement, so both paths share one code.
struct Measurement {
  game::PlayerState planar;          // pose, planar velocity, tilt, height, hull
  double quat[4] = {1, 0, 0, 0};     // trunk orientation w, x, y, z
  double lin_vel_body[3] = {0, 0, 0};
  double ang_vel_body[3] = {0, 0, 0};
  std::vector<double> q, dq;         // joint positions and velocities (model order)
  double foot_contact[4] = {0, 0, 0, 0};
};

// A timed horizontal push on a body (disturbance tests, adversarial pushes).
struct Push {
  double fx = 0, fy = 0;
  int left = 0;  // substeps still to apply
  void start(double x, double y, int substeps) {
    fx = x;
    fy = y;
    left = substeps;
  }
  // Writes the force for this substep into xfrc_applied (clears it when done).
  void save(BlobWriter& w) const {
    w.put(fx);
    w.put(fy);
    w.put<int32_t>(left);
  }
  void load(BlobReader& r) {
    fx = r.get<double>();
    fy = r.get<double>();
    left = r.get<int32_t>();
  }
  void apply(mjData* d, int body) {
    double* f = d->xfrc_applied + 6 * body;
    if (left > 0) {
      f[0] = fx;
      f[1] = fy;
      --left;
    } else {
      f[0] = f[1] = 0;
    }
  }
};

// One robot in one game: owns its control state (targets, last action). A
// Robot is bound to one mjModel (it caches ids) and used by one thread at a time.
class Robot {
 public:
  virtual ~Robot() = default;
  // Places the robot at `pose` at rest and clears its control state. When
  // `m_writable` is not null (a per-game model copy), applies the
  // randomization draws to it, starting from the values in `base`.
  virtual void reset(mjModel* m_writable, const mjModel* base, mjData* d, const game::Pose2& pose,
                     const RobotRandomization& rnd) = 0;
  // Takes a normalized action (clipped to [-1, 1]) for the next control period.
  virtual void set_action(const double* a) = 0;
  // Writes this robot's actuator controls (and pushes) for the coming physics
  // substep; `substep` counts from 0 within the control period.
  virtual void before_substep(const mjModel* m, mjData* d, int substep) = 0;
  virtual void measure(const mjModel* m, const mjData* d, Measurement& out) const = 0;
  // A hard push on the trunk (world-frame force, N) for the next `substeps` substeps.
  virtual void push(double fx, double fy, int substeps) = 0;
  // Exact control state (targets, commands, latency, push), for snapshots.
  virtual void save_state(BlobWriter& w) const = 0;
  virtual void load_state(BlobReader& r) = 0;
};

// A robot type: its MJCF template, its observation blocks, and a factory of
// instances bound to a compiled model.
class RobotModel {
 public:
  virtual ~RobotModel() = default;
  virtual std::string name() const = 0;
  // The robot whose trained policies and filters this one runs (same
  // observation and action layout): its own name, or e.g. "planar" for a
  // velocity-commanded model that observes what the planar model observes.
  virtual std::string trained_as() const { return name(); }
  virtual std::string mjcf_asset() const = 0;  // relative to assets/
  // Extra {KEY} -> value replacements in the MJCF template (parameters that
  // shape the model, e.g. the human's radius).
  virtual std::vector<std::pair<std::string, std::string>> mjcf_substitutions() const { return {}; }
  virtual game::Hull hull() const = 0;
  virtual int action_dim() const = 0;
  virtual int joint_dim() const { return 0; }  // joints a UI poses (0: rigid body)
  // Robot-specific parts of the policy and the filter observation.
  virtual int policy_proprio_dim() const = 0;
  virtual int filter_proprio_dim() const = 0;
  virtual void policy_proprio(const Measurement& m, double* out) const = 0;
  virtual void filter_proprio(const Measurement& m, double* out) const = 0;
  // Normalized action that tracks a desired world-frame planar velocity and
  // heading (scripted strategies); false for robots that cannot (go2).
  virtual bool velocity_action(const Measurement& m, game::Vec2 v_world, double desired_yaw,
                               double* a) const = 0;
  virtual std::unique_ptr<Robot> bind(const mjModel* m, const std::string& prefix) const = 0;

  // ---- capabilities: what the console, the twin and the UI ask of a robot
  // (instead of comparing its name) ----
  // How a normalized action drives it: planar velocity commands, or joint
  // targets through a PD law (such a robot lies down when powered: the
  // console stands it up before a round, and a stop lays it into damping).
  enum class Actuation { velocity, joints };
  virtual Actuation actuation() const { return Actuation::velocity; }
  bool joint_level() const { return actuation() == Actuation::joints; }
  // The console drives it on hardware through a low-level driver (ROBOT_CMD
  // joint targets); any other robot runs only in a twin.
  virtual bool runs_on_hardware() const { return false; }
  // Velocity-commanded robots: the limits a normalized action is scaled by
  // (nullptr for joint-level ones).
  virtual const PlanarParams* velocity_limits() const { return nullptr; }
  // Joint-level robots: the joint-increment law the console applies to its
  // actions (the one the simulated robot applies), with the soft limits of
  // the joints PREFIX... of a compiled model; false for velocity robots.
  virtual bool joint_action_law(const mjModel*, const std::string& /*prefix*/, Go2ActionLaw& /*out*/) const {
    return false;
  }
  // Joint-level robots: the standing angle of a joint (MJCF name without the
  // player prefix) a UI poses an idle model in; false when it has none.
  virtual bool standing_joint_angle(const std::string& /*joint*/, double& /*angle*/) const { return false; }
};

}  // namespace s2c::sim
