// `s2c train`: stage 2 for one (method, seed): IPPO with an opponent pool,
// S2C inside its stage-1 filter or a safe-RL baseline. Under `mpirun -np K`
// the K ranks train one run data-parallel over train.ppo.shards shards
// (docs/CLUSTER.md, "Run level"): rank 0 reads the configuration (and the
// filter folder) and sends them to the others, and it alone writes --out.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "app/commands.h"
#include "app/config.h"
#include "app/ranks.h"
#include "backend/base/blob.h"
#include "backend/base/error.h"
#include "backend/base/progress.h"
#include "backend/dist/dist.h"
#include "backend/dist/pack.h"
#include "training/ppo/trainer.h"
#include "training/safe/registry.h"

namespace s2c::app {
namespace {

namespace fs = std::filesystem;

struct TrainOptions {
  ConfigOptions cfg;
  std::string method, out, filter, scratch;
  int64_t seed = -1, iterations = -1, stop_after = -1;
  bool resume = false, quiet = false;
};

// A folder of this rank's own (the filter rank 0 sent), removed at the end.
struct ScratchDir {
  std::string path;
  ~ScratchDir() {
    std::error_code ec;
    if (!path.empty()) fs::remove_all(path, ec);
  }
};

void load_here(const TrainOptions& o, Config& c) {
  std::vector<std::string> flags;
  if (!o.method.empty()) flags.push_back("train.method=" + o.method);
  if (o.seed >= 0) flags.push_back("train.seed=" + std::to_string(o.seed));
  if (o.iterations > 0) flags.push_back("train.ppo.iterations=" + std::to_string(o.iterations));
  if (!o.filter.empty()) flags.push_back("train.filter=" + o.filter);
  load_config(o.cfg, c, flags);
  if (o.out.empty()) throw InputError("--out: an output folder is required");
}

// Rank 0 loads the configuration; the others get it (the resolved YAML) and
// the filter folder of method s2c from rank 0. A bad configuration stops every
// rank; rank 0 alone reports it. Returns false on a rank that should stop quietly.
// `yaml`: rank 0's resolved configuration (the run's, on every rank).
bool load_everywhere(const TrainOptions& o, Config& c, ScratchDir& scratch, std::string& yaml) {
  const char* title = "s2c train: resolved configuration";
  if (!dist::active()) {
    load_here(o, c);
    yaml = config::to_yaml(c, title);
    return true;
  }
  std::string msg;
  if (dist::rank() == 0) {
    try {
      load_here(o, c);
      BlobWriter w;
      w.put<uint8_t>(1);
      yaml = config::to_yaml(c, title);
      w.put_array(yaml.data(), yaml.size());
      const std::string pack = c.train.filter.empty() ? std::string() : dist::pack_dir(c.train.filter);
      w.put_array(pack.data(), pack.size());
      msg = w.take();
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
  BlobReader r(msg);
  r.get<uint8_t>();
  std::vector<char> text, pack;
  r.get_vector(text);
  r.get_vector(pack);
  yaml.assign(text.begin(), text.end());
  config::load_text(yaml, "configuration from rank 0", c);
  if (!c.train.filter.empty()) {
    std::string base = o.scratch.empty() ? fs::temp_directory_path().string() : o.scratch;
    std::string tmpl = base + "/s2c-train-rank" + std::to_string(dist::rank()) + "-XXXXXX";
    if (!mkdtemp(tmpl.data())) throw std::runtime_error("train: cannot make a scratch folder under " + base);
    scratch.path = tmpl;
    dist::unpack_dir(std::string_view(pack.data(), pack.size()), scratch.path + "/filter");
    c.train.filter = scratch.path + "/filter";
  }
  return true;
}

void run_train(const TrainOptions& o) {
  dist::Session mpi;
  const bool root = dist::rank() == 0;
  Config c;
  ScratchDir scratch;
  std::string yaml;
  if (!load_everywhere(o, c, scratch, yaml)) return;
  Progress::set_quiet(o.quiet || !root);
  ppo::TrainSetup s;
  s.rules = c.game;
  s.sim = c.sim;
  s.train = c.train;
  s.filter = c.filter;
  s.out_dir = o.out;
  s.resume = o.resume;
  s.stop_after = o.stop_after;
  s.data_parallel = true;
  // Rank 0's resolved configuration (the others' filter path is their copy's).
  s.config_yaml = yaml;
  ppo::TrainSummary sum;
  if (!run_on_every_rank(root, [&] { sum = ppo::train(s); })) return;
  if (!root) return;
  if (!sum.complete) {
    std::printf("stopped %s seed %lld after %lld iterations; continue with --resume\n", c.train.method.c_str(),
                (long long)c.train.seed, (long long)sum.iterations);
    return;
  }
  std::printf("trained %s seed %lld: %lld iterations, %lld env steps in %s (%.0f steps/s)\n",
              c.train.method.c_str(), (long long)c.train.seed, (long long)sum.iterations,
              (long long)sum.env_steps, Progress::duration(sum.seconds).c_str(), sum.steps_per_second);
  if (sum.ranks > 1)
    std::printf("  data-parallel: %d ranks x %d shards each; %.3f s in exchanges (%.1f %% of the run)\n",
                sum.ranks, sum.shards / sum.ranks, sum.exchange_seconds,
                100.0 * sum.exchange_seconds / std::max(1e-9, sum.seconds));
  std::printf("  log: %s/log.csv\n  selected policies: %s\n", o.out.c_str(), sum.selected.c_str());
}

}  // namespace

void add_train_command(CLI::App& app) {
  static TrainOptions o;
  auto* cmd = app.add_subcommand(
      "train", "Stage 2: train both players' task policies (IPPO + opponent pool) for one method");
  add_config_options(cmd, o.cfg, "game, sim, filter and train settings");
  cmd->add_option("--method", o.method, safe::method_choices() + " (train.method)")
      ->check(CLI::IsMember(safe::method_names()));
  cmd->add_option("--seed", o.seed, "random seed (train.seed)");
  cmd->add_option("--iterations", o.iterations, "policy iterations (train.ppo.iterations)");
  cmd->add_option("--filter", o.filter, "stage-1 filter folder for method s2c (train.filter)");
  cmd->add_option("--out", o.out, "output folder (log.csv, checkpoints, selected.ckpt)")->required();
  cmd->add_option("--scratch", o.scratch,
                  "under mpirun: where ranks other than 0 keep the filter rank 0 sends (default: $TMPDIR)");
  cmd->add_option("--stop-after", o.stop_after,
                  "stop after this many iterations with the resume state saved, as an interruption would "
                  "(schedulers that run in slices; continue with --resume)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--resume", o.resume, "continue an interrupted run in --out bit for bit");
  cmd->add_flag("--quiet", o.quiet, "no progress line");
  cmd->callback([] { run_train(o); });
}

}  // namespace s2c::app
