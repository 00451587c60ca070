// `s2c train`: stage 2 for one (method, seed): IPPO with an opponent pool,
// S2C inside its stage-1 filter or a safe-RL baseline.
#include <cstdio>

#include "app/commands.h"
#include "app/config.h"
#include "backend/base/error.h"
#include "backend/base/progress.h"
#include "training/ppo/trainer.h"

namespace s2c::app {
namespace {

struct TrainOptions {
  ConfigOptions cfg;
  std::string method, out, filter;
  int64_t seed = -1, iterations = -1;
  bool resume = false, quiet = false;
};

void run_train(const TrainOptions& o) {
  Config c;
  std::vector<std::string> flags;
  if (!o.method.empty()) flags.push_back("train.method=" + o.method);
  if (o.seed >= 0) flags.push_back("train.seed=" + std::to_string(o.seed));
  if (o.iterations > 0) flags.push_back("train.ppo.iterations=" + std::to_string(o.iterations));
  if (!o.filter.empty()) flags.push_back("train.filter=" + o.filter);
  load_config(o.cfg, c, flags);
  if (o.out.empty()) throw InputError("--out: an output folder is required");
  Progress::set_quiet(o.quiet);
  ppo::TrainSetup s;
  s.rules = c.game;
  s.sim = c.sim;
  s.train = c.train;
  s.filter = c.filter;
  s.out_dir = o.out;
  s.resume = o.resume;
  s.config_yaml = config::to_yaml(c, "s2c train: resolved configuration");
  auto sum = ppo::train(s);
  std::printf("trained %s seed %lld: %lld iterations, %lld env steps in %s (%.0f steps/s)\n",
              c.train.method.c_str(), (long long)c.train.seed, (long long)sum.iterations,
              (long long)sum.env_steps, Progress::duration(sum.seconds).c_str(), sum.steps_per_second);
  std::printf("  log: %s/log.csv\n  selected policies: %s\n", o.out.c_str(), sum.selected.c_str());
}

}  // namespace

void add_train_command(CLI::App& app) {
  static TrainOptions o;
  auto* cmd = app.add_subcommand(
      "train", "Stage 2: train both players' task policies (IPPO + opponent pool) for one method");
  add_config_options(cmd, o.cfg, "game, sim, filter and train settings");
  cmd->add_option("--method", o.method, "s2c | et | nom | cpo | lag (train.method)")
      ->check(CLI::IsMember({"s2c", "et", "nom", "cpo", "lag"}));
  cmd->add_option("--seed", o.seed, "random seed (train.seed)");
  cmd->add_option("--iterations", o.iterations, "policy iterations (train.ppo.iterations)");
  cmd->add_option("--filter", o.filter, "stage-1 filter folder for method s2c (train.filter)");
  cmd->add_option("--out", o.out, "output folder (log.csv, checkpoints, selected.ckpt)")->required();
  cmd->add_flag("--resume", o.resume, "continue an interrupted run in --out bit for bit");
  cmd->add_flag("--quiet", o.quiet, "no progress line");
  cmd->callback([] { run_train(o); });
}

}  // namespace s2c::app
