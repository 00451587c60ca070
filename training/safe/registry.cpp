#include "training/safe/registry.h"

#include <algorithm>

#include "backend/base/error.h"
#include "training/safe/cpo/cpo.h"
#include "training/safe/et/et.h"
#include "training/safe/lag/lag.h"
#include "training/safe/method.h"
#include "training/safe/nom/nom.h"
#include "training/safe/s2c/s2c.h"

namespace s2c::safe {
namespace {

struct Registry {
  std::vector<MethodEntry> entries;
  std::vector<std::string> names;
  std::vector<bool> behind_filter;
  void add(MethodEntry e) {
    behind_filter.push_back(e.make(MethodsConfig{})->filtered());
    names.push_back(e.name);
    entries.push_back(std::move(e));
  }
};

Registry& registry() {
  static Registry r = [] {
    Registry t;
    // One line per method, in the paper's order.
    t.add({"s2c", "S2C", true, [](const MethodsConfig&) { return make_s2c_method(); }});
    t.add({"et", "ET", true, [](const MethodsConfig&) { return make_et_method(); }});
    t.add({"nom", "Nom", true, [](const MethodsConfig& c) { return make_nom_method(c.nom); }});
    t.add({"cpo", "CPO", true, [](const MethodsConfig& c) { return make_cpo_method(c.cpo); }});
    t.add({"lag", "Lag", true, [](const MethodsConfig& c) { return make_lag_method(c.lag); }});
    return t;
  }();
  return r;
}

const MethodEntry* find(const std::string& name) {
  for (const auto& e : registry().entries)
    if (e.name == name) return &e;
  return nullptr;
}

}  // namespace

void register_method(MethodEntry e) {
  const bool plain = !e.name.empty() && std::all_of(e.name.begin(), e.name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
  });
  if (!plain) throw_input("method registry", "name", e.name, "a plain name of a-z, 0-9 and _");
  if (find(e.name)) throw_input("method registry", "name", e.name, "a name not registered yet");
  if (!e.make) throw_input("method registry", "make", e.name, "a factory");
  if (e.display.empty()) e.display = e.name;
  registry().add(std::move(e));
}

const std::vector<std::string>& method_names() { return registry().names; }

std::string method_choices() {
  std::string s;
  for (const auto& n : method_names()) s += (s.empty() ? "" : " | ") + n;
  return s;
}

bool trains_behind_filter(const std::string& name) {
  const auto& r = registry();
  for (size_t i = 0; i < r.names.size(); ++i)
    if (r.names[i] == name) return r.behind_filter[i];
  return false;
}

std::vector<std::string> baseline_names() {
  std::vector<std::string> v;
  for (const auto& n : method_names())
    if (!trains_behind_filter(n)) v.push_back(n);
  return v;
}

std::vector<std::string> default_methods() {
  std::vector<std::string> v;
  for (const auto& e : registry().entries)
    if (e.paper) v.push_back(e.name);
  return v;
}

std::vector<std::string> default_filtered() {
  std::vector<std::string> v;
  for (const auto& n : default_methods())
    if (!trains_behind_filter(n)) v.push_back(n);
  return v;
}

int method_rank(const std::string& name) {
  const auto& n = method_names();
  auto it = std::find(n.begin(), n.end(), name);
  return it == n.end() ? -1 : int(it - n.begin());
}

std::unique_ptr<SafeMethod> make_method(const std::string& name, const MethodsConfig& cfg) {
  if (const auto* e = find(name)) return e->make(cfg);
  throw InputError("method '" + name + "' is unknown (expected " + method_choices() + ")");
}

std::string display_name(const std::string& method) {
  std::string base = method, suffix;
  if (base.size() > 2 && base.substr(base.size() - 2) == "+f") {
    base = base.substr(0, base.size() - 2);
    suffix = "\u2020";
  }
  if (const auto* e = find(base)) return e->display + suffix;
  return base + suffix;
}

}  // namespace s2c::safe
