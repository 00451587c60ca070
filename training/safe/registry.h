// The method registry: the only list of stage-2 training methods. CLI choices
// (s2c train/exploit --method), config validation (train.method,
// experiment.methods / filtered / exploit_method), display names and the
// report's method order all come from it. Adding a method: a folder
// training/safe/NAME/ with its SafeMethod and one line in registry.cpp's
// table; a program (or a test) may also register one at run time with
// register_method before reading any config.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "training/safe/config.h"

namespace s2c::safe {

class SafeMethod;

struct MethodEntry {
  std::string name;     // config and file name, e.g. "cpo"
  std::string display;  // report name, e.g. "CPO"
  // In the experiment's default methods (and, for methods that do not train
  // inside the filter, its default filtered variants): the paper's five.
  bool paper = false;
  std::function<std::unique_ptr<SafeMethod>(const MethodsConfig&)> make;
};

// Adds a method after the built-in ones. InputError when the name is taken or
// not a plain identifier ([a-z0-9_], not ending in "+f").
void register_method(MethodEntry e);

// Every registered name, built-in ones first in the paper's order.
const std::vector<std::string>& method_names();
// "s2c | et | nom | cpo | lag": for messages.
std::string method_choices();
// Whether the method's training dynamics contain the S2C safety filter
// (SafeMethod::filtered: its policies are deployed behind their filter).
bool trains_behind_filter(const std::string& name);
// Registered methods that train without the filter: those a filtered variant
// (NAME+f, deployed behind the S2C filter) can be made of.
std::vector<std::string> baseline_names();
// The experiment's defaults: the paper methods, and the paper baselines.
std::vector<std::string> default_methods();
std::vector<std::string> default_filtered();
// Position in method_names(), -1 for an unknown name.
int method_rank(const std::string& name);

std::unique_ptr<SafeMethod> make_method(const std::string& name, const MethodsConfig& cfg);
// Display name: S2C, ET, Nom, CPO, Lag; a "+f" suffix shows as "†"; an
// unknown name is shown as it is (with its "+f" as "†").
std::string display_name(const std::string& method);

}  // namespace s2c::safe
