// `s2c synthesize`: stage 1, the robust safety filter by adversarial RL.
#include <cstdio>

#include "app/commands.h"
#include "app/config.h"
#include "backend/base/error.h"
#include "backend/base/progress.h"
#include "training/synthesis/synthesizer.h"

namespace s2c::app {
namespace {

struct SynthOptions {
  ConfigOptions cfg;
  std::string out;
  int64_t steps = -1, seed = -1;
  bool resume = false, quiet = false;
};

void run_synthesize(const SynthOptions& o) {
  Config c;
  std::vector<std::string> flags;
  if (o.steps > 0) flags.push_back("synthesis.env_steps=" + std::to_string(o.steps));
  if (o.seed >= 0) flags.push_back("synthesis.seed=" + std::to_string(o.seed));
  load_config(o.cfg, c, flags);
  Progress::set_quiet(o.quiet);
  synthesis::SynthesisSetup s;
  s.rules = c.game;
  s.sim = c.sim;
  s.cfg = c.synthesis;
  s.out_dir = o.out;
  s.resume = o.resume;
  s.config_yaml = config::to_yaml(c, "s2c synthesize: resolved configuration");
  auto sum = synthesis::synthesize(s);
  std::printf("synthesized a filter in %s: %lld env steps, %lld updates, %lld evaluations\n",
              Progress::duration(sum.seconds).c_str(), (long long)sum.env_steps, (long long)sum.updates,
              (long long)sum.evaluations);
  std::printf("  certified share %.3f, false-safe share %.3f, worst-case safe rate of the fallback %.3f\n",
              sum.certified_share, sum.false_safe_share, sum.worst_safe_rate);
  std::printf("  filter: %s\n  log: %s/synth.csv\n", sum.filter_dir.c_str(), o.out.c_str());
}

}  // namespace

void add_synthesize_command(CLI::App& app) {
  static SynthOptions o;
  auto* cmd = app.add_subcommand(
      "synthesize", "Stage 1: synthesize the robust safety filter (critic, fallback, adversary)");
  add_config_options(cmd, o.cfg, "game, sim and synthesis settings");
  cmd->add_option("--out", o.out, "output folder (filter/, synth.csv, state.ckpt)")->required();
  cmd->add_option("--steps", o.steps, "environment steps (synthesis.env_steps)");
  cmd->add_option("--seed", o.seed, "random seed (synthesis.seed)");
  cmd->add_flag("--resume", o.resume, "continue an interrupted run in --out");
  cmd->add_flag("--quiet", o.quiet, "no progress line");
  cmd->callback([] { run_synthesize(o); });
}

}  // namespace s2c::app
