// `s2c config`: show the resolved configuration (defaults, file, overrides) or its keys.
#include <iostream>

#include "app/commands.h"
#include "app/config.h"

namespace s2c::app {

void add_config_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("config", "Show the resolved configuration or list its keys");
  cmd->require_subcommand(1);
  static ConfigOptions opts;
  auto* show = cmd->add_subcommand(
      "show", "Print the configuration as commented YAML (defaults, then --config, then --set)");
  add_config_options(show, opts, "settings");
  show->callback([] {
    Config c;
    load_config(opts, c);
    std::cout << config::to_yaml(c, "s2c configuration" +
                                        (opts.file.empty() ? std::string(" (defaults)")
                                                           : " from " + opts.file));
  });
  auto* keys = cmd->add_subcommand("keys", "List every configuration key (dotted paths)");
  keys->callback([] {
    Config c;
    for (auto& k : config::keys(c)) std::cout << k << "\n";
  });
}

}  // namespace s2c::app
