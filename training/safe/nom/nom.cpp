#include "training/safe/nom/nom.h"

namespace s2c::safe {
namespace {
class NomMethod final : public SafeMethod {
 public:
  explicit NomMethod(const NomConfig& c) : c_(c) {}
  std::string name() const override { return "nom"; }
  sim::EnvOptions env_options() const override {
    return {.absorbing_violations = false, .end_on_touchdown = true};
  }
  double reward(double r, double cost) const override { return r - c_.penalty * cost; }

 private:
  NomConfig c_;
};
}  // namespace
std::unique_ptr<SafeMethod> make_nom_method(const NomConfig& c) {
  return std::make_unique<NomMethod>(c);
}
}  // namespace s2c::safe
