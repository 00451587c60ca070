// The field as the UI shows it: the touchdown world assembled by
// sim::World::build for a game variant and two player models (skins applied),
// compiled into the UI's own mjModel, and one mjData posed from TRIAL_STATE
// (base pose, orientation, robot joint angles) with kinematics only, never
// simulated. Rebuilt when the console switches game, robot model or role.
#pragma once

#include <mujoco/mujoco.h>

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "backend/comm/messages.h"
#include "backend/game/rules.h"
#include "backend/sim/config.h"
#include "backend/sim/world.h"
#include "ui/config.h"
#include "ui/skin.h"

namespace s2c::ui {

// Which world to show and which player is the robot (tinted, gauged).
struct SceneSpec {
  std::string game = "symmetric";
  std::array<std::string, 2> models{"planar", "human"};
  int robot = 0;  // player index of the robot
  bool operator==(const SceneSpec& o) const {
    return game == o.game && models == o.models && robot == o.robot;
  }
  bool operator!=(const SceneSpec& o) const { return !(*this == o); }
};

// Player index of the robot for a TRIAL_STATE role: attacker/player0 -> 0,
// defender/player1 -> 1; anything else -> 0.
int robot_player_of_role(const std::string& role);
// The live scene of a TRIAL_STATE: its game and robot model, the robot at its
// role's index and the human at the other. Empty fields fall back to `dflt`.
SceneSpec scene_of_trial(const s2c_lcm::trial_state_t& m, const SceneSpec& dflt);

class FieldScene {
 public:
  // `rules` and `sim` come from the config (field size, robot parameters);
  // the variant and player models of each SceneSpec override them.
  FieldScene(game::Rules rules, sim::SimConfig sim, UiConfig cfg);
  ~FieldScene();
  FieldScene(const FieldScene&) = delete;
  FieldScene& operator=(const FieldScene&) = delete;

  // Builds the world for `spec` unless it is the current one; true when a
  // new model was compiled (the renderer then remakes its GL resources).
  // InputError for unknown models, bad skins or configs that do not fit.
  bool ensure(const SceneSpec& spec);
  // Tags drawn from the next ensure() on (which then rebuilds the world).
  void set_tags(std::vector<SceneTag> tags);
  bool built() const { return model_ != nullptr; }
  // Size of MuJoCo's offscreen buffer for the models built from now on (and
  // the current one; the renderer remakes its context after a change).
  void set_offscreen_size(int width, int height);
  const SceneSpec& spec() const { return spec_; }
  const mjModel* model() const { return model_; }
  mjData* data() { return data_; }
  const mjData* data() const { return data_; }
  const game::Rules& rules() const { return world_->rules(); }
  const sim::World& world() const { return *world_; }

  // Places player `p`: position (trunk centre), orientation (w, x, y, z;
  // zero: from yaw) and, for jointed robots, joint angles in model order
  // (fewer than the model has: its default standing pose).
  void pose(int p, const float position[3], const float quat[4], float yaw,
            const std::vector<float>& joints);
  // Both players from a TRIAL_STATE (robot and human by the spec's roles).
  void pose(const s2c_lcm::trial_state_t& m);
  // Both players standing at the rules' spawn poses (before any TRIAL_STATE).
  void pose_at_spawns();
  // Kinematics and camera/light positions for the current qpos.
  void forward();

  // Which player a geom belongs to (-1: the field).
  int player_of_geom(int geom) const { return geom_player_[size_t(geom)]; }
  // Geoms that take the robot's mode tint (its coloured parts, skins included).
  bool tintable(int geom) const { return tintable_[size_t(geom)]; }
  int trunk_body(int p) const { return trunk_[p]; }

 private:
  struct PlayerJoints {
    int root_free = -1;              // qpos address of a free joint
    int slide_x = -1, slide_y = -1;  // qpos addresses of planar joints
    int hinge_yaw = -1;
    std::vector<int> joints;         // qpos addresses of the articulated joints, model order
    std::vector<double> defaults;    // their standing angles
  };
  void index_players();

  game::Rules rules_;
  sim::SimConfig sim_;
  UiConfig cfg_;
  SceneSpec spec_;
  int off_w_ = 1280, off_h_ = 720;
  std::shared_ptr<const sim::World> world_;
  mjModel* model_ = nullptr;
  mjData* data_ = nullptr;
  std::array<PlayerJoints, 2> pj_;
  std::array<int, 2> trunk_{-1, -1};
  std::vector<int> geom_player_;
  std::vector<bool> tintable_;
  std::vector<SceneTag> tags_;
  bool tags_changed_ = false;
};

// Compiles MJCF text held in memory (no files referenced). InputError with
// MuJoCo's message (and `where`) when it does not compile.
mjModel* compile_mjcf(const std::string& xml, const std::string& where);

}  // namespace s2c::ui
