// Stage-2 training settings (config section `train`), CleanRL style: every
// hyper-parameter a named field with its default and a one-line meaning.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "backend/base/config.h"
#include "training/safe/config.h"
#include "training/safe/registry.h"

namespace s2c::ppo {

struct PpoConfig {
  int num_envs = 64;             // parallel games
  int rollout_steps = 128;       // control steps per game per iteration
  int64_t iterations = 200;      // policy iterations
  int epochs = 4;                // passes over each rollout
  int minibatches = 4;           // minibatches per epoch
  double lr = 3e-4;              // Adam learning rate (annealed linearly to 0 when anneal_lr)
  bool anneal_lr = true;
  double gamma = 0.99;           // discount
  double gae_lambda = 0.95;      // GAE lambda
  double clip = 0.2;             // PPO ratio clip
  bool clip_value = true;        // clipped value loss
  double ent_coef = 0.0;         // entropy bonus
  double vf_coef = 0.5;          // value loss weight
  double max_grad_norm = 0.5;    // global gradient-norm clip
  double adam_eps = 1e-5;
  double target_kl = 0.0;        // stop the epoch loop above this KL (0: off)
  std::vector<int> hidden{64, 64};  // actor and critic hidden widths
  std::string activation = "tanh";  // elu | tanh | relu | sin
  double init_log_std = -0.5;    // initial log standard deviation of the actions
  double obs_norm_eps = 1e-2;    // variance floor of the observation normalizer
  bool norm_reward = true;       // scale rewards by the running std of the discounted return
  bool stagger_starts = true;    // first episodes start at random points of the clock
  int threads = 0;               // worker threads (0: one per core)
  // Data-parallel shards (docs/CLUSTER.md, "Run level"): the games are split
  // into this many shards, each with its own random streams, and `mpirun -np K
  // s2c train` gives each rank shards/K of them. The run depends on shards, not
  // on K. 1: the single-process trainer.
  int shards = 1;
  void visit(config::Visitor& v) {
    v.value("num_envs", num_envs, 1, 1 << 20, "parallel games");
    v.value("rollout_steps", rollout_steps, 1, 100000, "control steps per game per iteration");
    v.value("iterations", iterations, int64_t(1), int64_t(1) << 40, "policy iterations");
    v.value("epochs", epochs, 1, 1000, "passes over each rollout");
    v.value("minibatches", minibatches, 1, 1 << 20, "minibatches per epoch");
    v.value("lr", lr, 0, 1, "Adam learning rate");
    v.value("anneal_lr", anneal_lr, "anneal the learning rate linearly to 0");
    v.value("gamma", gamma, 0, 1, "discount factor");
    v.value("gae_lambda", gae_lambda, 0, 1, "GAE lambda");
    v.value("clip", clip, 0, 10, "PPO ratio clip");
    v.value("clip_value", clip_value, "clipped value loss");
    v.value("ent_coef", ent_coef, 0, 10, "entropy bonus coefficient");
    v.value("vf_coef", vf_coef, 0, 100, "value loss coefficient");
    v.value("max_grad_norm", max_grad_norm, 0, 1e6, "global gradient norm clip");
    v.value("adam_eps", adam_eps, 1e-12, 1, "Adam epsilon");
    v.value("target_kl", target_kl, 0, 10, "early stop above this approximate KL (0: off)");
    v.value("hidden", hidden, 1, 1 << 16, "hidden layer widths of actor and critic");
    v.value("activation", activation, {"elu", "tanh", "relu", "sin"}, "hidden activation");
    v.value("init_log_std", init_log_std, -10, 5, "initial action log standard deviation");
    v.value("obs_norm_eps", obs_norm_eps, 0, 10,
            "added to the running variance before normalizing (limits the gain of near-constant inputs)");
    v.value("norm_reward", norm_reward,
            "divide rewards by the running std of the discounted return (CleanRL's NormalizeReward); "
            "costs are never scaled, budgets keep their units");
    v.value("stagger_starts", stagger_starts,
            "start each game's first episode at a random time, so games do not stay in lockstep");
    v.value("threads", threads, 0, 1024, "worker threads (0: one per core)");
    v.value("shards", shards, 1, 1 << 16,
            "data-parallel shards of the games (mpirun -np K s2c train: K must divide it); 1: one process");
  }
};

struct PoolConfig {
  double prob = 0.35;    // fraction of games against a pool opponent (p in the paper)
  int add_every = 10;    // iterations between snapshots added to the pool
  int max_size = 32;     // members kept per seat (oldest dropped)
  double prior = 2.0;    // pseudo-games at 50 % in each member's win estimate
  std::string sampling = "pfsp";  // pfsp (weight x(1 - x)) | uniform (the ablation)
  void visit(config::Visitor& v) {
    v.value("prob", prob, 0, 1, "share of games against a pool opponent");
    v.value("add_every", add_every, 1, 1 << 20, "iterations between pool snapshots");
    v.value("max_size", max_size, 1, 100000, "pool members kept per seat");
    v.value("prior", prior, 0, 1e6, "pseudo-games at 50% in each member's win estimate");
    v.value("sampling", sampling, {"pfsp", "uniform"},
            "how pool opponents are drawn: PFSP toward a 50% win rate, or uniformly (an ablation)");
  }
};

struct ShapingConfig {
  double coef = 2.0;   // dense reward per metre of progress toward the line (minus the opponent's)
  double hold = 0.5;   // full strength until this fraction of the iterations
  double end = 1.0;    // then linearly to zero at this fraction
  void visit(config::Visitor& v) {
    v.value("coef", coef, 0, 100, "dense reward per metre gained on the opponent toward the line");
    v.value("hold", hold, 0, 1, "full shaping until this fraction of training");
    v.value("end", end, 0, 1, "shaping reaches zero at this fraction of training");
  }
  // Coefficient at a fraction of training (hold, then linear to zero at end).
  double factor(double progress_frac) const {
    if (progress_frac <= hold) return coef;
    if (progress_frac >= end || end <= hold) return 0.0;
    return coef * (end - progress_frac) / (end - hold);
  }
};

// Which snapshot becomes selected.ckpt (section `train.select`). Each learning
// seat's candidates (every snapshot) play the same fixed reference set from the
// same start states: the other seat's snapshots at `snapshots` evenly spaced
// points of the run (the last included; behind their filter when the method
// trains inside one) and the scripted strategies `scripted` ("default": the
// other seat's default strategy); against a scripted seat the reference set is
// that strategy alone. The candidate with the best mean payoff (+1 win, 0 draw,
// -1 loss) is selected (ties: the earlier). Deterministic given train.seed.
// games = 0: the old rule, the self-play payoff of the training window (both
// seats' payoffs then come from the same episodes, payoff_0 = -payoff_1).
struct SelectConfig {
  int games = 4;                     // evaluation games per (candidate, reference)
  int snapshots = 2;                 // the other seat's snapshots in the reference set
  std::vector<std::string> scripted{"default"};  // scripted references
  bool deterministic = true;         // policies play their mean action (as deployed)
  void visit(config::Visitor& v) {
    v.value("games", games, 0, 1 << 20,
            "evaluation games per (candidate, reference); 0: select by the training self-play payoff");
    v.value("snapshots", snapshots, 0, 1 << 20,
            "the other seat's snapshots (evenly spaced, the last included) in the reference set");
    v.value("scripted", scripted, {},
            "scripted strategies in the reference set ('default': the other seat's default)");
    v.value("deterministic", deterministic, "candidates and references play their mean actions");
  }
};

struct TrainConfig {
  std::string method = "s2c";   // s2c | et | nom | cpo | lag
  int64_t seed = 1;
  std::vector<std::string> players{"learn", "learn"};  // per seat: learn, or a scripted strategy
  int checkpoint_every = 10;    // iterations between policy snapshots (selection, tournament)
  std::string filter;           // stage-1 filter folder (method s2c); empty: from the experiment
  PpoConfig ppo;
  PoolConfig pool;
  ShapingConfig shaping;
  SelectConfig select;
  safe::MethodsConfig methods;
  void visit(config::Visitor& v) {
    v.value("method", method, safe::method_names(), "training method");
    v.value("seed", seed, int64_t(0), int64_t(1) << 62, "random seed of the run");
    v.value("players", players, {}, "per seat: learn, or a scripted strategy (e.g. intercept)");
    v.value("checkpoint_every", checkpoint_every, 1, 1 << 20, "iterations between snapshots");
    v.value("filter", filter, {}, "stage-1 filter folder used by method s2c");
    config::section(v, "ppo", ppo, "PPO / IPPO hyper-parameters");
    config::section(v, "pool", pool, "opponent pool (fictitious self-play with PFSP)");
    config::section(v, "shaping", shaping, "dense locomotion shaping, annealed");
    config::section(v, "select", select, "checkpoint selection against a fixed reference set");
    config::section(v, "methods", methods, "safe-RL baseline settings");
  }
};

// A resolved config's YAML as stage-2 runs are keyed (the experiment's stage
// hash, the trainer's resume check): keys added after runs existed are left
// out while at their default (train.pool.sampling: pfsp, train.ppo.shards: 1),
// so runs cached or interrupted before those keys existed stay valid.
inline std::string without_new_defaults(const std::string& yaml) {
  std::string out;
  size_t at = 0;
  while (at < yaml.size()) {
    size_t end = yaml.find('\n', at);
    end = end == std::string::npos ? yaml.size() : end + 1;
    const std::string_view line(yaml.data() + at, end - at);
    const size_t ind = line.find_first_not_of(' ');
    auto is = [&](std::string_view key_value) {
      if (ind == std::string_view::npos || line.compare(ind, key_value.size(), key_value) != 0) return false;
      const size_t after = ind + key_value.size();
      return after == line.size() || line[after] == ' ' || line[after] == '\n' || line[after] == '#';
    };
    if (!is("sampling: pfsp") && !is("shards: 1")) out.append(line);
    at = end;
  }
  return out;
}

}  // namespace s2c::ppo
