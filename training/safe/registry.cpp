#include <functional>

#include "backend/base/error.h"
#include "training/safe/cpo/cpo.h"
#include "training/safe/et/et.h"
#include "training/safe/lag/lag.h"
#include "training/safe/method.h"
#include "training/safe/nom/nom.h"
#include "training/safe/s2c/s2c.h"

namespace s2c::safe {
namespace {
struct Entry {
  const char* name;
  const char* display;
  std::function<std::unique_ptr<SafeMethod>(const MethodsConfig&)> make;
};
// One line per method.
const std::vector<Entry>& table() {
  static const std::vector<Entry> t = {
      {"s2c", "S2C", [](const MethodsConfig&) { return make_s2c_method(); }},
      {"et", "ET", [](const MethodsConfig&) { return make_et_method(); }},
      {"nom", "Nom", [](const MethodsConfig& c) { return make_nom_method(c.nom); }},
      {"cpo", "CPO", [](const MethodsConfig& c) { return make_cpo_method(c.cpo); }},
      {"lag", "Lag", [](const MethodsConfig& c) { return make_lag_method(c.lag); }},
  };
  return t;
}
}  // namespace

const std::vector<std::string>& method_names() {
  static const std::vector<std::string> n = [] {
    std::vector<std::string> v;
    for (auto& e : table()) v.push_back(e.name);
    return v;
  }();
  return n;
}

std::unique_ptr<SafeMethod> make_method(const std::string& name, const MethodsConfig& cfg) {
  for (auto& e : table())
    if (name == e.name) return e.make(cfg);
  throw InputError("method '" + name + "' is unknown (expected s2c | et | nom | cpo | lag)");
}

std::string display_name(const std::string& method) {
  std::string base = method, suffix;
  if (base.size() > 2 && base.substr(base.size() - 2) == "+f") {
    base = base.substr(0, base.size() - 2);
    suffix = "\u2020";
  }
  for (auto& e : table())
    if (base == e.name) return std::string(e.display) + suffix;
  return method;
}

}  // namespace s2c::safe
