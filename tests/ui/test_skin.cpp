// Skins: a small OBJ written by the test replaces the robot's primitive
// visuals (loaded with assimp, scaled, offset, rendered where it should be),
// the --skin flag syntax, and bad skins as InputErrors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "backend/base/error.h"
#include "tests/ui/ui_fixtures.h"
#include "ui/live_state.h"
#include "ui/renderer.h"
#include "ui/scene.h"
#include "ui/skin.h"

namespace s2c::ui {
namespace {

namespace fs = std::filesystem;

// A unit cube centred at (cx, cy, cz), as Wavefront OBJ (1-based faces, quads).
std::string write_cube_obj(const std::string& dir, double cx, double cy, double cz) {
  std::string path = dir + "/cube.obj";
  std::ofstream f(path);
  f << "# a test cube\n";
  for (int i = 0; i < 8; ++i)
    f << "v " << cx + ((i & 1) ? 0.5 : -0.5) << " " << cy + ((i & 2) ? 0.5 : -0.5) << " "
      << cz + ((i & 4) ? 0.5 : -0.5) << "\n";
  f << "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n";
  return path;
}

struct SkinDir {
  std::string path;
  SkinDir() {
    path = (fs::temp_directory_path() / ("s2c_ui_skin_" + std::to_string(::getpid()))).string();
    fs::create_directories(path);
  }
  ~SkinDir() { fs::remove_all(path); }
};

TEST(UiSkin, LoadsAnObjScaledAndOffset) {
  SkinDir d;
  SkinSpec s;
  s.file = write_cube_obj(d.path, 0, 0, 0);
  s.scale = {0.4, 0.2, 0.1};
  s.offset = {0, 0, 0.3};
  MeshData m = load_mesh(s);
  EXPECT_EQ(m.vertex_count(), 8);
  EXPECT_EQ(m.face_count(), 12) << "six quads, triangulated";
  float lo[3] = {1e9f, 1e9f, 1e9f}, hi[3] = {-1e9f, -1e9f, -1e9f};
  for (int v = 0; v < m.vertex_count(); ++v)
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], m.vertices[size_t(3 * v + k)]);
      hi[k] = std::max(hi[k], m.vertices[size_t(3 * v + k)]);
    }
  EXPECT_NEAR(hi[0] - lo[0], 0.4, 1e-6);
  EXPECT_NEAR(hi[1] - lo[1], 0.2, 1e-6);
  EXPECT_NEAR(lo[2], 0.25, 1e-6);
  EXPECT_NEAR(hi[2], 0.35, 1e-6);
  // Rotation: 90 degrees about z swaps the x and y extents.
  s.rotation = {0, 0, 90};
  MeshData r = load_mesh(s);
  float rx = 0;
  for (int v = 0; v < r.vertex_count(); ++v) rx = std::max(rx, r.vertices[size_t(3 * v)]);
  EXPECT_NEAR(rx, 0.1, 1e-5);
}

TEST(UiSkin, ReplacesTheRobotsPrimitivesInTheRenderedFrame) {
  SkinDir d;
  test::gl();
  UiConfig cfg;
  cfg.overlays.tint = false;  // show the skin's own colour
  cfg.overlays.trails = false;
  cfg.overlays.inset = false;
  SkinSpec s = parse_skin_flag("robot=" + write_cube_obj(d.path, 0, 0, 0) +
                               ",scale=0.3,offset=0:0:0.5,rgba=1:0:1:1");
  cfg.skins = {s};
  game::Rules rules;
  rules.variant = "asymmetric";
  FieldScene scene(rules, sim::SimConfig{}, cfg);
  Renderer r(scene, cfg, 640, 480);
  LiveState live;
  live.on_trial_state(test::trial(-0.5f, 0.3f, 1.2f, -0.6f), 1);
  r.draw(live, {0, 0, 640, 480}, FrameInfo{});
  std::vector<unsigned char> rgb;
  r.read_rgb({0, 0, 640, 480}, rgb);

  const mjModel* m = scene.model();
  const int g = mj_name2id(m, mjOBJ_GEOM, "ui_skin_0");
  ASSERT_GE(g, 0);
  EXPECT_EQ(m->geom_type[g], mjGEOM_MESH);
  EXPECT_EQ(m->geom_bodyid[g], scene.trunk_body(0));
  EXPECT_EQ(m->geom_contype[g], 0) << "skins are visual only";
  const int hull = mj_name2id(m, mjOBJ_GEOM, "p0_hull");
  EXPECT_EQ(m->geom_group[hull], kHiddenGroup);

  // The skin cube floats 0.5 m above the base: its top face is magenta; the
  // hidden primitive box (top at 0.39 m, 0.05 m ahead) no longer shows.
  const double top[3] = {-0.5, 0.3, 0.5 + 0.15};
  auto p = r.project(View::main, top, 480);
  ASSERT_TRUE(p);
  auto c = test::mean_at(rgb, 640, 480, int(p->col), int(p->row), 1);
  EXPECT_GT(c.r, 120);
  EXPECT_GT(c.b, 120);
  EXPECT_LT(c.g, c.r - 60) << c.r << " " << c.g << " " << c.b;
  // Where the primitive's front edge would be (below the cube, 0.3 m ahead):
  // turf, not the robot's blue.
  const double front[3] = {-0.5 + 0.32, 0.3, 0.30};
  auto q = r.project(View::main, front, 480);
  ASSERT_TRUE(q);
  auto f = test::mean_at(rgb, 640, 480, int(q->col), int(q->row), 1);
  EXPECT_FALSE(f.b > f.r + 40 && f.b > f.g + 15) << "hidden primitive still drawn: " << f.r << " "
                                                 << f.g << " " << f.b;
}

TEST(UiSkin, VenueSkinIsFixedToTheWorld) {
  SkinDir d;
  SkinSpec s;
  s.target = "venue";
  s.file = write_cube_obj(d.path, 0, 4, 0.5);
  std::string xml = apply_skins("<mujoco><worldbody><geom name=\"floor\" type=\"plane\" size=\"1 1 1\"/>"
                                "<body name=\"p0_trunk\"/><body name=\"p1_trunk\"/></worldbody></mujoco>",
                                {s}, 0);
  mjModel* m = compile_mjcf(xml, "test");
  const int g = mj_name2id(m, mjOBJ_GEOM, "ui_skin_0");
  ASSERT_GE(g, 0);
  EXPECT_EQ(m->geom_bodyid[g], 0);
  EXPECT_EQ(m->geom_group[mj_name2id(m, mjOBJ_GEOM, "floor")], 0) << "venue skins hide nothing";
  mj_deleteModel(m);
}

TEST(UiSkin, FlagSyntax) {
  SkinSpec a = parse_skin_flag("robot.dae");
  EXPECT_EQ(a.target, "robot");
  EXPECT_EQ(a.file, "robot.dae");
  SkinSpec b = parse_skin_flag("target=human,file=h.glb,scale=0.01,offset=0:0:-0.9,rotation=90:0:0,hide=false");
  EXPECT_EQ(b.target, "human");
  EXPECT_EQ(b.file, "h.glb");
  EXPECT_EQ(b.scale.size(), 1u);
  EXPECT_DOUBLE_EQ(b.offset[2], -0.9);
  EXPECT_DOUBLE_EQ(b.rotation[0], 90);
  EXPECT_FALSE(b.hide_primitives);
  EXPECT_THROW(parse_skin_flag("target=tree,file=x.obj"), InputError);
  EXPECT_THROW(parse_skin_flag("robot=x.obj,scale=-1"), InputError);
  EXPECT_THROW(parse_skin_flag("robot=x.obj,offset=1:2"), InputError);
  EXPECT_THROW(parse_skin_flag("robot=x.obj,colour=red"), InputError);
}

TEST(UiSkin, MissingOrUnreadableMeshIsAnInputErrorNamingTheFile) {
  SkinDir d;
  SkinSpec s;
  s.file = d.path + "/nope.obj";
  try {
    load_mesh(s);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nope.obj"), std::string::npos);
  }
  s.file = d.path + "/junk.obj";
  std::ofstream(s.file) << "this is not a mesh\n";
  EXPECT_THROW(load_mesh(s), InputError);
}

}  // namespace
}  // namespace s2c::ui
