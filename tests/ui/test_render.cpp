// Headless frames: not blank, the robot and the human drawn where TRIAL_STATE
// puts them (world positions projected with the renderer's camera, colours
// checked there and cross-checked with MuJoCo's own picking), the filter tint
// following the mode, the top-down inset, and a plain render for reference.
#include <gtest/gtest.h>

#include <cstdlib>
#include <set>

#include "tests/ui/ui_fixtures.h"
#include "ui/live_state.h"
#include "ui/renderer.h"
#include "ui/scene.h"
#include "ui/video.h"
#include "backend/base/error.h"

namespace s2c::ui {
namespace {

constexpr int W = 640, H = 480;

struct Frame {
  game::Rules rules;
  sim::SimConfig sim;
  UiConfig cfg;
  std::unique_ptr<FieldScene> scene;
  std::unique_ptr<Renderer> r;
  LiveState live;
  std::vector<unsigned char> rgb;
  explicit Frame(UiConfig c = {}) : cfg(std::move(c)) {
    test::gl();
    rules.variant = "asymmetric";
    scene = std::make_unique<FieldScene>(rules, sim, cfg);
    r = std::make_unique<Renderer>(*scene, cfg, W, H);
  }
  void draw() {
    FrameInfo info;
    info.now_us = live.last_message_us();
    r->draw(live, {0, 0, W, H}, info);
    r->read_rgb({0, 0, W, H}, rgb);
    if (const char* d = std::getenv("S2C_UI_DUMP")) {
      static int n = 0;
      write_png_gl_rgb(std::string(d) + "/frame" + std::to_string(n++) + ".png", rgb, W, H);
    }
  }
  Pixel px(View v, double x, double y, double z) {
    double p[3] = {x, y, z};
    auto q = r->project(v, p, H);
    EXPECT_TRUE(q.has_value());
    return q.value_or(Pixel{});
  }
  test::Rgb colour(const Pixel& p, int rad = 2) {
    return test::mean_at(rgb, W, H, int(std::lround(p.col)), int(std::lround(p.row)), rad);
  }
};

TEST(UiRender, FrameIsNotBlank) {
  Frame f;
  f.live.on_trial_state(test::trial(-1.0f, 0.3f, 1.0f, -0.4f), 1);
  f.draw();
  std::set<int> colours;
  for (size_t i = 0; i + 2 < f.rgb.size(); i += 3 * 97)
    colours.insert((f.rgb[i] >> 4) << 8 | (f.rgb[i + 1] >> 4) << 4 | (f.rgb[i + 2] >> 4));
  EXPECT_GT(colours.size(), 30u) << "a frame of a field, two players and overlays has many colours";
}

bool bluish(const test::Rgb& c) { return c.b > c.r + 40 && c.b > c.g + 15; }
bool orange(const test::Rgb& c) { return c.r > 140 && c.r > c.g + 25 && c.g > c.b + 15; }
bool turf(const test::Rgb& c) { return c.g > c.r + 15 && c.g > c.b + 15; }
bool yellow(const test::Rgb& c) { return c.r > 120 && c.g > 100 && c.b < c.g - 50; }
bool red(const test::Rgb& c) { return c.r > 120 && c.g < c.r - 60 && c.b < c.r - 60; }

std::string str(const test::Rgb& c) {
  return "(" + std::to_string(c.r) + ", " + std::to_string(c.g) + ", " + std::to_string(c.b) + ")";
}

// The body MuJoCo's own ray picking finds at a pixel of the main view.
int picked_body(Frame& f, const Pixel& p) {
  const mjrRect r = f.r->view_rect(View::main);
  mjtNum sel[3];
  int geom = -1, skin = -1;
  const double relx = (p.col - r.left) / r.width, rely = (H - p.row - r.bottom) / r.height;
  return mjv_select(f.scene->model(), f.scene->data(), &f.r->options(), double(r.width) / r.height,
                    relx, rely, &f.r->mjv_scene(), sel, &geom, &skin);
}

TEST(UiRender, PlayersAppearWhereTrialStatePutsThem) {
  UiConfig c;
  c.overlays.trails = false;
  Frame f(c);
  f.live.on_trial_state(test::trial(-1.2f, 0.5f, 1.0f, -0.6f), 1);
  f.draw();
  // Top face of the planar robot's box (centre 0.05 m ahead of the base,
  // 0.30 + 0.09 m high) and the middle of the human's capsule.
  Pixel robot = f.px(View::main, -1.15, 0.5, 0.39);
  Pixel human = f.px(View::main, 1.0, -0.6, 0.95);
  EXPECT_GT(robot.col, 0);
  EXPECT_LT(robot.col, W);
  EXPECT_TRUE(bluish(f.colour(robot))) << "robot pixel " << str(f.colour(robot));
  EXPECT_TRUE(orange(f.colour(human))) << "human pixel " << str(f.colour(human));
  // MuJoCo's picking agrees on who is at those pixels.
  EXPECT_EQ(picked_body(f, robot), f.scene->trunk_body(0));
  EXPECT_EQ(picked_body(f, human), f.scene->trunk_body(1));
  // The inset shows both from above.
  const test::Rgb inset_robot = f.colour(f.px(View::inset, -1.15, 0.5, 0.39), 1);
  // (Beside the 0.11 m head: the top of the 0.25 m capsule, seen from above.)
  const test::Rgb inset_human =
      f.colour(f.px(View::inset, 1.15, -0.6, 1.45 + std::sqrt(0.25 * 0.25 - 0.15 * 0.15)), 0);
  EXPECT_TRUE(bluish(inset_robot)) << "inset robot " << str(inset_robot);
  EXPECT_TRUE(orange(inset_human)) << "inset human " << str(inset_human);

  // Move the robot: it appears at its new place and leaves turf behind.
  f.live.on_trial_state(test::trial(0.2f, 1.0f, 1.0f, -0.6f, 0, 1'700'000'000'100'000), 2);
  f.draw();
  EXPECT_TRUE(turf(f.colour(robot))) << "old robot pixel " << str(f.colour(robot));
  Pixel moved = f.px(View::main, 0.25, 1.0, 0.39);
  EXPECT_TRUE(bluish(f.colour(moved))) << "new robot pixel " << str(f.colour(moved));
}

TEST(UiRender, DefenderRobotIsPlayerOne) {
  Frame f;
  auto m = test::trial(1.0f, 0.0f, -1.0f, 0.0f);
  m.robot_role = "defender";
  f.live.on_trial_state(m, 1);
  f.draw();
  EXPECT_EQ(f.scene->spec().robot, 1);
  EXPECT_EQ(f.scene->spec().models[0], "human");
  Pixel robot = f.px(View::main, 1.05, 0.0, 0.39);
  Pixel human = f.px(View::main, -1.0, 0.0, 0.95);
  EXPECT_TRUE(bluish(f.colour(robot))) << str(f.colour(robot));
  EXPECT_TRUE(orange(f.colour(human))) << str(f.colour(human));
}

TEST(UiRender, TintFollowsTheFilterMode) {
  UiConfig no_trails;
  no_trails.overlays.trails = false;
  Frame f(no_trails);
  test::Rgb c[3];
  for (int8_t mode = 0; mode < 3; ++mode) {
    f.live.on_trial_state(test::trial(-0.8f, 0.2f, 1.2f, -0.5f, mode, 1'700'000'000'000'000 + mode),
                          mode + 1);
    f.draw();
    c[mode] = f.colour(f.px(View::main, -0.75, 0.2, 0.39));
  }
  EXPECT_TRUE(bluish(c[0])) << "pass " << str(c[0]);
  EXPECT_TRUE(yellow(c[1])) << "projected " << str(c[1]);
  EXPECT_TRUE(red(c[2])) << "fallback " << str(c[2]);

  // With the tint off the robot keeps its model colour whatever the mode.
  UiConfig no_tint;
  no_tint.overlays.tint = false;
  Frame plain(no_tint);
  plain.live.on_trial_state(test::trial(-0.8f, 0.2f, 1.2f, -0.5f, 2), 1);
  plain.draw();
  EXPECT_TRUE(bluish(plain.colour(plain.px(View::main, -0.75, 0.2, 0.39))));
}

// The robot drives along y = 0.9 from x = -2.0 to -0.4; the filter projects
// between x = -1.6 and -1.2.
void drive_along(LiveState& live) {
  int64_t t = 1'700'000'000'000'000;
  for (int i = 0; i <= 80; ++i, t += 20'000) {
    float x = -2.0f + 0.02f * i;
    int8_t mode = (x > -1.6f && x < -1.2f) ? 1 : 0;
    live.on_trial_state(test::trial(x, 0.9f, 1.5f, -0.9f, mode, t), t);
  }
}

TEST(UiRender, TrailsAndInterventionMarkers) {
  Frame f;
  drive_along(f.live);
  ASSERT_FALSE(f.live.interventions().empty());
  f.draw();
  // Behind the robot the trail (pass colour) lies on the turf; where the
  // filter intervened the trail and the markers are yellow.
  test::Rgb behind = f.colour(f.px(View::main, -0.9, 0.9, 0.012), 1);
  test::Rgb marked = f.colour(f.px(View::main, -1.4, 0.9, 0.016), 1);
  test::Rgb off_trail = f.colour(f.px(View::main, -0.9, 0.3, 0.0), 1);
  EXPECT_TRUE(bluish(behind)) << "trail " << str(behind);
  EXPECT_TRUE(yellow(marked)) << "marker " << str(marked);
  EXPECT_TRUE(turf(off_trail)) << "turf " << str(off_trail);

  UiConfig c;
  c.overlays.trails = c.overlays.markers = false;
  Frame none(c);
  drive_along(none.live);
  none.draw();
  test::Rgb no_trail = none.colour(none.px(View::main, -0.9, 0.9, 0.012), 1);
  EXPECT_TRUE(turf(no_trail)) << "without trails " << str(no_trail);
}

TEST(UiRender, OverlaysAreDrawnOverTheField) {
  Frame f;
  f.live.on_trial_state(test::trial(-1.0f, 0.3f, 1.0f, -0.4f), 1);
  f.draw();
  auto full = f.rgb;
  f.r->draw_plain({0, 0, W, H});
  f.r->read_rgb({0, 0, W, H}, f.rgb);
  // Scoreboard (top left), link health (top right), plots (bottom left):
  // their dark panels change those regions; the field middle is the same scene.
  auto differs = [&](int c0, int r0, int c1, int r1) {
    long d = 0;
    for (int r = r0; r < r1; ++r)
      for (int c = c0; c < c1; ++c) {
        auto a = test::at(full, W, H, c, r), b = test::at(f.rgb, W, H, c, r);
        d += std::abs(a.r - b.r) + std::abs(a.g - b.g) + std::abs(a.b - b.b);
      }
    return double(d) / ((r1 - r0) * (c1 - c0));
  };
  EXPECT_GT(differs(10, 10, 150, 60), 10.0);
  EXPECT_GT(differs(W - 150, 10, W - 10, 40), 10.0);
  EXPECT_GT(differs(20, H - 90, 300, H - 10), 10.0);
}

// The link-health panel (top right) grows by a row per remote client of a
// bus server (BUS_CLIENTS), and a lagging client's row ends in a " !" where
// an on-time client's row ends with "ms".
TEST(UiRender, LinkPanelListsRemoteClientsAndMarksTheLaggingOne) {
  Frame f;
  f.live.on_trial_state(test::trial(-1.0f, 0.3f, 1.0f, -0.4f), 1);
  f.draw();
  const auto without = f.rgb;
  f.live.on_bus_clients(test::bus_clients(4), 1);  // lags 100, 900, 100, 900 ms
  f.draw();
  // The lines of text in the panel's value column (the top right corner,
  // clear of the field's white lines and the human): bands of rows holding
  // light (text) pixels, each with its rightmost text column.
  struct Band {
    int top, bottom, right;
  };
  auto bands = [&](const std::vector<unsigned char>& img) {
    std::vector<Band> out;
    bool open = false;
    for (int r = 0; r < H / 3; ++r) {
      int right = -1;
      for (int c = W - 180; c < W; ++c) {
        auto p = test::at(img, W, H, c, r);
        if (p.r > 170 && p.g > 170 && p.b > 170) right = c;
      }
      if (right < 0) {
        open = false;
        continue;
      }
      if (!open) out.push_back({r, r, right});
      open = true;
      out.back().bottom = r;
      out.back().right = std::max(out.back().right, right);
    }
    return out;
  };
  const auto before = bands(without), after = bands(f.rgb);
  ASSERT_FALSE(before.empty());
  ASSERT_EQ(after.size(), before.size() + 4) << "a line per remote client";
  const Band* n = &after[before.size()];  // the four new lines, top to bottom
  EXPECT_GT(n[0].top, before.back().bottom);
  EXPECT_GT(n[1].right, n[0].right + 4) << "900 ms: marked";
  EXPECT_GT(n[3].right, n[2].right + 4) << "900 ms: marked";
  EXPECT_EQ(n[0].right, n[2].right) << "both 100 ms: same text, unmarked";
}

TEST(UiRender, Go2IsPosedFromJointPositions) {
  test::gl();
  game::Rules rules;
  sim::SimConfig sim;
  UiConfig cfg;
  FieldScene scene(rules, sim, cfg);
  SceneSpec spec;
  spec.models = {"go2", "human"};
  ASSERT_TRUE(scene.ensure(spec));
  EXPECT_FALSE(scene.ensure(spec)) << "same spec: no rebuild";
  auto m = test::trial(0.5f, -0.2f, -1.0f, 0.4f);
  m.robot_model = "go2";
  m.game = "symmetric";
  m.robot_role = "player0";
  m.robot.position[2] = 0.32f;
  const int foot = mj_name2id(scene.model(), mjOBJ_GEOM, "p0_FL_foot");
  ASSERT_GE(foot, 0);
  scene.pose(m);
  scene.forward();
  const double* trunk = scene.data()->xpos + 3 * scene.trunk_body(0);
  EXPECT_NEAR(trunk[0], 0.5, 1e-6);
  EXPECT_NEAR(trunk[2], 0.32, 1e-6);
  const double stand_z = scene.data()->geom_xpos[3 * foot + 2];
  EXPECT_LT(stand_z, 0.1) << "default standing pose puts the feet near the ground";
  // Fold the front-left leg up: thigh and calf joints change the foot height.
  m.joint_position.assign(12, 0.f);
  m.joint_position[1] = 2.5f;   // FL thigh
  m.joint_position[2] = -2.6f;  // FL calf
  m.njoint = 12;
  scene.pose(m);
  scene.forward();
  EXPECT_GT(scene.data()->geom_xpos[3 * foot + 2], stand_z + 0.1);
}

TEST(UiRender, SceneFollowsTheConsolesRobotModelAndRole) {
  SceneSpec dflt;
  auto m = test::trial(0, 0, 1, 1);
  m.robot_model = "go2";
  m.robot_role = "defender";
  SceneSpec s = scene_of_trial(m, dflt);
  EXPECT_EQ(s.game, "asymmetric");
  EXPECT_EQ(s.robot, 1);
  EXPECT_EQ(s.models[1], "go2");
  EXPECT_EQ(s.models[0], "human");
  EXPECT_EQ(robot_player_of_role("attacker"), 0);
  EXPECT_EQ(robot_player_of_role("player1"), 1);
}

TEST(UiRender, UnknownRobotModelIsAnInputError) {
  test::gl();
  FieldScene scene(game::Rules{}, sim::SimConfig{}, UiConfig{});
  SceneSpec spec;
  spec.models = {"tank", "human"};
  EXPECT_THROW(scene.ensure(spec), InputError);
}

}  // namespace
}  // namespace s2c::ui
