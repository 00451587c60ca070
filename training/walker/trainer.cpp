#include "training/walker/trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "backend/base/csv.h"
#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "backend/base/progress.h"
#include "backend/base/thread_pool.h"
#include "backend/nn/distributions.h"
#include "backend/nn/parallel.h"
#include "training/ppo/agent.h"
#include "training/ppo/gae.h"
#include "training/ppo/update.h"
#include "training/safe/method.h"
#include "training/walker/walker_env.h"

namespace s2c::walker {

namespace {

using Eigen::Map;
using Eigen::MatrixXf;
using Eigen::VectorXf;
constexpr int D = sim::kWalkerObsDim, A = sim::kWalkerActDim;

std::string iter_name(int64_t it) {
  char b[32];
  std::snprintf(b, sizeof b, "iter_%06lld.ckpt", (long long)it);
  return b;
}
std::string fmt(double x) { return Progress::num(x, 4); }

void check_range(const std::vector<double>& r, const std::string& where, const std::string& field) {
  if (r.size() != 2 || r[0] > r[1]) {
    std::string v = "[";
    for (size_t i = 0; i < r.size(); ++i) v += (i ? ", " : "") + Progress::num(r[i]);
    throw_input(where, field, v + "]", "a range [lo, hi] with lo <= hi");
  }
}

policy::PolicyMeta walker_meta(int64_t iteration) {
  policy::PolicyMeta m;
  m.method = "ppo";
  m.robot = "go2walk";
  m.variant = "walker";
  m.layout = sim::kWalkerObsLayout;
  m.obs_dim = D;
  m.act_dim = A;
  m.iteration = iteration;
  return m;
}

struct IterStats {
  double reward = 0, steps = 0, lin_err = 0, yaw_err = 0, settled = 0, falls = 0, episodes = 0;
};

class Trainer {
 public:
  explicit Trainer(const WalkerTrainSetup& s)
      : s_(s), c_(s.cfg), pc_(s.cfg.ppo), dir_(s.out_dir), tpool_(pc_.threads) {
    validate(c_, "config");
    nn::set_threads(pc_.threads);
    world_ = walker_world(c_);
    const uint64_t seed = uint64_t(c_.walker.seed);
    N_ = pc_.num_envs;
    T_ = pc_.rollout_steps;
    for (int i = 0; i < N_; ++i)
      envs_.push_back(std::make_unique<WalkerEnv>(world_, c_.walker, derive_seed(seed, 6, uint64_t(i))));
    Rng init(derive_seed(seed, 1));
    agent_ = ppo::Agent(D, A, pc_, false, init);
    // A zero output layer: the untrained policy's mean residual is 0 (the gait alone).
    const int L = agent_.actor.layers() - 1;
    agent_.actor.weight(L).setZero();
    agent_.actor.bias(L).setZero();
    method_ = safe::make_method("nom", safe::MethodsConfig{});
    rng_act_ = Rng(derive_seed(seed, 2));
    rng_update_ = Rng(derive_seed(seed, 5));
    const size_t TN = size_t(T_) * size_t(N_);
    obs_.assign(TN * D, 0.f);
    act_.assign(TN * A, 0.f);
    for (auto* v : {&logp_, &val_, &rew_, &done_}) v->assign(TN, 0.f);
    clipped_.assign(size_t(N_) * A, 0.f);
    info_.resize(size_t(N_));
    disc_ret_.assign(size_t(N_), 0.0);
  }

  WalkerTrainSummary run() {
    make_dirs(dir_ + "/checkpoints");
    if (s_.resume && file_exists(dir_ + "/state.ckpt")) resume();
    else fresh_start();
    const int64_t total = pc_.iterations;
    Progress prog("walker train seed " + std::to_string(c_.walker.seed), long(total), "it");
    const auto t0 = std::chrono::steady_clock::now();
    const double elapsed0 = elapsed_;
    for (; it_ < total; ++it_) {
      iteration();
      elapsed_ = elapsed0 + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      log_row();
      const bool stop = s_.stop_after > 0 && it_ + 1 == s_.stop_after && it_ + 1 < total;
      if ((it_ + 1) % c_.walker.checkpoint_every == 0 || it_ + 1 == total) {
        nn::Checkpoint ck;
        agent_.policy(walker_meta(it_ + 1)).save(ck, kWalkerPrefix);
        ck.save(dir_ + "/checkpoints/" + iter_name(it_ + 1));
        save_state(it_ + 1);
      } else if (stop) {
        save_state(it_ + 1);
      }
      prog.update(long(it_ + 1),
                  {{"rew", Progress::num(st_.reward / std::max(1.0, st_.steps))},
                   {"err", Progress::num(st_.lin_err / std::max(1.0, st_.settled))},
                   {"falls", Progress::num(st_.falls)}},
                  double(env_steps_ - steps_at_start_), "steps");
      if (stop) {
        ++it_;
        WalkerTrainSummary partial;
        partial.iterations = it_;
        partial.env_steps = env_steps_;
        partial.seconds = elapsed_;
        return partial;
      }
    }
    prog.finish();
    nn::Checkpoint fin;
    agent_.policy(walker_meta(it_)).save(fin, kWalkerPrefix);
    fin.save(dir_ + "/walker.ckpt");
    WalkerTrainSummary sum;
    sum.iterations = it_;
    sum.env_steps = env_steps_;
    sum.seconds = elapsed_;
    sum.steps_per_second = double(env_steps_ - steps_at_start_) / std::max(1e-9, elapsed_ - elapsed_at_start_);
    sum.complete = true;
    sum.policy = dir_ + "/walker.ckpt";
    nlohmann::json j = {{"iterations", it_}, {"env_steps", env_steps_}, {"seconds", elapsed_},
                        {"steps_per_second", sum.steps_per_second}, {"policy", "walker.ckpt"}};
    write_file_atomic(dir_ + "/train.json", j.dump(2) + "\n");
    return sum;
  }

 private:
  void fresh_start() {
    it_ = env_steps_ = 0;
    elapsed_ = 0;
    write_file_atomic(dir_ + "/config.yaml", s_.config_yaml);
    for (const char* f : {"/log.csv", "/train.json", "/walker.ckpt"})
      if (file_exists(dir_ + f)) std::filesystem::remove(dir_ + f);
    if (pc_.stagger_starts) {
      Rng r(derive_seed(uint64_t(c_.walker.seed), 8));
      const int steps = std::max(1, int(c_.walker.episode_s / world_->sim().control_dt()));
      for (auto& e : envs_) e->set_episode_step(int(r.below(uint64_t(steps))));
    }
  }

  double value_of(const float* raw) {
    VectorXf x(D);
    agent_.norm.normalize(Map<const MatrixXf>(raw, D, 1), Map<MatrixXf>(x.data(), D, 1));
    return agent_.critic.forward(x, ws_)(0, 0);
  }

  void iteration() {
    const double frac = double(it_) / double(pc_.iterations);
    lr_ = pc_.anneal_lr ? pc_.lr * (1.0 - frac) : pc_.lr;
    st_ = IterStats{};
    MatrixXf raw(D, N_);
    const float gamma = float(pc_.gamma);
    for (int t = 0; t < T_; ++t) {
      const size_t off = size_t(t) * size_t(N_);
      for (int i = 0; i < N_; ++i) raw.col(i) = Map<const VectorXf>(envs_[size_t(i)]->obs(), D);
      agent_.norm.update(raw);
      Map<MatrixXf> X(obs_.data() + off * D, D, N_);
      agent_.norm.normalize(raw, X);
      const MatrixXf& mean = agent_.actor.forward(X, ws_);
      Map<MatrixXf> a(act_.data() + off * A, A, N_);
      for (int i = 0; i < N_; ++i)
        for (int k = 0; k < A; ++k)
          a(k, i) = mean(k, i) + std::exp(agent_.log_std[k]) * float(rng_act_.normal());
      Eigen::RowVectorXf lp = nn::DiagGaussian::log_prob(mean, agent_.log_std, a);
      const MatrixXf& v = agent_.critic.forward(X, ws_);
      for (int i = 0; i < N_; ++i) {
        logp_[off + size_t(i)] = lp[i];
        val_[off + size_t(i)] = v(0, i);
        for (int k = 0; k < A; ++k) clipped_[size_t(i) * A + size_t(k)] = std::clamp(a(k, i), -1.f, 1.f);
      }
      tpool_.parallel_for(N_, [&](int b, int e, int) {
        for (int i = b; i < e; ++i) info_[size_t(i)] = envs_[size_t(i)]->step(clipped_.data() + size_t(i) * A);
      });
      env_steps_ += N_;
      MatrixXf rets(1, N_);
      for (int i = 0; i < N_; ++i) {
        const StepInfo& in = info_[size_t(i)];
        rew_[off + size_t(i)] = float(in.reward);
        done_[off + size_t(i)] = (in.fell || in.truncated) ? 1.f : 0.f;
        disc_ret_[size_t(i)] = disc_ret_[size_t(i)] * pc_.gamma + in.reward;
        rets(0, i) = float(disc_ret_[size_t(i)]);
        st_.reward += in.reward;
        st_.steps += 1;
        if (in.settled) {
          st_.lin_err += in.lin_error;
          st_.yaw_err += in.yaw_error;
          st_.settled += 1;
        }
        st_.falls += in.fell;
        st_.episodes += in.fell || in.truncated;
      }
      if (pc_.norm_reward) {
        // gym's NormalizeReward, as the stage-2 trainer.
        ret_norm_.update(rets);
        const float inv = float(1.0 / std::sqrt(ret_norm_.var()[0] + 1e-8));
        for (int i = 0; i < N_; ++i) rew_[off + size_t(i)] *= inv;
      }
      for (int i = 0; i < N_; ++i) {
        const StepInfo& in = info_[size_t(i)];
        // A time limit is not an end: bootstrap from the final observation.
        if (in.truncated) rew_[off + size_t(i)] += gamma * float(value_of(envs_[size_t(i)]->final_obs()));
        if (in.fell || in.truncated) disc_ret_[size_t(i)] = 0.0;
      }
    }
    update();
  }

  void update() {
    const size_t TN = size_t(T_) * size_t(N_);
    MatrixXf raw(D, N_), Xl(D, N_);
    for (int i = 0; i < N_; ++i) raw.col(i) = Map<const VectorXf>(envs_[size_t(i)]->obs(), D);
    agent_.norm.normalize(raw, Xl);
    VectorXf last = agent_.critic.forward(Xl, ws_).row(0).transpose();
    std::vector<float> adv(TN), ret(TN);
    ppo::compute_gae(T_, N_, rew_.data(), val_.data(), done_.data(), last.data(), pc_.gamma,
                     pc_.gae_lambda, adv.data(), ret.data());
    ppo::Batch b;
    const Eigen::Index B = Eigen::Index(TN);
    b.obs = Map<const MatrixXf>(obs_.data(), D, B);
    b.actions = Map<const MatrixXf>(act_.data(), A, B);
    b.logp = Map<const VectorXf>(logp_.data(), B);
    b.values = Map<const VectorXf>(val_.data(), B);
    b.returns = Map<const VectorXf>(ret.data(), B);
    b.adv = Map<const VectorXf>(adv.data(), B);
    b.cost_values = b.cost_returns = b.cost_adv = VectorXf::Zero(B);
    safe::IterationCosts costs;
    upd_ = ppo::ppo_update(agent_, b, pc_, lr_, *method_, costs, rng_update_);
  }

  void log_row() {
    if (!log_)
      log_ = std::make_unique<CsvAppender>(
          dir_ + "/log.csv",
          std::vector<std::string>{"iteration", "env_steps", "time_s", "sps", "lr", "mean_reward",
                                   "tracking_error", "yaw_error", "falls", "episodes", "policy_loss",
                                   "value_loss", "entropy", "approx_kl", "clipfrac", "action_std"});
    const double sps = double(env_steps_ - steps_at_start_) / std::max(1e-9, elapsed_ - elapsed_at_start_);
    std::vector<std::string> r = {std::to_string(it_ + 1), std::to_string(env_steps_)};
    for (double x : {elapsed_, sps, lr_, st_.reward / std::max(1.0, st_.steps),
                     st_.lin_err / std::max(1.0, st_.settled), st_.yaw_err / std::max(1.0, st_.settled),
                     st_.falls, st_.episodes, upd_.policy_loss, upd_.value_loss, upd_.entropy,
                     upd_.approx_kl, upd_.clipfrac, double(agent_.log_std.array().exp().mean())})
      r.push_back(fmt(x));
    log_->row(r);
  }

  void save_state(int64_t completed) {
    nn::Checkpoint ck;
    ck.put_i64("trainer/head", std::vector<int64_t>{completed, env_steps_, N_, T_});
    ck.put_f64("trainer/elapsed", std::vector<double>{elapsed_});
    agent_.save(ck, "agent");
    nn::save_rng(ck, "trainer/rng_act", rng_act_);
    nn::save_rng(ck, "trainer/rng_update", rng_update_);
    nn::save_normalizer(ck, "trainer/ret_norm", ret_norm_);
    ck.put_f64("trainer/disc_ret", disc_ret_);
    BlobWriter w;
    for (const auto& e : envs_) {
      const std::string s = e->snapshot();
      w.put<uint64_t>(s.size());
      w.put_array(s.data(), s.size());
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
      throw InputError(path + ": trainer/head does not match ppo.num_envs/rollout_steps");
    it_ = head[0];
    env_steps_ = steps_at_start_ = head[1];
    elapsed_ = elapsed_at_start_ = ck.f64("trainer/elapsed").at(0);
    agent_.load(ck, "agent");
    nn::load_rng(ck, "trainer/rng_act", rng_act_);
    nn::load_rng(ck, "trainer/rng_update", rng_update_);
    nn::load_normalizer(ck, "trainer/ret_norm", ret_norm_);
    disc_ret_ = ck.f64("trainer/disc_ret");
    if (disc_ret_.size() != size_t(N_)) throw InputError(path + ": trainer/disc_ret does not match ppo.num_envs");
    const std::string envs = ck.text("trainer/envs");
    BlobReader r(envs);
    for (auto& e : envs_) {
      std::string s(r.get<uint64_t>(), '\0');
      r.get_array(s.data(), s.size());
      e->restore(s);
    }
    // The log ends at the state's iteration.
    const std::string log = dir_ + "/log.csv";
    if (file_exists(log)) {
      auto rows = csv_parse(read_file(log));
      std::string out;
      for (size_t k = 0; k < rows.size(); ++k)
        if (k == 0 || (!rows[k].empty() && std::stoll(rows[k][0]) <= it_)) out += csv_line(rows[k]);
      write_file_atomic(log, out);
    }
    std::fprintf(stderr, "resuming %s at iteration %lld\n", dir_.c_str(), (long long)it_);
  }

  const WalkerTrainSetup& s_;
  const WalkerTrainConfig& c_;
  const ppo::PpoConfig& pc_;
  std::string dir_;
  ThreadPool tpool_;
  std::shared_ptr<const sim::World> world_;
  std::vector<std::unique_ptr<WalkerEnv>> envs_;
  int N_ = 0, T_ = 0;
  ppo::Agent agent_;
  std::unique_ptr<safe::SafeMethod> method_;
  Rng rng_act_, rng_update_;
  nn::RunningNormalizer ret_norm_{1};
  std::vector<double> disc_ret_;
  std::vector<float> obs_, act_, logp_, val_, rew_, done_, clipped_;
  std::vector<StepInfo> info_;
  IterStats st_;
  ppo::UpdateStats upd_;
  nn::Mlp::Workspace ws_;
  std::unique_ptr<CsvAppender> log_;
  int64_t it_ = 0, env_steps_ = 0, steps_at_start_ = 0;
  double elapsed_ = 0, elapsed_at_start_ = 0, lr_ = 0;
};

}  // namespace

void validate(const WalkerTrainConfig& c, const std::string& where) {
  if (c.sim.player0 != "go2walk") throw_input(where, "sim.player0", c.sim.player0, "go2walk (the residual is the go2walk robot's)");
  check_range(c.walker.commands.segment_s, where, "walker.commands.segment_s");
  check_range(c.walker.pushes.every_s, where, "walker.pushes.every_s");
  check_range(c.walker.pushes.force, where, "walker.pushes.force");
  if (c.walker.commands.p_zero + c.walker.commands.p_top > 1)
    throw_input(where, "walker.commands.p_top", Progress::num(c.walker.commands.p_top),
                "at most 1 - walker.commands.p_zero");
  if (c.ppo.num_envs * c.ppo.rollout_steps < c.ppo.minibatches)
    throw_input(where, "ppo.minibatches", std::to_string(c.ppo.minibatches),
                "at most ppo.num_envs x ppo.rollout_steps");
}

WalkerTrainSummary train_walker(const WalkerTrainSetup& setup) {
  Trainer t(setup);
  return t.run();
}

RewardEval evaluate_training_reward(const WalkerTrainConfig& c, const policy::TaskPolicy* pol,
                                    const std::vector<uint64_t>& seeds, int steps) {
  auto world = walker_world(c);
  RewardEval out;
  double rew = 0, err = 0, settled = 0;
  policy::TaskPolicy::Scratch scratch;
  float r[A] = {};
  for (uint64_t seed : seeds) {
    WalkerEnv env(world, c.walker, seed);
    for (int k = 0; k < steps; ++k) {
      if (pol) pol->act1(env.obs(), r, scratch);
      const StepInfo in = env.step(r);
      rew += in.reward;
      if (in.settled) {
        err += in.lin_error;
        settled += 1;
      }
      if (in.fell || in.truncated) {
        out.falls += in.fell;
        break;
      }
    }
  }
  // Per scheduled step: an episode cut short by a fall earns nothing after it.
  out.reward_per_step = rew / std::max(1.0, double(seeds.size()) * steps);
  out.lin_error = err / std::max(1.0, settled);
  return out;
}

}  // namespace s2c::walker
