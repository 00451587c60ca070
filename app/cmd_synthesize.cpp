// `s2c synthesize`: stage 1, the robust safety filter by adversarial RL. Under
// `mpirun -np K` the K ranks synthesize one filter data-parallel over
// synthesis.shards shards (docs/CLUSTER.md, "Run level"): rank 0 reads the
// configuration and sends it to the others, and it alone writes --out.
#include <algorithm>
#include <cstdio>

#include "app/commands.h"
#include "app/config.h"
#include "app/ranks.h"
#include "backend/base/blob.h"
#include "backend/base/error.h"
#include "backend/base/progress.h"
#include "backend/dist/dist.h"
#include "training/synthesis/synthesizer.h"

namespace s2c::app {
namespace {

struct SynthOptions {
  ConfigOptions cfg;
  std::string out;
  int64_t steps = -1, seed = -1, stop_after = -1;
  bool resume = false, quiet = false;
};

void load_here(const SynthOptions& o, Config& c) {
  std::vector<std::string> flags;
  if (o.steps > 0) flags.push_back("synthesis.env_steps=" + std::to_string(o.steps));
  if (o.seed >= 0) flags.push_back("synthesis.seed=" + std::to_string(o.seed));
  load_config(o.cfg, c, flags);
}

// Rank 0 loads the configuration; the others get it (the resolved YAML) from
// rank 0. A bad configuration stops every rank; rank 0 alone reports it.
// Returns false on a rank that should stop quietly. `yaml`: rank 0's resolved
// configuration (the run's, on every rank).
bool load_everywhere(const SynthOptions& o, Config& c, std::string& yaml) {
  const char* title = "s2c synthesize: resolved configuration";
  if (!dist::active()) {
    load_here(o, c);
    yaml = config::to_yaml(c, title);
    return true;
  }
  std::string msg;
  if (dist::rank() == 0) {
    try {
      load_here(o, c);
      yaml = config::to_yaml(c, title);
      msg = std::string(1, char(1)) + yaml;
    } catch (const InputError&) {
      msg = std::string(1, char(2));
      dist::broadcast(msg);
      dist::stop_together();
      throw;
    } catch (const std::exception&) {
      msg = std::string(1, char(0));
      dist::broadcast(msg);
      dist::stop_together();
      throw;
    }
  }
  dist::broadcast(msg);
  if (dist::rank() == 0) return true;
  if (msg.empty() || msg[0] != 1) {
    dist::stop_together();
    set_exit_code(!msg.empty() && msg[0] == 2 ? 2 : 1);
    return false;
  }
  yaml = msg.substr(1);
  config::load_text(yaml, "configuration from rank 0", c);
  return true;
}

void run_synthesize(const SynthOptions& o) {
  dist::Session mpi;
  const bool root = dist::rank() == 0;
  Config c;
  std::string yaml;
  if (!load_everywhere(o, c, yaml)) return;
  Progress::set_quiet(o.quiet || !root);
  synthesis::SynthesisSetup s;
  s.rules = c.game;
  s.sim = c.sim;
  s.cfg = c.synthesis;
  s.out_dir = o.out;
  s.resume = o.resume;
  s.stop_after_steps = o.stop_after;
  s.data_parallel = true;
  s.config_yaml = yaml;
  synthesis::SynthesisSummary sum;
  if (!run_on_every_rank(root, [&] { sum = synthesis::synthesize(s); })) return;
  if (!root) return;
  if (!sum.complete) {
    std::printf("stopped after %lld env steps; continue with --resume\n", (long long)sum.env_steps);
    return;
  }
  std::printf("synthesized a filter in %s: %lld env steps, %lld updates, %lld evaluations\n",
              Progress::duration(sum.seconds).c_str(), (long long)sum.env_steps, (long long)sum.updates,
              (long long)sum.evaluations);
  std::printf("  certified share %.3f, false-safe share %.3f, worst-case safe rate of the fallback %.3f\n",
              sum.certified_share, sum.false_safe_share, sum.worst_safe_rate);
  if (sum.ranks > 1)
    std::printf("  data-parallel: %d ranks x %d shards each; %.3f s in exchanges (%.1f %% of the run)\n",
                sum.ranks, sum.shards / sum.ranks, sum.exchange_seconds,
                100.0 * sum.exchange_seconds / std::max(1e-9, sum.seconds));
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
  cmd->add_option("--stop-after", o.stop_after,
                  "stop once this many environment steps are done, with the resume state saved, as an "
                  "interruption would (schedulers that run in slices; continue with --resume)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--resume", o.resume, "continue an interrupted run in --out");
  cmd->add_flag("--quiet", o.quiet, "no progress line");
  cmd->callback([] { run_synthesize(o); });
}

}  // namespace s2c::app
