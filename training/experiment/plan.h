// `s2c plan`: how long an experiment takes on N nodes x C cores, from a cost
// profile measured on this machine with the config's own network sizes and
// robots (docs/CLUSTER.md, "Sizing a run").
//
// The model follows the experiment's structure (training/experiment/
// experiment.h): each stage is a list of items of some amount of work
// ("units": environment steps, game steps, games, replicates); an item costs
//     fixed + per_unit * units     core-seconds on one thread,
// and on a rank with C threads that time times
//     serial + (1 - serial) / C    (Amdahl; `serial` measured from 1 and 2 threads).
// The items of a stage that the experiment spreads over the MPI ranks go
// round robin to N ranks in their fixed order (one rank per node, rank 0
// included), so the stage lasts as long as the busiest rank; the stages that
// run on rank 0 alone last their whole time. Stages run one after another.
//
// `fixed` and `per_unit` are fitted per stage kind from two scaled-down
// experiments of the same config (every unit count at `scale` and `2 scale`,
// with threads 1): the line through the two points. Pure functions here;
// app/cmd_plan.cpp runs the measuring experiments.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "training/experiment/experiment.h"

namespace s2c::experiment {

// One stage kind's cost on one thread: core-seconds = fixed + per_unit * units.
struct StageCost {
  double fixed = 0;
  double per_unit = 0;
  double serial = 1;  // share that does not shrink with threads, in [0, 1]
};

// Per stage kind: "stage 1", "stage 1 evaluation", "stage 2 METHOD" (one per
// method and ablation id), "tournament", "ablations", "transfer", "unseen", "best responses",
// "report".
using CostProfile = std::map<std::string, StageCost>;

// One item of a stage: its work and whether the ranks share it out.
struct WorkItem {
  std::string stage;  // the stage kind (a CostProfile key)
  std::string label;  // e.g. "symmetric s2c seed 3"
  double units = 0;
  // Times the kind's fixed cost is paid: a synthesis pays one evaluation
  // (its fixed part, measured with one) per synthesis.eval_every steps.
  double fixed_times = 1;
  // Further work priced at another kind's per-unit cost: a stage-2 run's
  // checkpoint-selection games at the tournament's cost per game.
  std::vector<std::pair<std::string, double>> priced_as;
};

struct WorkStage {
  std::string name;  // as the experiment names it: "stage 2", "tournament: symmetric"
  std::string kind;  // CostProfile key of its items (stage 2: per item)
  std::string unit;  // what a unit is, for the printout
  bool spread = false;     // items go round robin over the ranks
  bool fixed_once = false; // the kind's fixed cost is paid once per stage, not per item
  std::vector<WorkItem> items;
  // > 1: items split over K ranks where K divides this, one item after
  // another on every rank together: a lone item only (a single synthesis with
  // synthesis.shards), or every item with `every_item` (the stage-2 runs with
  // train.ppo.shards). Their exchanges are not counted (docs/BENCHMARKS.md,
  // "MPI (run level)", measures them).
  int data_parallel = 1;
  bool every_item = false;
  // Items one process trains at once (experiment.jobs: the stage-2 runs and
  // best responses), each with all the cores' threads, so each gets
  // cores / jobs of them; on one node only (under mpirun a rank trains one).
  int jobs = 1;
};

// The work of `s`'s experiment, stage by stage, from the resolved config
// alone (nothing cached; no early stop by synthesis.patience).
std::vector<WorkStage> experiment_work(const ExperimentSetup& s);

// The same config at a small size for measuring: k (1 or 2) times a few
// units of each kind (stage 1: 16 vector steps with one evaluation; stage 2:
// 2 iterations without checkpoint selection; 2 games per cell; 1 best-response iteration and 2 evaluation
// games; 1 transfer and unseen game; 10 bootstrap replicates; each at most
// the config's own), the first seed, no ablations, figures, video or deploy;
// the parallel games of stage 2 capped at `max_games`, and `threads`
// threads. Everything else (networks, robots, rules, evaluation states) is
// the config's own.
ExperimentSetup scaled_setup(const ExperimentSetup& s, int k, int max_games, int threads);

// A measuring experiment's stage times as the fit reads them: "stage 1: ..."
// split into its stepping ("stage 1", synthesis.json's seconds: everything
// before the last evaluation, which the measuring runs make at their last
// step) and "stage 1 evaluations" (the rest). `stepping_seconds` < 0: no split.
std::vector<StageTime> split_stage1(std::vector<StageTime> times, double stepping_seconds);

// Fits each stage kind from the stage times of the two scaled experiments
// (`small` at the units of `small_work`, `large` likewise) on one thread, and
// the serial share from the `large` experiment on two threads.
CostProfile fit_profile(const std::vector<WorkStage>& small_work, const std::vector<StageTime>& small,
                        const std::vector<WorkStage>& large_work, const std::vector<StageTime>& large,
                        const std::vector<StageTime>& large_two_threads);

struct Cluster {
  int nodes = 1;   // MPI ranks, one per node
  int cores = 1;   // threads per rank
};

struct StagePlan {
  std::string name;
  size_t items = 0;
  int ranks_busy = 0;
  double core_seconds = 0;  // the stage's work on one thread
  double wall_seconds = 0;  // on the cluster
};

struct Plan {
  std::vector<StagePlan> stages;
  double wall_seconds = 0;
  std::vector<std::string> missing;  // stage kinds the profile has no cost for (counted as 0)
};

// The predicted wall time of `work` on `cluster` with `profile`.
Plan predict(const std::vector<WorkStage>& work, const CostProfile& profile, const Cluster& cluster);

// A job's factor when `jobs` jobs of `threads` threads each share `threads`
// cores: Amdahl's on threads / jobs cores, or, with less than one core a
// job, everything slowed by jobs / threads. jobs <= 1: thread_factor.
double shared_factor(double serial, int threads, int jobs);

// Amdahl's factor: serial + (1 - serial) / threads.
double thread_factor(double serial, int threads);

// Round robin of `seconds` (in order) over `ranks`: the busiest rank's sum.
double round_robin_makespan(const std::vector<double>& seconds, int ranks);

// The profile as JSON and back (InputError naming `where` and the field).
std::string profile_json(const CostProfile& p, const std::string& config_name);
CostProfile parse_profile(const std::string& text, const std::string& where);

}  // namespace s2c::experiment
