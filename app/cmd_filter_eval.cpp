// `s2c filter-eval`: safe rates with and without a synthesized filter.
#include <cstdio>

#include "app/commands.h"
#include "app/config.h"
#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "training/synthesis/filter_eval.h"

namespace s2c::app {
namespace {

struct FilterEvalOptions {
  ConfigOptions cfg;
  std::string filter, out;
  int episodes = 100;
  int64_t seed = 1;
  std::vector<std::string> opponents{"adversary", "ram", "herd"};
};

void run_filter_eval(const FilterEvalOptions& o) {
  Config c;
  load_config(o.cfg, c);
  if (o.episodes < 1) throw_input("--episodes", "episodes", std::to_string(o.episodes), "expected >= 1");
  synthesis::FilterEvalSetup s;
  s.rules = c.game;
  s.sim = c.sim;
  s.synthesis = c.synthesis;
  s.filter = c.filter;
  s.filter_dir = o.filter;
  s.episodes = o.episodes;
  s.seed = uint64_t(o.seed);
  s.opponents = o.opponents;
  auto rows = synthesis::evaluate_filter(s);
  std::printf("s2c filter-eval: %s, %d episodes per cell, from the game's spawns\n\n%s", o.filter.c_str(),
              o.episodes, synthesis::filter_eval_table(rows).c_str());
  if (!o.out.empty()) {
    write_file_atomic(o.out, synthesis::filter_eval_csv(rows));
    std::printf("\n  table: %s\n", o.out.c_str());
  }
}

}  // namespace

void add_filter_eval_command(CLI::App& app) {
  static FilterEvalOptions o;
  auto* cmd = app.add_subcommand(
      "filter-eval", "Safe rates of random play with and without a filter, and of its fallback alone");
  add_config_options(cmd, o.cfg, "the game, sim, synthesis and filter settings it was made with");
  cmd->add_option("--filter", o.filter, "filter folder (from s2c synthesize)")->required();
  cmd->add_option("--episodes", o.episodes, "episodes per cell")->capture_default_str();
  cmd->add_option("--seed", o.seed, "random seed")->capture_default_str();
  cmd->add_option("--opponents", o.opponents, "adversary and/or scripted strategies")->capture_default_str();
  cmd->add_option("--out", o.out, "also write the table as CSV");
  cmd->callback([] { run_filter_eval(o); });
}

}  // namespace s2c::app
