#include "backend/console/synthetic.h"

#include <filesystem>

#include "backend/base/fileio.h"
#include "backend/base/rng.h"
#include "backend/filter/networks.h"
#include "backend/nn/checkpoint.h"

namespace s2c::console {

void write_synthetic_deploy(const std::string& dir, const MethodContext& ctx, uint64_t seed) {
  namespace fs = std::filesystem;
  Rng rng(seed);
  const int P = ctx.policy_obs_dim, O = ctx.filter_obs_dim, A = ctx.action_dim, D = ctx.opponent_action_dim;
  make_dirs((fs::path(dir) / "policies").string());

  nn::Checkpoint ck;
  for (int seat = 0; seat < 2; ++seat) {
    nn::Mlp actor(nn::MlpSpec::make(P, {512, 256, 128}, A, nn::Activation::elu));
    actor.init_orthogonal(rng, 1.4142135623730951, 0.5);
    policy::PolicyMeta m;
    m.method = "synthetic";
    m.robot = ctx.robot;
    m.variant = ctx.variant;
    m.player = seat;
    m.obs_dim = P;
    m.act_dim = A;
    policy::TaskPolicy pol(m, actor, Eigen::VectorXf::Constant(A, -1.0f), nn::RunningNormalizer(P));
    pol.save(ck, "seat" + std::to_string(seat));
  }
  ck.save((fs::path(dir) / "policies" / "synthetic.ckpt").string());

  filter::SafetyNetworks n;
  n.meta.robot = ctx.robot;
  n.meta.opponent = ctx.opponent;
  n.meta.variant = ctx.variant;
  n.meta.player = 0;
  n.meta.obs_dim = O;
  n.meta.act_dim = A;
  n.meta.opp_dim = D;
  // The paper's sizes: critic 3 x 256, fallback (and adversary) 3 x 512.
  const std::vector<int> hc = {256, 256, 256}, ha = {512, 512, 512};
  n.critic1 = nn::Mlp(nn::MlpSpec::make(O + A + D, hc, 1, nn::Activation::elu));
  n.critic2 = nn::Mlp(nn::MlpSpec::make(O + A + D, hc, 1, nn::Activation::elu));
  n.fallback = nn::Mlp(nn::MlpSpec::make(O, ha, 2 * A, nn::Activation::elu));
  n.adversary = nn::Mlp(nn::MlpSpec::make(O + A, ha, 2 * D, nn::Activation::elu));
  for (auto* m : {&n.critic1, &n.critic2, &n.fallback, &n.adversary}) m->init_orthogonal(rng, 1.0, 1.0);
  n.norm = nn::RunningNormalizer(O);
  n.save((fs::path(dir) / "filter").string(), "# synthetic: random weights, for benchmarks and tests only\n");

  DeployManifest man;
  man.robot = ctx.robot;
  man.opponent = ctx.opponent;
  man.variant = ctx.variant;
  man.methods = {{"synthetic", "policies/synthetic.ckpt", true},
                 {"synthetic-raw", "policies/synthetic.ckpt", false}};
  write_manifest(dir, man);
}

}  // namespace s2c::console
