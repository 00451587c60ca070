// Settings of the safe-RL baselines (config section `train.methods`).
// Cost c_t = 1 on a step where the player's g_tot < 0; budgets bound the
// expected undiscounted cost per episode (violation steps).
#pragma once

#include "backend/base/config.h"

namespace s2c::safe {

struct NomConfig {
  double penalty = 1.0;  // reward -= penalty * cost
  void visit(config::Visitor& v) { v.value("penalty", penalty, 0, 1e6, "reward penalty per violation step"); }
};

struct LagConfig {
  double budget = 1.0;     // allowed violation steps per episode
  double lr = 0.05;        // multiplier step per unit of (J_C - budget), plain gradient ascent
  double init = 0.0;       // initial multiplier
  double max = 100.0;      // cap on the multiplier
  void visit(config::Visitor& v) {
    v.value("budget", budget, 0, 1e6, "allowed violation steps per episode");
    v.value("lr", lr, 0, 100, "multiplier learning rate (gradient ascent)");
    v.value("init", init, 0, 1e6, "initial multiplier");
    v.value("max", max, 0, 1e9, "largest multiplier");
  }
};

struct CpoConfig {
  double budget = 1.0;       // allowed violation steps per episode
  double target_kl = 0.01;   // trust region delta
  double damping = 0.1;      // Fisher damping
  int cg_iters = 15;         // conjugate gradient iterations
  double backtrack = 0.8;    // line search factor
  int backtrack_iters = 15;  // line search tries
  void visit(config::Visitor& v) {
    v.value("budget", budget, 0, 1e6, "allowed violation steps per episode");
    v.value("target_kl", target_kl, 1e-6, 10, "trust region (KL) size");
    v.value("damping", damping, 0, 100, "Fisher-vector product damping");
    v.value("cg_iters", cg_iters, 1, 1000, "conjugate gradient iterations");
    v.value("backtrack", backtrack, 0.01, 0.99, "line search step factor");
    v.value("backtrack_iters", backtrack_iters, 1, 1000, "line search tries");
  }
};

struct MethodsConfig {
  NomConfig nom;
  LagConfig lag;
  CpoConfig cpo;
  void visit(config::Visitor& v) {
    config::section(v, "nom", nom, "reward penalty");
    config::section(v, "lag", lag, "PPO-Lagrangian");
    config::section(v, "cpo", cpo, "constrained policy optimization");
  }
};

}  // namespace s2c::safe
