// `s2c experiment`: the paper's experiment end to end (training/experiment),
// then one S2C game rendered to video (ui/). Under `mpirun -np K` rank 0
// reads the configuration and sends it to the other ranks (which need no
// config file), the stages spread their items over the ranks, and rank 0
// writes the run folder, renders and prints.
#include <cstdio>
#include <filesystem>

#include "app/commands.h"
#include "app/config.h"
#include "backend/base/error.h"
#include "backend/base/progress.h"
#include "backend/dist/dist.h"
#include "training/experiment/experiment.h"
#include "ui/replay.h"

namespace s2c::app {
namespace {

struct ExperimentOptions {
  ConfigOptions cfg;
  std::string out;
  std::string scratch;
  bool quiet = false, no_video = false;
  std::string command;
};

// Rank 0 loads the configuration; every other rank gets it from rank 0 (the
// resolved YAML, numbers written exactly). A bad configuration stops all.
void load_everywhere(const ExperimentOptions& o, Config& c) {
  std::string msg;
  if (dist::rank() == 0) {
    try {
      load_config(o.cfg, c);
      if (o.out.empty()) throw InputError("--out: an output folder is required");
      if (dist::active()) msg = "1" + config::to_yaml(c, "rank 0's configuration");
    } catch (const std::exception& e) {
      if (dist::active()) {
        msg = "0" + std::string(e.what());
        dist::broadcast(msg);
        dist::stop_together();
      }
      throw;
    }
  }
  dist::broadcast(msg);
  if (dist::rank() == 0) return;
  if (msg.empty() || msg[0] != '1') {
    dist::stop_together();
    throw dist::Stopped("experiment: rank 0 could not load the configuration");
  }
  config::load_text(msg.substr(1), "configuration from rank 0", c);
}

void run_experiment_command(const ExperimentOptions& o) {
  dist::Session mpi;
  Config c;
  load_everywhere(o, c);
  const bool root = dist::rank() == 0;
  Progress::set_quiet(o.quiet || !root);
  experiment::ExperimentSetup s = experiment_setup(c, "s2c experiment: resolved configuration");
  s.out_dir = o.out;
  s.command = "s2c experiment" + (o.cfg.file.empty() ? std::string() : " --config " + o.cfg.file) +
              " --out " + o.out;
  s.scratch = o.scratch;
  experiment::ExperimentResult r;
  try {
    r = experiment::run_experiment(s);
  } catch (const dist::Stopped&) {
    set_exit_code(1);  // another rank failed and reports it
    return;
  }
  if (!root) return;
  std::vector<std::string> videos;
  if (c.experiment.render && !o.no_video)
    for (const auto& csv : r.trajectories) {
      ui::RenderOptions ro;
      ro.rules = c.game;
      ro.sim = c.sim;
      ro.ui = c.ui;
      ro.width = 960;
      ro.height = 540;
      ro.method = "S2C";
      std::string mp4 = std::filesystem::path(csv).replace_extension(".mp4").string();
      ui::render_trajectory_video(csv, mp4, ro);
      videos.push_back(mp4);
    }
  std::printf("\nexperiment finished in %s\n", Progress::duration(r.seconds).c_str());
  if (c.experiment.jobs > 1 && !dist::active())
    std::printf("  (experiment.jobs %d: that many stage-2 runs at once, so their times below overlap)\n",
                c.experiment.jobs);
  for (auto& st : r.stages)
    std::printf("  %-44s %9s%s\n", st.stage.c_str(), Progress::duration(st.seconds).c_str(),
                st.cached ? "  (cached)" : "");
  std::printf("\n  report: %s/report.md\n", r.report_dir.c_str());
  for (auto& d : r.deploy_dirs) std::printf("  console deploy folder: %s\n", d.c_str());
  for (auto& v : videos) std::printf("  video of an S2C game: %s\n", v.c_str());
}

}  // namespace

void add_experiment_command(CLI::App& app) {
  static ExperimentOptions o;
  auto* cmd = app.add_subcommand(
      "experiment",
      "The paper's experiment: filter, S2C and baselines x seeds, tournament, Elo, report, video");
  add_config_options(cmd, o.cfg, "the experiment (assets/experiments/*.yaml)");
  cmd->add_option("--out", o.out, "run folder (stages are cached there; rerun to resume)")->required();
  cmd->add_flag("--quiet", o.quiet, "no progress lines");
  cmd->add_option("--scratch", o.scratch,
                  "under mpirun: node-local folder where ranks other than 0 work (default: the system's "
                  "temporary folder)");
  cmd->add_flag("--no-video", o.no_video, "skip rendering the S2C game");
  cmd->callback([] { run_experiment_command(o); });
}

}  // namespace s2c::app
