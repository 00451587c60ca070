// The subcommands of `s2c`. Each lives in its own app/cmd_NAME.cpp and adds
// itself to the CLI; adding a command is one file and one line in
// add_all_commands (app/commands.cpp).
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace s2c::app {

void add_all_commands(CLI::App& app);

// A command may set a non-zero exit code without throwing (e.g. a check that failed).
void set_exit_code(int code);
int exit_code();

// Options every config-driven command shares: --config FILE and --set key=value.
struct ConfigOptions {
  std::string file;
  std::vector<std::string> sets;
};
void add_config_options(CLI::App* cmd, ConfigOptions& o, const std::string& what);

// Loads `cfg` from o.file (when given), then applies the --set overrides and
// then `extra` (flag-derived overrides, applied last so flags win).
template <class Cfg>
void load_config(const ConfigOptions& o, Cfg& cfg, const std::vector<std::string>& extra = {});

}  // namespace s2c::app

#include "backend/base/config.h"

namespace s2c::app {
template <class Cfg>
void load_config(const ConfigOptions& o, Cfg& cfg, const std::vector<std::string>& extra) {
  if (!o.file.empty()) config::load_file(o.file, cfg);
  config::apply_overrides(o.sets, cfg);
  config::apply_overrides(extra, cfg);
}
}  // namespace s2c::app
