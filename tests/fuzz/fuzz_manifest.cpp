// The deploy manifest (backend/console/methods.h): the input is written as
// DEPLOY/manifest.json in a scratch deploy folder that also holds one small
// valid task policy (policies/p.ckpt) and no filter, then read_manifest and
// MethodSet::load run on it for a planar robot in the asymmetric game.
// s2c::InputError is the documented rejection; anything else is a finding.
#include <filesystem>
#include <string>

#include "backend/base/error.h"
#include "backend/console/methods.h"
#include "backend/nn/checkpoint.h"
#include "backend/policy/task_policy.h"
#include "tests/fuzz/fuzz_util.h"

using namespace s2c;

namespace {
// policies/p.ckpt: a seat-0 planar policy that fits the context below.
void write_policy(const std::string& dir) {
  policy::PolicyMeta meta;
  meta.method = "s2c";
  meta.robot = "planar";
  meta.variant = "asymmetric";
  meta.player = 0;
  meta.obs_dim = 4;
  meta.act_dim = 3;
  nn::Mlp actor(nn::MlpSpec::make(4, {8}, 3, nn::Activation::elu));
  policy::TaskPolicy pol(meta, actor, Eigen::VectorXf::Zero(3), nn::RunningNormalizer(4));
  nn::Checkpoint ck;
  pol.save(ck, "seat0");
  std::filesystem::create_directories(dir + "/policies");
  ck.save(dir + "/policies/p.ckpt");
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string dir = fuzz::scratch_dir() + "/deploy";
  static const bool ready = (std::filesystem::create_directories(dir), write_policy(dir), true);
  (void)ready;
  fuzz::write_bytes(dir + "/manifest.json", std::string_view(reinterpret_cast<const char*>(data), size));

  console::MethodContext ctx;
  ctx.robot = "planar";
  ctx.opponent = "human";
  ctx.variant = "asymmetric";
  ctx.policy_obs_dim = 4;
  ctx.filter_obs_dim = 4;
  ctx.action_dim = 3;
  ctx.opponent_action_dim = 2;
  try {
    (void)console::read_manifest(dir);
  } catch (const InputError&) {
  }
  try {
    auto set = console::MethodSet::load(dir, ctx);
    for (const auto& m : set.methods()) (void)set.filter_for(m);
  } catch (const InputError&) {
  }
  return 0;
}
