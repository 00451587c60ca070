#include "training/synthesis/synthesizer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "backend/base/blob.h"
#include "backend/base/csv.h"
#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "backend/base/progress.h"
#include "backend/base/thread_pool.h"
#include "backend/dist/dist.h"
#include "backend/dist/shards.h"
#include "backend/nn/parallel.h"
#include "backend/sim/controllers.h"
#include "training/synthesis/sac.h"
#include "training/synthesis/safety_game.h"

namespace s2c::synthesis {
namespace {

namespace fs = std::filesystem;
using Eigen::Map;
using Eigen::MatrixXf;

// A frozen adversary (leaderboard member): its network and normalizer.
struct AdversarySnapshot {
  int64_t step = 0;
  double score = 1.0;  // safe rate of the latest fallback against it (lower: stronger)
  std::shared_ptr<filter::SafetyNetworks> nets;
  void act(const MatrixXf& obs_raw, const MatrixXf& u, MatrixXf& d, nn::Mlp::Workspace& ws) const {
    MatrixXf x(obs_raw.rows(), obs_raw.cols());
    nets->norm.normalize(obs_raw, x);
    MatrixXf xu(x.rows() + u.rows(), x.cols());
    xu << x, u;
    const int D = nets->meta.opp_dim;
    d = nets->adversary.forward(xu, ws).topRows(D).array().tanh().matrix();
  }
};

// The random streams and games of shard j: shard 0 uses the run's own (so
// shards = 1 is the single-process synthesizer), shard j > 0 streams derived
// from them and j.
uint64_t shard_seed(uint64_t seed, int j) { return j == 0 ? seed : derive_seed(seed, 0x5348415244ull, uint64_t(j)); }

// One shard of the training games with what is per game or per shard: its
// games, its stream for actions and start states, its stream for its part of
// every minibatch, and which leaderboard member each game plays.
struct Shard {
  int id = 0, n = 0;
  std::unique_ptr<SafetyGame> game;
  Rng rng, rng_update;
  std::vector<int> member;
};

struct EvalResult {
  double certified = 0, false_safe = 0, worst_safe = 0;
  std::vector<std::pair<std::string, double>> safe_by;  // adversary -> safe rate
  std::vector<double> leaderboard_safe;
};

class Synthesizer {
 public:
  explicit Synthesizer(const SynthesisSetup& s)
      : s_(s), c_(s.cfg), dir_(s.out_dir), pool_(c_.threads), group_(s.data_parallel, s.cfg.shards, "synthesis.shards") {
    if (c_.gammas.empty() || c_.gammas.size() != c_.gamma_at.size())
      throw InputError(bad_value("config", "synthesis.gamma_at", std::to_string(c_.gamma_at.size()) + " values",
                                 "one switching point per entry of synthesis.gammas"));
    S_ = c_.shards;
    if (c_.num_envs % S_ != 0)
      throw InputError(bad_value("config", "synthesis.shards", std::to_string(S_),
                                 "must divide synthesis.num_envs (" + std::to_string(c_.num_envs) +
                                     "): every shard plays num_envs / shards games"));
    if (S_ > c_.batch)
      throw InputError(bad_value("config", "synthesis.shards", std::to_string(S_),
                                 "must be at most synthesis.batch (" + std::to_string(c_.batch) +
                                     "): every shard samples its part of each minibatch"));
    nn::set_threads(c_.threads);
    const uint64_t seed = uint64_t(c_.seed);
    const int per = c_.num_envs / S_;
    for (int k = 0; k < group_.local_shards(); ++k) {
      auto sh = std::make_unique<Shard>();
      sh->id = group_.first_shard() + k;
      sh->n = per;
      sh->game = std::make_unique<SafetyGame>(s.sim, s.rules, c_, per, shard_seed(derive_seed(seed, 1), sh->id),
                                              &pool_);
      sh->rng = Rng(shard_seed(derive_seed(seed, 4), sh->id));
      sh->rng_update = Rng(shard_seed(derive_seed(seed, 5), sh->id));
      sh->member.assign(size_t(per), -1);
      shards_.push_back(std::move(sh));
    }
    game0_ = shards_[0]->game.get();
    eval_ = std::make_unique<SafetyGame>(s.sim, s.rules, c_, c_.eval_states, derive_seed(seed, 2), &pool_);
    O_ = game0_->obs_dim();
    A_ = game0_->act_dim();
    D_ = game0_->adv_dim();
    Rng init(derive_seed(seed, 3));
    agents_ = std::make_unique<SafetyAgents>(O_, A_, D_, c_, init);
    replay_ = std::make_unique<ReplayBuffer>(c_.replay, O_, A_, D_);
    Rng states(derive_seed(seed, 6));
    for (int i = 0; i < c_.eval_states; ++i) eval_states_.push_back(eval_->sample(states));
  }

  SynthesisSummary run() {
    std::string state;  // state.ckpt's bytes (rank 0 reads them; empty: a fresh run)
    if (group_.root()) {
      make_dirs(dir_);
      if (s_.resume && file_exists(dir_ + "/state.ckpt")) state = read_file(dir_ + "/state.ckpt");
    }
    group_.broadcast(state);
    if (!state.empty()) resume(state);
    else fresh();
    share_observations();
    Progress prog("synthesize " + game0_->meta().robot + " vs " + game0_->meta().opponent,
                  long(c_.env_steps), "steps");
    auto t0 = std::chrono::steady_clock::now();
    const double elapsed0 = elapsed_;
    const double exchanged0 = group_.exchange_seconds();
    const int n = c_.num_envs / S_;
    MatrixXf u, d;
    std::vector<std::string> mine;
    std::vector<Transitions> parts(shards_.size());
    std::vector<SafetyAgents::Part> refs;
    for (size_t k = 0; k < shards_.size(); ++k) refs.push_back({&parts[k], &shards_[k]->rng_update});
    while (steps_ < c_.env_steps) {
      update_gamma();
      // The observation normalizer sees every shard's observations, in shard order.
      for (const MatrixXf& o : obs_) agents_->update_normalizer(o);
      mine.clear();
      for (auto& shp : shards_) {
        Shard& sh = *shp;
        SafetyGame& game = *sh.game;
        const MatrixXf& obs = obs_[size_t(sh.id)];
        if (steps_ < c_.warmup_steps) {
          // Uniform in [-1, 1] from the shard's seeded stream (resumable, and
          // the same run for the same seed).
          u.resize(A_, n);
          d.resize(D_, n);
          for (Eigen::Index k = 0; k < u.size(); ++k) u.data()[k] = float(sh.rng.uniform(-1.0, 1.0));
          for (Eigen::Index k = 0; k < d.size(); ++k) d.data()[k] = float(sh.rng.uniform(-1.0, 1.0));
        } else {
          agents_->fallback_act(obs, true, sh.rng, u);
          agents_->adversary_act(obs, u, true, sh.rng, d);
          leaderboard_actions(sh, obs, u, d);
        }
        game.step(u.data(), d.data());
        // The shard's transitions (from obs_, the observations before the
        // step), then its observations after the restarts.
        BlobWriter w;
        w.put_array(u.data(), size_t(u.size()));
        w.put_array(d.data(), size_t(d.size()));
        w.put_array(game.next_obs().data(), size_t(O_) * size_t(n));
        w.put_vector(game.margin());
        w.put_vector(game.terminal());
        for (int i = 0; i < n; ++i)
          if (game.terminal()[size_t(i)] || game.truncated()[size_t(i)]) restart(sh, i);
        w.put_array(game.obs(), size_t(O_) * size_t(n));
        mine.push_back(w.take());
      }
      // Every shard's transitions enter the replay buffer (the same on every
      // rank), in shard order.
      const std::vector<std::string> all = group_.gather(std::move(mine));
      mine = {};
      MatrixXf tu(A_, n), td(D_, n), next(O_, n);
      std::vector<float> margin;
      std::vector<uint8_t> terminal;
      for (int j = 0; j < S_; ++j) {
        BlobReader r(all[size_t(j)]);
        r.get_array(tu.data(), size_t(tu.size()));
        r.get_array(td.data(), size_t(td.size()));
        r.get_array(next.data(), size_t(next.size()));
        r.get_vector(margin);
        r.get_vector(terminal);
        MatrixXf& obs = obs_[size_t(j)];
        for (int i = 0; i < n; ++i)
          replay_->add(obs.col(i).data(), tu.col(i).data(), td.col(i).data(), next.col(i).data(),
                       margin[size_t(i)], terminal[size_t(i)] != 0);
        r.get_array(obs.data(), size_t(obs.size()));
      }
      steps_ += c_.num_envs;
      if (steps_ >= c_.warmup_steps && replay_->size() >= c_.batch) {
        for (int k = 0; k < c_.updates_per_step; ++k) {
          // Shard j samples its part of the minibatch with its own stream.
          for (size_t p = 0; p < shards_.size(); ++p) {
            const int j = shards_[p]->id;
            const int part = int(int64_t(c_.batch) * (j + 1) / S_ - int64_t(c_.batch) * j / S_);
            replay_->sample(part, shards_[p]->rng_update, parts[p]);
          }
          last_ = agents_->update(refs, c_.batch, gamma_, exchange_);
        }
      }
      elapsed_ = elapsed0 + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      exchanged_ = group_.exchange_seconds() - exchanged0;
      if (steps_ >= next_eval_) {
        evaluate_and_ratchet();
        next_eval_ += c_.eval_every;
        save_state();
        if (c_.patience > 0 && stale_ >= c_.patience) {
          if (group_.root())
            std::fprintf(stderr, "synthesize: no ratchet progress in %d evaluations, stopping\n", stale_);
          break;
        }
      }
      prog.update(long(std::min(steps_, c_.env_steps)),
                  {{"gamma", Progress::num(gamma_, 5)},
                   {"critic", Progress::num(last_.critic_loss)},
                   {"certified", Progress::num(best_.certified)},
                   {"worst safe", Progress::num(last_eval_.worst_safe)}});
      if (s_.stop_after_steps > 0 && steps_ >= s_.stop_after_steps && steps_ < c_.env_steps) {
        save_state();
        SynthesisSummary partial;
        partial.env_steps = steps_;
        partial.seconds = elapsed_;
        fill_parallel(partial);
        return partial;
      }
    }
    if (!kept_any_) evaluate_and_ratchet();  // a run shorter than one evaluation still exports
    prog.finish();
    save_state();
    return finish();
  }

 private:
  void fresh() {
    steps_ = 0;
    elapsed_ = 0;
    next_eval_ = c_.eval_every;
    if (group_.root()) {
      write_file_atomic(dir_ + "/config.yaml", s_.config_yaml);
      for (const char* f : {"/synth.csv", "/synthesis.json", "/leaderboard.csv"})
        if (file_exists(dir_ + f)) fs::remove(dir_ + f);
    }
    for (auto& sh : shards_)
      for (int i = 0; i < sh->n; ++i) restart(*sh, i);
  }

  // Every shard's current observations (O x n each) on every rank, in shard order.
  void share_observations() {
    std::vector<std::string> mine;
    for (auto& sh : shards_) {
      BlobWriter w;
      w.put_array(sh->game->obs(), size_t(O_) * size_t(sh->n));
      mine.push_back(w.take());
    }
    const std::vector<std::string> all = group_.gather(std::move(mine));
    obs_.assign(size_t(S_), MatrixXf(O_, c_.num_envs / S_));
    for (int j = 0; j < S_; ++j) {
      BlobReader r(all[size_t(j)]);
      r.get_array(obs_[size_t(j)].data(), size_t(obs_[size_t(j)].size()));
    }
  }

  void restart(Shard& sh, int i) {
    Rng& rng = sh.rng;
    std::vector<int>& member = sh.member;
    sh.game->reset(i, sh.game->sample(rng));
    member[size_t(i)] = -1;
    if (!leaderboard_.empty() && rng.uniform() < c_.leaderboard_prob) {
      std::vector<double> w;
      double total = 0;
      for (auto& m : leaderboard_) {
        w.push_back(std::exp(-c_.leaderboard_beta * m.score));
        total += w.back();
      }
      double r = rng.uniform() * total;
      for (size_t k = 0; k < w.size(); ++k) {
        r -= w[k];
        if (r <= 0) {
          member[size_t(i)] = int(k);
          break;
        }
      }
      if (member[size_t(i)] < 0) member[size_t(i)] = int(w.size()) - 1;
    }
  }

  void leaderboard_actions(const Shard& sh, const MatrixXf& obs, const MatrixXf& u, MatrixXf& d) {
    for (size_t k = 0; k < leaderboard_.size(); ++k) {
      std::vector<int> envs;
      for (int i = 0; i < sh.n; ++i)
        if (sh.member[size_t(i)] == int(k)) envs.push_back(i);
      if (envs.empty()) continue;
      MatrixXf o(O_, envs.size()), uu(A_, envs.size()), dd;
      for (size_t j = 0; j < envs.size(); ++j) {
        o.col(Eigen::Index(j)) = obs.col(envs[j]);
        uu.col(Eigen::Index(j)) = u.col(envs[j]);
      }
      leaderboard_[k].act(o, uu, dd, ws_);
      for (size_t j = 0; j < envs.size(); ++j) d.col(envs[j]) = dd.col(Eigen::Index(j));
    }
  }

  void update_gamma() {
    const double frac = double(steps_) / double(c_.env_steps);
    size_t k = 0;
    for (size_t i = 0; i < c_.gamma_at.size(); ++i)
      if (frac >= c_.gamma_at[i]) k = i;
    if (int(k) != gamma_index_) {
      if (gamma_index_ >= 0) agents_->reset_temperatures();  // as ISAACS, at each jump
      gamma_index_ = int(k);
    }
    gamma_ = c_.gammas[k];
  }

  // Rolls out the fallback from every evaluation state against one adversary;
  // returns per state whether the ego stayed safe for the horizon.
  // `defender`: the fallback that plays the ego (the learner, or the kept
  // incumbent); "current" is always the learner's current adversary.
  std::vector<uint8_t> rollout(const std::string& kind, const AdversarySnapshot* snap,
                               SafetyAgents& defender) {
    const int N = eval_->num_envs();
    for (int i = 0; i < N; ++i) eval_->reset(i, eval_states_[size_t(i)]);
    std::vector<uint8_t> safe(size_t(N), 1), active(size_t(N), 1);
    const int H = std::max(1, int(std::lround(c_.eval_horizon_s / s_.rules.control_dt)));
    std::unique_ptr<sim::Controller> scripted;
    if (kind != "current" && kind != "zero" && !snap)
      scripted = sim::make_controller(kind, N, derive_seed(uint64_t(c_.seed), 9));
    MatrixXf u, d(D_, N);
    Rng unused(0);
    std::vector<float> opp(size_t(N) * eval_->opp_act_dim());
    for (int t = 0; t < H; ++t) {
      Map<const MatrixXf> obs(eval_->obs(), O_, N);
      defender.fallback_act(obs, false, unused, u);
      if (kind == "current") agents_->adversary_act(obs, u, false, unused, d);
      else if (snap) snap->act(obs, u, d, ws_);
      else {
        d.setZero();
        if (scripted) {
          scripted->act(eval_->vec(), 1 - game0_->ego(), opp.data());
          for (int i = 0; i < N; ++i)
            for (int k = 0; k < eval_->opp_act_dim(); ++k) d(k, i) = opp[size_t(i) * eval_->opp_act_dim() + k];
        }
      }
      eval_->step(u.data(), d.data());
      if (scripted) scripted->after_step(eval_->vec());
      for (int i = 0; i < N; ++i) {
        if (!active[size_t(i)]) continue;
        if (eval_->ego_failed()[size_t(i)]) safe[size_t(i)] = 0;
        if (eval_->terminal()[size_t(i)] || eval_->truncated()[size_t(i)]) active[size_t(i)] = 0;
      }
    }
    return safe;
  }

  // Scores `defender` (its fallback, and its value for certification) against
  // the current adversary set: the learner's adversary, zero, the scripted
  // attackers and every leaderboard member.
  EvalResult evaluate(SafetyAgents& defender) {
    EvalResult r;
    const int N = eval_->num_envs();
    for (int i = 0; i < N; ++i) eval_->reset(i, eval_states_[size_t(i)]);
    Map<const MatrixXf> obs0(eval_->obs(), O_, N);
    Eigen::RowVectorXf v0 = defender.value(obs0);
    std::vector<uint8_t> worst(size_t(N), 1);
    auto fold = [&](const std::string& name, const std::vector<uint8_t>& safe) {
      double n = 0;
      for (int i = 0; i < N; ++i) {
        worst[size_t(i)] &= safe[size_t(i)];
        n += safe[size_t(i)];
      }
      r.safe_by.push_back({name, n / N});
      return n / N;
    };
    fold("current", rollout("current", nullptr, defender));
    fold("zero", rollout("zero", nullptr, defender));
    for (const auto& s : c_.scripted) fold(s, rollout(s, nullptr, defender));
    for (const auto& m : leaderboard_)
      r.leaderboard_safe.push_back(fold("leaderboard", rollout("", &m, defender)));
    for (int i = 0; i < N; ++i) {
      bool certified = v0[i] >= 0;
      r.certified += certified && worst[size_t(i)];
      r.false_safe += certified && !worst[size_t(i)];
      r.worst_safe += worst[size_t(i)];
    }
    r.certified /= N;
    r.false_safe /= N;
    r.worst_safe /= N;
    return r;
  }

  void evaluate_and_ratchet() {
    ++evaluations_;
    EvalResult r = evaluate(*agents_);
    last_eval_ = r;
    // The incumbent (the kept filter) is re-scored against the same adversary
    // set before the comparison: its old score was measured against another
    // leaderboard and another current adversary, so comparing with it would
    // let the ratchet keep (or reject) a filter on a stale number.
    const bool had_incumbent = kept_any_ && incumbent_;
    if (had_incumbent) best_ = evaluate(*incumbent_);
    const EvalResult incumbent = best_;
    // Leaderboard: scores from this evaluation, the current adversary joins,
    // the weakest (highest safe rate against it) leaves.
    for (size_t k = 0; k < leaderboard_.size(); ++k) leaderboard_[k].score = r.leaderboard_safe[k];
    if (c_.leaderboard > 0) {
      AdversarySnapshot snap;
      snap.step = steps_;
      snap.score = r.safe_by[0].second;
      snap.nets = agents_->export_networks(game0_->meta());
      leaderboard_.push_back(std::move(snap));
      if (int(leaderboard_.size()) > c_.leaderboard) {
        auto weakest = std::max_element(leaderboard_.begin(), leaderboard_.end(),
                                        [](const auto& a, const auto& b) { return a.score < b.score; });
        leaderboard_.erase(weakest);
        for (auto& sh : shards_)
          for (auto& m : sh->member) m = -1;  // members change: current games use the learner
      }
    }
    // The ratchet: keep this filter only if the certified set did not shrink
    // (ties: fewer false-safe states, then the newer one).
    bool keep = !kept_any_ || r.certified > best_.certified ||
                (r.certified == best_.certified && r.false_safe <= best_.false_safe);
    if (keep) {
      const bool grew = !kept_any_ || r.certified > best_.certified;
      best_ = r;
      kept_any_ = true;
      stale_ = grew ? 0 : stale_ + 1;
      incumbent_ = std::make_unique<SafetyAgents>(*agents_);
      if (group_.root()) export_filter();
    } else {
      ++stale_;
    }
    std::vector<std::string> head = {"env_steps", "updates", "gamma", "critic_loss", "fallback_loss",
                                     "adversary_loss", "alpha_c", "alpha_d", "q_mean",
                                     "certified_share", "false_safe_share", "worst_safe_rate"};
    std::vector<std::string> row = {std::to_string(steps_), std::to_string(agents_->updates()),
                                    Progress::num(gamma_, 6), Progress::num(last_.critic_loss),
                                    Progress::num(last_.fallback_loss), Progress::num(last_.adversary_loss),
                                    Progress::num(last_.alpha_c), Progress::num(last_.alpha_d),
                                    Progress::num(last_.q_mean), Progress::num(r.certified),
                                    Progress::num(r.false_safe), Progress::num(r.worst_safe)};
    double lb_min = 1;
    for (auto& [name, v] : r.safe_by) {
      if (name == "leaderboard") lb_min = std::min(lb_min, v);
      else {
        head.push_back("safe_vs_" + name);
        row.push_back(Progress::num(v));
      }
    }
    // incumbent_*: the kept filter re-scored in this evaluation (empty before the first).
    head.insert(head.end(), {"safe_vs_leaderboard_min", "incumbent_certified_share",
                             "incumbent_false_safe_share", "kept", "best_certified_share"});
    const bool had = had_incumbent;
    row.insert(row.end(), {Progress::num(lb_min), had ? Progress::num(incumbent.certified) : "",
                           had ? Progress::num(incumbent.false_safe) : "", keep ? "1" : "0",
                           Progress::num(best_.certified)});
    if (!group_.root()) return;  // every rank decides the same; rank 0 writes
    CsvAppender(dir_ + "/synth.csv", head).row(row);
    std::string lb = csv_line({"step", "safe_rate_against"});
    for (auto& m : leaderboard_) lb += csv_line({std::to_string(m.step), Progress::num(m.score)});
    write_file_atomic(dir_ + "/leaderboard.csv", lb);
  }

  void export_filter() {
    auto nets = agents_->export_networks(game0_->meta());
    std::string extra = "# kept at env step " + std::to_string(steps_) + ": certified share " +
                        Progress::num(best_.certified) + ", false-safe share " +
                        Progress::num(best_.false_safe) + ", worst-case safe rate " +
                        Progress::num(best_.worst_safe) + "\n";
    const std::string tmp = dir_ + "/filter.tmp", out = dir_ + "/filter";
    fs::remove_all(tmp);
    nets->save(tmp, extra);
    fs::remove_all(out);
    fs::rename(tmp, out);
  }

  SynthesisSummary finish() {
    SynthesisSummary sum;
    sum.env_steps = steps_;
    sum.updates = agents_->updates();
    sum.evaluations = evaluations_;
    sum.seconds = elapsed_;
    sum.certified_share = best_.certified;
    sum.false_safe_share = best_.false_safe;
    sum.worst_safe_rate = best_.worst_safe;
    sum.filter_dir = dir_ + "/filter";
    sum.complete = true;
    fill_parallel(sum);
    if (!group_.root()) return sum;
    nlohmann::json j = {{"env_steps", steps_}, {"updates", sum.updates}, {"evaluations", evaluations_},
                        {"seconds", elapsed_}, {"certified_share", best_.certified},
                        {"false_safe_share", best_.false_safe}, {"worst_safe_rate", best_.worst_safe},
                        {"robot", game0_->meta().robot}, {"opponent", game0_->meta().opponent}};
    write_file_atomic(dir_ + "/synthesis.json", j.dump(2) + "\n");
    return sum;
  }

  void fill_parallel(SynthesisSummary& sum) const {
    sum.ranks = group_.size();
    sum.shards = S_;
    sum.exchange_seconds = exchanged_;
  }

  // One shard's state (its games and leaderboard members, its streams). With
  // shards = 1 these entries sit at the top of state.ckpt, as before
  // sharding; with S > 1 each shard's is a checkpoint of its own under "shardJ".
  void save_shard(const Shard& sh, nn::Checkpoint& ck) const {
    nn::save_rng(ck, "rng", sh.rng);
    nn::save_rng(ck, "rng_update", sh.rng_update);
    BlobWriter w;
    for (int i = 0; i < sh.n; ++i) {
      w.put<int32_t>(sh.member[size_t(i)]);
      std::string e = sh.game->vec().env(i).snapshot();
      w.put<uint64_t>(e.size());
      w.put_array(e.data(), e.size());
    }
    ck.put_text("envs", w.bytes());
  }

  void load_shard(Shard& sh, const nn::Checkpoint& ck) {
    nn::load_rng(ck, "rng", sh.rng);
    nn::load_rng(ck, "rng_update", sh.rng_update);
    std::string envs = ck.text("envs");
    BlobReader r(envs);
    for (int i = 0; i < sh.n; ++i) {
      sh.member[size_t(i)] = r.get<int32_t>();
      uint64_t len = r.get<uint64_t>();
      std::string e(len, '\0');
      r.get_array(e.data(), len);
      sh.game->vec().env(i).restore(e);
    }
    sh.game->vec().refresh_observations();
  }

  // The resume check's hash: synthesis.shards counts only away from its default.
  std::string config_hash() const { return config::hash_text(without_new_defaults(s_.config_yaml)); }

  // Every rank takes part (the shards' states travel to rank 0, which writes).
  void save_state() {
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
    if (S_ > 1) ck.put_i64("shards", std::vector<int64_t>{S_});
    ck.put_text("config_hash", config_hash());
    ck.put_i64("head", std::vector<int64_t>{steps_, next_eval_, evaluations_, stale_, kept_any_,
                                            gamma_index_});
    ck.put_f64("best", std::vector<double>{best_.certified, best_.false_safe, best_.worst_safe, elapsed_});
    agents_->save(ck, "agents");
    if (incumbent_) {
      ck.put_i64("incumbent/present", std::vector<int64_t>{1});
      incumbent_->save(ck, "incumbent");
    }
    replay_->save(ck, "replay");
    ck.put_i64("leaderboard/n", std::vector<int64_t>{int64_t(leaderboard_.size())});
    for (size_t k = 0; k < leaderboard_.size(); ++k) {
      std::string q = "leaderboard/" + std::to_string(k);
      ck.put_f64(q + "/score", std::vector<double>{leaderboard_[k].score, double(leaderboard_[k].step)});
      nn::save_mlp(ck, q + "/adversary", leaderboard_[k].nets->adversary);
      nn::save_normalizer(ck, q + "/obs_norm", leaderboard_[k].nets->norm);
    }
    ck.save(dir_ + "/state.ckpt");
  }

  // From state.ckpt's bytes (read by rank 0, the same on every rank): every
  // rank checks them the same way and loads the shared state and its shards.
  void resume(std::string_view bytes) {
    const std::string path = dir_ + "/state.ckpt";
    auto ck = nn::Checkpoint::parse(bytes, path);
    if (ck.text("config_hash") != config_hash())
      throw InputError(path + ": the run was started with another configuration; resume with the "
                       "same settings or use a new --out");
    const int64_t saved_shards = ck.has("shards") ? ck.i64("shards").at(0) : 1;
    if (saved_shards != S_)
      throw InputError(bad_value(path, "shards", std::to_string(saved_shards),
                                 "the run has synthesis.shards = " + std::to_string(S_)));
    auto h = ck.i64("head");
    steps_ = h.at(0);
    next_eval_ = h.at(1);
    evaluations_ = h.at(2);
    stale_ = int(h.at(3));
    kept_any_ = h.at(4) != 0;
    gamma_index_ = int(h.at(5));
    auto b = ck.f64("best");
    best_.certified = b.at(0);
    best_.false_safe = b.at(1);
    best_.worst_safe = b.at(2);
    elapsed_ = b.at(3);
    agents_->load(ck, "agents");
    incumbent_.reset();
    if (ck.has("incumbent/present")) {  // absent in states written before re-scoring
      Rng init(derive_seed(uint64_t(c_.seed), 3));
      incumbent_ = std::make_unique<SafetyAgents>(O_, A_, D_, c_, init);
      incumbent_->load(ck, "incumbent");
    }
    replay_->load(ck, "replay");
    leaderboard_.clear();
    const int64_t n = ck.i64("leaderboard/n").at(0);
    for (int64_t k = 0; k < n; ++k) {
      std::string q = "leaderboard/" + std::to_string(k);
      AdversarySnapshot m;
      auto sc = ck.f64(q + "/score");
      m.score = sc.at(0);
      m.step = int64_t(sc.at(1));
      m.nets = agents_->export_networks(game0_->meta());
      m.nets->adversary = nn::make_mlp(ck, q + "/adversary");
      m.nets->norm = nn::make_normalizer(ck, q + "/obs_norm", O_);
      leaderboard_.push_back(std::move(m));
    }
    if (S_ == 1) {
      load_shard(*shards_[0], ck);
    } else {
      for (auto& sh : shards_) {
        const std::string key = "shard" + std::to_string(sh->id);
        load_shard(*sh, nn::Checkpoint::parse(ck.text(key), path + ": " + key));
      }
    }
    if (group_.root()) std::fprintf(stderr, "resuming %s at step %lld\n", dir_.c_str(), (long long)steps_);
  }

  const SynthesisSetup& s_;
  const SynthesisConfig& c_;
  std::string dir_;
  ThreadPool pool_;
  dist::ShardGroup group_;
  const dist::ShardExchange exchange_ = group_.exchange();  // after group_
  int S_ = 1;
  std::vector<std::unique_ptr<Shard>> shards_;  // this rank's shards, in order
  SafetyGame* game0_ = nullptr;                 // the first one's games (their dimensions and meta)
  std::vector<MatrixXf> obs_;                   // every shard's current observations, in shard order
  std::unique_ptr<SafetyGame> eval_;
  std::unique_ptr<SafetyAgents> agents_;
  std::unique_ptr<SafetyAgents> incumbent_;  // the kept filter's networks (re-scored at every evaluation)
  std::unique_ptr<ReplayBuffer> replay_;
  std::vector<StartState> eval_states_;
  std::vector<AdversarySnapshot> leaderboard_;
  nn::Mlp::Workspace ws_;
  SacStats last_;
  EvalResult best_, last_eval_;
  int O_ = 0, A_ = 0, D_ = 0, stale_ = 0, gamma_index_ = -1;
  int64_t steps_ = 0, next_eval_ = 0, evaluations_ = 0;
  bool kept_any_ = false;
  double gamma_ = 0.99, elapsed_ = 0;
  double exchanged_ = 0;  // time in exchanges over the steps of this process (as elapsed_ counts them)
};

}  // namespace

SynthesisSummary synthesize(const SynthesisSetup& setup) {
  Synthesizer s(setup);
  return s.run();
}

}  // namespace s2c::synthesis
