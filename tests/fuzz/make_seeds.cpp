// Writes the seed corpora of tests/fuzz/corpus/ (small valid inputs for
// every target) and the dictionaries tests/fuzz/{lcm,config,manifest}.dict. Built in the normal build as fuzz_make_seeds; run it after
// a format change and commit what it writes:
//
//   build/tests/fuzz/fuzz_make_seeds tests/fuzz/corpus
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "app/config.h"
#include "backend/base/config.h"
#include "backend/comm/auth.h"
#include "backend/comm/messages.h"
#include "backend/filter/networks.h"
#include "backend/nn/checkpoint.h"
#include "backend/policy/task_policy.h"
#include "backend/trial/store.h"
#include "hardware/go2/frames.h"
#include "tests/fuzz/fuzz_util.h"

using namespace s2c;
namespace fs = std::filesystem;

namespace {

fs::path out_root;

void put(const std::string& target, const std::string& name, const std::string& bytes) {
  fs::create_directories(out_root / target);
  fuzz::write_bytes((out_root / target / name).string(), bytes);
}
template <class T>
std::string enc(const T& m) {
  auto b = comm::encode(m);
  return std::string(b.begin(), b.end());
}
std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

// ------------------------------------------------------------------ lcm
void lcm_seeds() {
  // The channel byte: 0 TRIAL_STATE, 1 ROUND_EVENT, 2 CONSOLE_STATUS,
  // 3 OPERATOR_CMD, 4 ROBOT_STATE, 5 ROBOT_CMD, 6 TRACKER_POSE, 7 unknown.
  auto lcm = [](const std::string& name, char ch, const std::string& body) { put("lcm", name, ch + body); };
  s2c_lcm::trial_state_t ts{};
  ts.utime = 1;
  ts.game = "asymmetric";
  ts.method = "s2c";
  ts.robot_role = "attacker";
  ts.robot_model = "planar";
  ts.robot.orientation[0] = 1;
  ts.joint_position = {0.1f, 0.2f, 0.3f};
  ts.proposed = {0.5f, -0.5f, 0.f};
  ts.executed = {0.4f, -0.4f, 0.f};
  lcm("trial_state", 0, enc(ts));
  s2c_lcm::round_event_t ev{};
  ev.round_id = 3;
  ev.method = "s2c";
  ev.winner = "robot";
  ev.cause = "touchdown";
  ev.reason = "note";
  lcm("round_event", 1, enc(ev));
  s2c_lcm::console_status_t st{};
  st.session_id = 7;
  st.state = "idle";
  st.methods = {"s2c", "intercept"};
  s2c_lcm::link_health_t lh{};
  lh.channel = "ROBOT_STATE";
  lh.rate_hz = 50;
  st.links = {lh};
  s2c_lcm::job_status_t js{};
  js.job_id = 1;
  js.kind = "train";
  js.state = "running";
  st.jobs = {js};
  lcm("console_status", 2, enc(st));
  s2c_lcm::operator_cmd_t oc{};
  oc.session_id = 7;
  oc.seq = 1;
  oc.sender = "ui";
  oc.command = s2c_lcm::operator_cmd_t::ARM;
  oc.role = "attacker";
  oc.method = "s2c";
  lcm("operator_cmd", 3, enc(oc));
  comm::sign(oc, comm::HmacKey::from_bytes(std::string(32, 'k')));
  lcm("operator_cmd_signed", 3, enc(oc));
  s2c_lcm::robot_state_t rs{};
  rs.utime = 1;
  rs.quaternion[0] = 1;
  lcm("robot_state", 4, enc(rs));
  s2c_lcm::robot_cmd_t rc{};
  rc.mode = s2c_lcm::robot_cmd_t::MODE_STAND_UP;
  lcm("robot_cmd", 5, enc(rc));
  s2c_lcm::tracker_pose_t tp{};
  tp.tracker_id = "human";
  tp.orientation[0] = 1;
  tp.valid = 1;
  lcm("tracker_pose", 6, enc(tp));
  s2c_lcm::filter_record_t fr{};
  fr.mode = s2c_lcm::filter_record_t::MODE_PROJECTED;
  lcm("filter_record", 7, enc(fr));
  lcm("player_state", 7, enc(ts.robot));
  lcm("link_health", 7, enc(lh));
  lcm("job_status", 7, enc(js));
  s2c_lcm::bus_clients_t bc{};
  bc.server = "relay";
  bc.listen = "127.0.0.1:7700";
  s2c_lcm::bus_client_t cl{};
  cl.peer = "127.0.0.1:50000";
  cl.channels = {"TRIAL_STATE"};
  cl.lag_ms = 12;
  bc.clients = {cl};
  lcm("bus_clients", 7, enc(bc));
}

// -------------------------------------------------------------- console
struct Program {
  std::string b;
  Program& op(uint8_t o) { return b.push_back(char(o)), *this; }
  Program& u8(uint8_t v) { return b.push_back(char(v)), *this; }
  Program& f32(float f) {
    char c[4];
    std::memcpy(c, &f, 4);
    b.append(c, 4);
    return *this;
  }
  // op 3: command, role, method index, text index, override, round, flags, 2 floats.
  Program& cmd(uint8_t command, uint8_t role = 0, uint8_t method = 0, uint8_t text = 0, uint8_t ovr = 0) {
    return op(3).u8(command).u8(role).u8(method).u8(text).u8(ovr).u8(2).u8(0).f32(0).f32(0);
  }
  Program& state() {
    op(4).u8(0);
    for (int j = 0; j < 12; ++j) u8(0).u8(0);
    return u8(2);
  }
  Program& tracker(uint8_t which, int8_t x, int8_t y) { return op(5).u8(which).u8(uint8_t(x)).u8(uint8_t(y)).u8(0).u8(0).u8(1); }
  Program& ticks(int n) {
    for (; n > 0; n -= 8) op(6).u8(uint8_t(std::min(n, 8) - 1));
    return *this;
  }
  Program& live(int n) {  // fresh inputs every tick
    for (int i = 0; i < n; ++i) state().tracker(0, -40, 0).tracker(1, 40, int8_t(i % 20)).ticks(1);
    return *this;
  }
};

void console_seeds() {
  using oc = s2c_lcm::operator_cmd_t;
  put("console", "round", Program().live(3).cmd(oc::ARM).live(3).cmd(oc::START).live(170).b);
  put("console", "estop", Program().live(3).cmd(oc::ARM).cmd(oc::START).live(20).cmd(oc::ESTOP).live(5)
                              .cmd(oc::RESET_ESTOP).live(3).b);
  put("console", "watchdog", Program().live(3).cmd(oc::ARM).cmd(oc::START).live(15).ticks(10).op(7).u8(50).live(2).b);
  put("console", "annotate_export", Program().live(3).cmd(oc::ARM).cmd(oc::START).live(15).cmd(oc::ABORT)
                                        .cmd(oc::ANNOTATE, 0, 0, 5 + 6 * 4, 3).b.append("good")
                                        + Program().cmd(oc::EXPORT, 0, 0, 1).cmd(oc::EXPORT, 0, 0, 2).cmd(oc::EXPORT, 0, 0, 3).ticks(4).b);
  put("console", "job", Program().cmd(oc::JOB, 0, 253, 4).ticks(8).cmd(oc::HUMAN_INPUT).ticks(2).b);
  put("console", "roles", Program().live(2).cmd(oc::ARM, 1, 1).live(2).cmd(oc::ABORT).cmd(oc::ARM, 2, 250).live(2).b);
  s2c_lcm::robot_state_t rs{};
  rs.utime = 5;
  rs.quaternion[0] = 1;
  std::string raw = enc(rs);
  Program p;
  p.op(0).u8(uint8_t(raw.size())).u8(uint8_t(raw.size() >> 8));
  p.b += raw;
  put("console", "raw_state", p.ticks(2).b);
}

// ---------------------------------------------------------- checkpoints
policy::TaskPolicy small_policy() {
  policy::PolicyMeta meta;
  meta.method = "s2c";
  meta.robot = "planar";
  meta.variant = "asymmetric";
  meta.obs_dim = 4;
  meta.act_dim = 3;
  return policy::TaskPolicy(meta, nn::Mlp(nn::MlpSpec::make(4, {8}, 3, nn::Activation::elu)),
                            Eigen::VectorXf::Zero(3), nn::RunningNormalizer(4));
}

void checkpoint_seeds(const fs::path& tmp) {
  filter::SafetyNetworks n;
  n.meta.robot = "planar";
  n.meta.opponent = "human";
  n.meta.variant = "asymmetric";
  n.meta.obs_dim = 4;
  n.meta.act_dim = 3;
  n.meta.opp_dim = 2;
  n.critic1 = nn::Mlp(nn::MlpSpec::make(9, {8}, 1, nn::Activation::elu));
  n.critic2 = nn::Mlp(nn::MlpSpec::make(9, {8}, 1, nn::Activation::tanh));
  n.fallback = nn::Mlp(nn::MlpSpec::make(4, {8}, 6, nn::Activation::relu));
  n.adversary = nn::Mlp(nn::MlpSpec::make(7, {8, 8}, 4, nn::Activation::sin));
  n.norm = nn::RunningNormalizer(4);
  n.save((tmp / "filter").string());
  put("checkpoint", "filter", slurp(tmp / "filter" / "networks.ckpt"));
  nn::Checkpoint ck;
  small_policy().save(ck, "seat0");
  put("checkpoint", "policy", ck.serialize());
  nn::Checkpoint ck2;
  nn::save_mlp(ck2, "net", nn::Mlp(nn::MlpSpec::make(2, {3}, 1, nn::Activation::tanh)));
  nn::save_normalizer(ck2, "net", nn::RunningNormalizer(2));
  std::vector<uint64_t> w = {1, 2, 3, 4};
  ck2.put_u64("rng", w);
  ck2.put_text("note", "hello");
  put("checkpoint", "mlp", ck2.serialize());
  put("checkpoint", "empty", nn::Checkpoint().serialize());
}

// --------------------------------------------------------------- config
void config_seeds() {
  put("config", "empty", "");
  put("config", "game", "game:\n  variant: asymmetric\n  episode_s: 3\n");
  put("config", "console", "console:\n  robot: planar\n  countdown_s: 0.2\n  max_jobs: 1\n"
                           "=console.robot_tracker=robot\n=game.variant=symmetric\n");
  put("config", "lists", "go2_bridge:\n  tau_max: [20, 20, 40]\nsim:\n  robots:\n    go2:\n      kp: [20, 20, 20]\n");
  app::Config c;
  put("config", "defaults", config::to_yaml(c, "defaults"));
}

// ------------------------------------------------------------- manifest
void manifest_seeds() {
  put("manifest", "one", R"({"format": "s2c-deploy-v1", "robot": "planar", "opponent": "human",
 "variant": "asymmetric", "methods": [{"name": "s2c", "file": "policies/p.ckpt", "filtered": false}]})");
  put("manifest", "filtered", R"({"format": "s2c-deploy-v1", "robot": "planar", "variant": "asymmetric",
 "methods": [{"name": "s2c", "file": "policies/p.ckpt", "filtered": true},
             {"name": "et", "file": "policies/p.ckpt"}]})");
  put("manifest", "bad", R"({"format": "s2c-deploy-v1", "robot": "go2", "methods": [{"name": "a b", "file": "../x"}]})");
}

// ---------------------------------------------------------------- store
void store_seeds(const fs::path& tmp) {
  const std::string path = (tmp / "trials.db").string();
  {
    trial::TrialStore s(path);
    trial::SessionInfo si;
    si.started_us = 10;
    si.robot = "planar";
    si.game = "asymmetric";
    si.twin = true;
    int64_t sid = s.create_session(si);
    trial::NewRound nr;
    nr.session = sid;
    nr.method = "s2c";
    nr.role = "attacker";
    nr.game = "asymmetric";
    nr.armed_us = 11;
    int64_t r1 = s.create_round(nr);
    s.set_countdown(r1, 12);
    s.start_round(r1, 13);
    trial::RoundOutcome o;
    o.finished_us = 14;
    o.winner = "robot";
    o.cause = "touchdown";
    o.hps = 2.5;
    s.finish_round(r1, o);
    s.annotate(r1, 15, "clean", "draw");
    int64_t r2 = s.create_round(nr);
    s.start_round(r2, 16);  // left running: the next open recovers it
    s.add_event(sid, std::nullopt, 17, "note", R"({"a": 1})");
  }
  std::string db = slurp(path);
  put("store", "console", std::string(1, '\0') + db);
  put("store", "tool", std::string(1, '\1') + db);
  put("store", "empty", std::string(1, '\0'));
}

// ------------------------------------------------------------------ go2
void go2_seeds() {
  using namespace s2c::go2;
  const JointMap& map = JointMap::standard();
  JointCommand jc;
  for (int j = 0; j < kJoints; ++j) {
    jc.q[size_t(j)] = 0.1f * float(j);
    jc.kp[size_t(j)] = 20;
    jc.kd[size_t(j)] = 1;
  }
  LowCmd cmd;
  fill_lowcmd(jc, map, cmd);
  RobotSample rs;
  rs.q = jc.q;
  rs.foot_force = {10, 20, 30, 40};
  LowState st;
  fill_lowstate(rs, map, st);
  std::string frames(1, '\0');
  frames.append(reinterpret_cast<const char*>(&cmd), sizeof cmd);
  frames.append(reinterpret_cast<const char*>(&st), sizeof st);
  put("go2", "frames", frames);

  Program p;
  p.u8(1);
  auto state = [&] {
    p.op(0);
    for (int j = 0; j < kJoints; ++j) p.u8(0).u8(0);
  };
  auto robot_cmd = [&](int8_t mode, float q, float kp, float kd) {
    p.op(2).u8(uint8_t(mode));
    for (float v : {q, 0.f, kp, kd, 0.f})
      for (int j = 0; j < kJoints; ++j) p.f32(v);
  };
  auto ticks = [&](int n) {
    for (; n > 0; n -= 16) p.op(3).u8(uint8_t(std::min(n, 16) - 1));
  };
  state();
  ticks(4);
  robot_cmd(s2c_lcm::robot_cmd_t::MODE_STAND_UP, 0, 0, 0);
  for (int i = 0; i < 60; ++i) {
    state();
    ticks(16);
  }
  robot_cmd(s2c_lcm::robot_cmd_t::MODE_POSITION, 0.3f, 30, 1);
  for (int i = 0; i < 5; ++i) {
    state();
    ticks(8);
  }
  s2c_lcm::robot_cmd_t rc{};
  rc.mode = s2c_lcm::robot_cmd_t::MODE_STOP;
  std::string raw = enc(rc);
  p.op(1).u8(uint8_t(raw.size())).u8(uint8_t(raw.size() >> 8));
  p.b += raw;
  ticks(20);
  put("go2", "driver", p.b);
}

// ---------------------------------------------------------------- dicts
std::string dict_entry(const std::string& bytes) {
  std::string out = "\"";
  for (unsigned char c : bytes) {
    char buf[8];
    if (c >= 0x20 && c < 0x7f && c != '"' && c != '\\') {
      out += char(c);
    } else {
      std::snprintf(buf, sizeof buf, "\\x%02X", c);
      out += buf;
    }
  }
  return out + "\"\n";
}
template <class T>
std::string fingerprint() {
  uint64_t h = uint64_t(T::getHash());
  std::string b;
  for (int i = 7; i >= 0; --i) b.push_back(char((h >> (8 * i)) & 0xff));
  return dict_entry(b);
}

void dicts() {
  const fs::path dir = out_root.parent_path();
  std::string lcm = "# LCM fingerprints (big-endian, the first 8 bytes of every message)\n";
  lcm += fingerprint<s2c_lcm::bus_client_t>() + fingerprint<s2c_lcm::bus_clients_t>() +
         fingerprint<s2c_lcm::console_status_t>() + fingerprint<s2c_lcm::filter_record_t>() +
         fingerprint<s2c_lcm::job_status_t>() + fingerprint<s2c_lcm::link_health_t>() +
         fingerprint<s2c_lcm::operator_cmd_t>() + fingerprint<s2c_lcm::player_state_t>() +
         fingerprint<s2c_lcm::robot_cmd_t>() + fingerprint<s2c_lcm::robot_state_t>() +
         fingerprint<s2c_lcm::round_event_t>() + fingerprint<s2c_lcm::tracker_pose_t>() +
         fingerprint<s2c_lcm::trial_state_t>();
  fuzz::write_bytes((dir / "lcm.dict").string(), lcm);
  app::Config c;
  std::string cfg = "# every key of the schema (app::Config)\n";
  std::vector<std::string> seen;
  for (const auto& k : config::keys(c)) {
    for (size_t b = 0, e; b <= k.size(); b = e + 1) {
      e = k.find('.', b);
      if (e == std::string::npos) e = k.size();
      std::string part = k.substr(b, e - b);
      if (std::find(seen.begin(), seen.end(), part) == seen.end()) {
        seen.push_back(part);
        cfg += dict_entry(part + ":");
      }
    }
  }
  fuzz::write_bytes((dir / "config.dict").string(), cfg);
  std::string man = "# manifest.json fields and values\n";
  for (const char* w : {"\"format\"", "\"s2c-deploy-v1\"", "\"robot\"", "\"opponent\"", "\"variant\"",
                        "\"methods\"", "\"name\"", "\"file\"", "\"filtered\"", "\"planar\"", "\"go2\"",
                        "\"human\"", "\"asymmetric\"", "\"symmetric\"", "\"policies/p.ckpt\"", "true",
                        "false", "null", "\"../\"", "\"\\u0000\""})
    man += dict_entry(w);
  fuzz::write_bytes((dir / "manifest.dict").string(), man);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_make_seeds OUT_DIR (tests/fuzz/corpus)\n");
    return 2;
  }
  out_root = argv[1];
  fs::path tmp = fs::temp_directory_path() / ("s2c_fuzz_seeds_" + std::to_string(::getpid()));
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  lcm_seeds();
  console_seeds();
  checkpoint_seeds(tmp);
  config_seeds();
  manifest_seeds();
  store_seeds(tmp);
  go2_seeds();
  dicts();
  fs::remove_all(tmp);
  std::printf("fuzz seeds written under %s\n", out_root.c_str());
  return 0;
}
