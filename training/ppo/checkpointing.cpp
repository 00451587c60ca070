// Checkpointing of the stage-2 trainer: snapshots (DIR/checkpoints/iter_N.ckpt
// and index.csv), the resume state DIR/state.ckpt (every shard's games, random
// streams and returns in flight, the learners, methods, normalizers, pool and
// statistics windows) and resuming bit for bit from it.
#include <cstdio>
#include <filesystem>

#include "backend/base/blob.h"
#include "backend/base/config.h"
#include "backend/base/csv.h"
#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "backend/nn/checkpoint.h"
#include "training/ppo/trainer_impl.h"

namespace s2c::ppo::detail {
namespace {

// Keeps the rows of a CSV log up to iteration `upto` (the header too).
void trim_csv(const std::string& path, int64_t upto) {
  if (!file_exists(path)) return;
  auto rows = csv_parse(read_file(path));
  std::string out;
  for (size_t r = 0; r < rows.size(); ++r)
    if (r == 0 || (!rows[r].empty() && std::stoll(rows[r][0]) <= upto)) out += csv_line(rows[r]);
  write_file_atomic(path, out);
}

}  // namespace

// A resumed run (--resume with DIR/state.ckpt) or a fresh one.
void Trainer::start_or_resume() {
  // Rank 0 owns the run folder: it reads the resume state and sends it on.
  std::string state;
  if (shard_group_.root()) {
    make_dirs(out_dir_ + "/checkpoints");
    if (setup_.resume && file_exists(out_dir_ + "/state.ckpt")) state = "1" + read_file(out_dir_ + "/state.ckpt");
  }
  shard_group_.broadcast(state);
  if (!state.empty()) resume(std::string_view(state).substr(1));
  else fresh_start();
}

// After iteration `completed`: a snapshot every checkpoint_every iterations
// and at the end (with the resume state), else the resume state alone when
// the run stops here.
void Trainer::checkpoint(int64_t completed, bool stopping) {
  if (completed % config_.checkpoint_every == 0 || completed == ppo_config_.iterations) snapshot(completed);
  else if (stopping)
    save_state(completed);
}

// DIR/checkpoints/iter_N.ckpt of the learners and their rows of index.csv
// (the window's statistics, which then start over), then the resume state.
void Trainer::snapshot(int64_t iteration) {
  if (shard_group_.root()) {
    nn::Checkpoint ck;
    for (int p = 0; p < 2; ++p)
      if (learner_[p]) agent_[p].policy(meta(p, iteration)).save(ck, "seat" + std::to_string(p));
    ck.save(out_dir_ + "/checkpoints/" + iter_name(iteration));
    CsvAppender idx(out_dir_ + "/checkpoints/index.csv",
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

// ------------------------------------------------------------ resume
// One shard's state (its games, scripted opponents, random streams, returns
// in flight). With shards = 1 these entries sit at the top of state.ckpt,
// as before sharding; with S > 1 each shard's is a checkpoint of its own
// under "shardJ".
void Trainer::save_shard(const Shard& sh, nn::Checkpoint& ck) const {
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
    std::string env = sh.envs->env(i).snapshot();
    w.put<uint64_t>(env.size());
    w.put_array(env.data(), env.size());
  }
  ck.put_text("trainer/envs", w.bytes());
}

void Trainer::load_shard(Shard& sh, const nn::Checkpoint& ck, const std::string& path) {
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
    sh.envs->env(i).restore(env);
  }
  sh.envs->refresh_observations();
}

// `completed`: iterations done (the resumed run starts with iteration `completed`).
// Every rank takes part (the shards' states travel to rank 0, which writes).
void Trainer::save_state(int64_t completed) {
  nn::Checkpoint ck;
  std::vector<std::string> shard_states;
  if (num_shards_ == 1) {
    save_shard(*shards_[0], ck);
  } else {
    std::vector<std::string> mine;
    for (auto& sh : shards_) {
      nn::Checkpoint sc;
      save_shard(*sh, sc);
      mine.push_back(sc.serialize());
    }
    shard_states = shard_group_.gather(std::move(mine));
  }
  if (!shard_group_.root()) return;
  for (size_t j = 0; j < shard_states.size(); ++j) ck.put_text("shard" + std::to_string(j), shard_states[j]);
  std::vector<int64_t> head = {completed, env_steps_, num_envs_, rollout_steps_};
  ck.put_i64("trainer/head", head);
  if (num_shards_ > 1) ck.put_i64("trainer/shards", std::vector<int64_t>{num_shards_});
  ck.put_f64("trainer/elapsed", std::vector<double>{elapsed_});
  for (int p = 0; p < 2; ++p) {
    std::string q = "seat" + std::to_string(p);
    if (learner_[p]) agent_[p].save(ck, q);
    method_[p]->save(ck, q + "/method");
    const SeatStats& ws = window_stats_[p];
    ck.put_f64(q + "/window", std::vector<double>{ws.episodes, ws.ret, ws.score, ws.pool_episodes,
                                                  ws.pool_score, ws.self_episodes, ws.self_payoff,
                                                  ws.safe, ws.cost, ws.steps, ws.interventions});
    nn::save_normalizer(ck, q + "/ret_norm", return_norm_[p]);
  }
  opponent_pool_.save(ck, "pool");
  ck.put_text("trainer/config_hash", config::hash_text(without_new_defaults(setup_.config_yaml)));
  ck.save(out_dir_ + "/state.ckpt");
}

// From state.ckpt's bytes (read by rank 0, the same on every rank): every
// rank checks them the same way and loads the global state and its shards.
void Trainer::resume(std::string_view bytes) {
  const std::string path = out_dir_ + "/state.ckpt";
  auto ck = nn::Checkpoint::parse(bytes, path);
  if (ck.text("trainer/config_hash") != config::hash_text(without_new_defaults(setup_.config_yaml)))
    throw InputError(path + ": the run was started with another configuration (see " + out_dir_ +
                     "/config.yaml); resume with the same settings or use a new --out");
  auto head = ck.i64("trainer/head");
  if (head.size() != 4 || head[2] != num_envs_ || head[3] != rollout_steps_)
    throw InputError(path + ": trainer/head does not match num_envs/rollout_steps");
  const int64_t saved_shards = ck.has("trainer/shards") ? ck.i64("trainer/shards").at(0) : 1;
  if (saved_shards != num_shards_)
    throw InputError(bad_value(path, "trainer/shards", std::to_string(saved_shards),
                               "the run has train.ppo.shards = " + std::to_string(num_shards_)));
  iteration_ = head[0];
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
    nn::load_normalizer(ck, q + "/ret_norm", return_norm_[p]);
  }
  opponent_pool_.load(ck, "pool");
  if (num_shards_ == 1) {
    load_shard(*shards_[0], ck, path);
  } else {
    for (auto& sh : shards_) {
      const std::string name = "shard" + std::to_string(sh->id);
      if (!ck.has(name)) throw InputError(bad_value(path, "entry", name, "missing: every shard's state is saved"));
      const std::string blob = ck.text(name);
      load_shard(*sh, nn::Checkpoint::parse(blob, path + " (" + name + ")"), path);
    }
  }
  if (!shard_group_.root()) return;
  // Keep the log and the snapshot index consistent with the state.
  trim_csv(out_dir_ + "/log.csv", iteration_);
  trim_csv(out_dir_ + "/checkpoints/index.csv", iteration_);
  std::fprintf(stderr, "resuming %s at iteration %lld\n", out_dir_.c_str(), (long long)iteration_);
}

}  // namespace s2c::ppo::detail
