// `s2c filter-eval`: what a synthesized filter buys, side by side. For each
// ego (a random task policy without and with the filter, and the filter's
// fallback alone) against each opponent (the learned adversary, a scripted
// rammer, a scripted herder toward the boundary), from the game's spawns:
// the ego's safe rate, the intervention rate (filtered rows), and the
// false-safe rate: the share of certified decisions (pass or projected) after
// which the ego violated on the very next step; and the intervention rate far
// from danger (steps starting with the ego's margin at least 1 m).
// The random task policy holds a uniform random action for 0.5 s on average
// (white noise barely moves a velocity-tracking body, held actions run it into
// walls and opponents).
#pragma once

#include <string>
#include <vector>

#include "backend/filter/filter.h"
#include "backend/game/rules.h"
#include "backend/sim/config.h"
#include "training/synthesis/config.h"

namespace s2c::synthesis {

struct FilterEvalRow {
  std::string ego;       // "random", "random+filter", "fallback"
  std::string opponent;  // "adversary", "ram", "herd", ...
  int episodes = 0;
  double safe_rate = 0, intervention_rate = 0, false_safe_rate = 0, mean_correction = 0;
  // Filtered rows: the intervention rate on steps that start far from danger
  // (ego margin >= 1 m), and the share of steps that do.
  double far_intervention_rate = 0, far_steps_share = 0;
};

struct FilterEvalSetup {
  game::Rules rules;
  sim::SimConfig sim;
  SynthesisConfig synthesis;   // opponent model and pushes, as synthesized
  filter::FilterParams filter;
  std::string filter_dir;
  int episodes = 100;
  uint64_t seed = 1;
  std::vector<std::string> opponents{"adversary", "ram", "herd"};
};

std::vector<FilterEvalRow> evaluate_filter(const FilterEvalSetup& s);
// The rows as a printed table and as CSV.
std::string filter_eval_table(const std::vector<FilterEvalRow>& rows);
std::string filter_eval_csv(const std::vector<FilterEvalRow>& rows);

}  // namespace s2c::synthesis
