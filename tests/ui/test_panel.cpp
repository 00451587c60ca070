// The operator panel sends the right OPERATOR_CMD: each action function, the
// ImGui buttons clicked through ImGuiIO in a headless ImGui frame, the
// keyboard shortcuts, the human drive, HMAC signing; commands received over
// memq://.
#include <GLFW/glfw3.h>
#include <gtest/gtest.h>
#include <imgui.h>

#include "backend/comm/auth.h"
#include "backend/comm/bus.h"
#include "tests/ui/ui_fixtures.h"
#include "ui/live_state.h"
#include "ui/operator.h"
#include "ui/panel.h"

namespace s2c::ui {
namespace {

// A console's ear: every OPERATOR_CMD on the bus.
struct Inbox {
  comm::Bus bus{"memq://"};
  std::vector<Cmd> got;
  Inbox() {
    bus.subscribe<Cmd>(comm::channel::kOperatorCmd,
                       [this](const Cmd& c, const comm::MessageInfo&) { got.push_back(c); });
  }
  std::vector<Cmd> take() {
    bus.drain();
    auto v = std::move(got);
    got.clear();
    return v;
  }
};

TEST(UiPanel, ActionsSendTheRightCommands) {
  Inbox in;
  LiveState live;
  live.on_console_status(test::status(42), 1);
  OperatorClient op(in.bus, "panel-test");
  op.set_session(42);
  PanelState st;
  PanelActions act(st, live, op);

  st.role = 1;    // defender (asymmetric game)
  st.method = 1;  // ppo_lag
  act.arm();
  auto c = in.take();
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].command, Cmd::ARM);
  EXPECT_EQ(c[0].role, "defender");
  EXPECT_EQ(c[0].method, "ppo_lag");
  EXPECT_EQ(c[0].session_id, 42);
  EXPECT_EQ(c[0].sender, "panel-test");
  EXPECT_EQ(c[0].nhmac, 0) << "no key: unsigned";

  act.start();
  act.abort();
  act.estop();
  act.reset_estop();
  c = in.take();
  ASSERT_EQ(c.size(), 4u);
  EXPECT_EQ(c[0].command, Cmd::START);
  EXPECT_EQ(c[1].command, Cmd::ABORT);
  EXPECT_EQ(c[2].command, Cmd::ESTOP);
  EXPECT_EQ(c[3].command, Cmd::RESET_ESTOP);
  EXPECT_LT(c[0].seq, c[1].seq);
  EXPECT_LT(c[2].seq, c[3].seq) << "seq strictly increases";

  // Annotate refers to the last finished round, with the override chosen.
  s2c_lcm::round_event_t fin{};
  fin.kind = s2c_lcm::round_event_t::FINISHED;
  fin.round_id = 7;
  live.on_round_event(fin, 2);
  std::snprintf(st.note, sizeof st.note, "human slipped");
  st.outcome = 4;  // void
  act.annotate();
  st.format = 2;  // report
  act.export_trials();
  c = in.take();
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[0].command, Cmd::ANNOTATE);
  EXPECT_EQ(c[0].round_id, 7);
  EXPECT_EQ(c[0].text, "human slipped");
  EXPECT_EQ(c[0].outcome_override, "void");
  EXPECT_EQ(st.note[0], 0) << "the note is cleared once sent";
  EXPECT_EQ(c[1].command, Cmd::EXPORT);
  EXPECT_EQ(c[1].text, "report");
}

TEST(UiPanel, WithoutASessionOnlyEstopIsSent) {
  Inbox in;
  LiveState live;
  OperatorClient op(in.bus, "panel-test");
  PanelState st;
  PanelActions act(st, live, op);
  act.start();
  EXPECT_NE(st.message.find("no CONSOLE_STATUS"), std::string::npos) << st.message;
  act.arm();
  EXPECT_NE(st.message.find("no methods"), std::string::npos) << st.message;
  act.estop();
  auto c = in.take();
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].command, Cmd::ESTOP);
  EXPECT_EQ(c[0].session_id, 0);
}

TEST(UiPanel, SignedCommandsVerifyWithTheConsolesKey) {
  Inbox in;
  auto key = comm::HmacKey::from_bytes("0123456789abcdef0123456789abcdef", "test key");
  OperatorClient op(in.bus, "panel-test", key);
  op.set_session(5);
  op.arm("attacker", "s2c");
  op.human_input(1.0f, -0.5f);
  auto c = in.take();
  ASSERT_EQ(c.size(), 2u);
  EXPECT_TRUE(comm::verify(c[0], key));
  EXPECT_TRUE(comm::verify(c[1], key));
  EXPECT_FLOAT_EQ(c[1].human_cmd[0], 1.0f);
  EXPECT_FLOAT_EQ(c[1].human_cmd[1], -0.5f);
  auto other = comm::HmacKey::from_bytes("fedcba9876543210fedcba9876543210", "other key");
  EXPECT_FALSE(comm::verify(c[0], other));
}

// A headless ImGui context (no window, no GL): fonts built, fixed display size.
struct ImGuiHarness {
  Inbox in;
  LiveState live;
  OperatorClient op{in.bus, "imgui-test"};
  PanelState st;
  double now = 0;
  ImGuiHarness() {
    ImGui::CreateContext();
    ImGuiIO& io = ImGui::GetIO();
    io.DisplaySize = ImVec2(1280, 720);
    io.DeltaTime = 1.f / 60.f;
    io.IniFilename = nullptr;
    unsigned char* px;
    int w, h;
    io.Fonts->GetTexDataAsRGBA32(&px, &w, &h);
    live.on_console_status(test::status(42), 1);
    op.set_session(42);
  }
  ~ImGuiHarness() { ImGui::DestroyContext(); }
  void frame() {
    ImGui::NewFrame();
    draw_panel(st, live, op, 900, 0, 380, 720);
    handle_keys(st, live, op, DriveConfig{}, 90.0, now);
    ImGui::Render();
    now += 1.0 / 60.0;
  }
  ImVec2 centre(const std::string& label) {
    auto it = st.rects.find(label);
    EXPECT_NE(it, st.rects.end()) << label;
    if (it == st.rects.end()) return {0, 0};
    return {0.5f * (it->second[0] + it->second[2]), 0.5f * (it->second[1] + it->second[3])};
  }
  void click(const std::string& label) {
    ImGuiIO& io = ImGui::GetIO();
    io.MousePos = centre(label);
    frame();  // hover
    io.MouseDown[0] = true;
    frame();  // press
    io.MouseDown[0] = false;
    frame();  // release: the button fires
  }
  void key(int k, bool shift = false) {
    ImGuiIO& io = ImGui::GetIO();
    io.KeyShift = shift;
    io.KeysDown[k] = true;
    frame();
    io.KeysDown[k] = false;
    io.KeyShift = false;
    frame();
  }
};

TEST(UiPanel, ClickingTheButtonsSendsTheirCommands) {
  ImGuiHarness h;
  h.frame();  // lay out once
  ASSERT_TRUE(h.st.rects.count("E-STOP"));
  // The e-stop is the biggest button, at the top of the panel.
  const auto& e = h.st.rects["E-STOP"];
  const auto& s = h.st.rects["Start"];
  EXPECT_GE(e[3] - e[1], 2 * (s[3] - s[1]));
  EXPECT_LT(e[1], s[1]);

  h.click("E-STOP");
  auto c = h.in.take();
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].command, Cmd::ESTOP);

  h.st.role = 0;
  h.st.method = 0;
  h.click("Arm");
  h.click("Start");
  h.click("Abort");
  h.click("Export");
  c = h.in.take();
  ASSERT_EQ(c.size(), 4u);
  EXPECT_EQ(c[0].command, Cmd::ARM);
  EXPECT_EQ(c[0].role, "attacker");
  EXPECT_EQ(c[0].method, "s2c");
  EXPECT_EQ(c[1].command, Cmd::START);
  EXPECT_EQ(c[2].command, Cmd::ABORT);
  EXPECT_EQ(c[3].command, Cmd::EXPORT);
  EXPECT_EQ(c[3].text, "csv");

  // Hovering without a click sends nothing.
  ImGui::GetIO().MousePos = h.centre("Start");
  h.frame();
  h.frame();
  EXPECT_TRUE(h.in.take().empty());
}

TEST(UiPanel, TypedNoteIsAnnotated) {
  ImGuiHarness h;
  h.frame();
  ImGuiIO& io = ImGui::GetIO();
  h.click("Note");  // focus the text field
  for (char ch : std::string("good round")) io.AddInputCharacter(ch);
  h.frame();
  EXPECT_STREQ(h.st.note, "good round");
  // While typing, letters are text, not shortcuts: 's' does not start.
  h.key(GLFW_KEY_S);
  EXPECT_TRUE(h.in.take().empty());
  h.click("Annotate");
  auto c = h.in.take();
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].command, Cmd::ANNOTATE);
  EXPECT_EQ(c[0].text.substr(0, 10), "good round");
}

TEST(UiPanel, KeyboardShortcuts) {
  ImGuiHarness h;
  h.frame();
  h.key(GLFW_KEY_A);
  h.key(GLFW_KEY_S);
  h.key(GLFW_KEY_X);
  h.key(GLFW_KEY_SPACE);
  h.key(GLFW_KEY_R, true);
  h.key(GLFW_KEY_R);  // without shift: nothing
  h.key(GLFW_KEY_ESCAPE);
  auto c = h.in.take();
  ASSERT_EQ(c.size(), 6u);
  EXPECT_EQ(c[0].command, Cmd::ARM);
  EXPECT_EQ(c[1].command, Cmd::START);
  EXPECT_EQ(c[2].command, Cmd::ABORT);
  EXPECT_EQ(c[3].command, Cmd::ESTOP);
  EXPECT_EQ(c[4].command, Cmd::RESET_ESTOP);
  EXPECT_EQ(c[5].command, Cmd::ESTOP);
  h.key(GLFW_KEY_P);
  EXPECT_TRUE(h.st.screenshot);
}

TEST(UiPanel, ArrowKeysDriveTheHuman) {
  ImGuiHarness h;
  h.frame();
  ImGuiIO& io = ImGui::GetIO();
  io.KeysDown[GLFW_KEY_RIGHT] = true;
  h.frame();
  EXPECT_TRUE(h.in.take().empty()) << "driving is off until H";
  io.KeysDown[GLFW_KEY_RIGHT] = false;
  h.key(GLFW_KEY_H);
  ASSERT_TRUE(h.st.drive);
  io.KeysDown[GLFW_KEY_RIGHT] = true;
  for (int i = 0; i < 30; ++i) h.frame();  // half a second at 60 frames/s
  io.KeysDown[GLFW_KEY_RIGHT] = false;
  h.frame();
  auto c = h.in.take();
  // 25 Hz for 0.5 s: about 13 moving commands, then one stop.
  ASSERT_GE(c.size(), 10u);
  ASSERT_LE(c.size(), 17u);
  for (size_t i = 0; i + 1 < c.size(); ++i) {
    EXPECT_EQ(c[i].command, Cmd::HUMAN_INPUT);
    // Camera at azimuth 90: screen right is world +x.
    EXPECT_NEAR(c[i].human_cmd[0], DriveConfig{}.speed, 1e-5);
    EXPECT_NEAR(c[i].human_cmd[1], 0.0, 1e-5);
  }
  EXPECT_EQ(c.back().human_cmd[0], 0.f) << "releasing the key stops the human";
  EXPECT_EQ(c.back().human_cmd[1], 0.f);
}

TEST(UiPanel, ScreenDirectionsFollowTheCamera) {
  auto v = screen_to_world(0, 1, 90, 2.0f);  // up on screen, camera looking along +y
  EXPECT_NEAR(v[0], 0, 1e-6);
  EXPECT_NEAR(v[1], 2.0, 1e-6);
  v = screen_to_world(1, 0, 0, 1.0f);  // camera looking along +x: screen right is -y
  EXPECT_NEAR(v[0], 0, 1e-6);
  EXPECT_NEAR(v[1], -1.0, 1e-6);
  v = screen_to_world(1, 1, 90, 1.0f);
  EXPECT_NEAR(std::hypot(v[0], v[1]), 1.0, 1e-6) << "diagonals are not faster";
}

}  // namespace
}  // namespace s2c::ui
