// Constrained policy optimization (CPO): play continues through violations;
// a cost critic gives cost advantages, and the actor takes one constrained
// trust-region step per iteration on the whole batch (cpo_step.h) with exact
// Fisher-vector products (nn/fisher.h), conjugate gradient and a backtracking
// line search that accepts when KL <= delta, the reward surrogate improved
// (feasible cases 2-4 only: the infeasible cases 0 and 1 take recovery steps
// that may cost reward) and the cost surrogate rose by at most max(0, -c)
// (cpo::line_search_accepts).
// c = (J_C - budget) / mean episode length: the per-step surrogate's units
// (as safety-starter-agents).
#pragma once

#include "training/safe/method.h"

namespace s2c::safe {
std::unique_ptr<SafeMethod> make_cpo_method(const CpoConfig& c);
}
