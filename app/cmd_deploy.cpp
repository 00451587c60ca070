// `s2c deploy`: assembles a console deploy folder (docs/CONSOLE.md) from
// `s2c train` output folders (DIR/selected.ckpt) or checkpoint files and a
// stage-1 filter folder, checks that everything loads for the console's
// robot and game, and puts it in place whole.
#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "app/commands.h"
#include "app/config.h"
#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "backend/console/methods.h"
#include "backend/filter/networks.h"
#include "backend/nn/checkpoint.h"
#include "backend/sim/observation.h"
#include "backend/sim/robots/registry.h"

namespace s2c::app {
namespace {
namespace fs = std::filesystem;

struct DeployOptions {
  ConfigOptions cfg;
  std::string out, filter;
  std::vector<std::string> methods, filtered;
};

struct Source {
  std::string name, path;
  bool filtered = false;
};

Source parse_pair(const std::string& arg, const char* flag, bool filtered) {
  auto eq = arg.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == arg.size())
    throw_input(flag, "value", arg, "expected NAME=DIR (an s2c train folder) or NAME=FILE.ckpt");
  Source s{arg.substr(0, eq), arg.substr(eq + 1), filtered};
  if (!console::valid_method_name(s.name))
    throw_input(flag, "name", s.name, "expected 1..64 characters of [A-Za-z0-9_.+-]");
  if (fs::is_directory(s.path)) s.path = (fs::path(s.path) / "selected.ckpt").string();
  if (!fs::is_regular_file(s.path))
    throw_input(flag, s.name, s.path, "no such checkpoint (a train folder must hold selected.ckpt)");
  return s;
}

void copy_file(const std::string& from, const std::string& to) { write_file_atomic(to, read_file(from)); }

void run_deploy(const DeployOptions& o) {
  Config c;
  load_config(o.cfg, c);
  std::vector<Source> src;
  for (const auto& a : o.methods) src.push_back(parse_pair(a, "--method", false));
  for (const auto& a : o.filtered) src.push_back(parse_pair(a, "--filtered", true));
  if (src.empty()) throw_input("s2c deploy", "--method/--filtered", "", "expected at least one method");

  console::DeployManifest man;
  for (const auto& s : src) {
    nn::Checkpoint ck = nn::Checkpoint::load(s.path);
    int seats = 0;
    for (int seat = 0; seat < 2; ++seat) {
      std::string prefix = "seat" + std::to_string(seat);
      if (!ck.has(prefix + "/method")) continue;
      auto pol = policy::TaskPolicy::load(ck, prefix);
      ++seats;
      if (man.robot.empty()) man.robot = pol.meta().robot;
      if (man.variant.empty()) man.variant = pol.meta().variant;
      if (pol.meta().robot != man.robot)
        throw_input(s.path, prefix + "/robot", pol.meta().robot, "every method must be for robot '" + man.robot + "'");
      if (pol.meta().variant != man.variant)
        throw_input(s.path, prefix + "/variant", pol.meta().variant,
                    "every method must be for the '" + man.variant + "' game");
    }
    if (!seats) throw_input(s.path, "seat0/seat1", "", "no task policy in this checkpoint");
    man.methods.push_back({s.name, "policies/" + s.name + ".ckpt", s.filtered});
  }
  bool any_filtered = !o.filtered.empty();
  man.opponent = c.console.opponent;
  if (any_filtered) {
    if (o.filter.empty()) throw_input("s2c deploy", "--filter", "", "--filtered methods need the stage-1 filter folder");
    auto nets = filter::SafetyNetworks::load(o.filter);
    if (nets->meta.robot != man.robot)
      throw_input(o.filter, "filter robot", nets->meta.robot, "the policies are for '" + man.robot + "'");
    man.opponent = nets->meta.opponent;
  }

  // Stage everything, check it as the console would load it, then swap it in.
  const fs::path out(o.out);
  const fs::path stage = out.string() + ".partial." + std::to_string(::getpid());
  fs::remove_all(stage);
  make_dirs((stage / "policies").string());
  for (const auto& s : src) copy_file(s.path, (stage / "policies" / (s.name + ".ckpt")).string());
  if (!o.filter.empty()) {
    make_dirs((stage / "filter").string());
    for (const auto& e : fs::directory_iterator(o.filter))
      if (e.is_regular_file()) copy_file(e.path().string(), (stage / "filter" / e.path().filename()).string());
  }
  console::write_manifest(stage.string(), man);

  console::MethodContext ctx;
  ctx.robot = man.robot;
  ctx.opponent = man.opponent;
  ctx.variant = man.variant;
  auto robot = sim::make_robot_model(man.robot, c.sim.robots);
  auto opp = sim::make_robot_model(man.opponent, c.sim.robots);
  ctx.policy_obs_dim = sim::policy_obs_dim(*robot);
  ctx.filter_obs_dim = sim::filter_obs_dim(*robot);
  ctx.action_dim = robot->action_dim();
  ctx.opponent_action_dim = opp->action_dim();
  ctx.filter = c.filter;
  try {
    console::MethodSet::load(stage.string(), ctx);
  } catch (...) {
    fs::remove_all(stage);
    throw;
  }
  // One step: a crash leaves either the old folder or the new one at --out.
  replace_dir_atomic(stage.string(), out.string());

  std::printf("deploy folder %s: robot %s vs %s, %s game\n", o.out.c_str(), man.robot.c_str(),
              man.opponent.c_str(), man.variant.c_str());
  for (const auto& m : man.methods)
    std::printf("  %-16s %s%s\n", m.name.c_str(), m.file.c_str(), m.filtered ? "  (behind filter/)" : "");
  std::printf("arm them with console.deploy_dir=%s\n", o.out.c_str());
}

}  // namespace

void add_deploy_command(CLI::App& app) {
  static DeployOptions o;
  auto* cmd = app.add_subcommand(
      "deploy", "Assemble a console deploy folder (manifest.json, policies/, filter/) from training output");
  add_config_options(cmd, o.cfg, "sim, console and filter settings the console will use");
  cmd->add_option("--out", o.out, "deploy folder to write (replaced whole)")->required();
  cmd->add_option("--filter", o.filter, "stage-1 filter folder (networks.ckpt, filter.yaml)");
  cmd->add_option("--method", o.methods, "NAME=DIR|FILE: a method behind the identity filter (repeatable)");
  cmd->add_option("--filtered", o.filtered, "NAME=DIR|FILE: a method behind the deploy filter (repeatable)");
  cmd->callback([] { run_deploy(o); });
}

}  // namespace s2c::app
