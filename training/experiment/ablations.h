// S2C's ablations (config key experiment.ablations, docs/EVALUATION.md
// "Ablations"). Each is one line of a registry: a name and the config
// overrides it applies to a full S2C run ("section.key=value", the syntax of
// --set), so adding an ablation is adding a line. The experiment trains each
// listed ablation for every seed like a method (its runs and players are
// named by the ablation's id, e.g. stage2/GAME/s2c-no_pool/seedK), with its own
// stage-1 filter when it changes the synthesis section (DIR/stage1-ID/, cached
// like stage 1), deploys it behind its own filter settings, and plays it
// against every member of the main pool (DIR/ablations/GAME/), outside the
// main tournament: the main table, Elo and headline stay those of the pool.
#pragma once

#include <string>
#include <vector>

#include "backend/base/config.h"
#include "backend/filter/filter.h"
#include "training/eval/elo.h"
#include "training/eval/games.h"
#include "training/ppo/config.h"
#include "training/synthesis/config.h"

namespace s2c::experiment {

// The config sections an ablation may change (its overrides name keys in
// these, e.g. train.pool.prob, filter.kind, synthesis.closing_weight).
struct AblationTarget {
  ppo::TrainConfig train;
  filter::FilterParams filter;
  synthesis::SynthesisConfig synthesis;
  void visit(config::Visitor& v) {
    config::section(v, "train", train, "stage 2");
    config::section(v, "filter", filter, "the deployed filter");
    config::section(v, "synthesis", synthesis, "stage 1");
  }
};

// One registry line. A parametric ablation is listed as NAME=VALUE; "%" in its
// display name and overrides stands for VALUE.
struct AblationKind {
  std::string name;
  bool takes_value = false;
  std::string display;                 // report name, e.g. "S2C−pool"
  std::vector<std::string> overrides;  // applied to a full S2C run's config
  std::string what;                    // one line for the report
};
const std::vector<AblationKind>& ablation_registry();

// One entry of experiment.ablations, resolved.
struct Ablation {
  std::string entry;    // as listed: "no_pool", "kappa=0.5"
  std::string id;       // method name of its runs and players: "s2c-no_pool", "s2c-kappa0.5"
  std::string display;  // "S2C−pool", "S2C κ=0.5"
  std::string what;
  std::vector<std::string> overrides;  // with the value filled in
  bool own_filter() const;             // changes the synthesis section: a stage-1 filter of its own
};

// An entry of experiment.ablations; an unknown name, a missing, extra or bad
// value (one the config key refuses, e.g. kappa=1.5) is an InputError whose
// one line names experiment.ablations and the entry.
Ablation parse_ablation(const std::string& entry);
// Every entry (a duplicate is an InputError too).
std::vector<Ablation> parse_ablations(const std::vector<std::string>& entries);

// `base` with the ablation's overrides applied (a pure function; the method
// stays whatever base.train.method is: the experiment passes S2C's run).
AblationTarget apply_ablation(const Ablation& a, AblationTarget base);

// An InputError naming experiment.ablations and the entry when the ablation
// changes nothing in `base` (e.g. kappa=0.9 where filter.kappa is 0.9, shield
// where filter.kind is shield): it would only retrain S2C under another name.
void require_effect(const Ablation& a, const AblationTarget& base);

// The report's "Ablations" section of one game: full S2C and each ablation,
// WR and SR against the main pool's other methods (the same opponents as
// S2C's WR), the score head to head against S2C, Elo in one fit of the main
// pool's games and the ablation games (with intervals when `boot` has
// replicates), per seed where there are several; and the same as CSV rows
// (game, variant, id, seed, ...; seed "all" for the mean over seeds).
struct AblationTables {
  std::string markdown, csv;
};
AblationTables ablation_tables(const std::string& game, const std::vector<Ablation>& ablations,
                               const std::vector<eval::GameRecord>& main_games,
                               const std::vector<eval::GameRecord>& ablation_games, const eval::EloOptions& elo,
                               const eval::BootstrapOptions& boot);

}  // namespace s2c::experiment
