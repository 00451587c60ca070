#include "training/safe/et/et.h"

namespace s2c::safe {
namespace {
class EtMethod final : public SafeMethod {
 public:
  std::string name() const override { return "et"; }
  sim::EnvOptions env_options() const override {
    return {.absorbing_violations = true, .end_on_touchdown = true};
  }
};
}  // namespace
std::unique_ptr<SafeMethod> make_et_method() { return std::make_unique<EtMethod>(); }
}  // namespace s2c::safe
