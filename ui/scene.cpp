#include "ui/scene.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "backend/base/error.h"
#include "ui/skin.h"

namespace s2c::ui {

int robot_player_of_role(const std::string& role) { return std::max(0, game::role_seat(role)); }

SceneSpec scene_of_trial(const s2c_lcm::trial_state_t& m, const SceneSpec& dflt) {
  SceneSpec s = dflt;
  if (!m.game.empty()) s.game = m.game;
  const int robot = m.robot_role.empty() ? dflt.robot : robot_player_of_role(m.robot_role);
  std::string robot_model = m.robot_model.empty() ? dflt.models[size_t(dflt.robot)] : m.robot_model;
  s.robot = robot;
  s.models[size_t(robot)] = robot_model;
  s.models[size_t(1 - robot)] = "human";
  return s;
}

mjModel* compile_mjcf(const std::string& xml, const std::string& where) {
  mjVFS vfs;
  mj_defaultVFS(&vfs);
  const char* name = "ui_world.xml";
  if (mj_makeEmptyFileVFS(&vfs, name, int(xml.size())) != 0)
    throw std::runtime_error("MuJoCo VFS: cannot allocate " + std::string(name));
  std::memcpy(vfs.filedata[mj_findFileVFS(&vfs, name)], xml.data(), xml.size());
  char err[1000] = {0};
  mjModel* m = mj_loadXML(name, &vfs, err, sizeof err);
  mj_deleteVFS(&vfs);
  if (!m) {
    std::string e = err;
    for (char& c : e)
      if (c == '\n') c = ' ';
    throw InputError(where + ": MuJoCo could not compile the world: " + e);
  }
  return m;
}

void FieldScene::set_tags(std::vector<SceneTag> tags) {
  tags_ = std::move(tags);
  tags_changed_ = true;
}

FieldScene::FieldScene(game::Rules rules, sim::SimConfig sim, UiConfig cfg)
    : rules_(std::move(rules)), sim_(std::move(sim)), cfg_(std::move(cfg)) {}

FieldScene::~FieldScene() {
  if (data_) mj_deleteData(data_);
  if (model_) mj_deleteModel(model_);
}

void FieldScene::set_offscreen_size(int width, int height) {
  off_w_ = std::max(1, width);
  off_h_ = std::max(1, height);
  if (model_) {
    model_->vis.global.offwidth = off_w_;
    model_->vis.global.offheight = off_h_;
  }
}

bool FieldScene::ensure(const SceneSpec& spec) {
  if (model_ && spec == spec_ && !tags_changed_) return false;
  game::Rules r = rules_;
  r.variant = spec.game;
  sim::SimConfig s = sim_;
  s.player0 = spec.models[0];
  s.player1 = spec.models[1];
  auto world = sim::World::build(s, r);
  mjModel* m = nullptr;
  if (cfg_.skins.empty() && tags_.empty()) {
    m = mj_copyModel(nullptr, world->model());
  } else {
    std::string where = "skins";
    for (auto& sk : cfg_.skins) where += " " + sk.file;
    m = compile_mjcf(apply_tags(apply_skins(world->xml(), cfg_.skins, spec.robot), tags_, spec.robot), where);
    fill_tag_textures(m, tags_);
  }
  tags_changed_ = false;
  if (!m) throw std::runtime_error("MuJoCo: cannot copy the world model");
  m->vis.global.offwidth = off_w_;
  m->vis.global.offheight = off_h_;
  m->vis.quality.shadowsize = cfg_.quality.shadow_size;
  m->vis.quality.offsamples = cfg_.quality.msaa;

  if (data_) mj_deleteData(data_);
  if (model_) mj_deleteModel(model_);
  model_ = m;
  data_ = mj_makeData(model_);
  world_ = std::move(world);
  spec_ = spec;
  index_players();
  forward();
  return true;
}

void FieldScene::index_players() {
  const mjModel* m = model_;
  for (int p = 0; p < 2; ++p) {
    trunk_[p] = mj_name2id(m, mjOBJ_BODY, (sim::World::prefix(p) + "trunk").c_str());
    pj_[p] = PlayerJoints{};
  }
  auto player_of_body = [&](int b) {
    while (b > 0 && m->body_parentid[b] != 0) b = m->body_parentid[b];
    for (int p = 0; p < 2; ++p)
      if (b > 0 && b == trunk_[p]) return p;
    return -1;
  };
  for (int j = 0; j < m->njnt; ++j) {
    int p = player_of_body(m->jnt_bodyid[j]);
    if (p < 0) continue;
    const char* raw = mj_id2name(m, mjOBJ_JOINT, j);
    std::string name = raw ? raw : "";
    const std::string prefix = sim::World::prefix(p);
    if (name.rfind(prefix, 0) == 0) name = name.substr(prefix.size());
    const int adr = m->jnt_qposadr[j];
    PlayerJoints& pj = pj_[p];
    if (m->jnt_type[j] == mjJNT_FREE) {
      pj.root_free = adr;
    } else if (name == "x" && m->jnt_type[j] == mjJNT_SLIDE) {
      pj.slide_x = adr;
    } else if (name == "y" && m->jnt_type[j] == mjJNT_SLIDE) {
      pj.slide_y = adr;
    } else if (name == "yaw" && m->jnt_type[j] == mjJNT_HINGE) {
      pj.hinge_yaw = adr;
    } else if (m->jnt_type[j] == mjJNT_HINGE || m->jnt_type[j] == mjJNT_SLIDE) {
      pj.joints.push_back(adr);
      double d = m->qpos0[adr];
      world_->robot(p).standing_joint_angle(name, d);  // an idle legged model stands
      pj.defaults.push_back(d);
    }
  }
  geom_player_.assign(size_t(m->ngeom), -1);
  tintable_.assign(size_t(m->ngeom), false);
  for (int g = 0; g < m->ngeom; ++g) {
    int p = player_of_body(m->geom_bodyid[g]);
    geom_player_[size_t(g)] = p;
    if (p != spec_.robot) continue;
    const float* c = m->geom_rgba + 4 * g;
    const char* raw = mj_id2name(m, mjOBJ_GEOM, g);
    const bool skin = raw && std::strncmp(raw, "ui_skin_", 8) == 0;
    const bool tag = raw && std::strncmp(raw, "ui_tag_", 7) == 0;  // a fiducial keeps its colours
    tintable_[size_t(g)] = !tag && (skin || std::max({c[0], c[1], c[2]}) > 0.45f);
  }
  // Start from the standing pose.
  for (int p = 0; p < 2; ++p)
    for (size_t k = 0; k < pj_[p].joints.size(); ++k)
      data_->qpos[pj_[p].joints[k]] = pj_[p].defaults[k];
}

void FieldScene::pose(int p, const float position[3], const float quat[4], float yaw,
                      const std::vector<float>& joints) {
  const PlayerJoints& pj = pj_[p];
  double* q = data_->qpos;
  if (pj.root_free >= 0) {
    double* r = q + pj.root_free;
    r[0] = position[0];
    r[1] = position[1];
    r[2] = position[2] > 0.01f ? double(position[2]) : model_->qpos0[pj.root_free + 2];
    double n = std::sqrt(double(quat[0]) * quat[0] + double(quat[1]) * quat[1] +
                         double(quat[2]) * quat[2] + double(quat[3]) * quat[3]);
    if (n > 0.5) {
      for (int k = 0; k < 4; ++k) r[3 + k] = quat[k] / n;
    } else {
      r[3] = std::cos(0.5 * yaw);
      r[4] = r[5] = 0;
      r[6] = std::sin(0.5 * yaw);
    }
  }
  const double* body = model_->body_pos + 3 * trunk_[p];
  if (pj.slide_x >= 0) q[pj.slide_x] = position[0] - body[0];
  if (pj.slide_y >= 0) q[pj.slide_y] = position[1] - body[1];
  if (pj.hinge_yaw >= 0) q[pj.hinge_yaw] = yaw;
  const bool given = joints.size() == pj.joints.size();
  for (size_t k = 0; k < pj.joints.size(); ++k)
    q[pj.joints[k]] = given ? double(joints[k]) : pj.defaults[k];
}

void FieldScene::pose(const s2c_lcm::trial_state_t& m) {
  const int r = spec_.robot;
  pose(r, m.robot.position, m.robot.orientation, m.robot.yaw, m.joint_position);
  pose(1 - r, m.human.position, m.human.orientation, m.human.yaw, {});
}

void FieldScene::pose_at_spawns() {
  for (int p = 0; p < 2; ++p) {
    const game::Pose2 s = world_->rules().spawn(p);
    const float pos[3] = {float(s.x), float(s.y), 0.f};
    const float quat[4] = {0, 0, 0, 0};
    pose(p, pos, quat, float(s.yaw), {});
  }
}

void FieldScene::forward() {
  mj_kinematics(model_, data_);
  mj_camlight(model_, data_);
}

}  // namespace s2c::ui
