// Writes a deploy folder's filter for tests/packaging/test-install.sh:
// DIR/filter/ with random stage-1 networks (SafetyNetworks::save), plus
// DIR/input.txt (an observation and a proposed action the Q-CBF filter
// projects) and DIR/expected.txt (what examples/embed_filter must print for
// it, computed here by the in-tree s2c_filter).
//
//   make_test_filter DIR
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "backend/base/error.h"
#include "backend/base/rng.h"
#include "backend/filter/learned.h"

using namespace s2c;

namespace {

constexpr int kObs = 8, kAct = 2, kOpp = 2;

std::shared_ptr<filter::SafetyNetworks> random_networks(uint64_t seed) {
  Rng rng(seed);
  auto n = std::make_shared<filter::SafetyNetworks>();
  n->meta.robot = "planar";
  n->meta.opponent = "planar";
  n->meta.variant = "symmetric";
  n->meta.obs_dim = kObs;
  n->meta.act_dim = kAct;
  n->meta.opp_dim = kOpp;
  auto mlp = [&](int in, int out) {
    nn::Mlp m(nn::MlpSpec::make(in, {16, 16}, out, nn::Activation::tanh));
    m.init_orthogonal(rng);
    return m;
  };
  n->critic1 = mlp(kObs + kAct + kOpp, 1);
  n->critic2 = mlp(kObs + kAct + kOpp, 1);
  n->fallback = mlp(kObs, 2 * kAct);
  n->adversary = mlp(kObs + kAct, 2 * kOpp);
  n->norm = nn::RunningNormalizer(kObs);
  Eigen::VectorXd mean(kObs), var(kObs);
  for (int i = 0; i < kObs; ++i) {
    mean[i] = rng.uniform(-0.5, 0.5);
    var[i] = rng.uniform(0.5, 2.0);
  }
  n->norm.set_state(1000, mean, var);
  n->norm.set_frozen(true);
  return n;
}

// The same text examples/embed_filter/main.cpp prints.
std::string report(const filter::SafetyFilter& f, const filter::Decision& d, const float* executed) {
  char buf[512];
  std::string s;
  std::snprintf(buf, sizeof buf, "filter %s obs_dim %d act_dim %d\n", f.kind().c_str(), f.obs_dim(),
                f.action_dim());
  s += buf;
  std::snprintf(buf, sizeof buf, "mode %s q_hat %.9g value %.9g threshold %.9g correction %.9g iterations %d\n",
                filter::mode_name(d.mode), d.q_hat, d.value, d.threshold, d.correction, d.iterations);
  s += buf;
  s += "executed";
  for (int i = 0; i < f.action_dim(); ++i) {
    std::snprintf(buf, sizeof buf, " %.9g", executed[i]);
    s += buf;
  }
  return s + "\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_test_filter DIR\n");
    return 2;
  }
  try {
    const std::filesystem::path dir = argv[1];
    random_networks(7)->save((dir / "filter").string());

    // Load it back the way the example does, with the example's parameters.
    filter::FilterParams params;
    auto f = filter::load_filter((dir / "filter").string(), params, filter::FilterMeta{});
    auto scratch = f->make_scratch();
    auto state = f->make_state();
    Rng rng(11);
    float obs[kObs], u[kAct], out[kAct];
    filter::Decision d;
    bool projected = false;
    for (int trial = 0; trial < 10000 && !projected; ++trial) {
      for (float& x : obs) x = float(rng.uniform(-2, 2));
      for (float& x : u) x = float(rng.uniform(-1, 1));
      d = f->apply(obs, u, out, scratch.get(), state.get());
      projected = d.mode == filter::Mode::Projected;
    }
    if (!projected) {
      std::fprintf(stderr, "make_test_filter: no input in 10000 tries is projected\n");
      return 1;
    }
    std::ostringstream in;
    in.precision(9);
    for (float x : obs) in << x << " ";
    in << "\n";
    for (float x : u) in << x << " ";
    in << "\n";
    // What the example reads back: the numbers as printed (%.9g round-trips a float).
    std::istringstream back(in.str());
    for (float& x : obs) back >> x;
    for (float& x : u) back >> x;
    d = f->apply(obs, u, out, scratch.get(), state.get());
    std::ofstream(dir / "input.txt") << in.str();
    std::ofstream(dir / "expected.txt") << report(*f, d, out);
    std::printf("make_test_filter: %s (mode %s)\n", dir.c_str(), filter::mode_name(d.mode));
    return 0;
  } catch (const InputError& e) {
    std::fprintf(stderr, "make_test_filter: %s\n", e.what());
    return 2;
  }
}
