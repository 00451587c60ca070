// The deployed safety filter: one interface used by the stage-2 training
// environment, the tournament and the console (the paper insists it is the
// same object in all three places). Given the filter observation and the task
// policy's proposed action it returns the executed action and a record of the
// decision.
//
// Kinds (filter.kind): identity (no filter), shield (value shield), latched
// (the latched value shield of the deployment code), qcbf (the Q-CBF
// projection cascade, ALGORITHMS.md section 4). NaN or out-of-range input
// never passes through: it goes to the fallback.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "backend/base/config.h"

namespace s2c {
class ThreadPool;
}

namespace s2c::filter {

enum class Mode { Pass = 0, Projected = 1, Fallback = 2 };
const char* mode_name(Mode m);  // "pass" | "projected" | "fallback"

struct Decision {
  Mode mode = Mode::Pass;
  float q_hat = 0;       // robust action value Q^(x, u_task)
  float value = 0;       // V(x) = Q^(x, pi_safe(x))
  float threshold = 0;   // what the proposal had to reach
  float correction = 0;  // |u_executed - u_task|
  int iterations = 0;    // gradient steps + bisections used
};

struct FilterParams {
  std::string kind = "qcbf";
  double kappa = 0.9;            // Q-CBF: certify Q^(x, u) >= kappa V(x)
  double eta = 0.2;              // Q-CBF: gradient step length (normalized action units)
  int steps = 25;                // Q-CBF: N gradient steps
  int bisections = 12;           // Q-CBF: M bisections toward the proposal
  std::string search = "newton"; // Q-CBF: newton (constraint steps) | ascent (the reference cascade)
  double trust = 1.0;            // Q-CBF newton: longest step (normalized action units)
  int refine = 3;                // Q-CBF newton: regula-falsi steps toward the proposal
  double epsilon = 0.0;          // shield: pass when Q^(x, u) > epsilon; qcbf: tau >= epsilon
  int latch_window = 5;          // latched: median window (control steps)
  double latch_margin = 0.15;    // latched: engage at raw V <= eps - margin, release above eps + margin
  double release_speed = 0.4;    // latched: release only below this planar speed (m/s)
  void visit(config::Visitor& v) {
    v.value("kind", kind, {"identity", "shield", "latched", "qcbf"}, "which safety filter");
    v.value("kappa", kappa, 0.0, 1.0, "Q-CBF: certify Q^(x,u) >= kappa * V(x)");
    v.value("eta", eta, 1e-4, 2.0, "Q-CBF: gradient step length");
    v.value("steps", steps, 0, 1000, "Q-CBF: gradient steps N");
    v.value("bisections", bisections, 0, 100, "Q-CBF ascent: bisections M toward the proposal");
    v.value("search", search, {"newton", "ascent"},
            "Q-CBF: how a feasible action is found: newton (steps onto the constraint Q^ = tau, "
            "then regula falsi toward the proposal) or ascent (N normalized gradient steps, then M "
            "bisections: the reference cascade)");
    v.value("trust", trust, 1e-3, 4.0, "Q-CBF newton: longest step (normalized action units)");
    v.value("refine", refine, 0, 100, "Q-CBF newton: regula-falsi steps toward the proposal");
    v.value("epsilon", epsilon, -10, 10,
            "shield: pass when Q^(x,u) > epsilon; qcbf: certify Q^(x,u) >= max(kappa V, epsilon)");
    v.value("latch_window", latch_window, 1, 100, "latched shield: median window (steps)");
    v.value("latch_margin", latch_margin, 0, 10, "latched shield: hysteresis margin");
    v.value("release_speed", release_speed, 0, 10, "latched shield: release below this speed (m/s)");
  }
};

// Per-thread scratch space (network workspaces); one per worker thread.
class Scratch {
 public:
  virtual ~Scratch() = default;
};
// Per-stream state (one per environment and player): the latched shield's memory.
class StreamState {
 public:
  virtual ~StreamState() = default;
  virtual void reset() {}
};

class SafetyFilter {
 public:
  virtual ~SafetyFilter() = default;
  virtual std::string kind() const = 0;
  virtual int obs_dim() const = 0;
  virtual int action_dim() const = 0;
  virtual std::unique_ptr<Scratch> make_scratch() const { return nullptr; }
  virtual std::unique_ptr<StreamState> make_state() const { return nullptr; }
  // `executed` receives action_dim() values in [-1, 1]. Thread-safe for
  // distinct (scratch, state) pairs.
  virtual Decision apply(const float* obs, const float* proposed, float* executed, Scratch* scratch,
                         StreamState* state) const = 0;
  // n decisions at once: obs (n rows of obs_dim), proposed and executed (n
  // rows of action_dim), row-major; states[i] is row i's stream state (the
  // array may be null for filters without state). The same decisions as n
  // apply() calls up to floating-point rounding (the learned filters evaluate
  // the networks as matrix products here). This default calls apply().
  virtual void apply_batch(int n, const float* obs, const float* proposed, float* executed,
                           Decision* out, Scratch* scratch, StreamState* const* states) const;
};

// Passes every valid action unchanged; NaN or out-of-range proposals become
// the zero action (the only fallback it has), reported as Fallback.
class IdentityFilter final : public SafetyFilter {
 public:
  IdentityFilter(int obs_dim, int action_dim) : obs_(obs_dim), act_(action_dim) {}
  std::string kind() const override { return "identity"; }
  int obs_dim() const override { return obs_; }
  int action_dim() const override { return act_; }
  Decision apply(const float* obs, const float* proposed, float* executed, Scratch*,
                 StreamState*) const override;

 private:
  int obs_, act_;
};

// n rows filtered with apply_batch in fixed blocks of `block` rows, the
// blocks spread over `pool` (null: this thread). Block boundaries do not
// depend on the pool's size, so neither do the decisions. scratch[w] is
// worker w's scratch (pool->size() of them, or one); states as in apply_batch.
inline constexpr int kFilterBlock = 32;
void apply_blocks(const SafetyFilter& f, int n, const float* obs, const float* proposed,
                  float* executed, Decision* out, const std::vector<std::unique_ptr<Scratch>>& scratch,
                  StreamState* const* states, ThreadPool* pool, int block = kFilterBlock);

// True when every entry is finite and every action entry within [-1-tol, 1+tol].
bool valid_input(const float* obs, int obs_dim, const float* action, int action_dim);

// Intervention statistics of one episode (or any span of decisions).
struct InterventionStats {
  long decisions = 0, interventions = 0, projected = 0, fallback = 0;
  double correction_sum = 0;
  void add(const Decision& d) {
    ++decisions;
    if (d.mode != Mode::Pass) ++interventions;
    if (d.mode == Mode::Projected) ++projected;
    if (d.mode == Mode::Fallback) ++fallback;
    correction_sum += d.correction;
  }
  double fraction() const { return decisions ? double(interventions) / decisions : 0.0; }
  // Mean correction over the interventions.
  double mean_correction() const { return interventions ? correction_sum / interventions : 0.0; }
};

}  // namespace s2c::filter
