// The checkpoint loader (backend/nn/checkpoint.h) and the loaders built on
// it: the input is a checkpoint file. It is parsed from memory, then loaded
// from disk as a stage-1 filter folder (filter::SafetyNetworks::load) and as
// task policies (policy::TaskPolicy::load, prefixes seat0/seat1) and every
// network whose "PREFIX/sizes" entry it holds (nn::make_mlp). Whatever
// loads is evaluated once on a zero observation.
// s2c::InputError is the documented rejection; anything else is a finding.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "backend/base/error.h"
#include "backend/filter/networks.h"
#include "backend/nn/checkpoint.h"
#include "backend/policy/task_policy.h"
#include "tests/fuzz/fuzz_util.h"

using namespace s2c;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  static const std::string dir = fuzz::scratch_dir() + "/filter";
  std::filesystem::create_directories(dir);
  fuzz::write_bytes(dir + "/networks.ckpt", bytes);

  try {
    auto nets = filter::SafetyNetworks::load(dir);
    filter::RobustValue rv(*nets);
    std::vector<float> x(size_t(nets->meta.obs_dim), 0.f), u(size_t(nets->meta.act_dim), 0.f);
    rv.set_obs(x.data());
    (void)rv.value(u.data());
  } catch (const InputError&) {
  }

  nn::Checkpoint ck;
  try {
    ck = nn::Checkpoint::parse(bytes, "fuzz.ckpt");
  } catch (const InputError&) {
    return 0;
  }
  for (const char* seat : {"seat0", "seat1"}) {
    try {
      auto p = policy::TaskPolicy::load(ck, seat);
      std::vector<float> obs(size_t(p.meta().obs_dim), 0.f), act(size_t(p.meta().act_dim), 0.f);
      policy::TaskPolicy::Scratch s;
      p.act1(obs.data(), act.data(), s);
    } catch (const InputError&) {
    }
  }
  for (const auto& name : ck.names()) {
    static constexpr std::string_view kSizes = "/sizes";
    if (name.size() <= kSizes.size() || name.compare(name.size() - kSizes.size(), kSizes.size(), kSizes) != 0)
      continue;
    const std::string prefix = name.substr(0, name.size() - kSizes.size());
    try {
      nn::Mlp net = nn::make_mlp(ck, prefix);
      nn::Mlp::SingleWorkspace ws;
      Eigen::VectorXf x = Eigen::VectorXf::Zero(net.inputs());
      (void)net.forward1(x, ws);
      (void)nn::make_normalizer(ck, prefix, net.inputs());
    } catch (const InputError&) {
    }
  }
  return 0;
}
