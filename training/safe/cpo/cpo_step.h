// The CPO policy step as a pure function (Achiam et al. 2017; the analytic
// dual of safety-starter-agents, ALGORITHMS.md section 6).
//
// Inputs: g = gradient of the reward surrogate, b = gradient of the cost
// surrogate, c = J_C - budget (in the surrogate's units), delta = target KL,
// and the products x = H^-1 g, p = H^-1 b (conjugate gradient). With
//   q = g'x, r = g'p, s = b'p, A = q - r^2/s, B = 2 delta - c^2/s
// (r written with g the loss gradient, as the reference; with the ascent g here
// r = -g'p) the step direction is
//   case 4  c < 0 and b'b tiny   feasible, no cost gradient: TRPO step sqrt(2 delta/q) x
//   case 3  c < 0 and B < 0      the whole trust region is feasible: TRPO step
//   case 2  B >= 0, c < 0        lambda*, nu* from the dual; step (x - nu* p)/lambda*
//   case 1  B >= 0, c >= 0       same formula, infeasible but recoverable in one step
//   case 0  c >= 0 and B < 0     infeasible: recovery step -sqrt(2 delta/s) p
// lambda* picks the better of lambda_a = sqrt(A/B) projected on [0, r/c] (c < 0)
// or [r/c, inf) (c >= 0) scored by f_a(l) = -(A/l + B l)/2 - r c/s, and
// lambda_b = sqrt(q/(2 delta)) projected on the complementary interval scored by
// f_b(l) = -(q/l + 2 delta l)/2; nu* = max(0, lambda* c - r)/s.
#pragma once

#include "backend/nn/eigen.h"

namespace s2c::cpo {

struct CpoStep {
  Eigen::VectorXd step;   // full step (before line search)
  int optim_case = -1;    // 0..4 as above
  double lambda = 0, nu = 0;
};

CpoStep cpo_direction(const Eigen::VectorXd& g, const Eigen::VectorXd& b, double c, double delta,
                      const Eigen::VectorXd& x, const Eigen::VectorXd& p);

// The line search's acceptance test for a trial step (safety-starter-agents'
// CPO, ALGORITHMS.md section 6): the KL within delta, a finite reward
// surrogate, the cost surrogate risen by at most max(0, -c), and the reward
// surrogate improved only in the cases whose step maximizes it (optim_case > 1:
// cases 2, 3, 4, feasible). Cases 0 and 1 start infeasible: their step is a
// recovery step that may trade reward for cost, so demanding a reward gain
// there would reject the very steps that restore feasibility.
// reward0/cost0: reward/cost surrogates at the old policy, reward1/cost1 at the trial step.
bool line_search_accepts(int optim_case, double kl, double target_kl, double reward0, double reward1,
                         double cost0, double cost1, double c);

// Conjugate gradient for H x = rhs with H given as a product function.
template <class Hv>
Eigen::VectorXd conjugate_gradient(const Hv& hv, const Eigen::VectorXd& rhs, int iters,
                                   double tol = 1e-10) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(rhs.size()), r = rhs, p = rhs;
  double rr = r.squaredNorm();
  for (int i = 0; i < iters && rr > tol; ++i) {
    Eigen::VectorXd Ap = hv(p);
    double alpha = rr / (p.dot(Ap) + 1e-12);
    x += alpha * p;
    r -= alpha * Ap;
    double rr_new = r.squaredNorm();
    p = r + (rr_new / rr) * p;
    rr = rr_new;
  }
  return x;
}

}  // namespace s2c::cpo
