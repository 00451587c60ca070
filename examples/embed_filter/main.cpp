// Filters one proposed action with the safety filter of an s2c deploy folder
// (DEPLOY/filter/: networks.ckpt and filter.yaml, as `s2c deploy` writes it;
// the console loads the same folder, backend/console/methods.cpp).
//
//   embed_filter DEPLOY_DIR [ROBOT] < input
//
// input: the filter observation (obs_dim numbers, the layout of
// sim/observation.h) and then the task policy's proposed action (act_dim
// numbers in [-1, 1]), separated by white space. Prints the decision and the
// executed action. ROBOT (e.g. go2): refuse a filter made for another robot.
#include <cstdio>
#include <exception>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "backend/base/error.h"
#include "backend/filter/learned.h"

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    std::fprintf(stderr, "usage: embed_filter DEPLOY_DIR [ROBOT] < observation-and-action\n");
    return 2;
  }
  try {
    // What this controller needs of the filter: a robot (optional here), the
    // observation layout it fills (the default: the layout this s2c writes).
    s2c::filter::FilterMeta want;
    if (argc == 3) want.robot = argv[2];
    s2c::filter::FilterParams params;  // kind qcbf, kappa 0.9, ...: the config's `filter:` defaults
    std::unique_ptr<s2c::filter::SafetyFilter> filter =
        s2c::filter::load_filter(std::string(argv[1]) + "/filter", params, want);

    std::vector<float> obs(filter->obs_dim()), proposed(filter->action_dim()),
        executed(filter->action_dim());
    for (float& x : obs)
      if (!(std::cin >> x)) throw s2c::InputError("stdin: expected " + std::to_string(obs.size()) + " observation numbers");
    for (float& u : proposed)
      if (!(std::cin >> u)) throw s2c::InputError("stdin: expected " + std::to_string(proposed.size()) + " action numbers");

    // Per-thread scratch and per-stream state: make once, reuse every control step.
    auto scratch = filter->make_scratch();
    auto state = filter->make_state();
    s2c::filter::Decision d = filter->apply(obs.data(), proposed.data(), executed.data(), scratch.get(), state.get());

    std::printf("filter %s obs_dim %d act_dim %d\n", filter->kind().c_str(), filter->obs_dim(), filter->action_dim());
    std::printf("mode %s q_hat %.9g value %.9g threshold %.9g correction %.9g iterations %d\n",
                s2c::filter::mode_name(d.mode), d.q_hat, d.value, d.threshold, d.correction, d.iterations);
    std::printf("executed");
    for (float u : executed) std::printf(" %.9g", u);
    std::printf("\n");
    return 0;
  } catch (const s2c::InputError& e) {
    std::fprintf(stderr, "embed_filter: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "embed_filter: %s\n", e.what());
    return 1;
  }
}
