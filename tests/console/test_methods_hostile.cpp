// Hostile input to the console's loaders and run-time guards (issue 12 items
// 8 and 9): deploy manifests built to crash the parser or the error message
// (deep nesting, invalid UTF-8, control characters, huge files), the deploy
// folder replacement interrupted at every step, and task policies whose
// finite weights produce NaN at run time.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <string>

#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "backend/console/controller.h"
#include "backend/console/methods.h"
#include "backend/filter/learned.h"
#include "backend/nn/checkpoint.h"
#include "backend/sim/observation.h"
#include "backend/sim/robots/registry.h"

using namespace s2c;
using namespace s2c::console;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  auto d = fs::temp_directory_path() /
           ("s2c_hostile_" + std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" + info->name());
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

// The InputError of reading `text` as DIR/manifest.json ("" when accepted);
// any other exception fails the test.
std::string manifest_error(const fs::path& dir, const std::string& text) {
  { std::ofstream(dir / "manifest.json", std::ios::binary) << text; }
  try {
    read_manifest(dir.string());
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << e.what() << " instead of an InputError";
    return "?";
  }
  return "";
}

const std::string kHead = R"({"format":"s2c-deploy-v1","robot":"go2","variant":"asymmetric",)";

void expect_one_short_line(const std::string& e, const std::string& needle) {
  EXPECT_NE(e.find("manifest.json"), std::string::npos) << e;
  EXPECT_NE(e.find(needle), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  EXPECT_EQ(e.find('\r'), std::string::npos) << e;
  EXPECT_EQ(e.find('\x1b'), std::string::npos) << e;
  EXPECT_LT(e.size(), 400u) << e;
}

}  // namespace

TEST(ManifestHostile, DeepNestingIsRefusedWhileParsing) {
  const auto dir = temp_dir();
  // Half a million levels (just under the size bound): the old error path
  // dumped the value recursively (SIGSEGV).
  const std::string deep = std::string(500'000, '[') + std::string(500'000, ']');
  expect_one_short_line(manifest_error(dir, deep), "nested");
  expect_one_short_line(manifest_error(dir, kHead + R"("methods":)" + deep + "}"), "nested");
  expect_one_short_line(manifest_error(dir, kHead + R"("methods":[],"x":)" + deep + "}"), "nested");
  std::string objs;
  for (int i = 0; i < 150000; ++i) objs += R"({"a":)";
  objs += "1" + std::string(150000, '}');
  expect_one_short_line(manifest_error(dir, objs), "nested");
  // A million levels: refused by size before parsing.
  expect_one_short_line(manifest_error(dir, std::string(1'000'000, '[') + std::string(1'000'000, ']')), "bytes");
  // Nesting within the bound is parsed and then refused for what it is.
  expect_one_short_line(manifest_error(dir, kHead + R"("methods":[[[[1]]]]})"), "methods[0]");
}

TEST(ManifestHostile, HostileValuesAreEscapedExcerpts) {
  const auto dir = temp_dir();
  // Invalid UTF-8 in a value or a key: the parser refuses it, and the
  // message shows the bytes escaped.
  expect_one_short_line(manifest_error(dir, kHead + "\"methods\":[],\"bad\":\"\xff\xfe\"}"), "not JSON");
  expect_one_short_line(manifest_error(dir, kHead + "\"methods\":[],\"\xc3\x28\":1}"), "not JSON");
  // An unknown key with a control-character name and a huge value.
  std::string big_list = "[";
  for (int i = 0; i < 20000; ++i) big_list += i ? ",1" : "1";
  big_list += "]";
  expect_one_short_line(manifest_error(dir, kHead + R"("methods":[],"\u001b[2J\n":)" + big_list + "}"),
                        "unknown key");
  // Control characters and a long value in a method name and a file.
  const std::string nasty = "a\\n\\r\\u001b[2J" + std::string(5000, 'x');
  std::string e = manifest_error(dir, kHead + R"("methods":[{"name":")" + nasty + R"(","file":"a"}]})");
  expect_one_short_line(e, "methods[0].name");
  e = manifest_error(dir, kHead + R"("methods":[{"name":"a","file":")" + nasty + R"("}]})");
  expect_one_short_line(e, "methods[0].file");
  // A huge wrongly typed value is quoted as an excerpt.
  e = manifest_error(dir, kHead + R"("methods":[{"name":")" + std::string(100000, 'n') + R"(","file":1}]})");
  expect_one_short_line(e, "methods[0]");
  e = manifest_error(dir, kHead + R"("methods":[{"name":"a","file":)" + big_list + "}]}");
  expect_one_short_line(e, "methods[0].file");
  // Wrong types for every field, each named.
  for (const char* field : {"format", "robot", "variant"}) {
    std::string j = R"({"format":"s2c-deploy-v1","robot":"go2","variant":"asymmetric","methods":[{"name":"a","file":"a"}]})";
    const std::string from = std::string("\"") + field + "\":\"";
    const size_t at = j.find(from);
    const size_t close = j.find('"', at + from.size());
    j.replace(at + from.size() - 1, close - (at + from.size() - 1) + 1, "{\"x\":[1]}");
    expect_one_short_line(manifest_error(dir, j), field);
  }
  expect_one_short_line(manifest_error(dir, kHead + R"("methods":[{"name":"a","file":"a","filtered":1}]})"),
                        "methods[0].filtered");
}

TEST(ManifestHostile, SizeAndCountBounds) {
  const auto dir = temp_dir();
  std::string big = kHead + R"("methods":[],"pad":")" + std::string(kMaxManifestBytes, ' ') + "\"}";
  expect_one_short_line(manifest_error(dir, big), "bytes");
  std::string many = kHead + R"("methods":[)";
  for (size_t i = 0; i <= kMaxManifestMethods; ++i)
    many += (i ? "," : "") + std::string(R"({"name":"m)") + std::to_string(i) + R"(","file":"a"})";
  many += "]}";
  expect_one_short_line(manifest_error(dir, many), "at most");
  fs::remove(dir / "manifest.json");
  fs::create_directories(dir / "manifest.json");
  try {
    read_manifest(dir.string());
    ADD_FAILURE() << "a directory read as a manifest";
  } catch (const InputError& e) {
    expect_one_short_line(e.what(), "directory");
  }
}

// ---------------------------------------------------------------- replacement

namespace {
const char* g_stop_at = nullptr;
struct Crash {};
void crash_at(const char* step) {
  if (g_stop_at && std::string(step) == g_stop_at) throw Crash{};
}
void make_folder(const fs::path& d, const std::string& tag) {
  fs::create_directories(d / "policies");
  std::ofstream(d / "manifest.json") << tag;
  std::ofstream(d / "policies" / "a.ckpt") << tag;
}
}  // namespace

TEST(DeployReplace, ACrashAtAnyStepLeavesTheOldOrTheNewFolder) {
  const auto dir = temp_dir();
  const fs::path out = dir / "deploy", stage = dir / "deploy.partial";
  // The old code: rename(out, old); rename(stage, out) — a crash between the
  // two left no folder at `out`. Each step of the helper is interrupted here.
  for (const char* step : {"exchanged", "renamed"}) {
    fs::remove_all(out);
    fs::remove_all(stage);
    make_folder(out, "old");
    make_folder(stage, "new");
    g_stop_at = step;
    bool atomic = false;
    try {
      atomic = replace_dir_atomic(stage.string(), out.string(), crash_at);
    } catch (const Crash&) {
      atomic = true;
    }
    g_stop_at = nullptr;
    ASSERT_TRUE(atomic) << "this filesystem refused RENAME_EXCHANGE";
    ASSERT_TRUE(fs::is_directory(out)) << "crash at '" << step << "' left no folder";
    EXPECT_EQ(slurp(out / "manifest.json"), "new") << step;
    EXPECT_EQ(slurp(out / "policies" / "a.ckpt"), "new") << step;
  }
  // Uninterrupted: new folder in place, the old one and the stage gone.
  fs::remove_all(out);
  fs::remove_all(stage);
  make_folder(out, "old");
  make_folder(stage, "new");
  EXPECT_TRUE(replace_dir_atomic(stage.string(), out.string()));
  EXPECT_EQ(slurp(out / "manifest.json"), "new");
  EXPECT_FALSE(fs::exists(stage));
  // Nothing there yet: a plain rename.
  fs::remove_all(out);
  make_folder(stage, "first");
  EXPECT_TRUE(replace_dir_atomic(stage.string(), out.string()));
  EXPECT_EQ(slurp(out / "manifest.json"), "first");
  // A stage that does not exist: an error, and the folder in place stays.
  EXPECT_THROW(replace_dir_atomic((dir / "nothing").string(), out.string()), std::runtime_error);
  EXPECT_EQ(slurp(out / "manifest.json"), "first");
}

// ---------------------------------------------------------------- run time

namespace {

// Finite weights that give NaN: hidden units at 3e38, output weights ±3e38,
// so the output sums +inf and -inf. The loader accepts them (they are finite).
nn::Mlp nan_network(int in, int out) {
  nn::Mlp net(nn::MlpSpec::make(in, {2}, out, nn::Activation::elu));
  net.params().setZero();
  net.bias(0).setConstant(3e38f);
  for (int o = 0; o < out; ++o) {
    net.weight(1)(o, 0) = 3e38f;
    net.weight(1)(o, 1) = -3e38f;
  }
  return net;
}

nn::Mlp small_network(int in, int out, uint64_t seed) {
  nn::Mlp net(nn::MlpSpec::make(in, {8}, out, nn::Activation::elu));
  Rng rng(seed);
  net.init_orthogonal(rng, 1.0, 0.1);
  return net;
}

struct Rig {
  sim::RobotsConfig robots;
  std::shared_ptr<const sim::RobotModel> robot = sim::make_robot_model("planar", robots);
  std::shared_ptr<const sim::RobotModel> human = sim::make_robot_model("human", robots);
  int P = sim::policy_obs_dim(*robot), F = sim::filter_obs_dim(*robot), A = robot->action_dim(),
      D = human->action_dim();
  ControlSetup cs;
  sim::Measurement me;
  game::PlayerState opp;
  Rig() {
    cs.robot = robot;
    me.q.assign(size_t(robot->joint_dim()), 0.0);
    me.dq.assign(size_t(robot->joint_dim()), 0.0);
    me.planar.pos.x = -1.0;
    opp.pos.x = 1.0;
  }
  Method policy_method(nn::Mlp actor) const {
    policy::PolicyMeta pm;
    pm.method = "nan";
    pm.robot = "planar";
    pm.obs_dim = P;
    pm.act_dim = A;
    Method m;
    m.name = "nan";
    m.kind = MethodKind::policy;
    m.seat[0] = std::make_shared<policy::TaskPolicy>(pm, std::move(actor), Eigen::VectorXf::Zero(A),
                                                     nn::RunningNormalizer(P));
    return m;
  }
  std::shared_ptr<const filter::SafetyFilter> learned(bool nan_fallback) const {
    auto n = std::make_shared<filter::SafetyNetworks>();
    n->meta.robot = "planar";
    n->meta.opponent = "human";
    n->meta.obs_dim = F;
    n->meta.act_dim = A;
    n->meta.opp_dim = D;
    n->critic1 = small_network(F + A + D, 1, 1);
    n->critic2 = small_network(F + A + D, 1, 2);
    n->fallback = nan_fallback ? nan_network(F, 2 * A) : small_network(F, 2 * A, 3);
    n->adversary = small_network(F + A, 2 * D, 4);
    n->norm = nn::RunningNormalizer(F);
    n->norm.set_frozen(true);
    filter::FilterParams fp;
    fp.kind = "shield";
    return filter::make_learned_filter(fp, n);
  }
};

// The referee's closing-speed EMAs the filter observation shows (any finite values here).
const std::array<double, 2> kEma{0.0, 0.0};

bool all_finite(const s2c_lcm::robot_cmd_t& c) {
  for (int i = 0; i < 12; ++i)
    if (!std::isfinite(c.q[i]) || !std::isfinite(c.dq[i]) || !std::isfinite(c.kp[i]) ||
        !std::isfinite(c.kd[i]) || !std::isfinite(c.tau_ff[i]))
      return false;
  return true;
}

}  // namespace

TEST(ControllerNonFinite, TheLoaderAcceptsTheseWeightsButTheyGiveNaN) {
  Rig r;
  const Method m = r.policy_method(nan_network(r.P, r.A));
  nn::Checkpoint ck;
  m.seat[0]->save(ck, "seat0");
  const auto back = policy::TaskPolicy::load(nn::Checkpoint::parse(ck.serialize(), "nan.ckpt"), "seat0");
  std::vector<float> obs(size_t(r.P), 0.5f), act(size_t(r.A));
  policy::TaskPolicy::Scratch s;
  back.act1(obs.data(), act.data(), s);
  EXPECT_TRUE(std::isnan(act[0])) << act[0];
}

TEST(ControllerNonFinite, UnfilteredNaNPolicyStopsTheRobot) {
  Rig r;
  RobotController c(r.cs);
  const Method m = r.policy_method(nan_network(r.P, r.A));
  c.begin(m, 0, std::make_shared<filter::IdentityFilter>(r.F, r.A), 1);
  s2c_lcm::robot_cmd_t cmd{};
  c.step(r.me, r.opp, 0.0, 1.0, kEma, cmd);
  // The identity filter turned NaN into the zero action; with no fallback the
  // controller must stop instead of driving on.
  EXPECT_EQ(cmd.mode, s2c_lcm::robot_cmd_t::MODE_DAMPING);
  EXPECT_TRUE(all_finite(cmd));
  EXPECT_TRUE(c.halted());
  EXPECT_EQ(c.nonfinite().proposals, 1);
  EXPECT_EQ(c.nonfinite().halts, 1);
  c.step(r.me, r.opp, 0.02, 0.99, kEma, cmd);
  EXPECT_EQ(cmd.mode, s2c_lcm::robot_cmd_t::MODE_DAMPING) << "halted for the rest of the round";
  EXPECT_EQ(c.nonfinite().proposals, 2);
  EXPECT_EQ(c.nonfinite().halts, 1);
  // A new round with a healthy policy drives again.
  const Method ok = r.policy_method(small_network(r.P, r.A, 9));
  c.begin(ok, 0, std::make_shared<filter::IdentityFilter>(r.F, r.A), 2);
  EXPECT_FALSE(c.halted());
  c.step(r.me, r.opp, 0.0, 1.0, kEma, cmd);
  EXPECT_EQ(cmd.mode, s2c_lcm::robot_cmd_t::MODE_VELOCITY);
  EXPECT_FALSE(c.halted());
  EXPECT_EQ(c.nonfinite().proposals, 2);
}

TEST(ControllerNonFinite, FilteredNaNPolicyGoesToTheFallback) {
  Rig r;
  RobotController c(r.cs);
  const Method m = r.policy_method(nan_network(r.P, r.A));
  c.begin(m, 0, r.learned(false), 1);
  s2c_lcm::robot_cmd_t cmd{};
  for (int k = 0; k < 3; ++k) {
    c.step(r.me, r.opp, 0.02 * k, 1.0, kEma, cmd);
    EXPECT_EQ(c.decision().mode, filter::Mode::Fallback);
    EXPECT_EQ(cmd.mode, s2c_lcm::robot_cmd_t::MODE_VELOCITY);
    EXPECT_TRUE(all_finite(cmd));
    for (float x : c.executed()) EXPECT_TRUE(std::isfinite(x));
  }
  EXPECT_FALSE(c.halted());
  EXPECT_EQ(c.nonfinite().proposals, 3);
  EXPECT_EQ(c.nonfinite().executed, 0);
}

namespace {
// A filter that breaks its contract: NaN out, whatever comes in.
class BrokenFilter final : public filter::SafetyFilter {
 public:
  BrokenFilter(int o, int a) : o_(o), a_(a) {}
  std::string kind() const override { return "broken"; }
  int obs_dim() const override { return o_; }
  int action_dim() const override { return a_; }
  filter::Decision apply(const float*, const float*, float* executed, filter::Scratch*,
                         filter::StreamState*) const override {
    for (int i = 0; i < a_; ++i) executed[i] = std::numeric_limits<float>::quiet_NaN();
    return {};
  }

 private:
  int o_, a_;
};
}  // namespace

TEST(ControllerNonFinite, ANaNFallbackNetworkIsCaughtByTheFilter) {
  // The learned filters zero a non-finite fallback action themselves.
  Rig r;
  RobotController c(r.cs);
  const Method m = r.policy_method(nan_network(r.P, r.A));  // begin() keeps a pointer
  c.begin(m, 0, r.learned(true), 1);
  s2c_lcm::robot_cmd_t cmd{};
  c.step(r.me, r.opp, 0.0, 1.0, kEma, cmd);
  EXPECT_TRUE(all_finite(cmd));
  for (float x : c.executed()) EXPECT_TRUE(std::isfinite(x));
  EXPECT_EQ(c.nonfinite().proposals, 1);
  EXPECT_EQ(c.nonfinite().executed, 0);
}

TEST(ControllerNonFinite, ANaNFilterOutputStopsTheRobot) {
  Rig r;
  RobotController c(r.cs);
  const Method m = r.policy_method(small_network(r.P, r.A, 5));
  c.begin(m, 0, std::make_shared<BrokenFilter>(r.F, r.A), 1);
  s2c_lcm::robot_cmd_t cmd{};
  c.step(r.me, r.opp, 0.0, 1.0, kEma, cmd);
  EXPECT_EQ(cmd.mode, s2c_lcm::robot_cmd_t::MODE_DAMPING);
  EXPECT_TRUE(all_finite(cmd));
  EXPECT_TRUE(c.halted());
  EXPECT_EQ(c.nonfinite().halts, 1);
  EXPECT_EQ(c.nonfinite().executed, 1);
  EXPECT_EQ(c.nonfinite().proposals, 0);
  // The NaN does not reach the next observation's action history.
  c.step(r.me, r.opp, 0.02, 0.99, kEma, cmd);
  EXPECT_EQ(cmd.mode, s2c_lcm::robot_cmd_t::MODE_DAMPING);
  EXPECT_EQ(c.nonfinite().proposals, 0) << "the policy saw a NaN in its observation";
}
