#include "training/safe/s2c/s2c.h"

namespace s2c::safe {
namespace {
class S2cMethod final : public SafeMethod {
 public:
  std::string name() const override { return "s2c"; }
  sim::EnvOptions env_options() const override {
    return {.absorbing_violations = true, .end_on_touchdown = true};
  }
  bool filtered() const override { return true; }
};
}  // namespace
std::unique_ptr<SafeMethod> make_s2c_method() { return std::make_unique<S2cMethod>(); }
}  // namespace s2c::safe
