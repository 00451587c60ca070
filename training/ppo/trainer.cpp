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
#include "training/ppo/update.h"
#include "training/safe/method.h"

namespace s2c::ppo {
namespace {

namespace fs = std::filesystem;
using Eigen::Map;
using Eigen::MatrixXf;
using Eigen::VectorXf;

// Which seat of a game a pool member plays (-1: both seats are current learners).
struct EnvMode {
  int pool_seat = -1;
  int64_t member = 0;
};

// Per-seat sums over the episodes of one window (an iteration, or the span
// between two snapshots).
struct SeatStats {
  double episodes = 0, ret = 0, score = 0, pool_episodes = 0, pool_score = 0, self_episodes = 0,
         self_payoff = 0, safe = 0, cost = 0, steps = 0, interventions = 0;
  void clear() { *this = SeatStats{}; }
  double mean(double s, double n, double empty = 0) const { return n > 0 ? s / n : empty; }
};

std::string iter_name(int64_t it) {
  char b[32];
  std::snprintf(b, sizeof b, "iter_%06lld.ckpt", (long long)it);
  return b;
}

std::string fmt(double x) { return Progress::num(x, 4); }

class Trainer {
 public:
  explicit Trainer(const TrainSetup& s)
      : s_(s), tc_(s.train), pc_(s.train.ppo), dir_(s.out_dir), tpool_(pc_.threads),
        pool_(s.train.pool.prior, s.train.pool.sampling == "uniform") {
    if (tc_.players.size() != 2)
      throw InputError(bad_value("config", "train.players", std::to_string(tc_.players.size()) + " entries",
                                 "expected two: [learn|STRATEGY, learn|STRATEGY]"));
    for (int p = 0; p < 2; ++p) {
      learner_[p] = tc_.players[p] == "learn";
      frozen_seat_[p] = tc_.players[p] == "frozen";
      if (frozen_seat_[p] && s.frozen[size_t(p)].checkpoint.empty())
        throw InputError(bad_value("config", "train.players", "frozen",
                                   "a frozen seat needs a policy checkpoint (s2c exploit --against)"));
      if (!learner_[p] && !frozen_seat_[p]) sim::make_strategy(tc_.players[p]);  // validates the name
    }
    for (const auto& name : tc_.select.scripted)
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
    nn::set_threads(pc_.threads);
    world_ = sim::World::build(s.sim, s.rules);
    for (int p = 0; p < 2; ++p) method_[p] = safe::make_method(tc_.method, tc_.methods);
    const uint64_t seed = uint64_t(tc_.seed);
    ve_ = std::make_unique<sim::VecEnv>(world_, pc_.num_envs, derive_seed(seed, 6), &tpool_,
                                        method_[0]->env_options());
    N_ = ve_->num_envs();
    T_ = pc_.rollout_steps;
    if (method_[0]->filtered()) load_filters();
    for (int p = 0; p < 2; ++p)
      if (frozen_seat_[p]) load_frozen(p);
    Rng init(derive_seed(seed, 1));
    for (int p = 0; p < 2; ++p) {
      D_[p] = ve_->policy_obs_dim(p);
      A_[p] = ve_->action_dim(p);
      if (learner_[p])
        agent_[p] = Agent(D_[p], A_[p], pc_, method_[p]->uses_cost_critic(), init);
      else if (!frozen_seat_[p])
        scripted_[p] = sim::make_controller(tc_.players[p], N_, derive_seed(seed, 7, p));
      rng_act_[p] = Rng(derive_seed(seed, 2, p));
      rng_update_[p] = Rng(derive_seed(seed, 5, p));
      act_[p].assign(size_t(N_) * A_[p], 0.f);
      ep_ret_[p].assign(size_t(N_), 0.0);
      disc_ret_[p].assign(size_t(N_), 0.0);
      alloc_buffers(p);
    }
    rng_pool_ = Rng(derive_seed(seed, 3));
    ret_batch_.assign(size_t(N_), 0.f);
    boot_.assign(size_t(N_), 0.f);
    for (int i = 0; i < N_; ++i) rng_mode_.emplace_back(derive_seed(seed, 4, i));
    mode_.assign(size_t(N_), EnvMode{});
    use_pool_ = learner_[0] && learner_[1] && s.train.pool.prob > 0;
  }

  TrainSummary run() {
    make_dirs(dir_ + "/checkpoints");
    if (s_.resume && file_exists(dir_ + "/state.ckpt")) resume();
    else fresh_start();
    const int64_t total = pc_.iterations;
    Progress prog("train " + tc_.method + " seed " + std::to_string(tc_.seed), long(total), "it");
    auto t0 = std::chrono::steady_clock::now();
    const double elapsed0 = elapsed_;
    for (; it_ < total; ++it_) {
      iteration();
      elapsed_ = elapsed0 + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      log_row();
      const bool stop = s_.stop_after > 0 && it_ + 1 == s_.stop_after && it_ + 1 < total;
      if ((it_ + 1) % tc_.checkpoint_every == 0 || it_ + 1 == total) snapshot(it_ + 1);
      else if (stop)
        save_state(it_ + 1);
      prog.update(long(it_ + 1), progress_metrics(), double(env_steps_ - env_steps_at_start_),
                  "steps");
      if (stop) {
        ++it_;
        TrainSummary partial;
        partial.iterations = it_;
        partial.env_steps = env_steps_;
        partial.seconds = elapsed_;
        return partial;
      }
    }
    prog.finish();
    return finish();
  }

 private:
  // ------------------------------------------------------------ setup
  void load_filters() {
    std::string dir = tc_.filter;
    if (dir.empty())
      throw InputError("config: train.filter is empty: method s2c trains inside a stage-1 filter "
                       "(run `s2c synthesize` first and pass --filter DIR)");
    for (int p = 0; p < 2; ++p) {
      // The filter must be the ego's (robot, observation layout); its adversary
      // may model the opponent with another motion model (synthesis.opponent_model).
      filter::FilterMeta want;
      want.robot = s_.sim.player(p);
      want.obs_dim = ve_->filter_obs_dim(p);
      want.act_dim = ve_->action_dim(p);
      std::shared_ptr<const filter::SafetyFilter> f = filter::load_filter(dir, s_.filter, want);
      hook_[p] = std::make_unique<FilterHook>(f, N_, tpool_.size());
      filter_[p] = f;
    }
  }

  // A frozen seat: its policy (the tournament's loader) and, when given, its
  // filter (the deployment's loader) in place of the method's filter.
  void load_frozen(int p) {
    const FrozenSeat& fs = s_.frozen[size_t(p)];
    const std::string seat = "seat" + std::to_string(p);
    auto ck = nn::Checkpoint::load(fs.checkpoint);
    if (!ck.has(seat + "/dims"))
      throw InputError(bad_value(fs.checkpoint, "entry", seat, "a task policy for seat " + std::to_string(p)));
    auto pol = std::make_shared<const policy::TaskPolicy>(policy::TaskPolicy::load(ck, seat));
    policy::PolicyMeta want;
    want.robot = s_.sim.player(p);
    want.variant = s_.rules.variant;
    want.player = p;
    want.obs_dim = ve_->policy_obs_dim(p);
    want.act_dim = ve_->action_dim(p);
    pol->check_compatible(want, fs.checkpoint);
    arena::Player& fp = frozen_[size_t(p)];
    fp.label = "frozen seat" + std::to_string(p);
    fp.policy = pol;
    fp.deterministic = fs.deterministic;
    fp.filter = nullptr;
    hook_[p].reset();
    if (!fs.filter.empty()) {
      filter::FilterMeta fw;
      fw.robot = s_.sim.player(p);
      fw.obs_dim = ve_->filter_obs_dim(p);
      fw.act_dim = ve_->action_dim(p);
      fp.filter = filter::load_filter(fs.filter, s_.filter, fw);
      hook_[p] = std::make_unique<FilterHook>(fp.filter, N_, tpool_.size());
    }
    filter_[p] = fp.filter;
  }

  void act_frozen(int p) {
    const arena::Player& fp = frozen_[size_t(p)];
    const int D = D_[p], A = A_[p];
    MatrixXf a;
    fp.policy->act(Map<const MatrixXf>(ve_->policy_obs(p), D, N_), fp.deterministic, &rng_act_[p], a, ws_);
    for (int i = 0; i < N_; ++i)
      for (int k = 0; k < A; ++k) act_[p][size_t(i) * A + k] = a(k, i);
  }

  void alloc_buffers(int p) {
    const size_t TN = size_t(T_) * N_;
    Buf& b = buf_[p];
    b.obs.assign(TN * D_[p], 0.f);
    b.raw.assign(TN * D_[p], 0.f);
    b.act.assign(TN * A_[p], 0.f);
    for (auto* v : {&b.logp, &b.val, &b.cval, &b.rew, &b.cost, &b.done, &b.mask}) v->assign(TN, 0.f);
  }

  void fresh_start() {
    it_ = 0;
    env_steps_ = 0;
    elapsed_ = 0;
    write_file_atomic(dir_ + "/config.yaml", s_.config_yaml);
    for (const char* f : {"/log.csv", "/checkpoints/index.csv", "/train.json"})
      if (file_exists(dir_ + f)) fs::remove(dir_ + f);
    for (int i = 0; i < N_; ++i) new_mode(i);
    if (s_.save_initial) {
      nn::Checkpoint ck;
      for (int p = 0; p < 2; ++p)
        if (learner_[p]) agent_[p].policy(meta(p, 0)).save(ck, "seat" + std::to_string(p));
      ck.save(dir_ + "/initial.ckpt");
    }
    if (pc_.stagger_starts) {
      Rng r(derive_seed(uint64_t(tc_.seed), 8));
      const int steps = s_.rules.episode_steps();
      for (int i = 0; i < N_; ++i) ve_->env(i).set_clock(int(r.below(uint64_t(steps))));
      ve_->refresh_observations();
    }
    env_steps_at_start_ = 0;
  }

  // ------------------------------------------------------------ one iteration
  struct Buf {
    std::vector<float> obs, raw, act, logp, val, cval, rew, cost, done, mask;
  };

  bool controls(int p, int i) const { return learner_[p] && mode_[size_t(i)].pool_seat != p; }

  void new_mode(int i) {
    EnvMode m;
    if (use_pool_ && rng_mode_[size_t(i)].uniform() < tc_.pool.prob) {
      int seat = rng_mode_[size_t(i)].uniform() < 0.5 ? 0 : 1;
      if (!pool_.empty(seat)) {
        m.pool_seat = seat;
        m.member = pool_.sample(seat, rng_mode_[size_t(i)]);
      }
    }
    mode_[size_t(i)] = m;
  }

  void act_learner(int p, int t) {
    Buf& b = buf_[p];
    Agent& ag = agent_[p];
    const int D = D_[p], A = A_[p];
    const size_t off = size_t(t) * N_;
    Map<const MatrixXf> raw(ve_->policy_obs(p), D, N_);
    Map<MatrixXf>(b.raw.data() + off * D, D, N_) = raw;
    Map<MatrixXf> X(b.obs.data() + off * D, D, N_);
    // Running statistics follow every step (gym's NormalizeObservation, as
    // CleanRL): the observations this learner acts on update them first.
    update_normalizer(p, raw);
    ag.norm.normalize(raw, X);
    const MatrixXf& mean = ag.actor.forward(X, ws_);
    Map<MatrixXf> a(b.act.data() + off * A, A, N_);
    for (int i = 0; i < N_; ++i)
      for (int k = 0; k < A; ++k) a(k, i) = mean(k, i) + std::exp(ag.log_std[k]) * float(rng_act_[p].normal());
    Eigen::RowVectorXf lp = nn::DiagGaussian::log_prob(mean, ag.log_std, a);
    const MatrixXf& v = ag.critic.forward(X, ws_);
    for (int i = 0; i < N_; ++i) {
      b.logp[off + i] = lp[i];
      b.val[off + i] = v(0, i);
      b.mask[off + i] = controls(p, i) ? 1.f : 0.f;
    }
    if (ag.has_cost_critic) {
      const MatrixXf& cv = ag.cost_critic.forward(X, ws_);
      for (int i = 0; i < N_; ++i) b.cval[off + i] = cv(0, i);
    }
    for (int i = 0; i < N_; ++i)
      for (int k = 0; k < A; ++k) act_[p][size_t(i) * A + k] = std::clamp(a(k, i), -1.f, 1.f);
  }

  void act_pool(int seat) {
    std::map<int64_t, std::vector<int>> groups;
    for (int i = 0; i < N_; ++i)
      if (mode_[size_t(i)].pool_seat == seat) groups[mode_[size_t(i)].member].push_back(i);
    const int D = D_[seat], A = A_[seat];
    for (auto& [id, envs] : groups) {
      MatrixXf obs(D, envs.size());
      for (size_t j = 0; j < envs.size(); ++j)
        obs.col(Eigen::Index(j)) = Map<const VectorXf>(ve_->policy_obs(seat) + size_t(envs[j]) * D, D);
      MatrixXf a;
      pool_.member(seat, id).policy.act(obs, false, &rng_pool_, a, ws_);
      for (size_t j = 0; j < envs.size(); ++j)
        for (int k = 0; k < A; ++k) act_[seat][size_t(envs[j]) * A + k] = a(k, Eigen::Index(j));
    }
  }

  double value_of(int p, const float* raw_obs, bool cost) {
    Agent& ag = agent_[p];
    VectorXf x(D_[p]);
    ag.norm.normalize(Map<const MatrixXf>(raw_obs, D_[p], 1), Map<MatrixXf>(x.data(), D_[p], 1));
    const nn::Mlp& net = cost ? ag.cost_critic : ag.critic;
    return net.forward(x, ws_)(0, 0);
  }

  void iteration() {
    const double frac = double(it_) / double(pc_.iterations);
    lr_ = pc_.anneal_lr ? pc_.lr * (1.0 - frac) : pc_.lr;
    shaping_ = tc_.shaping.factor(frac);
    for (int p = 0; p < 2; ++p) iter_stats_[p].clear();
    for (int t = 0; t < T_; ++t) {
      for (int p = 0; p < 2; ++p) {
        if (learner_[p]) act_learner(p, t);
        else if (frozen_seat_[p]) act_frozen(p);
        else scripted_[p]->act(*ve_, p, act_[p].data());
        if (use_pool_) act_pool(p);
      }
      std::array<sim::ActionHook*, 2> hooks = {hook_[0].get(), hook_[1].get()};
      ve_->step({act_[0].data(), act_[1].data()}, hooks);
      env_steps_ += N_;
      record_step(t);
      for (int p = 0; p < 2; ++p)
        if (scripted_[p]) scripted_[p]->after_step(*ve_);
    }
    for (int p = 0; p < 2; ++p)
      if (learner_[p]) update(p);
    if (use_pool_ && (it_ + 1) % tc_.pool.add_every == 0) {
      std::vector<int64_t> in_use;
      for (auto& m : mode_)
        if (m.pool_seat >= 0) in_use.push_back(m.member);
      for (int p = 0; p < 2; ++p) {
        pool_.add(p, agent_[p].policy(meta(p, it_ + 1)), it_ + 1);
        pool_.evict(p, size_t(tc_.pool.max_size), in_use);
      }
    }
  }

  void record_step(int t) {
    const size_t off = size_t(t) * N_;
    const float gamma = float(pc_.gamma);
    for (int p = 0; p < 2; ++p) {
      if (!learner_[p]) continue;
      Buf& b = buf_[p];
      const float* r = ve_->reward(p);
      const float* c = ve_->cost(p);
      const float* pr = ve_->progress(p);
      const float* po = ve_->progress(1 - p);
      for (int i = 0; i < N_; ++i) {
        double rew = r[i] + shaping_ * (pr[i] - po[i]);
        rew = method_[p]->reward(rew, c[i]);
        ep_ret_[p][size_t(i)] += rew;
        if (pc_.norm_reward) {
          disc_ret_[p][size_t(i)] = disc_ret_[p][size_t(i)] * pc_.gamma + rew;
          ret_batch_[size_t(i)] = float(disc_ret_[p][size_t(i)]);
        }
        double cost = c[i];
        boot_[size_t(i)] = 0.f;
        if (ve_->truncated()[i]) {
          // A truncated episode did not end: bootstrap from its final observation
          // (in the critic's units, added after reward scaling).
          const float* fo = ve_->final_policy_obs(p) + size_t(i) * D_[p];
          boot_[size_t(i)] = float(gamma * value_of(p, fo, false));
          if (agent_[p].has_cost_critic) cost += gamma * value_of(p, fo, true);
        }
        b.rew[off + i] = float(rew);
        b.cost[off + i] = float(cost);
        b.done[off + i] = ve_->done()[i] ? 1.f : 0.f;
      }
      if (pc_.norm_reward) scale_rewards(p, off);
      for (int i = 0; i < N_; ++i) {
        b.rew[off + i] += boot_[size_t(i)];
        if (ve_->done()[i]) disc_ret_[p][size_t(i)] = 0.0;
      }
    }
    for (const auto& [i, sum] : ve_->finished()) {
      const EnvMode m = mode_[size_t(i)];
      for (int p = 0; p < 2; ++p) {
        if (!controls(p, i)) continue;
        const auto& v = sum.verdict;
        double score = v.winner == p ? 1.0 : v.winner < 0 ? 0.5 : 0.0;
        for (SeatStats* st : {&iter_stats_[p], &window_stats_[p]}) {
          st->episodes += 1;
          st->ret += ep_ret_[p][size_t(i)];
          st->score += score;
          st->safe += sum.violated[p] ? 0 : 1;
          st->cost += sum.violation_steps[p];
          st->steps += sum.steps;
          st->interventions += sum.interventions[p];
          if (m.pool_seat >= 0) {
            st->pool_episodes += 1;
            st->pool_score += score;
          } else if (learner_[1 - p]) {
            st->self_episodes += 1;
            st->self_payoff += 2 * score - 1;
          }
        }
        if (m.pool_seat >= 0) pool_.record(m.pool_seat, m.member, score);
      }
      for (int p = 0; p < 2; ++p) ep_ret_[p][size_t(i)] = 0;
      new_mode(i);
    }
  }

  void update(int p) {
    Buf& b = buf_[p];
    Agent& ag = agent_[p];
    const int D = D_[p], A = A_[p];
    const size_t TN = size_t(T_) * N_;
    // Bootstrap values of the observations after the last step.
    MatrixXf Xl(D, N_);
    ag.norm.normalize(Map<const MatrixXf>(ve_->policy_obs(p), D, N_), Xl);
    VectorXf last = ag.critic.forward(Xl, ws_).row(0).transpose();
    std::vector<float> adv(TN), ret(TN), cadv(TN, 0.f), cret(TN, 0.f);
    compute_gae(T_, N_, b.rew.data(), b.val.data(), b.done.data(), last.data(), pc_.gamma,
                pc_.gae_lambda, adv.data(), ret.data());
    if (ag.has_cost_critic) {
      VectorXf clast = ag.cost_critic.forward(Xl, ws_).row(0).transpose();
      compute_gae(T_, N_, b.cost.data(), b.cval.data(), b.done.data(), clast.data(), pc_.gamma,
                  pc_.gae_lambda, cadv.data(), cret.data());
    }
    // The samples this learner controlled.
    std::vector<size_t> idx;
    for (size_t k = 0; k < TN; ++k)
      if (b.mask[k] > 0) idx.push_back(k);
    Batch batch;
    const Eigen::Index B = Eigen::Index(idx.size());
    batch.obs.resize(D, B);
    batch.actions.resize(A, B);
    MatrixXf raw(D, B);
    for (auto* v : {&batch.logp, &batch.values, &batch.returns, &batch.adv, &batch.cost_values,
                    &batch.cost_returns, &batch.cost_adv})
      v->resize(B);
    for (Eigen::Index j = 0; j < B; ++j) {
      size_t k = idx[size_t(j)];
      batch.obs.col(j) = Map<const VectorXf>(b.obs.data() + k * D, D);
      raw.col(j) = Map<const VectorXf>(b.raw.data() + k * D, D);
      batch.actions.col(j) = Map<const VectorXf>(b.act.data() + k * A, A);
      batch.logp[j] = b.logp[k];
      batch.values[j] = b.val[k];
      batch.returns[j] = ret[k];
      batch.adv[j] = adv[k];
      batch.cost_values[j] = b.cval[k];
      batch.cost_returns[j] = cret[k];
      batch.cost_adv[j] = cadv[k];
    }
    safe::IterationCosts costs;
    const SeatStats& st = iter_stats_[p];
    costs.episodes = int(st.episodes);
    costs.episode_cost = st.mean(st.cost, st.episodes);
    costs.mean_episode_length = st.mean(st.steps, st.episodes, 1.0);
    method_[p]->before_update(costs);
    upd_[p] = ppo_update(ag, batch, pc_, lr_, *method_[p], costs, rng_update_[p]);
  }

  // gym's NormalizeReward: divide by the running std of the discounted return
  // of the games this learner controls.
  void scale_rewards(int p, size_t off) {
    int n = 0;
    for (int i = 0; i < N_; ++i) n += controls(p, i);
    MatrixXf sel(1, n);
    for (int i = 0, j = 0; i < N_; ++i)
      if (controls(p, i)) sel(0, j++) = ret_batch_[size_t(i)];
    ret_norm_[p].update(sel);
    const float inv = float(1.0 / std::sqrt(ret_norm_[p].var()[0] + 1e-8));
    for (int i = 0; i < N_; ++i) buf_[p].rew[off + i] *= inv;
  }

  void update_normalizer(int p, const Map<const MatrixXf>& raw) {
    int n = 0;
    for (int i = 0; i < N_; ++i) n += controls(p, i);
    if (n == N_) {
      agent_[p].norm.update(raw);
      return;
    }
    MatrixXf sel(raw.rows(), n);
    for (int i = 0, j = 0; i < N_; ++i)
      if (controls(p, i)) sel.col(j++) = raw.col(i);
    agent_[p].norm.update(sel);
  }

  // ------------------------------------------------------------ outputs
  policy::PolicyMeta meta(int p, int64_t iteration) const {
    policy::PolicyMeta m;
    m.method = tc_.method;
    m.robot = s_.sim.player(p);
    m.variant = s_.rules.variant;
    m.player = p;
    m.iteration = iteration;
    return m;
  }

  std::vector<std::string> log_header() const {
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

  // This iteration's return, win rate, safe rate and intervention rate,
  // averaged over the learning seats.
  struct Summary {
    double ret = 0, win = 0, safe = 0, interv = 0;
  };
  Summary summary() const {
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

  void log_row() {
    if (!log_) log_ = std::make_unique<CsvAppender>(dir_ + "/log.csv", log_header());
    std::vector<std::string> r = {std::to_string(it_ + 1), std::to_string(env_steps_), fmt(elapsed_),
                                  fmt(double(env_steps_ - env_steps_at_start_) / std::max(1e-9, elapsed_ - elapsed_at_start_)),
                                  fmt(lr_), fmt(shaping_)};
    const Summary m = summary();
    for (double x : {m.ret, m.win, m.safe, m.interv}) r.push_back(fmt(x));
    for (int p = 0; p < 2; ++p) {
      const SeatStats& s = iter_stats_[p];
      const UpdateStats& u = upd_[p];
      for (double x : {s.mean(s.ret, s.episodes), s.mean(s.score, s.episodes, 0.5),
                       s.mean(s.pool_score, s.pool_episodes, 0.5), s.mean(s.self_payoff, s.self_episodes),
                       s.mean(s.safe, s.episodes, 1.0), s.mean(s.cost, s.episodes),
                       s.mean(s.interventions, s.steps), s.mean(s.steps, s.episodes), s.episodes,
                       u.policy_loss, u.value_loss, u.cost_value_loss, u.entropy, u.approx_kl,
                       u.clipfrac, u.grad_norm})
        r.push_back(fmt(x));
      for (auto& [k, v] : method_[p]->metrics()) r.push_back(fmt(v));
      r.push_back(std::to_string(pool_.size(p)));
    }
    log_->row(r);
  }

  std::vector<std::pair<std::string, std::string>> progress_metrics() const {
    std::vector<std::pair<std::string, std::string>> m;
    const Summary sm = summary();
    m.push_back({"ret", Progress::num(sm.ret)});
    m.push_back({use_pool_ ? "win vs pool" : "win", Progress::num(use_pool_ ? pool_win() : sm.win)});
    m.push_back({"safe", Progress::num(sm.safe)});
    if (hook_[0] || hook_[1]) m.push_back({"interv", Progress::num(sm.interv)});
    for (int p = 0; p < 2; ++p)
      if (learner_[p])
        for (auto& [k, v] : method_[p]->metrics())
          m.push_back({k + std::to_string(p), Progress::num(v)});
    return m;
  }

  double pool_win() const {
    double s = 0, n = 0;
    for (int p = 0; p < 2; ++p) {
      s += iter_stats_[p].pool_score;
      n += iter_stats_[p].pool_episodes;
    }
    return n > 0 ? s / n : 0.5;
  }

  void snapshot(int64_t iteration) {
    nn::Checkpoint ck;
    for (int p = 0; p < 2; ++p)
      if (learner_[p]) agent_[p].policy(meta(p, iteration)).save(ck, "seat" + std::to_string(p));
    ck.save(dir_ + "/checkpoints/" + iter_name(iteration));
    CsvAppender idx(dir_ + "/checkpoints/index.csv",
                    {"iteration", "seat", "selfplay_payoff", "win_rate", "safe_rate", "episodes", "file"});
    for (int p = 0; p < 2; ++p) {
      if (!learner_[p]) continue;
      const SeatStats& s = window_stats_[p];
      // Self-play payoff when both seats learn; otherwise the score against the fixed opponent.
      double payoff = s.self_episodes > 0 ? s.self_payoff / s.self_episodes
                                          : s.mean(2 * s.score - s.episodes, s.episodes);
      idx.row({std::to_string(iteration), std::to_string(p), fmt(payoff), fmt(s.mean(s.score, s.episodes, 0.5)),
               fmt(s.mean(s.safe, s.episodes, 1.0)), fmt(s.episodes), iter_name(iteration)});
      window_stats_[p].clear();
    }
    save_state(iteration);
  }

  TrainSummary finish() {
    // Final and selected policies.
    nn::Checkpoint fin;
    for (int p = 0; p < 2; ++p)
      if (learner_[p]) agent_[p].policy(meta(p, it_)).save(fin, "seat" + std::to_string(p));
    fin.save(dir_ + "/final.ckpt");
    nn::Checkpoint sel;
    nlohmann::json selected = select_checkpoints(sel);
    sel.save(dir_ + "/selected.ckpt");
    TrainSummary sum;
    sum.iterations = it_;
    sum.env_steps = env_steps_;
    sum.seconds = elapsed_;
    sum.steps_per_second = double(env_steps_ - env_steps_at_start_) / std::max(1e-9, elapsed_ - elapsed_at_start_);
    sum.selected = dir_ + "/selected.ckpt";
    sum.complete = true;
    nlohmann::json j = {{"method", tc_.method}, {"seed", tc_.seed}, {"iterations", it_},
                        {"env_steps", env_steps_}, {"seconds", elapsed_},
                        {"steps_per_second", sum.steps_per_second}, {"selected", selected}};
    write_file_atomic(dir_ + "/train.json", j.dump(2) + "\n");
    return sum;
  }

  // ------------------------------------------------------------ selection
  struct Candidate {
    int64_t iteration = 0;
    std::string file;
    double selfplay = 0;  // the training window's payoff (index.csv)
    std::shared_ptr<const policy::TaskPolicy> policy;
  };

  // Picks each learning seat's snapshot into `sel` (train.select) and writes
  // DIR/checkpoints/selection.csv (one row per candidate and reference).
  nlohmann::json select_checkpoints(nn::Checkpoint& sel) {
    const SelectConfig& sc = tc_.select;
    auto rows = csv_parse(read_file(dir_ + "/checkpoints/index.csv"));
    std::array<std::vector<Candidate>, 2> cand;
    for (size_t r = 1; r < rows.size(); ++r) {
      if (rows[r].size() < 7) continue;
      const int p = std::stoi(rows[r][1]);
      if (p < 0 || p > 1 || !learner_[p]) continue;
      Candidate c;
      c.iteration = std::stoll(rows[r][0]);
      c.selfplay = std::stod(rows[r][2]);
      c.file = rows[r][6];
      auto ck = nn::Checkpoint::load(dir_ + "/checkpoints/" + c.file);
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
        scripted_ref(tc_.players[q]);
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
          scripted_ref(name == "default" ? sim::default_strategy(s_.rules, q) : name);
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
            mo.seed = derive_seed(derive_seed(uint64_t(tc_.seed), 11, uint64_t(p)), uint64_t(j));
            auto res = p == 0 ? arena::play(world_, me, refs[j], mo, &tpool_)
                              : arena::play(world_, refs[j], me, mo, &tpool_);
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
      policy::TaskPolicy::load(nn::Checkpoint::load(dir_ + "/checkpoints/" + cp[best].file),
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
    write_file_atomic(dir_ + "/checkpoints/selection.csv", table);
    return selected;
  }

  // ------------------------------------------------------------ resume
  // `completed`: iterations done (the resumed run starts with iteration `completed`).
  void save_state(int64_t completed) {
    nn::Checkpoint ck;
    std::vector<int64_t> head = {completed, env_steps_, N_, T_};
    ck.put_i64("trainer/head", head);
    ck.put_f64("trainer/elapsed", std::vector<double>{elapsed_});
    for (int p = 0; p < 2; ++p) {
      std::string q = "seat" + std::to_string(p);
      if (learner_[p]) agent_[p].save(ck, q);
      method_[p]->save(ck, q + "/method");
      nn::save_rng(ck, q + "/rng_act", rng_act_[p]);
      nn::save_rng(ck, q + "/rng_update", rng_update_[p]);
      if (scripted_[p]) {
        BlobWriter w;
        scripted_[p]->save(w);
        ck.put_text(q + "/scripted", w.bytes());
      }
      const SeatStats& ws = window_stats_[p];
      ck.put_f64(q + "/window", std::vector<double>{ws.episodes, ws.ret, ws.score, ws.pool_episodes,
                                                    ws.pool_score, ws.self_episodes, ws.self_payoff,
                                                    ws.safe, ws.cost, ws.steps, ws.interventions});
      ck.put_f64(q + "/ep_ret", ep_ret_[p]);
      ck.put_f64(q + "/disc_ret", disc_ret_[p]);
      nn::save_normalizer(ck, q + "/ret_norm", ret_norm_[p]);
    }
    pool_.save(ck, "pool");
    nn::save_rng(ck, "trainer/rng_pool", rng_pool_);
    BlobWriter w;
    for (int i = 0; i < N_; ++i) {
      w.put<int32_t>(mode_[size_t(i)].pool_seat);
      w.put<int64_t>(mode_[size_t(i)].member);
      w.put(rng_mode_[size_t(i)].state());
      std::string env = ve_->env(i).snapshot();
      w.put<uint64_t>(env.size());
      w.put_array(env.data(), env.size());
    }
    ck.put_text("trainer/envs", w.bytes());
    ck.put_text("trainer/config_hash", config::hash_text(s_.config_yaml));
    ck.save(dir_ + "/state.ckpt");
  }

  void resume() {
    const std::string path = dir_ + "/state.ckpt";
    auto ck = nn::Checkpoint::load(path);
    if (ck.text("trainer/config_hash") != config::hash_text(s_.config_yaml))
      throw InputError(path + ": the run was started with another configuration (see " + dir_ +
                       "/config.yaml); resume with the same settings or use a new --out");
    auto head = ck.i64("trainer/head");
    if (head.size() != 4 || head[2] != N_ || head[3] != T_)
      throw InputError(path + ": trainer/head does not match num_envs/rollout_steps");
    it_ = head[0];
    env_steps_ = head[1];
    elapsed_ = ck.f64("trainer/elapsed").at(0);
    env_steps_at_start_ = env_steps_;
    elapsed_at_start_ = elapsed_;
    for (int p = 0; p < 2; ++p) {
      std::string q = "seat" + std::to_string(p);
      if (learner_[p]) agent_[p].load(ck, q);
      method_[p]->load(ck, q + "/method");
      nn::load_rng(ck, q + "/rng_act", rng_act_[p]);
      nn::load_rng(ck, q + "/rng_update", rng_update_[p]);
      if (scripted_[p]) {
        std::string blob = ck.text(q + "/scripted");
        BlobReader r(blob);
        scripted_[p]->load(r);
      }
      auto wv = ck.f64(q + "/window");
      SeatStats& ws = window_stats_[p];
      double* f[] = {&ws.episodes, &ws.ret, &ws.score, &ws.pool_episodes, &ws.pool_score,
                     &ws.self_episodes, &ws.self_payoff, &ws.safe, &ws.cost, &ws.steps,
                     &ws.interventions};
      for (size_t k = 0; k < 11; ++k) *f[k] = wv.at(k);
      ep_ret_[p] = ck.f64(q + "/ep_ret");
      disc_ret_[p] = ck.f64(q + "/disc_ret");
      nn::load_normalizer(ck, q + "/ret_norm", ret_norm_[p]);
    }
    pool_.load(ck, "pool");
    nn::load_rng(ck, "trainer/rng_pool", rng_pool_);
    std::string envs = ck.text("trainer/envs");
    BlobReader r(envs);
    for (int i = 0; i < N_; ++i) {
      mode_[size_t(i)].pool_seat = r.get<int32_t>();
      mode_[size_t(i)].member = r.get<int64_t>();
      rng_mode_[size_t(i)].set_state(r.get<Rng::State>());
      uint64_t n = r.get<uint64_t>();
      std::string env(n, '\0');
      r.get_array(env.data(), n);
      ve_->env(i).restore(env);
    }
    ve_->refresh_observations();
    // Keep the log and the snapshot index consistent with the state.
    trim_csv(dir_ + "/log.csv", it_);
    trim_csv(dir_ + "/checkpoints/index.csv", it_);
    std::fprintf(stderr, "resuming %s at iteration %lld\n", dir_.c_str(), (long long)it_);
  }

  static void trim_csv(const std::string& path, int64_t upto) {
    if (!file_exists(path)) return;
    auto rows = csv_parse(read_file(path));
    std::string out;
    for (size_t r = 0; r < rows.size(); ++r)
      if (r == 0 || (!rows[r].empty() && std::stoll(rows[r][0]) <= upto)) out += csv_line(rows[r]);
    write_file_atomic(path, out);
  }

  const TrainSetup& s_;
  const TrainConfig& tc_;
  const PpoConfig& pc_;
  std::string dir_;
  ThreadPool tpool_;
  std::shared_ptr<const sim::World> world_;
  std::unique_ptr<sim::VecEnv> ve_;
  int N_ = 0, T_ = 0;
  std::array<bool, 2> learner_{}, frozen_seat_{};
  std::array<arena::Player, 2> frozen_;
  std::array<int, 2> D_{}, A_{};
  std::array<std::unique_ptr<safe::SafeMethod>, 2> method_;
  std::array<Agent, 2> agent_;
  std::array<std::unique_ptr<sim::Controller>, 2> scripted_;
  std::array<std::unique_ptr<FilterHook>, 2> hook_;
  std::array<std::shared_ptr<const filter::SafetyFilter>, 2> filter_;
  std::array<Buf, 2> buf_;
  std::array<std::vector<float>, 2> act_;
  std::array<std::vector<double>, 2> ep_ret_, disc_ret_;
  std::array<nn::RunningNormalizer, 2> ret_norm_{nn::RunningNormalizer(1), nn::RunningNormalizer(1)};
  std::vector<float> ret_batch_, boot_;
  std::array<Rng, 2> rng_act_, rng_update_;
  Rng rng_pool_;
  std::vector<Rng> rng_mode_;
  std::vector<EnvMode> mode_;
  OpponentPool pool_;
  bool use_pool_ = false;
  std::array<SeatStats, 2> iter_stats_, window_stats_;
  std::array<UpdateStats, 2> upd_;
  nn::Mlp::Workspace ws_;
  std::unique_ptr<CsvAppender> log_;
  int64_t it_ = 0, env_steps_ = 0, env_steps_at_start_ = 0;
  double elapsed_ = 0, elapsed_at_start_ = 0, lr_ = 0, shaping_ = 0;
};

}  // namespace

TrainSummary train(const TrainSetup& setup) {
  Trainer t(setup);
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
