#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "backend/base/error.h"
#include "backend/base/paths.h"
#include "tests/sim/sim_fixtures.h"

using namespace s2c;

TEST(World, BuildsEveryRobotPairing) {
  for (auto p0 : {"go2", "planar"})
    for (auto p1 : {"go2", "planar", "human"})
      for (auto v : {"symmetric", "asymmetric"}) {
        auto w = test::world(p0, p1, v);
        ASSERT_NE(w->model(), nullptr);
        EXPECT_GE(mj_name2id(w->model(), mjOBJ_BODY, "p0_trunk"), 0);
        EXPECT_GE(mj_name2id(w->model(), mjOBJ_BODY, "p1_trunk"), 0);
        EXPECT_GE(mj_name2id(w->model(), mjOBJ_GEOM, "boundary_xp"), 0);
      }
}

TEST(World, Go2HasTheReferenceMassAndJoints) {
  auto w = test::world("go2", "planar");
  const mjModel* m = w->model();
  int trunk = mj_name2id(m, mjOBJ_BODY, "p0_trunk");
  EXPECT_NEAR(m->body_subtreemass[trunk], 15.205, 0.01);
  int knee = mj_name2id(m, mjOBJ_JOINT, "p0_RL_calf_joint");
  EXPECT_NEAR(m->jnt_range[2 * knee], -2.723, 1e-9);
  int act = mj_name2id(m, mjOBJ_ACTUATOR, "p0_RL_calf");
  EXPECT_NEAR(m->actuator_ctrlrange[2 * act + 1], 45.4, 1e-9);
  EXPECT_EQ(w->robot(0).action_dim(), 12);
}

TEST(World, ControlPeriodMismatchIsInputError) {
  sim::SimConfig s;
  s.substeps = 5;
  game::Rules r;
  EXPECT_THROW(sim::World::build(s, r), InputError);
}

namespace {
// A copy of the assets folder with one file replaced.
std::string broken_assets(const std::string& rel, const std::string& text) {
  namespace fs = std::filesystem;
  auto dir = fs::temp_directory_path() / ("s2c_bad_assets_" + std::to_string(std::rand()));
  fs::remove_all(dir);
  fs::copy(assets_dir(), dir, fs::copy_options::recursive);
  std::ofstream(dir / rel) << text;
  return dir.string();
}
std::string build_error(const std::string& assets) {
  sim::SimConfig s;
  game::Rules r;
  try {
    sim::World::build(s, r, assets);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(World, MalformedRobotTemplateIsOneLineInputError) {
  std::string dir = broken_assets("robots/planar.xml",
                                  "<mujoco>\n<worldbody><body name=\"{P}trunk\"></worldbody></mujoco>");
  std::string e = build_error(dir);
  EXPECT_NE(e.find("robots/planar.xml:2: malformed MJCF"), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  std::filesystem::remove_all(dir);
}

TEST(World, MissingAndUncompilableModelsAreInputErrors) {
  namespace fs = std::filesystem;
  std::string dir = broken_assets("robots/planar.xml", "<mujoco/>");
  fs::remove(fs::path(dir) / "world" / "field.xml");
  EXPECT_NE(build_error(dir).find("field.xml: cannot open"), std::string::npos) << build_error(dir);
  fs::remove_all(dir);
  // Well-formed XML that MuJoCo rejects (unknown attribute).
  dir = broken_assets("robots/planar.xml",
                      "<mujoco><worldbody><body name=\"{P}trunk\" bogus=\"1\"/></worldbody></mujoco>");
  EXPECT_NE(build_error(dir).find("MuJoCo could not compile"), std::string::npos) << build_error(dir);
  fs::remove_all(dir);
  // Elements a robot template may not carry.
  dir = broken_assets("robots/planar.xml", "<mujoco><option timestep=\"0.1\"/></mujoco>");
  EXPECT_NE(build_error(dir).find("is not allowed in a robot template"), std::string::npos);
  fs::remove_all(dir);
}
