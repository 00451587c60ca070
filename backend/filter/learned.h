// Filters built on a stage-1 critic (networks.h): the value shield, its
// latched deployment variant, and the Q-CBF projection cascade.
//
// Q-CBF (ALGORITHMS.md section 4), threshold tau = max(kappa V(x), epsilon)
// (epsilon = 0: the reference cascade; a positive margin keeps away from the
// critic's zero level, where a learned critic is least reliable):
//   1. Q^(u_task) >= tau                -> pass u_task
//   2. V(x) < tau (nothing certified)    -> fallback pi_safe(x)
//   3. search for a feasible u_f (filter.search):
//      ascent (the reference cascade): u = u_task; up to N times: stop when
//        Q^(u) >= tau; g = dQ^/du; u = clip(u + eta g / |g|, -1, 1); stop
//        when |g| < 1e-8; then M bisections on [u_task, u_f], keeping the
//        feasible end nearest u_task
//      newton (default): up to N constraint steps u += (tau - Q^(u) + 2 %
//        of the first gap) g / |g|^2 (at most `trust` long, clipped), the
//        closed-form projection onto the linearized constraint, until
//        Q^(u) >= tau; then `refine` regula-falsi steps on [u_task, u_f]
//        keeping the feasible end
//   4. feasible u_f found -> projected (Q^(x, u_executed) >= tau holds: only
//      evaluated feasible points are returned)
//   5. otherwise                         -> fallback
// apply_batch evaluates steps 1-2 for all rows as matrix products and runs
// the search row by row.
// Value shield: pass when Q^(u_task) > epsilon, else fallback. Latched: engages
// when the median V over the last latch_window steps is <= epsilon (or the raw
// V <= epsilon - latch_margin) and releases when the median exceeds
// epsilon + latch_margin and the planar speed (first two observation entries,
// the body velocity in every filter layout) is below release_speed.
#pragma once

#include <memory>

#include "backend/filter/filter.h"
#include "backend/filter/networks.h"

namespace s2c::filter {

std::unique_ptr<SafetyFilter> make_learned_filter(const FilterParams& p,
                                                  std::shared_ptr<const SafetyNetworks> nets);

// Any kind: identity needs no networks (nets may be null; dims from obs/act).
std::unique_ptr<SafetyFilter> make_filter(const FilterParams& p,
                                          std::shared_ptr<const SafetyNetworks> nets, int obs_dim,
                                          int act_dim);

// Loads DIR (SafetyNetworks::load), checks it against `want` and builds the filter.
std::unique_ptr<SafetyFilter> load_filter(const std::string& dir, const FilterParams& p,
                                          const FilterMeta& want);

}  // namespace s2c::filter
