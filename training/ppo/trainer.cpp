#include "training/ppo/trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "backend/base/blob.h"
#include "backend/base/csv.h"
#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "backend/base/progress.h"
#include "backend/base/thread_pool.h"
#include "backend/dist/dist.h"
#include "backend/dist/shards.h"
#include "backend/filter/learned.h"
#include "backend/nn/distributions.h"
#include "backend/nn/parallel.h"
#include "backend/sim/controllers.h"
#include "backend/sim/observation.h"
#include "backend/sim/vec_env.h"
#include "training/arena/arena.h"
#include "training/ppo/agent.h"
#include "training/ppo/filter_hook.h"
#include "training/ppo/gae.h"
#include "training/ppo/pool.h"
#include "training/ppo/trainer_impl.h"
#include "training/ppo/update.h"
#include "training/safe/method.h"

namespace s2c::ppo {
namespace detail {
namespace {

namespace fs = std::filesystem;
using Eigen::Map;
using Eigen::MatrixXf;
using Eigen::VectorXf;

// The random streams of shard j: shard 0 uses the run's own (so shards = 1 is
// the single-process trainer), shard j > 0 streams derived from them and j.
uint64_t shard_seed(uint64_t seed, int j) { return j == 0 ? seed : derive_seed(seed, 0x5348415244ull, uint64_t(j)); }

// The statistics a RunningNormalizer::update of `batch` merges, computed the
// same way (so merging them gives the same bits as update()).
void put_moments(BlobWriter& w, const Eigen::Ref<const MatrixXf>& batch) {
  const Eigen::Index D = batch.rows();
  w.put<double>(double(batch.cols()));
  Eigen::VectorXd mb = Eigen::VectorXd::Zero(D), vb = Eigen::VectorXd::Zero(D);
  if (batch.cols() > 0) {
    const Eigen::MatrixXd x = batch.cast<double>();
    const double nb = double(x.cols());
    mb = x.rowwise().sum() / nb;
    vb = (x.colwise() - mb).array().square().rowwise().sum() / nb;
  }
  w.put_array(mb.data(), size_t(D));
  w.put_array(vb.data(), size_t(D));
}
void merge_moments(BlobReader& r, nn::RunningNormalizer& norm) {
  const double nb = r.get<double>();
  Eigen::VectorXd mb(norm.dim()), vb(norm.dim());
  r.get_array(mb.data(), size_t(mb.size()));
  r.get_array(vb.data(), size_t(vb.size()));
  norm.merge(nb, mb, vb);
}

// One finished episode's outcome for one seat (what the statistics and the
// pool's win table need), as it travels between ranks.
struct Outcome {
  double score, ret, safe, cost, steps, interventions;
  int64_t member;
  int32_t pool_seat, pad;
};

// A snapshot the selection considers.
struct Candidate {
  int64_t iteration = 0;
  std::string file;
  double selfplay = 0;  // the training window's payoff (index.csv)
  std::shared_ptr<const policy::TaskPolicy> policy;
};

}  // namespace

// ------------------------------------------------------------ setup
Trainer::Trainer(const TrainSetup& setup)
    : setup_(setup), config_(setup.train), ppo_config_(setup.train.ppo), out_dir_(setup.out_dir),
      threads_(ppo_config_.threads),
      opponent_pool_(setup.train.pool.prior, setup.train.pool.sampling == "uniform"),
      shard_group_(setup.data_parallel, setup.train.ppo.shards, "train.ppo.shards") {
  check_players();
  num_shards_ = ppo_config_.shards;
  if (ppo_config_.num_envs % num_shards_ != 0)
    throw InputError(bad_value("config", "train.ppo.shards", std::to_string(num_shards_),
                               "must divide train.ppo.num_envs (" + std::to_string(ppo_config_.num_envs) +
                                   "): every shard plays num_envs / shards games"));
  nn::set_threads(ppo_config_.threads);
  world_ = sim::World::build(setup.sim, setup.rules);
  for (int p = 0; p < 2; ++p) method_[p] = safe::make_method(config_.method, config_.methods);
  num_envs_ = ppo_config_.num_envs;
  rollout_steps_ = ppo_config_.rollout_steps;
  make_shards();
  if (method_[0]->filtered()) load_filters();
  for (int p = 0; p < 2; ++p)
    if (frozen_seat_[p]) load_frozen(p);
  make_agents();
  seed_shards();
  use_pool_ = learner_[0] && learner_[1] && setup.train.pool.prob > 0;
}

// train.players (and the scripted references of train.select) name known seats.
void Trainer::check_players() {
  if (config_.players.size() != 2)
    throw InputError(bad_value("config", "train.players", std::to_string(config_.players.size()) + " entries",
                               "expected two: [learn|STRATEGY, learn|STRATEGY]"));
  for (int p = 0; p < 2; ++p) {
    learner_[p] = config_.players[p] == "learn";
    frozen_seat_[p] = config_.players[p] == "frozen";
    if (frozen_seat_[p] && setup_.frozen[size_t(p)].checkpoint.empty())
      throw InputError(bad_value("config", "train.players", "frozen",
                                 "a frozen seat needs a policy checkpoint (s2c exploit --against)"));
    if (!learner_[p] && !frozen_seat_[p]) sim::make_strategy(config_.players[p]);  // validates the name
  }
  for (const auto& name : config_.select.scripted)
    if (name != "default") {
      try {
        sim::make_strategy(name);
      } catch (const std::exception&) {
        throw InputError(bad_value("config", "train.select.scripted", name,
                                   "a scripted strategy name or 'default'"));
      }
    }
  if (!learner_[0] && !learner_[1])
    throw InputError("config: train.players: at least one seat must be 'learn'");
}

// The shards of this rank, each with its games.
void Trainer::make_shards() {
  const uint64_t seed = uint64_t(config_.seed);
  const int per = ppo_config_.num_envs / num_shards_;
  for (int k = 0; k < shard_group_.local_shards(); ++k) {
    auto sh = std::make_unique<Shard>();
    sh->id = shard_group_.first_shard() + k;
    sh->first = sh->id * per;
    sh->envs = std::make_unique<sim::VecEnv>(world_, per, shard_seed(derive_seed(seed, 6), sh->id), &threads_,
                                             method_[0]->env_options());
    sh->n = sh->envs->num_envs();
    shards_.push_back(std::move(sh));
  }
}

// The learners' networks (one stream for both seats, seat 0 first).
void Trainer::make_agents() {
  const uint64_t seed = uint64_t(config_.seed);
  Rng init(derive_seed(seed, 1));
  const sim::VecEnv& envs0 = *shards_[0]->envs;
  for (int p = 0; p < 2; ++p) {
    obs_dim_[p] = envs0.policy_obs_dim(p);
    act_dim_[p] = envs0.action_dim(p);
    if (learner_[p]) agent_[p] = Agent(obs_dim_[p], act_dim_[p], ppo_config_, method_[p]->uses_cost_critic(), init);
  }
}

// Every shard's scripted opponents, random streams and per-game state.
void Trainer::seed_shards() {
  const uint64_t seed = uint64_t(config_.seed);
  for (auto& shp : shards_) {
    Shard& sh = *shp;
    for (int p = 0; p < 2; ++p) {
      if (!learner_[p] && !frozen_seat_[p])
        sh.scripted[p] = sim::make_controller(config_.players[p], sh.n, shard_seed(derive_seed(seed, 7, p), sh.id));
      sh.rng_act[p] = Rng(shard_seed(derive_seed(seed, 2, p), sh.id));
      sh.rng_update[p] = Rng(shard_seed(derive_seed(seed, 5, p), sh.id));
      sh.actions[p].assign(size_t(sh.n) * act_dim_[p], 0.f);
      sh.ep_ret[p].assign(size_t(sh.n), 0.0);
      sh.disc_ret[p].assign(size_t(sh.n), 0.0);
      sh.disc_ret_sample[p].assign(size_t(sh.n), 0.f);
      sh.bootstrap[p].assign(size_t(sh.n), 0.f);
      alloc_buffers(sh, p);
    }
    sh.rng_pool = Rng(shard_seed(derive_seed(seed, 3), sh.id));
    for (int i = 0; i < sh.n; ++i) sh.rng_mode.emplace_back(derive_seed(seed, 4, uint64_t(sh.first + i)));
    sh.mode.assign(size_t(sh.n), EnvMode{});
  }
}

void Trainer::load_filters() {
  std::string dir = config_.filter;
  if (dir.empty())
    throw InputError("config: train.filter is empty: method s2c trains inside a stage-1 filter "
                     "(run `s2c synthesize` first and pass --filter DIR)");
  const sim::VecEnv& envs0 = *shards_[0]->envs;
  for (int p = 0; p < 2; ++p) {
    // The filter must be the ego's (robot, observation layout); its adversary
    // may model the opponent with another motion model (synthesis.opponent_model).
    filter::FilterMeta want;
    want.robot = setup_.sim.player(p);
    want.obs_dim = envs0.filter_obs_dim(p);
    want.act_dim = envs0.action_dim(p);
    std::shared_ptr<const filter::SafetyFilter> f = filter::load_filter(dir, setup_.filter, want);
    for (auto& sh : shards_) sh->hook[p] = std::make_unique<FilterHook>(f, sh->n, threads_.size());
    filter_[p] = f;
  }
}

// A frozen seat: its policy (the tournament's loader) and, when given, its
// filter (the deployment's loader) in place of the method's filter.
void Trainer::load_frozen(int p) {
  const FrozenSeat& fs = setup_.frozen[size_t(p)];
  const std::string seat = "seat" + std::to_string(p);
  const sim::VecEnv& envs0 = *shards_[0]->envs;
  auto ck = nn::Checkpoint::load(fs.checkpoint);
  if (!ck.has(seat + "/dims"))
    throw InputError(bad_value(fs.checkpoint, "entry", seat, "a task policy for seat " + std::to_string(p)));
  auto pol = std::make_shared<const policy::TaskPolicy>(policy::TaskPolicy::load(ck, seat));
  policy::PolicyMeta want;
  want.robot = setup_.sim.player(p);
  want.variant = setup_.rules.variant;
  want.player = p;
  want.obs_dim = envs0.policy_obs_dim(p);
  want.act_dim = envs0.action_dim(p);
  pol->check_compatible(want, fs.checkpoint);
  arena::Player& fp = frozen_[size_t(p)];
  fp.label = "frozen seat" + std::to_string(p);
  fp.policy = pol;
  fp.deterministic = fs.deterministic;
  fp.filter = nullptr;
  for (auto& sh : shards_) sh->hook[p].reset();
  if (!fs.filter.empty()) {
    filter::FilterMeta fw;
    fw.robot = setup_.sim.player(p);
    fw.obs_dim = envs0.filter_obs_dim(p);
    fw.act_dim = envs0.action_dim(p);
    fp.filter = filter::load_filter(fs.filter, setup_.filter, fw);
    for (auto& sh : shards_) sh->hook[p] = std::make_unique<FilterHook>(fp.filter, sh->n, threads_.size());
  }
  filter_[p] = fp.filter;
}

void Trainer::alloc_buffers(Shard& sh, int p) {
  const size_t TN = size_t(rollout_steps_) * sh.n;
  RolloutBuffer& b = sh.rollout[p];
  b.obs.assign(TN * obs_dim_[p], 0.f);
  b.raw.assign(TN * obs_dim_[p], 0.f);
  b.act.assign(TN * act_dim_[p], 0.f);
  for (auto* v : {&b.logp, &b.val, &b.cval, &b.rew, &b.cost, &b.done, &b.mask}) v->assign(TN, 0.f);
}

void Trainer::fresh_start() {
  iteration_ = 0;
  env_steps_ = 0;
  elapsed_ = 0;
  if (shard_group_.root()) {
    write_file_atomic(out_dir_ + "/config.yaml", setup_.config_yaml);
    for (const char* f : {"/log.csv", "/checkpoints/index.csv", "/train.json"})
      if (file_exists(out_dir_ + f)) fs::remove(out_dir_ + f);
  }
  for (auto& sh : shards_)
    for (int i = 0; i < sh->n; ++i) new_mode(*sh, i);
  if (setup_.save_initial && shard_group_.root()) {
    nn::Checkpoint ck;
    for (int p = 0; p < 2; ++p)
      if (learner_[p]) agent_[p].policy(meta(p, 0)).save(ck, "seat" + std::to_string(p));
    ck.save(out_dir_ + "/initial.ckpt");
  }
  if (ppo_config_.stagger_starts) {
    const int steps = setup_.rules.episode_steps();
    for (auto& sh : shards_) {
      Rng r(shard_seed(derive_seed(uint64_t(config_.seed), 8), sh->id));
      for (int i = 0; i < sh->n; ++i) sh->envs->env(i).set_clock(int(r.below(uint64_t(steps))));
      sh->envs->refresh_observations();
    }
  }
  env_steps_at_start_ = 0;
}

// ------------------------------------------------------------ the loop
// The loop: one iteration, its log row, its snapshot or resume state; an
// early stop (stop_after) returns with the state saved.
TrainSummary Trainer::run() {
  start_or_resume();
  const int64_t total = ppo_config_.iterations;
  Progress prog("train " + config_.method + " seed " + std::to_string(config_.seed), long(total), "it");
  auto t0 = std::chrono::steady_clock::now();
  const double elapsed0 = elapsed_;
  for (; iteration_ < total; ++iteration_) {
    iterate();
    elapsed_ = elapsed0 + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (shard_group_.root()) log_row();
    const bool stop = setup_.stop_after > 0 && iteration_ + 1 == setup_.stop_after && iteration_ + 1 < total;
    checkpoint(iteration_ + 1, stop);
    prog.update(long(iteration_ + 1), progress_metrics(), double(env_steps_ - env_steps_at_start_),
                "steps");
    if (stop) {
      ++iteration_;
      return stopped_early();
    }
  }
  prog.finish();
  return finish();
}

// ------------------------------------------------------------ one iteration
// One iteration: every game's rollout, then per learning seat its advantages
// and its update, then the opponent pool's new members.
void Trainer::iterate() {
  begin_iteration();
  collect_rollout();
  for (int p = 0; p < 2; ++p)
    if (learner_[p]) update(p, advantage_batches(p));
  if (use_pool_ && (iteration_ + 1) % config_.pool.add_every == 0) grow_pool();
}

// This iteration's learning rate and shaping (annealed), and fresh statistics.
void Trainer::begin_iteration() {
  const double frac = double(iteration_) / double(ppo_config_.iterations);
  learning_rate_ = ppo_config_.anneal_lr ? ppo_config_.lr * (1.0 - frac) : ppo_config_.lr;
  shaping_factor_ = config_.shaping.factor(frac);
  for (int p = 0; p < 2; ++p) iter_stats_[p].clear();
}

// rollout_steps control steps of every game: the learners' observations
// normalized, every seat's action, one step, its rewards recorded.
void Trainer::collect_rollout() {
  for (int t = 0; t < rollout_steps_; ++t) {
    update_normalizers();
    for (auto& shp : shards_) {
      Shard& sh = *shp;
      choose_actions(sh, t);
      std::array<sim::ActionHook*, 2> hooks = {sh.hook[0].get(), sh.hook[1].get()};
      sh.envs->step({sh.actions[0].data(), sh.actions[1].data()}, hooks);
    }
    env_steps_ += num_envs_;
    record_step(t);
    for (auto& shp : shards_)
      for (int p = 0; p < 2; ++p)
        if (shp->scripted[p]) shp->scripted[p]->after_step(*shp->envs);
  }
}

// Every seat's actions in one shard: a learner samples its policy, a frozen
// seat plays its checkpoint, a scripted seat its strategy, and the games
// against a pool member play that member's.
void Trainer::choose_actions(Shard& sh, int t) {
  for (int p = 0; p < 2; ++p) {
    if (learner_[p]) act_learner(sh, p, t);
    else if (frozen_seat_[p]) act_frozen(sh, p);
    else sh.scripted[p]->act(*sh.envs, p, sh.actions[p].data());
    if (use_pool_) act_pool(sh, p);
  }
}

// Whether seat p's learner plays game i (not a pool member in its place).
bool Trainer::controls(const Shard& sh, int p, int i) const {
  return learner_[p] && sh.mode[size_t(i)].pool_seat != p;
}

void Trainer::new_mode(Shard& sh, int i) {
  EnvMode m;
  Rng& r = sh.rng_mode[size_t(i)];
  if (use_pool_ && r.uniform() < config_.pool.prob) {
    int seat = r.uniform() < 0.5 ? 0 : 1;
    if (!opponent_pool_.empty(seat)) {
      m.pool_seat = seat;
      m.member = opponent_pool_.sample(seat, r);
    }
  }
  sh.mode[size_t(i)] = m;
}

// The observation normalizers follow every step (gym's NormalizeObservation,
// as CleanRL): each shard's controlled observations, merged in shard order.
void Trainer::update_normalizers() {
  if (!learner_[0] && !learner_[1]) return;
  std::vector<std::string> mine;
  for (auto& shp : shards_) {
    const Shard& sh = *shp;
    BlobWriter w;
    for (int p = 0; p < 2; ++p) {
      if (!learner_[p]) continue;
      Map<const MatrixXf> raw(sh.envs->policy_obs(p), obs_dim_[p], sh.n);
      int n = 0;
      for (int i = 0; i < sh.n; ++i) n += controls(sh, p, i);
      if (n == sh.n) {
        put_moments(w, raw);
        continue;
      }
      MatrixXf sel(raw.rows(), n);
      for (int i = 0, j = 0; i < sh.n; ++i)
        if (controls(sh, p, i)) sel.col(j++) = raw.col(i);
      put_moments(w, sel);
    }
    mine.push_back(w.take());
  }
  for (const std::string& m : shard_group_.gather(std::move(mine))) {
    BlobReader r(m);
    for (int p = 0; p < 2; ++p)
      if (learner_[p]) merge_moments(r, agent_[p].norm);
  }
}

void Trainer::act_learner(Shard& sh, int p, int t) {
  RolloutBuffer& b = sh.rollout[p];
  Agent& ag = agent_[p];
  const int D = obs_dim_[p], A = act_dim_[p], n = sh.n;
  const size_t off = size_t(t) * n;
  Map<const MatrixXf> raw(sh.envs->policy_obs(p), D, n);
  Map<MatrixXf>(b.raw.data() + off * D, D, n) = raw;
  Map<MatrixXf> X(b.obs.data() + off * D, D, n);
  ag.norm.normalize(raw, X);
  const MatrixXf& mean = ag.actor.forward(X, workspace_);
  Map<MatrixXf> a(b.act.data() + off * A, A, n);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < A; ++k) a(k, i) = mean(k, i) + std::exp(ag.log_std[k]) * float(sh.rng_act[p].normal());
  Eigen::RowVectorXf lp = nn::DiagGaussian::log_prob(mean, ag.log_std, a);
  const MatrixXf& v = ag.critic.forward(X, workspace_);
  for (int i = 0; i < n; ++i) {
    b.logp[off + i] = lp[i];
    b.val[off + i] = v(0, i);
    b.mask[off + i] = controls(sh, p, i) ? 1.f : 0.f;
  }
  if (ag.has_cost_critic) {
    const MatrixXf& cv = ag.cost_critic.forward(X, workspace_);
    for (int i = 0; i < n; ++i) b.cval[off + i] = cv(0, i);
  }
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < A; ++k) sh.actions[p][size_t(i) * A + k] = std::clamp(a(k, i), -1.f, 1.f);
}

void Trainer::act_frozen(Shard& sh, int p) {
  const arena::Player& fp = frozen_[size_t(p)];
  const int D = obs_dim_[p], A = act_dim_[p], n = sh.n;
  MatrixXf a;
  fp.policy->act(Map<const MatrixXf>(sh.envs->policy_obs(p), D, n), fp.deterministic, &sh.rng_act[p], a, workspace_);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < A; ++k) sh.actions[p][size_t(i) * A + k] = a(k, i);
}

void Trainer::act_pool(Shard& sh, int seat) {
  std::map<int64_t, std::vector<int>> groups;
  for (int i = 0; i < sh.n; ++i)
    if (sh.mode[size_t(i)].pool_seat == seat) groups[sh.mode[size_t(i)].member].push_back(i);
  const int D = obs_dim_[seat], A = act_dim_[seat];
  for (auto& [id, envs] : groups) {
    MatrixXf obs(D, envs.size());
    for (size_t j = 0; j < envs.size(); ++j)
      obs.col(Eigen::Index(j)) = Map<const VectorXf>(sh.envs->policy_obs(seat) + size_t(envs[j]) * D, D);
    MatrixXf a;
    opponent_pool_.member(seat, id).policy.act(obs, false, &sh.rng_pool, a, workspace_);
    for (size_t j = 0; j < envs.size(); ++j)
      for (int k = 0; k < A; ++k) sh.actions[seat][size_t(envs[j]) * A + k] = a(k, Eigen::Index(j));
  }
}

double Trainer::value_of(int p, const float* raw_obs, bool cost) {
  Agent& ag = agent_[p];
  VectorXf x(obs_dim_[p]);
  ag.norm.normalize(Map<const MatrixXf>(raw_obs, obs_dim_[p], 1), Map<MatrixXf>(x.data(), obs_dim_[p], 1));
  const nn::Mlp& net = cost ? ag.cost_critic : ag.critic;
  return net.forward(x, workspace_)(0, 0);
}

// One step's rewards, costs and finished episodes: into the rollout buffers
// (rewards scaled by every shard's return statistics), the statistics windows
// and the pool's win table; the finished games draw their next opponents.
void Trainer::record_step(int t) {
  std::vector<std::string> mine;
  for (auto& shp : shards_) {
    BlobWriter w;
    record_rewards(*shp, t, w);
    put_finished(*shp, w);
    mine.push_back(w.take());
  }
  std::vector<std::string> all = shard_group_.gather(std::move(mine));
  std::vector<BlobReader> rd;
  for (const std::string& m : all) rd.emplace_back(m);
  if (ppo_config_.norm_reward) scale_rewards(t, rd);
  add_bootstraps(t);
  record_finished(rd);
}

// The learners' shaped, method-made rewards and costs of step t in one shard
// (before scaling); `w` gets the moments of their discounted returns.
void Trainer::record_rewards(Shard& sh, int t, BlobWriter& w) {
  const float gamma = float(ppo_config_.gamma);
  const size_t off = size_t(t) * sh.n;
  for (int p = 0; p < 2; ++p) {
    if (!learner_[p]) continue;
    RolloutBuffer& b = sh.rollout[p];
    const float* r = sh.envs->reward(p);
    const float* c = sh.envs->cost(p);
    const float* pr = sh.envs->progress(p);
    const float* po = sh.envs->progress(1 - p);
    for (int i = 0; i < sh.n; ++i) {
      double rew = r[i] + shaping_factor_ * (pr[i] - po[i]);
      rew = method_[p]->reward(rew, c[i]);
      sh.ep_ret[p][size_t(i)] += rew;
      if (ppo_config_.norm_reward) {
        sh.disc_ret[p][size_t(i)] = sh.disc_ret[p][size_t(i)] * ppo_config_.gamma + rew;
        sh.disc_ret_sample[p][size_t(i)] = float(sh.disc_ret[p][size_t(i)]);
      }
      double cost = c[i];
      sh.bootstrap[p][size_t(i)] = 0.f;
      if (sh.envs->truncated()[i]) {
        // A truncated episode did not end: bootstrap from its final observation
        // (in the critic's units, added after reward scaling).
        const float* fo = sh.envs->final_policy_obs(p) + size_t(i) * obs_dim_[p];
        sh.bootstrap[p][size_t(i)] = float(gamma * value_of(p, fo, false));
        if (agent_[p].has_cost_critic) cost += gamma * value_of(p, fo, true);
      }
      b.rew[off + i] = float(rew);
      b.cost[off + i] = float(cost);
      b.done[off + i] = sh.envs->done()[i] ? 1.f : 0.f;
    }
    // gym's NormalizeReward: the running std of the discounted return of
    // the games this learner controls (every shard's, merged in order).
    if (ppo_config_.norm_reward) {
      int n = 0;
      for (int i = 0; i < sh.n; ++i) n += controls(sh, p, i);
      MatrixXf sel(1, n);
      for (int i = 0, j = 0; i < sh.n; ++i)
        if (controls(sh, p, i)) sel(0, j++) = sh.disc_ret_sample[p][size_t(i)];
      put_moments(w, sel);
    }
  }
}

// The episodes that ended in one shard's step, in its order.
void Trainer::put_finished(const Shard& sh, BlobWriter& w) const {
  const auto& fin = sh.envs->finished();
  w.put<uint64_t>(fin.size());
  for (const auto& [i, sum] : fin) {
    const EnvMode m = sh.mode[size_t(i)];
    w.put<int32_t>(i);
    for (int p = 0; p < 2; ++p) {
      const bool ctl = controls(sh, p, i);
      w.put<uint8_t>(ctl);
      if (!ctl) continue;
      const auto& v = sum.verdict;
      Outcome o{};
      o.score = v.winner == p ? 1.0 : v.winner < 0 ? 0.5 : 0.0;
      o.ret = sh.ep_ret[p][size_t(i)];
      o.safe = sum.violated[p] ? 0 : 1;
      o.cost = sum.violation_steps[p];
      o.steps = sum.steps;
      o.interventions = sum.interventions[p];
      o.pool_seat = m.pool_seat;
      o.member = m.member;
      w.put(o);
    }
  }
}

// Reward scales: every shard's return statistics in shard order, then each
// local shard's rewards of step t.
void Trainer::scale_rewards(int t, std::vector<BlobReader>& rd) {
  for (int p = 0; p < 2; ++p) {
    if (!learner_[p]) continue;
    for (size_t j = 0; j < rd.size(); ++j) merge_moments(rd[j], return_norm_[p]);
    const float inv = float(1.0 / std::sqrt(return_norm_[p].var()[0] + 1e-8));
    for (auto& shp : shards_) {
      const size_t off = size_t(t) * shp->n;
      for (int i = 0; i < shp->n; ++i) shp->rollout[p].rew[off + i] *= inv;
    }
  }
}

// The truncated games' bootstrap values join their (scaled) rewards; the
// discounted returns of the games that ended restart.
void Trainer::add_bootstraps(int t) {
  for (auto& shp : shards_) {
    Shard& sh = *shp;
    const size_t off = size_t(t) * sh.n;
    for (int p = 0; p < 2; ++p) {
      if (!learner_[p]) continue;
      for (int i = 0; i < sh.n; ++i) {
        sh.rollout[p].rew[off + i] += sh.bootstrap[p][size_t(i)];
        if (sh.envs->done()[i]) sh.disc_ret[p][size_t(i)] = 0.0;
      }
    }
  }
}

// Finished episodes, shard by shard: statistics and the pool's win table,
// and the next opponent of each game (drawn after its own shard's earlier
// episodes and every earlier shard's are recorded).
void Trainer::record_finished(std::vector<BlobReader>& rd) {
  for (size_t j = 0; j < rd.size(); ++j) {
    Shard* local = nullptr;
    for (auto& shp : shards_)
      if (size_t(shp->id) == j) local = shp.get();
    const uint64_t nf = rd[j].get<uint64_t>();
    for (uint64_t e = 0; e < nf; ++e) {
      const int i = rd[j].get<int32_t>();
      for (int p = 0; p < 2; ++p) {
        if (!rd[j].get<uint8_t>()) continue;
        const Outcome o = rd[j].get<Outcome>();
        for (SeatStats* st : {&iter_stats_[p], &window_stats_[p]}) {
          st->episodes += 1;
          st->ret += o.ret;
          st->score += o.score;
          st->safe += o.safe;
          st->cost += o.cost;
          st->steps += o.steps;
          st->interventions += o.interventions;
          if (o.pool_seat >= 0) {
            st->pool_episodes += 1;
            st->pool_score += o.score;
          } else if (learner_[1 - p]) {
            st->self_episodes += 1;
            st->self_payoff += 2 * o.score - 1;
          }
        }
        if (o.pool_seat >= 0) opponent_pool_.record(o.pool_seat, o.member, o.score);
      }
      if (local) {
        for (int p = 0; p < 2; ++p) local->ep_ret[p][size_t(i)] = 0;
        new_mode(*local, i);
      }
    }
  }
}

// GAE over each shard's rollout of seat p (and over its costs, with a cost
// critic): the samples the learner controlled, one batch per shard.
std::vector<Batch> Trainer::advantage_batches(int p) {
  Agent& ag = agent_[p];
  const int D = obs_dim_[p], A = act_dim_[p];
  std::vector<Batch> batches(shards_.size());
  for (size_t s = 0; s < shards_.size(); ++s) {
    Shard& sh = *shards_[s];
    RolloutBuffer& b = sh.rollout[p];
    const int n = sh.n;
    const size_t TN = size_t(rollout_steps_) * n;
    // Bootstrap values of the observations after the last step.
    MatrixXf Xl(D, n);
    ag.norm.normalize(Map<const MatrixXf>(sh.envs->policy_obs(p), D, n), Xl);
    VectorXf last = ag.critic.forward(Xl, workspace_).row(0).transpose();
    std::vector<float> adv(TN), ret(TN), cadv(TN, 0.f), cret(TN, 0.f);
    compute_gae(rollout_steps_, n, b.rew.data(), b.val.data(), b.done.data(), last.data(), ppo_config_.gamma,
                ppo_config_.gae_lambda, adv.data(), ret.data());
    if (ag.has_cost_critic) {
      VectorXf clast = ag.cost_critic.forward(Xl, workspace_).row(0).transpose();
      compute_gae(rollout_steps_, n, b.cost.data(), b.cval.data(), b.done.data(), clast.data(), ppo_config_.gamma,
                  ppo_config_.gae_lambda, cadv.data(), cret.data());
    }
    // The samples this learner controlled.
    std::vector<size_t> idx;
    for (size_t k = 0; k < TN; ++k)
      if (b.mask[k] > 0) idx.push_back(k);
    Batch& batch = batches[s];
    const Eigen::Index B = Eigen::Index(idx.size());
    batch.obs.resize(D, B);
    batch.actions.resize(A, B);
    for (auto* v : {&batch.logp, &batch.values, &batch.returns, &batch.adv, &batch.cost_values,
                    &batch.cost_returns, &batch.cost_adv})
      v->resize(B);
    for (Eigen::Index j = 0; j < B; ++j) {
      size_t k = idx[size_t(j)];
      batch.obs.col(j) = Map<const VectorXf>(b.obs.data() + k * D, D);
      batch.actions.col(j) = Map<const VectorXf>(b.act.data() + k * A, A);
      batch.logp[j] = b.logp[k];
      batch.values[j] = b.val[k];
      batch.returns[j] = ret[k];
      batch.adv[j] = adv[k];
      batch.cost_values[j] = b.cval[k];
      batch.cost_returns[j] = cret[k];
      batch.cost_adv[j] = cadv[k];
    }
  }
  return batches;
}

// The method's once-per-iteration step on this iteration's costs, then the
// PPO update (sharded when the run is) of seat p on its batches.
void Trainer::update(int p, const std::vector<Batch>& batches) {
  Agent& ag = agent_[p];
  safe::IterationCosts costs;
  const SeatStats& st = iter_stats_[p];
  costs.episodes = int(st.episodes);
  costs.episode_cost = st.mean(st.cost, st.episodes);
  costs.mean_episode_length = st.mean(st.steps, st.episodes, 1.0);
  method_[p]->before_update(costs);
  if (num_shards_ == 1) {
    update_stats_[p] = ppo_update(ag, batches[0], ppo_config_, learning_rate_, *method_[p], costs,
                                  shards_[0]->rng_update[p]);
    return;
  }
  std::vector<ShardBatch> mine;
  for (size_t s = 0; s < shards_.size(); ++s) mine.push_back({&batches[s], &shards_[s]->rng_update[p]});
  const ShardExchange exchange = shard_group_.exchange();
  update_stats_[p] = ppo_update_sharded(ag, mine, ppo_config_, learning_rate_, *method_[p], costs, exchange);
}

// Snapshots of both learners join the pool; members no game still plays may leave it.
void Trainer::grow_pool() {
  // The members any game still plays (every shard's, in shard order).
  std::vector<std::string> mine;
  for (auto& shp : shards_) {
    std::vector<int64_t> used;
    for (auto& m : shp->mode)
      if (m.pool_seat >= 0) used.push_back(m.member);
    BlobWriter w;
    w.put_vector(used);
    mine.push_back(w.take());
  }
  std::vector<int64_t> in_use;
  for (const std::string& m : shard_group_.gather(std::move(mine))) {
    BlobReader r(m);
    std::vector<int64_t> used;
    r.get_vector(used);
    in_use.insert(in_use.end(), used.begin(), used.end());
  }
  for (int p = 0; p < 2; ++p) {
    opponent_pool_.add(p, agent_[p].policy(meta(p, iteration_ + 1)), iteration_ + 1);
    opponent_pool_.evict(p, size_t(config_.pool.max_size), in_use);
  }
}

// ------------------------------------------------------------ outputs
policy::PolicyMeta Trainer::meta(int p, int64_t iteration) const {
  policy::PolicyMeta m;
  m.method = config_.method;
  m.robot = setup_.sim.player(p);
  m.variant = setup_.rules.variant;
  m.player = p;
  m.iteration = iteration;
  return m;
}

std::vector<std::string> Trainer::log_header() const {
  std::vector<std::string> h = {"iteration", "env_steps", "time_s", "sps", "lr", "shaping",
                                "mean_return", "win_rate", "safe_rate", "intervention_rate"};
  for (int p = 0; p < 2; ++p) {
    std::string q = "p" + std::to_string(p) + "_";
    for (auto f : {"return", "win_rate", "win_rate_pool", "selfplay_payoff", "safe_rate",
                   "episode_cost", "intervention_rate", "episode_length", "episodes",
                   "policy_loss", "value_loss", "cost_value_loss", "entropy", "approx_kl",
                   "clipfrac", "grad_norm"})
      h.push_back(q + f);
    for (auto& [k, v] : method_[p]->metrics()) h.push_back(q + k);
    h.push_back("pool" + std::to_string(p) + "_size");
  }
  return h;
}

Trainer::Summary Trainer::summary() const {
  Summary m;
  int n = 0;
  for (int p = 0; p < 2; ++p) {
    if (!learner_[p]) continue;
    const SeatStats& s = iter_stats_[p];
    m.ret += s.mean(s.ret, s.episodes);
    m.win += s.mean(s.score, s.episodes, 0.5);
    m.safe += s.mean(s.safe, s.episodes, 1.0);
    m.interv += s.mean(s.interventions, s.steps);
    ++n;
  }
  for (double* x : {&m.ret, &m.win, &m.safe, &m.interv}) *x /= std::max(1, n);
  return m;
}

void Trainer::log_row() {
  if (!log_csv_) log_csv_ = std::make_unique<CsvAppender>(out_dir_ + "/log.csv", log_header());
  std::vector<std::string> r = {std::to_string(iteration_ + 1), std::to_string(env_steps_), fmt(elapsed_),
                                fmt(double(env_steps_ - env_steps_at_start_) /
                                    std::max(1e-9, elapsed_ - elapsed_at_start_)),
                                fmt(learning_rate_), fmt(shaping_factor_)};
  const Summary m = summary();
  for (double x : {m.ret, m.win, m.safe, m.interv}) r.push_back(fmt(x));
  for (int p = 0; p < 2; ++p) {
    const SeatStats& s = iter_stats_[p];
    const UpdateStats& u = update_stats_[p];
    for (double x : {s.mean(s.ret, s.episodes), s.mean(s.score, s.episodes, 0.5),
                     s.mean(s.pool_score, s.pool_episodes, 0.5), s.mean(s.self_payoff, s.self_episodes),
                     s.mean(s.safe, s.episodes, 1.0), s.mean(s.cost, s.episodes),
                     s.mean(s.interventions, s.steps), s.mean(s.steps, s.episodes), s.episodes,
                     u.policy_loss, u.value_loss, u.cost_value_loss, u.entropy, u.approx_kl,
                     u.clipfrac, u.grad_norm})
      r.push_back(fmt(x));
    for (auto& [k, v] : method_[p]->metrics()) r.push_back(fmt(v));
    r.push_back(std::to_string(opponent_pool_.size(p)));
  }
  log_csv_->row(r);
}

std::vector<std::pair<std::string, std::string>> Trainer::progress_metrics() const {
  std::vector<std::pair<std::string, std::string>> m;
  const Summary sm = summary();
  m.push_back({"ret", Progress::num(sm.ret)});
  m.push_back({use_pool_ ? "win vs pool" : "win", Progress::num(use_pool_ ? pool_win() : sm.win)});
  m.push_back({"safe", Progress::num(sm.safe)});
  if (shards_[0]->hook[0] || shards_[0]->hook[1]) m.push_back({"interv", Progress::num(sm.interv)});
  for (int p = 0; p < 2; ++p)
    if (learner_[p])
      for (auto& [k, v] : method_[p]->metrics())
        m.push_back({k + std::to_string(p), Progress::num(v)});
  return m;
}

double Trainer::pool_win() const {
  double s = 0, n = 0;
  for (int p = 0; p < 2; ++p) {
    s += iter_stats_[p].pool_score;
    n += iter_stats_[p].pool_episodes;
  }
  return n > 0 ? s / n : 0.5;
}

void Trainer::fill_dist(TrainSummary& s) const {
  s.ranks = shard_group_.size();
  s.shards = num_shards_;
  s.exchange_seconds = shard_group_.exchange_seconds();
}

TrainSummary Trainer::stopped_early() const {
  TrainSummary partial;
  partial.iterations = iteration_;
  partial.env_steps = env_steps_;
  partial.seconds = elapsed_;
  fill_dist(partial);
  return partial;
}

TrainSummary Trainer::finish() {
  TrainSummary sum;
  sum.iterations = iteration_;
  sum.env_steps = env_steps_;
  sum.seconds = elapsed_;
  sum.steps_per_second = double(env_steps_ - env_steps_at_start_) / std::max(1e-9, elapsed_ - elapsed_at_start_);
  sum.selected = out_dir_ + "/selected.ckpt";
  sum.complete = true;
  fill_dist(sum);
  if (!shard_group_.root()) return sum;  // rank 0 writes the outputs
  // Final and selected policies.
  nn::Checkpoint fin;
  for (int p = 0; p < 2; ++p)
    if (learner_[p]) agent_[p].policy(meta(p, iteration_)).save(fin, "seat" + std::to_string(p));
  fin.save(out_dir_ + "/final.ckpt");
  nn::Checkpoint sel;
  nlohmann::json selected = select_checkpoints(sel);
  sel.save(out_dir_ + "/selected.ckpt");
  nlohmann::json j = {{"method", config_.method}, {"seed", config_.seed}, {"iterations", iteration_},
                      {"env_steps", env_steps_}, {"seconds", elapsed_},
                      {"steps_per_second", sum.steps_per_second}, {"selected", selected}};
  write_file_atomic(out_dir_ + "/train.json", j.dump(2) + "\n");
  return sum;
}

// ------------------------------------------------------------ selection
// Picks each learning seat's snapshot into `sel` (train.select) and writes
// DIR/checkpoints/selection.csv (one row per candidate and reference).
nlohmann::json Trainer::select_checkpoints(nn::Checkpoint& sel) {
  const SelectConfig& sc = config_.select;
  auto rows = csv_parse(read_file(out_dir_ + "/checkpoints/index.csv"));
  std::array<std::vector<Candidate>, 2> cand;
  for (size_t r = 1; r < rows.size(); ++r) {
    if (rows[r].size() < 7) continue;
    const int p = std::stoi(rows[r][1]);
    if (p < 0 || p > 1 || !learner_[p]) continue;
    Candidate c;
    c.iteration = std::stoll(rows[r][0]);
    c.selfplay = std::stod(rows[r][2]);
    c.file = rows[r][6];
    auto ck = nn::Checkpoint::load(out_dir_ + "/checkpoints/" + c.file);
    c.policy = std::make_shared<const policy::TaskPolicy>(
        policy::TaskPolicy::load(ck, "seat" + std::to_string(p)));
    cand[size_t(p)].push_back(std::move(c));
  }
  std::string table = csv_line({"iteration", "seat", "reference", "games", "payoff"});
  nlohmann::json selected;
  for (int p = 0; p < 2; ++p) {
    if (!learner_[p] || cand[size_t(p)].empty()) continue;
    const int q = 1 - p;
    const auto& cp = cand[size_t(p)];
    // The fixed reference set of seat p.
    std::vector<arena::Player> refs;
    auto scripted_ref = [&](const std::string& name) {
      arena::Player r;
      r.label = name;
      r.scripted = name;
      refs.push_back(r);
    };
    if (frozen_seat_[q]) {
      refs.push_back(frozen_[size_t(q)]);
    } else if (!learner_[q]) {
      scripted_ref(config_.players[q]);
    } else {
      const auto& cq = cand[size_t(q)];
      const size_t C = cq.size(), S = std::min(size_t(sc.snapshots), C);
      for (size_t k = 0; k < S; ++k) {
        const Candidate& c = cq[(k + 1) * C / S - 1];
        arena::Player r;
        r.label = "seat" + std::to_string(q) + "@" + std::to_string(c.iteration);
        r.policy = c.policy;
        r.filter = filter_[q];
        r.deterministic = sc.deterministic;
        refs.push_back(r);
      }
      for (const auto& name : sc.scripted)
        scripted_ref(name == "default" ? sim::default_strategy(setup_.rules, q) : name);
    }
    size_t best = 0;
    double best_payoff = -1e300;
    const bool by_reference = sc.games > 0 && !refs.empty();
    for (size_t k = 0; k < cp.size(); ++k) {
      double payoff = cp[k].selfplay;
      if (by_reference) {
        arena::Player me;
        me.label = "candidate";
        me.policy = cp[k].policy;
        me.filter = filter_[p];
        me.deterministic = sc.deterministic;
        double sum = 0;
        for (size_t j = 0; j < refs.size(); ++j) {
          arena::MatchOptions mo;
          mo.games = sc.games;
          mo.parallel = sc.games;
          // The same start states for every candidate of this seat.
          mo.seed = derive_seed(derive_seed(uint64_t(config_.seed), 11, uint64_t(p)), uint64_t(j));
          auto res = p == 0 ? arena::play(world_, me, refs[j], mo, &threads_)
                            : arena::play(world_, refs[j], me, mo, &threads_);
          double s = 0;
          for (const auto& g : res) {
            const int w = g.summary.verdict.winner;
            s += w == p ? 1.0 : w < 0 ? 0.0 : -1.0;
          }
          sum += s;
          table += csv_line({std::to_string(cp[k].iteration), std::to_string(p), refs[j].label,
                             std::to_string(res.size()), fmt(s / double(std::max<size_t>(1, res.size())))});
        }
        payoff = sum / double(refs.size() * size_t(sc.games));
      }
      if (payoff > best_payoff) {  // ties: the earlier snapshot
        best_payoff = payoff;
        best = k;
      }
    }
    policy::TaskPolicy::load(nn::Checkpoint::load(out_dir_ + "/checkpoints/" + cp[best].file),
                             "seat" + std::to_string(p))
        .save(sel, "seat" + std::to_string(p));
    nlohmann::json j = {{"iteration", cp[best].iteration},
                        {"selfplay_payoff", cp[best].selfplay},
                        {"rule", by_reference ? "reference" : "selfplay"}};
    if (by_reference) {
      j["reference_payoff"] = best_payoff;
      nlohmann::json names = nlohmann::json::array();
      for (const auto& r : refs) names.push_back(r.label);
      j["references"] = names;
    }
    selected["seat" + std::to_string(p)] = j;
  }
  write_file_atomic(out_dir_ + "/checkpoints/selection.csv", table);
  return selected;
}

}  // namespace detail

TrainSummary train(const TrainSetup& setup) {
  detail::Trainer t(setup);
  return t.run();
}

bool read_summary(const std::string& dir, TrainSummary& out) {
  std::string path = dir + "/train.json";
  if (!file_exists(path)) return false;
  try {
    auto j = nlohmann::json::parse(read_file(path));
    out.iterations = j.at("iterations");
    out.env_steps = j.at("env_steps");
    out.seconds = j.at("seconds");
    out.steps_per_second = j.at("steps_per_second");
    out.selected = dir + "/selected.ckpt";
    out.complete = true;
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace s2c::ppo
