// `s2c plan`: the predicted wall time of an experiment on N nodes x C cores
// (training/experiment/plan.h). Measures a cost profile first, from three
// small experiments of the same config on this machine (minutes; the go2
// configs longest), unless --profile gives one saved by --save-profile.
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <sstream>

#include "app/commands.h"
#include "app/config.h"
#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "backend/base/progress.h"
#include "training/experiment/plan.h"

namespace s2c::app {
namespace {

namespace fs = std::filesystem;
using namespace s2c::experiment;

struct PlanOptions {
  ConfigOptions cfg;
  std::vector<int> nodes{1, 8, 32};
  std::vector<int> cores{2, 16};
  std::string profile, save_profile, work_dir;
  int max_games = 64;
  bool keep = false;
};

std::string hms(double s) {
  if (s < 120) return Progress::num(s, 3) + " s";
  if (s < 7200) return Progress::num(s / 60, 3) + " min";
  return Progress::num(s / 3600, 3) + " h";
}

CostProfile measure(const ExperimentSetup& full, const PlanOptions& o) {
  const fs::path dir = o.work_dir.empty()
                           ? fs::temp_directory_path() / ("s2c-plan-" + std::to_string(::getpid()))
                           : fs::path(o.work_dir);
  struct Run {
    int k, threads;
    const char* what;
    std::vector<WorkStage> work;
    std::vector<StageTime> times;
  };
  Run runs[3] = {{1, 1, "small, 1 thread", {}, {}}, {2, 1, "twice as large, 1 thread", {}, {}},
                 {2, 2, "twice as large, 2 threads", {}, {}}};
  for (Run& r : runs) {
    ExperimentSetup s = scaled_setup(full, r.k, o.max_games, r.threads);
    s.out_dir = (dir / ("k" + std::to_string(r.k) + "_t" + std::to_string(r.threads))).string();
    fs::remove_all(s.out_dir);  // measured from scratch, never from a cache
    s.command = "s2c plan (measuring: " + std::string(r.what) + ")";
    std::fprintf(stderr, "plan: measuring, %s, in %s\n", r.what, s.out_dir.c_str());
    r.work = experiment_work(s);
    r.times = run_experiment(s).stages;
    double stepping = -1;
    try {
      const auto j = nlohmann::json::parse(read_file(s.out_dir + "/stage1/synthesis.json"));
      stepping = j.at("seconds").get<double>();
    } catch (const std::exception&) {
      // no stage 1 (no method needs the filter)
    }
    r.times = split_stage1(r.times, stepping);
  }
  if (!o.keep) fs::remove_all(dir);
  std::printf("measured on this machine (%ld cores online), one experiment per row:\n", sysconf(_SC_NPROCESSORS_ONLN));
  std::printf("  %-28s", "stage");
  for (const Run& r : runs) std::printf(" %24s", r.what);
  std::printf("\n");
  for (size_t i = 0; i < runs[0].times.size(); ++i) {
    std::printf("  %-28s", runs[0].times[i].stage.c_str());
    for (const Run& r : runs) std::printf(" %24s", i < r.times.size() ? hms(r.times[i].seconds).c_str() : "-");
    std::printf("\n");
  }
  return fit_profile(runs[0].work, runs[0].times, runs[1].work, runs[1].times, runs[2].times);
}

void run_plan(const PlanOptions& o) {
  Config c;
  load_config(o.cfg, c);
  for (int n : o.nodes)
    if (n < 1 || n > 1 << 20) throw_input("--nodes", "nodes", std::to_string(n), "expected 1..1048576");
  for (int n : o.cores)
    if (n < 1 || n > 4096) throw_input("--cores", "cores", std::to_string(n), "expected 1..4096");
  if (o.max_games < 1) throw_input("--max-games", "games", std::to_string(o.max_games), "expected >= 1");
  const ExperimentSetup full = experiment_setup(c, "s2c plan: measuring run");
  const std::vector<WorkStage> work = experiment_work(full);
  CostProfile profile;
  if (!o.profile.empty()) {
    profile = parse_profile(read_file(o.profile), o.profile);
  } else {
    profile = measure(full, o);
  }
  if (!o.save_profile.empty()) write_file_atomic(o.save_profile, profile_json(profile, o.cfg.file));

  std::printf("\ncost profile (one thread; serial: the share that does not shrink with threads):\n");
  std::printf("  %-24s %12s %14s %8s\n", "stage kind", "fixed", "per unit", "serial");
  for (const auto& [k, v] : profile)
    std::printf("  %-24s %12s %14.3g %8.2f\n", k.c_str(), hms(v.fixed).c_str(), v.per_unit, v.serial);

  std::printf("\nwork of %s:\n", o.cfg.file.empty() ? "the built-in defaults" : o.cfg.file.c_str());
  for (const auto& st : work) {
    double units = 0;
    for (const auto& it : st.items) units += it.units;
    std::printf("  %-28s %8zu item(s) %14.4g %s%s\n", st.name.c_str(), st.items.size(), units, st.unit.c_str(),
                st.spread ? ", spread over the ranks" : ", on rank 0");
  }

  // One column per (nodes, cores).
  std::vector<std::pair<Cluster, Plan>> plans;
  for (int n : o.nodes)
    for (int cpr : o.cores) plans.push_back({Cluster{n, cpr}, predict(work, profile, Cluster{n, cpr})});
  const int jobs = full.experiment.jobs;
  std::printf("\npredicted wall time (nodes x cores, one rank per node%s):\n  %-28s",
              jobs > 1 ? (", on one node " + std::to_string(jobs) + " runs at once (experiment.jobs)").c_str() : "",
              "stage");
  for (const auto& [cl, p] : plans) std::printf(" %11s", (std::to_string(cl.nodes) + "x" + std::to_string(cl.cores)).c_str());
  std::printf("\n");
  for (size_t i = 0; i < work.size(); ++i) {
    std::printf("  %-28s", work[i].name.c_str());
    for (const auto& [cl, p] : plans) std::printf(" %11s", hms(p.stages[i].wall_seconds).c_str());
    std::printf("\n");
  }
  std::printf("  %-28s", "total");
  for (const auto& [cl, p] : plans) std::printf(" %11s", hms(p.wall_seconds).c_str());
  std::printf("\n");
  if (!plans.empty() && !plans.front().second.missing.empty()) {
    std::string m;
    for (const auto& k : plans.front().second.missing) m += (m.empty() ? "" : ", ") + k;
    std::printf("  (no cost in the profile for: %s; counted as 0)\n", m.c_str());
  }
}

}  // namespace

void add_plan_command(CLI::App& app) {
  static PlanOptions o;
  auto* cmd = app.add_subcommand("plan", "Predict an experiment's wall time on N nodes x C cores from measured costs");
  add_config_options(cmd, o.cfg, "the experiment to plan (assets/experiments/*.yaml)");
  cmd->add_option("--nodes", o.nodes, "node counts to predict for (one MPI rank per node)")->capture_default_str();
  cmd->add_option("--cores", o.cores, "cores per node (the rank's threads)")->capture_default_str();
  cmd->add_option("--profile", o.profile, "a cost profile saved by --save-profile (skips the measuring)");
  cmd->add_option("--save-profile", o.save_profile, "write the measured cost profile here (JSON)");
  cmd->add_option("--max-games", o.max_games, "parallel games of the measuring runs' stage 2, at most")
      ->capture_default_str();
  cmd->add_option("--work-dir", o.work_dir, "folder for the measuring runs (default: a temporary one)");
  cmd->add_flag("--keep", o.keep, "keep the measuring runs' folders");
  cmd->footer(
      "Measures three small experiments of the config on this machine (every stage at a few units and at\n"
      "twice that on one thread, and the larger on two threads), fits each stage kind's fixed and per-unit\n"
      "cost and its serial share, counts the full config's work, and predicts each stage's wall time\n"
      "with the experiment's own rules for what spreads over the MPI ranks. See docs/CLUSTER.md,\n"
      "\"Sizing a run\", for the model and its limits.");
  cmd->callback([] { run_plan(o); });
}

}  // namespace s2c::app
