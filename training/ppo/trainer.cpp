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

// One shard's rollout buffers (T x n samples of one seat).
struct Buf {
  std::vector<float> obs, raw, act, logp, val, cval, rew, cost, done, mask;
};

// One shard of the games with everything that is per game or per shard:
// its VecEnv, scripted and filter state, random streams and rollout buffers.
struct Shard {
  int id = 0;      // j in 0 .. S-1
  int first = 0;   // the run's index of its first game
  int n = 0;       // games
  std::unique_ptr<sim::VecEnv> ve;
  std::array<std::unique_ptr<sim::Controller>, 2> scripted;
  std::array<std::unique_ptr<FilterHook>, 2> hook;
  std::array<Buf, 2> buf;
  std::array<std::vector<float>, 2> act, ret_batch, boot;
  std::array<std::vector<double>, 2> ep_ret, disc_ret;
  std::array<Rng, 2> rng_act, rng_update;
  Rng rng_pool;
  std::vector<Rng> rng_mode;
  std::vector<EnvMode> mode;
};

class Trainer {
 public:
  explicit Trainer(const TrainSetup& s)
      : s_(s), tc_(s.train), pc_(s.train.ppo), dir_(s.out_dir), tpool_(pc_.threads),
        pool_(s.train.pool.prior, s.train.pool.sampling == "uniform"), group_(s.data_parallel, s.train.ppo.shards, "train.ppo.shards") {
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
    S_ = pc_.shards;
    if (pc_.num_envs % S_ != 0)
      throw InputError(bad_value("config", "train.ppo.shards", std::to_string(S_),
                                 "must divide train.ppo.num_envs (" + std::to_string(pc_.num_envs) +
                                     "): every shard plays num_envs / shards games"));
    nn::set_threads(pc_.threads);
    world_ = sim::World::build(s.sim, s.rules);
    for (int p = 0; p < 2; ++p) method_[p] = safe::make_method(tc_.method, tc_.methods);
    if (S_ > 1 && method_[0]->own_actor_step())
      throw InputError(bad_value("config", "train.ppo.shards", std::to_string(S_),
                                 "method " + tc_.method +
                                     " takes its own actor step over the whole batch and is not sharded; use 1"));
    const uint64_t seed = uint64_t(tc_.seed);
    const int per = pc_.num_envs / S_;
    for (int k = 0; k < group_.local_shards(); ++k) {
      auto sh = std::make_unique<Shard>();
      sh->id = group_.first_shard() + k;
      sh->first = sh->id * per;
      sh->ve = std::make_unique<sim::VecEnv>(world_, per, shard_seed(derive_seed(seed, 6), sh->id), &tpool_,
                                             method_[0]->env_options());
      sh->n = sh->ve->num_envs();
      shards_.push_back(std::move(sh));
    }
    N_ = pc_.num_envs;
    T_ = pc_.rollout_steps;
    if (method_[0]->filtered()) load_filters();
    for (int p = 0; p < 2; ++p)
      if (frozen_seat_[p]) load_frozen(p);
    Rng init(derive_seed(seed, 1));
    const sim::VecEnv& ve0 = *shards_[0]->ve;
    for (int p = 0; p < 2; ++p) {
      D_[p] = ve0.policy_obs_dim(p);
      A_[p] = ve0.action_dim(p);
      if (learner_[p]) agent_[p] = Agent(D_[p], A_[p], pc_, method_[p]->uses_cost_critic(), init);
    }
    for (auto& shp : shards_) {
      Shard& sh = *shp;
      for (int p = 0; p < 2; ++p) {
        if (!learner_[p] && !frozen_seat_[p])
          sh.scripted[p] = sim::make_controller(tc_.players[p], sh.n, shard_seed(derive_seed(seed, 7, p), sh.id));
        sh.rng_act[p] = Rng(shard_seed(derive_seed(seed, 2, p), sh.id));
        sh.rng_update[p] = Rng(shard_seed(derive_seed(seed, 5, p), sh.id));
        sh.act[p].assign(size_t(sh.n) * A_[p], 0.f);
        sh.ep_ret[p].assign(size_t(sh.n), 0.0);
        sh.disc_ret[p].assign(size_t(sh.n), 0.0);
        sh.ret_batch[p].assign(size_t(sh.n), 0.f);
        sh.boot[p].assign(size_t(sh.n), 0.f);
        alloc_buffers(sh, p);
      }
      sh.rng_pool = Rng(shard_seed(derive_seed(seed, 3), sh.id));
      for (int i = 0; i < sh.n; ++i) sh.rng_mode.emplace_back(derive_seed(seed, 4, uint64_t(sh.first + i)));
      sh.mode.assign(size_t(sh.n), EnvMode{});
    }
    use_pool_ = learner_[0] && learner_[1] && s.train.pool.prob > 0;
  }

  TrainSummary run() {
    // Rank 0 owns the run folder: it reads the resume state and sends it on.
    std::string state;
    if (group_.root()) {
      make_dirs(dir_ + "/checkpoints");
      if (s_.resume && file_exists(dir_ + "/state.ckpt")) state = "1" + read_file(dir_ + "/state.ckpt");
    }
    group_.broadcast(state);
    if (!state.empty()) resume(std::string_view(state).substr(1));
    else fresh_start();
    const int64_t total = pc_.iterations;
    Progress prog("train " + tc_.method + " seed " + std::to_string(tc_.seed), long(total), "it");
    auto t0 = std::chrono::steady_clock::now();
    const double elapsed0 = elapsed_;
    for (; it_ < total; ++it_) {
      iteration();
      elapsed_ = elapsed0 + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (group_.root()) log_row();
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
        fill_dist(partial);
        return partial;
      }
    }
    prog.finish();
    return finish();
  }

 private:
  void fill_dist(TrainSummary& s) const {
    s.ranks = group_.size();
    s.shards = S_;
    s.exchange_seconds = group_.exchange_seconds();
  }

  // ------------------------------------------------------------ setup
  void load_filters() {
    std::string dir = tc_.filter;
    if (dir.empty())
      throw InputError("config: train.filter is empty: method s2c trains inside a stage-1 filter "
                       "(run `s2c synthesize` first and pass --filter DIR)");
    const sim::VecEnv& ve0 = *shards_[0]->ve;
    for (int p = 0; p < 2; ++p) {
      // The filter must be the ego's (robot, observation layout); its adversary
      // may model the opponent with another motion model (synthesis.opponent_model).
      filter::FilterMeta want;
      want.robot = s_.sim.player(p);
      want.obs_dim = ve0.filter_obs_dim(p);
      want.act_dim = ve0.action_dim(p);
      std::shared_ptr<const filter::SafetyFilter> f = filter::load_filter(dir, s_.filter, want);
      for (auto& sh : shards_) sh->hook[p] = std::make_unique<FilterHook>(f, sh->n, tpool_.size());
      filter_[p] = f;
    }
  }

  // A frozen seat: its policy (the tournament's loader) and, when given, its
  // filter (the deployment's loader) in place of the method's filter.
  void load_frozen(int p) {
    const FrozenSeat& fs = s_.frozen[size_t(p)];
    const std::string seat = "seat" + std::to_string(p);
    const sim::VecEnv& ve0 = *shards_[0]->ve;
    auto ck = nn::Checkpoint::load(fs.checkpoint);
    if (!ck.has(seat + "/dims"))
      throw InputError(bad_value(fs.checkpoint, "entry", seat, "a task policy for seat " + std::to_string(p)));
    auto pol = std::make_shared<const policy::TaskPolicy>(policy::TaskPolicy::load(ck, seat));
    policy::PolicyMeta want;
    want.robot = s_.sim.player(p);
    want.variant = s_.rules.variant;
    want.player = p;
    want.obs_dim = ve0.policy_obs_dim(p);
    want.act_dim = ve0.action_dim(p);
    pol->check_compatible(want, fs.checkpoint);
    arena::Player& fp = frozen_[size_t(p)];
    fp.label = "frozen seat" + std::to_string(p);
    fp.policy = pol;
    fp.deterministic = fs.deterministic;
    fp.filter = nullptr;
    for (auto& sh : shards_) sh->hook[p].reset();
    if (!fs.filter.empty()) {
      filter::FilterMeta fw;
      fw.robot = s_.sim.player(p);
      fw.obs_dim = ve0.filter_obs_dim(p);
      fw.act_dim = ve0.action_dim(p);
      fp.filter = filter::load_filter(fs.filter, s_.filter, fw);
      for (auto& sh : shards_) sh->hook[p] = std::make_unique<FilterHook>(fp.filter, sh->n, tpool_.size());
    }
    filter_[p] = fp.filter;
  }

  void act_frozen(Shard& sh, int p) {
    const arena::Player& fp = frozen_[size_t(p)];
    const int D = D_[p], A = A_[p], n = sh.n;
    MatrixXf a;
    fp.policy->act(Map<const MatrixXf>(sh.ve->policy_obs(p), D, n), fp.deterministic, &sh.rng_act[p], a, ws_);
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < A; ++k) sh.act[p][size_t(i) * A + k] = a(k, i);
  }

  void alloc_buffers(Shard& sh, int p) {
    const size_t TN = size_t(T_) * sh.n;
    Buf& b = sh.buf[p];
    b.obs.assign(TN * D_[p], 0.f);
    b.raw.assign(TN * D_[p], 0.f);
    b.act.assign(TN * A_[p], 0.f);
    for (auto* v : {&b.logp, &b.val, &b.cval, &b.rew, &b.cost, &b.done, &b.mask}) v->assign(TN, 0.f);
  }

  void fresh_start() {
    it_ = 0;
    env_steps_ = 0;
    elapsed_ = 0;
    if (group_.root()) {
      write_file_atomic(dir_ + "/config.yaml", s_.config_yaml);
      for (const char* f : {"/log.csv", "/checkpoints/index.csv", "/train.json"})
        if (file_exists(dir_ + f)) fs::remove(dir_ + f);
    }
    for (auto& sh : shards_)
      for (int i = 0; i < sh->n; ++i) new_mode(*sh, i);
    if (s_.save_initial && group_.root()) {
      nn::Checkpoint ck;
      for (int p = 0; p < 2; ++p)
        if (learner_[p]) agent_[p].policy(meta(p, 0)).save(ck, "seat" + std::to_string(p));
      ck.save(dir_ + "/initial.ckpt");
    }
    if (pc_.stagger_starts) {
      const int steps = s_.rules.episode_steps();
      for (auto& sh : shards_) {
        Rng r(shard_seed(derive_seed(uint64_t(tc_.seed), 8), sh->id));
        for (int i = 0; i < sh->n; ++i) sh->ve->env(i).set_clock(int(r.below(uint64_t(steps))));
        sh->ve->refresh_observations();
      }
    }
    env_steps_at_start_ = 0;
  }

  // ------------------------------------------------------------ one iteration
  bool controls(const Shard& sh, int p, int i) const { return learner_[p] && sh.mode[size_t(i)].pool_seat != p; }

  void new_mode(Shard& sh, int i) {
    EnvMode m;
    Rng& r = sh.rng_mode[size_t(i)];
    if (use_pool_ && r.uniform() < tc_.pool.prob) {
      int seat = r.uniform() < 0.5 ? 0 : 1;
      if (!pool_.empty(seat)) {
        m.pool_seat = seat;
        m.member = pool_.sample(seat, r);
      }
    }
    sh.mode[size_t(i)] = m;
  }

  // The observation normalizers follow every step (gym's NormalizeObservation,
  // as CleanRL): each shard's controlled observations, merged in shard order.
  void update_normalizers() {
    if (!learner_[0] && !learner_[1]) return;
    std::vector<std::string> mine;
    for (auto& shp : shards_) {
      const Shard& sh = *shp;
      BlobWriter w;
      for (int p = 0; p < 2; ++p) {
        if (!learner_[p]) continue;
        Map<const MatrixXf> raw(sh.ve->policy_obs(p), D_[p], sh.n);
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
    for (const std::string& m : group_.gather(std::move(mine))) {
      BlobReader r(m);
      for (int p = 0; p < 2; ++p)
        if (learner_[p]) merge_moments(r, agent_[p].norm);
    }
  }

  void act_learner(Shard& sh, int p, int t) {
    Buf& b = sh.buf[p];
    Agent& ag = agent_[p];
    const int D = D_[p], A = A_[p], n = sh.n;
    const size_t off = size_t(t) * n;
    Map<const MatrixXf> raw(sh.ve->policy_obs(p), D, n);
    Map<MatrixXf>(b.raw.data() + off * D, D, n) = raw;
    Map<MatrixXf> X(b.obs.data() + off * D, D, n);
    ag.norm.normalize(raw, X);
    const MatrixXf& mean = ag.actor.forward(X, ws_);
    Map<MatrixXf> a(b.act.data() + off * A, A, n);
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < A; ++k) a(k, i) = mean(k, i) + std::exp(ag.log_std[k]) * float(sh.rng_act[p].normal());
    Eigen::RowVectorXf lp = nn::DiagGaussian::log_prob(mean, ag.log_std, a);
    const MatrixXf& v = ag.critic.forward(X, ws_);
    for (int i = 0; i < n; ++i) {
      b.logp[off + i] = lp[i];
      b.val[off + i] = v(0, i);
      b.mask[off + i] = controls(sh, p, i) ? 1.f : 0.f;
    }
    if (ag.has_cost_critic) {
      const MatrixXf& cv = ag.cost_critic.forward(X, ws_);
      for (int i = 0; i < n; ++i) b.cval[off + i] = cv(0, i);
    }
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < A; ++k) sh.act[p][size_t(i) * A + k] = std::clamp(a(k, i), -1.f, 1.f);
  }

  void act_pool(Shard& sh, int seat) {
    std::map<int64_t, std::vector<int>> groups;
    for (int i = 0; i < sh.n; ++i)
      if (sh.mode[size_t(i)].pool_seat == seat) groups[sh.mode[size_t(i)].member].push_back(i);
    const int D = D_[seat], A = A_[seat];
    for (auto& [id, envs] : groups) {
      MatrixXf obs(D, envs.size());
      for (size_t j = 0; j < envs.size(); ++j)
        obs.col(Eigen::Index(j)) = Map<const VectorXf>(sh.ve->policy_obs(seat) + size_t(envs[j]) * D, D);
      MatrixXf a;
      pool_.member(seat, id).policy.act(obs, false, &sh.rng_pool, a, ws_);
      for (size_t j = 0; j < envs.size(); ++j)
        for (int k = 0; k < A; ++k) sh.act[seat][size_t(envs[j]) * A + k] = a(k, Eigen::Index(j));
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
      update_normalizers();
      for (auto& shp : shards_) {
        Shard& sh = *shp;
        for (int p = 0; p < 2; ++p) {
          if (learner_[p]) act_learner(sh, p, t);
          else if (frozen_seat_[p]) act_frozen(sh, p);
          else sh.scripted[p]->act(*sh.ve, p, sh.act[p].data());
          if (use_pool_) act_pool(sh, p);
        }
        std::array<sim::ActionHook*, 2> hooks = {sh.hook[0].get(), sh.hook[1].get()};
        sh.ve->step({sh.act[0].data(), sh.act[1].data()}, hooks);
      }
      env_steps_ += N_;
      record_step(t);
      for (auto& shp : shards_)
        for (int p = 0; p < 2; ++p)
          if (shp->scripted[p]) shp->scripted[p]->after_step(*shp->ve);
    }
    for (int p = 0; p < 2; ++p)
      if (learner_[p]) update(p);
    if (use_pool_ && (it_ + 1) % tc_.pool.add_every == 0) {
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
      for (const std::string& m : group_.gather(std::move(mine))) {
        BlobReader r(m);
        std::vector<int64_t> used;
        r.get_vector(used);
        in_use.insert(in_use.end(), used.begin(), used.end());
      }
      for (int p = 0; p < 2; ++p) {
        pool_.add(p, agent_[p].policy(meta(p, it_ + 1)), it_ + 1);
        pool_.evict(p, size_t(tc_.pool.max_size), in_use);
      }
    }
  }

  // One finished episode's outcome for one seat (what the statistics and the
  // pool's win table need), as it travels between ranks.
  struct Outcome {
    double score, ret, safe, cost, steps, interventions;
    int64_t member;
    int32_t pool_seat, pad;
  };

  void record_step(int t) {
    const float gamma = float(pc_.gamma);
    std::vector<std::string> mine;
    for (auto& shp : shards_) {
      Shard& sh = *shp;
      const size_t off = size_t(t) * sh.n;
      BlobWriter w;
      for (int p = 0; p < 2; ++p) {
        if (!learner_[p]) continue;
        Buf& b = sh.buf[p];
        const float* r = sh.ve->reward(p);
        const float* c = sh.ve->cost(p);
        const float* pr = sh.ve->progress(p);
        const float* po = sh.ve->progress(1 - p);
        for (int i = 0; i < sh.n; ++i) {
          double rew = r[i] + shaping_ * (pr[i] - po[i]);
          rew = method_[p]->reward(rew, c[i]);
          sh.ep_ret[p][size_t(i)] += rew;
          if (pc_.norm_reward) {
            sh.disc_ret[p][size_t(i)] = sh.disc_ret[p][size_t(i)] * pc_.gamma + rew;
            sh.ret_batch[p][size_t(i)] = float(sh.disc_ret[p][size_t(i)]);
          }
          double cost = c[i];
          sh.boot[p][size_t(i)] = 0.f;
          if (sh.ve->truncated()[i]) {
            // A truncated episode did not end: bootstrap from its final observation
            // (in the critic's units, added after reward scaling).
            const float* fo = sh.ve->final_policy_obs(p) + size_t(i) * D_[p];
            sh.boot[p][size_t(i)] = float(gamma * value_of(p, fo, false));
            if (agent_[p].has_cost_critic) cost += gamma * value_of(p, fo, true);
          }
          b.rew[off + i] = float(rew);
          b.cost[off + i] = float(cost);
          b.done[off + i] = sh.ve->done()[i] ? 1.f : 0.f;
        }
        // gym's NormalizeReward: the running std of the discounted return of
        // the games this learner controls (every shard's, merged in order).
        if (pc_.norm_reward) {
          int n = 0;
          for (int i = 0; i < sh.n; ++i) n += controls(sh, p, i);
          MatrixXf sel(1, n);
          for (int i = 0, j = 0; i < sh.n; ++i)
            if (controls(sh, p, i)) sel(0, j++) = sh.ret_batch[p][size_t(i)];
          put_moments(w, sel);
        }
      }
      // The episodes that ended, in the shard's order.
      const auto& fin = sh.ve->finished();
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
      mine.push_back(w.take());
    }
    std::vector<std::string> all = group_.gather(std::move(mine));
    std::vector<BlobReader> rd;
    for (const std::string& m : all) rd.emplace_back(m);
    // Reward scales: every shard's statistics in shard order, then each local
    // shard's rewards.
    if (pc_.norm_reward) {
      for (int p = 0; p < 2; ++p) {
        if (!learner_[p]) continue;
        for (size_t j = 0; j < all.size(); ++j) merge_moments(rd[j], ret_norm_[p]);
        const float inv = float(1.0 / std::sqrt(ret_norm_[p].var()[0] + 1e-8));
        for (auto& shp : shards_) {
          const size_t off = size_t(t) * shp->n;
          for (int i = 0; i < shp->n; ++i) shp->buf[p].rew[off + i] *= inv;
        }
      }
    }
    for (auto& shp : shards_) {
      Shard& sh = *shp;
      const size_t off = size_t(t) * sh.n;
      for (int p = 0; p < 2; ++p) {
        if (!learner_[p]) continue;
        for (int i = 0; i < sh.n; ++i) {
          sh.buf[p].rew[off + i] += sh.boot[p][size_t(i)];
          if (sh.ve->done()[i]) sh.disc_ret[p][size_t(i)] = 0.0;
        }
      }
    }
    // Finished episodes, shard by shard: statistics and the pool's win table,
    // and the next opponent of each game (drawn after its own shard's earlier
    // episodes and every earlier shard's are recorded).
    for (size_t j = 0; j < all.size(); ++j) {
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
          if (o.pool_seat >= 0) pool_.record(o.pool_seat, o.member, o.score);
        }
        if (local) {
          for (int p = 0; p < 2; ++p) local->ep_ret[p][size_t(i)] = 0;
          new_mode(*local, i);
        }
      }
    }
  }

  void update(int p) {
    Agent& ag = agent_[p];
    const int D = D_[p], A = A_[p];
    std::vector<Batch> batches(shards_.size());
    for (size_t s = 0; s < shards_.size(); ++s) {
      Shard& sh = *shards_[s];
      Buf& b = sh.buf[p];
      const int n = sh.n;
      const size_t TN = size_t(T_) * n;
      // Bootstrap values of the observations after the last step.
      MatrixXf Xl(D, n);
      ag.norm.normalize(Map<const MatrixXf>(sh.ve->policy_obs(p), D, n), Xl);
      VectorXf last = ag.critic.forward(Xl, ws_).row(0).transpose();
      std::vector<float> adv(TN), ret(TN), cadv(TN, 0.f), cret(TN, 0.f);
      compute_gae(T_, n, b.rew.data(), b.val.data(), b.done.data(), last.data(), pc_.gamma,
                  pc_.gae_lambda, adv.data(), ret.data());
      if (ag.has_cost_critic) {
        VectorXf clast = ag.cost_critic.forward(Xl, ws_).row(0).transpose();
        compute_gae(T_, n, b.cost.data(), b.cval.data(), b.done.data(), clast.data(), pc_.gamma,
                    pc_.gae_lambda, cadv.data(), cret.data());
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
    safe::IterationCosts costs;
    const SeatStats& st = iter_stats_[p];
    costs.episodes = int(st.episodes);
    costs.episode_cost = st.mean(st.cost, st.episodes);
    costs.mean_episode_length = st.mean(st.steps, st.episodes, 1.0);
    method_[p]->before_update(costs);
    if (S_ == 1) {
      upd_[p] = ppo_update(ag, batches[0], pc_, lr_, *method_[p], costs, shards_[0]->rng_update[p]);
      return;
    }
    std::vector<ShardBatch> mine;
    for (size_t s = 0; s < shards_.size(); ++s) mine.push_back({&batches[s], &shards_[s]->rng_update[p]});
    upd_[p] = ppo_update_sharded(ag, mine, pc_, lr_, *method_[p],
                                 [this](std::vector<std::string> m) { return group_.gather(std::move(m)); });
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
    if (shards_[0]->hook[0] || shards_[0]->hook[1]) m.push_back({"interv", Progress::num(sm.interv)});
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
    if (group_.root()) {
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
      }
    }
    for (int p = 0; p < 2; ++p) window_stats_[p].clear();
    save_state(iteration);
  }

  TrainSummary finish() {
    TrainSummary sum;
    sum.iterations = it_;
    sum.env_steps = env_steps_;
    sum.seconds = elapsed_;
    sum.steps_per_second = double(env_steps_ - env_steps_at_start_) / std::max(1e-9, elapsed_ - elapsed_at_start_);
    sum.selected = dir_ + "/selected.ckpt";
    sum.complete = true;
    fill_dist(sum);
    if (!group_.root()) return sum;  // rank 0 writes the outputs
    // Final and selected policies.
    nn::Checkpoint fin;
    for (int p = 0; p < 2; ++p)
      if (learner_[p]) agent_[p].policy(meta(p, it_)).save(fin, "seat" + std::to_string(p));
    fin.save(dir_ + "/final.ckpt");
    nn::Checkpoint sel;
    nlohmann::json selected = select_checkpoints(sel);
    sel.save(dir_ + "/selected.ckpt");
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
  // One shard's state (its games, scripted opponents, random streams, returns
  // in flight). With shards = 1 these entries sit at the top of state.ckpt,
  // as before sharding; with S > 1 each shard's is a checkpoint of its own
  // under "shardJ".
  void save_shard(const Shard& sh, nn::Checkpoint& ck) const {
    for (int p = 0; p < 2; ++p) {
      std::string q = "seat" + std::to_string(p);
      nn::save_rng(ck, q + "/rng_act", sh.rng_act[p]);
      nn::save_rng(ck, q + "/rng_update", sh.rng_update[p]);
      if (sh.scripted[p]) {
        BlobWriter w;
        sh.scripted[p]->save(w);
        ck.put_text(q + "/scripted", w.bytes());
      }
      ck.put_f64(q + "/ep_ret", sh.ep_ret[p]);
      ck.put_f64(q + "/disc_ret", sh.disc_ret[p]);
    }
    nn::save_rng(ck, "trainer/rng_pool", sh.rng_pool);
    BlobWriter w;
    for (int i = 0; i < sh.n; ++i) {
      w.put<int32_t>(sh.mode[size_t(i)].pool_seat);
      w.put<int64_t>(sh.mode[size_t(i)].member);
      w.put(sh.rng_mode[size_t(i)].state());
      std::string env = sh.ve->env(i).snapshot();
      w.put<uint64_t>(env.size());
      w.put_array(env.data(), env.size());
    }
    ck.put_text("trainer/envs", w.bytes());
  }

  void load_shard(Shard& sh, const nn::Checkpoint& ck, const std::string& path) {
    for (int p = 0; p < 2; ++p) {
      std::string q = "seat" + std::to_string(p);
      nn::load_rng(ck, q + "/rng_act", sh.rng_act[p]);
      nn::load_rng(ck, q + "/rng_update", sh.rng_update[p]);
      if (sh.scripted[p]) {
        std::string blob = ck.text(q + "/scripted");
        BlobReader r(blob);
        sh.scripted[p]->load(r);
      }
      sh.ep_ret[p] = ck.f64(q + "/ep_ret");
      sh.disc_ret[p] = ck.f64(q + "/disc_ret");
      if (sh.ep_ret[p].size() != size_t(sh.n) || sh.disc_ret[p].size() != size_t(sh.n))
        throw InputError(path + ": " + q + "/ep_ret does not match the shard's games");
    }
    nn::load_rng(ck, "trainer/rng_pool", sh.rng_pool);
    std::string envs = ck.text("trainer/envs");
    BlobReader r(envs);
    for (int i = 0; i < sh.n; ++i) {
      sh.mode[size_t(i)].pool_seat = r.get<int32_t>();
      sh.mode[size_t(i)].member = r.get<int64_t>();
      sh.rng_mode[size_t(i)].set_state(r.get<Rng::State>());
      uint64_t n = r.get<uint64_t>();
      std::string env(n, '\0');
      r.get_array(env.data(), n);
      sh.ve->env(i).restore(env);
    }
    sh.ve->refresh_observations();
  }

  // `completed`: iterations done (the resumed run starts with iteration `completed`).
  // Every rank takes part (the shards' states travel to rank 0, which writes).
  void save_state(int64_t completed) {
    nn::Checkpoint ck;
    std::vector<std::string> shard_states;
    if (S_ == 1) {
      save_shard(*shards_[0], ck);
    } else {
      std::vector<std::string> mine;
      for (auto& sh : shards_) {
        nn::Checkpoint sc;
        save_shard(*sh, sc);
        mine.push_back(sc.serialize());
      }
      shard_states = group_.gather(std::move(mine));
    }
    if (!group_.root()) return;
    for (size_t j = 0; j < shard_states.size(); ++j) ck.put_text("shard" + std::to_string(j), shard_states[j]);
    std::vector<int64_t> head = {completed, env_steps_, N_, T_};
    ck.put_i64("trainer/head", head);
    if (S_ > 1) ck.put_i64("trainer/shards", std::vector<int64_t>{S_});
    ck.put_f64("trainer/elapsed", std::vector<double>{elapsed_});
    for (int p = 0; p < 2; ++p) {
      std::string q = "seat" + std::to_string(p);
      if (learner_[p]) agent_[p].save(ck, q);
      method_[p]->save(ck, q + "/method");
      const SeatStats& ws = window_stats_[p];
      ck.put_f64(q + "/window", std::vector<double>{ws.episodes, ws.ret, ws.score, ws.pool_episodes,
                                                    ws.pool_score, ws.self_episodes, ws.self_payoff,
                                                    ws.safe, ws.cost, ws.steps, ws.interventions});
      nn::save_normalizer(ck, q + "/ret_norm", ret_norm_[p]);
    }
    pool_.save(ck, "pool");
    ck.put_text("trainer/config_hash", config::hash_text(without_new_defaults(s_.config_yaml)));
    ck.save(dir_ + "/state.ckpt");
  }

  // From state.ckpt's bytes (read by rank 0, the same on every rank): every
  // rank checks them the same way and loads the global state and its shards.
  void resume(std::string_view bytes) {
    const std::string path = dir_ + "/state.ckpt";
    auto ck = nn::Checkpoint::parse(bytes, path);
    if (ck.text("trainer/config_hash") != config::hash_text(without_new_defaults(s_.config_yaml)))
      throw InputError(path + ": the run was started with another configuration (see " + dir_ +
                       "/config.yaml); resume with the same settings or use a new --out");
    auto head = ck.i64("trainer/head");
    if (head.size() != 4 || head[2] != N_ || head[3] != T_)
      throw InputError(path + ": trainer/head does not match num_envs/rollout_steps");
    const int64_t saved_shards = ck.has("trainer/shards") ? ck.i64("trainer/shards").at(0) : 1;
    if (saved_shards != S_)
      throw InputError(bad_value(path, "trainer/shards", std::to_string(saved_shards),
                                 "the run has train.ppo.shards = " + std::to_string(S_)));
    it_ = head[0];
    env_steps_ = head[1];
    elapsed_ = ck.f64("trainer/elapsed").at(0);
    env_steps_at_start_ = env_steps_;
    elapsed_at_start_ = elapsed_;
    for (int p = 0; p < 2; ++p) {
      std::string q = "seat" + std::to_string(p);
      if (learner_[p]) agent_[p].load(ck, q);
      method_[p]->load(ck, q + "/method");
      auto wv = ck.f64(q + "/window");
      SeatStats& ws = window_stats_[p];
      double* f[] = {&ws.episodes, &ws.ret, &ws.score, &ws.pool_episodes, &ws.pool_score,
                     &ws.self_episodes, &ws.self_payoff, &ws.safe, &ws.cost, &ws.steps,
                     &ws.interventions};
      for (size_t k = 0; k < 11; ++k) *f[k] = wv.at(k);
      nn::load_normalizer(ck, q + "/ret_norm", ret_norm_[p]);
    }
    pool_.load(ck, "pool");
    if (S_ == 1) {
      load_shard(*shards_[0], ck, path);
    } else {
      for (auto& sh : shards_) {
        const std::string name = "shard" + std::to_string(sh->id);
        if (!ck.has(name)) throw InputError(bad_value(path, "entry", name, "missing: every shard's state is saved"));
        const std::string blob = ck.text(name);
        load_shard(*sh, nn::Checkpoint::parse(blob, path + " (" + name + ")"), path);
      }
    }
    if (!group_.root()) return;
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
  OpponentPool pool_;
  dist::ShardGroup group_;
  int S_ = 1;
  std::vector<std::unique_ptr<Shard>> shards_;  // this rank's, in shard order
  std::shared_ptr<const sim::World> world_;
  int64_t N_ = 0, T_ = 0;
  std::array<bool, 2> learner_{}, frozen_seat_{};
  std::array<arena::Player, 2> frozen_;
  std::array<int, 2> D_{}, A_{};
  std::array<std::unique_ptr<safe::SafeMethod>, 2> method_;
  std::array<Agent, 2> agent_;
  std::array<std::shared_ptr<const filter::SafetyFilter>, 2> filter_;
  std::array<nn::RunningNormalizer, 2> ret_norm_{nn::RunningNormalizer(1), nn::RunningNormalizer(1)};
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
