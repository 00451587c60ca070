// `s2c config`: show the resolved configuration (defaults, file, overrides) or its keys.
#include <algorithm>
#include <iostream>
#include <sstream>

#include "backend/base/error.h"

#include "app/commands.h"
#include "app/config.h"

namespace s2c::app {

void add_config_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("config", "Show the resolved configuration or list its keys");
  cmd->require_subcommand(1);
  static ConfigOptions opts;
  static std::vector<std::string> sections;
  auto* show = cmd->add_subcommand(
      "show", "Print the configuration as commented YAML (defaults, then --config, then --set)");
  add_config_options(show, opts, "settings");
  show->add_option("--sections", sections, "print only these top-level sections (e.g. game sim train)");
  show->callback([] {
    Config c;
    load_config(opts, c);
    std::string text = config::to_yaml(c, "s2c configuration" +
                                              (opts.file.empty() ? std::string(" (defaults)")
                                                                 : " from " + opts.file));
    if (sections.empty()) {
      std::cout << text;
      return;
    }
    // Keep the blocks of the chosen top-level keys (with the comment line above each).
    std::istringstream in(text);
    std::string line, pending, out;
    bool keep = false;
    while (std::getline(in, line)) {
      if (!line.empty() && line[0] == '#') {
        pending += line + "\n";
        continue;
      }
      if (!line.empty() && line[0] != ' ') {
        std::string key = line.substr(0, line.find(':'));
        keep = std::find(sections.begin(), sections.end(), key) != sections.end();
        if (keep) out += pending;
      }
      pending.clear();
      if (keep) out += line + "\n";
    }
    for (const auto& sname : sections)
      if (out.find("\n" + sname + ":") == std::string::npos && out.rfind(sname + ":", 0) != 0)
        throw InputError("--sections: '" + sname + "' is not a configuration section");
    std::cout << out;
  });
  auto* keys = cmd->add_subcommand("keys", "List every configuration key (dotted paths)");
  keys->callback([] {
    Config c;
    for (auto& k : config::keys(c)) std::cout << k << "\n";
  });
}

}  // namespace s2c::app
