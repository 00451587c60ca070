// `s2c walker`: the go2walk robot's learned residual.
//   s2c walker train --config FILE --out DIR [--iterations N] [--threads T] [--resume]
//   s2c walker eval --policy CKPT [--config FILE] [--seeds 1,2,3]
// train: PPO on the residual (training/walker/trainer.h), then the schedule
// evaluation below (also written to DIR/eval.txt). eval: the 60 s command
// schedule under randomization and pushes (training/walker/eval.h), the gait
// alone (r = 0) beside the policy, seed by seed.
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "app/commands.h"
#include "app/config.h"
#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "backend/base/progress.h"
#include "training/walker/eval.h"
#include "training/walker/trainer.h"

namespace s2c::app {
namespace {

struct WalkerOptions {
  ConfigOptions cfg;
  std::string out, policy;
  int64_t iterations = -1;
  int threads = -1;
  std::vector<uint64_t> seeds{1, 2, 3};
  bool resume = false, quiet = false;
};

walker::WalkerTrainConfig load_walker_config(const WalkerOptions& o) {
  walker::WalkerTrainConfig c;
  std::vector<std::string> flags;
  if (o.iterations > 0) flags.push_back("ppo.iterations=" + std::to_string(o.iterations));
  if (o.threads >= 0) flags.push_back("ppo.threads=" + std::to_string(o.threads));
  load_config(o.cfg, c, flags);
  walker::validate(c, o.cfg.file.empty() ? "config" : o.cfg.file);
  return c;
}

std::string f3(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", x);
  return b;
}

// The schedule, gait alone and policy, per seed; the table as text.
std::string eval_table(const sim::SimConfig& sim, const std::string& policy,
                       const std::vector<uint64_t>& seeds) {
  std::ostringstream os;
  struct Row {
    std::string label, policy;
  };
  std::vector<Row> rows = {{"gait alone", ""}};
  if (!policy.empty()) rows.push_back({"learned", policy});
  const auto& plan = walker::schedule_60s();
  os << "60 s schedule, randomization on, a 60 N push every 4 s; seeds";
  for (auto s : seeds) os << " " << s;
  os << "\n";
  std::vector<std::vector<double>> seg_sum(rows.size(), std::vector<double>(plan.size(), 0.0));
  for (size_t r = 0; r < rows.size(); ++r) {
    double sum = 0, ysum = 0;
    int falls = 0;
    for (uint64_t seed : seeds) {
      auto res = walker::run_schedule(sim, rows[r].policy, plan, seed, true, true);
      sum += res.mean_error;
      ysum += res.mean_yaw_error;
      falls += res.fell;
      for (size_t k = 0; k < res.segments.size(); ++k) seg_sum[r][k] += res.segments[k].error;
      os << "  " << rows[r].label << " seed " << seed << ": mean error " << f3(res.mean_error)
         << " m/s, yaw " << f3(res.mean_yaw_error) << " rad/s, " << (res.fell ? "FELL at " : "")
         << f3(res.seconds) << " s\n";
    }
    const auto st = walker::standing_start(sim, rows[r].policy, seeds.front());
    os << rows[r].label << ": mean error " << f3(sum / double(seeds.size())) << " m/s, yaw "
       << f3(ysum / double(seeds.size())) << " rad/s, falls " << falls << " of " << seeds.size()
       << "; standing start: " << f3(st.speed) << " m/s after 2 s (asked 0.5)\n";
  }
  os << "per segment (vx, vy, wz): mean velocity error (m/s)";
  for (const auto& r : rows) os << " | " << r.label;
  os << "\n";
  for (size_t k = 0; k < plan.size(); ++k) {
    char b[96];
    std::snprintf(b, sizeof b, "  (%+.1f, %+.1f, %+.1f)", plan[k].vx, plan[k].vy, plan[k].wz);
    os << b;
    for (size_t r = 0; r < rows.size(); ++r) os << " | " << f3(seg_sum[r][k] / double(seeds.size()));
    os << "\n";
  }
  return os.str();
}

void run_walker_train(const WalkerOptions& o) {
  if (o.out.empty()) throw InputError("--out: an output folder is required");
  walker::WalkerTrainConfig c = load_walker_config(o);
  Progress::set_quiet(o.quiet);
  walker::WalkerTrainSetup s;
  s.cfg = c;
  s.out_dir = o.out;
  s.resume = o.resume;
  // --threads is how the run is executed, not what it computes: kept out of the hash.
  walker::WalkerTrainConfig canon = c;
  canon.ppo.threads = 0;
  s.config_yaml = config::to_yaml(canon, "s2c walker train: resolved configuration");
  auto sum = walker::train_walker(s);
  std::printf("trained the walker: %lld iterations, %lld env steps in %s (%.0f steps/s)\n",
              (long long)sum.iterations, (long long)sum.env_steps,
              Progress::duration(sum.seconds).c_str(), sum.steps_per_second);
  std::printf("  log: %s/log.csv\n  policy: %s\n", o.out.c_str(), sum.policy.c_str());
  const std::string table =
      eval_table(c.sim, std::filesystem::absolute(sum.policy).string(), o.seeds);
  write_file_atomic(o.out + "/eval.txt", table);
  std::fputs(table.c_str(), stdout);
}

void run_walker_eval(const WalkerOptions& o) {
  walker::WalkerTrainConfig c = load_walker_config(o);
  std::string pol = o.policy;
  if (!pol.empty()) {
    if (!file_exists(pol)) throw InputError("--policy " + pol + ": no such walker checkpoint");
    pol = std::filesystem::absolute(pol).string();
  }
  std::fputs(eval_table(c.sim, pol, o.seeds).c_str(), stdout);
}

}  // namespace

void add_walker_command(CLI::App& app) {
  static WalkerOptions o;
  auto* cmd = app.add_subcommand("walker", "The go2walk robot's learned residual: train it, evaluate it");
  cmd->require_subcommand(1);
  auto* train = cmd->add_subcommand(
      "train", "PPO on the walker's residual (gait + learned offsets) under randomization and pushes");
  add_config_options(train, o.cfg, "sim, walker and ppo settings (assets/walker/walker.yaml)");
  train->add_option("--out", o.out, "output folder (log.csv, checkpoints, walker.ckpt)")->required();
  train->add_option("--iterations", o.iterations, "policy iterations (ppo.iterations)");
  train->add_option("--threads", o.threads, "worker threads (ppo.threads; 0: one per core)");
  train->add_option("--seeds", o.seeds, "evaluation seeds of the schedule after training");
  train->add_flag("--resume", o.resume, "continue an interrupted run in --out bit for bit");
  train->add_flag("--quiet", o.quiet, "no progress line");
  train->callback([] { run_walker_train(o); });
  auto* eval = cmd->add_subcommand(
      "eval", "Track the 60 s command schedule under randomization and pushes, gait alone vs a policy");
  add_config_options(eval, o.cfg, "sim settings (robots.go2walk, randomization)");
  eval->add_option("--policy", o.policy, "walker checkpoint (empty: the gait alone only)");
  eval->add_option("--seeds", o.seeds, "schedule seeds");
  eval->callback([] { run_walker_eval(o); });
}

}  // namespace s2c::app
