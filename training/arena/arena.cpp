#include "training/arena/arena.h"

#include <algorithm>

#include "backend/sim/controllers.h"
#include "backend/sim/vec_env.h"
#include "training/ppo/filter_hook.h"

namespace s2c::arena {

std::vector<GameResult> play(std::shared_ptr<const sim::World> world, const Player& p0,
                             const Player& p1, const MatchOptions& opt, ThreadPool* pool) {
  std::vector<GameResult> out;
  if (opt.games <= 0) return out;
  const int n = std::max(1, std::min(opt.parallel, opt.games));
  sim::VecEnv ve(world, n, opt.seed, pool, opt.env);
  const Player* players[2] = {&p0, &p1};
  std::array<std::unique_ptr<ppo::FilterHook>, 2> hooks;
  std::array<std::unique_ptr<sim::Controller>, 2> scripted;
  std::array<std::vector<Rng>, 2> rngs;  // per game, for stochastic policies
  for (int p = 0; p < 2; ++p) {
    if (players[p]->filter)
      hooks[p] = std::make_unique<ppo::FilterHook>(players[p]->filter, n, pool ? pool->size() : 1);
    if (!players[p]->policy)
      scripted[p] = sim::make_controller(players[p]->scripted, n, derive_seed(opt.seed, 0x5C, p));
    rngs[p].resize(size_t(n));
  }
  std::vector<int> game(size_t(n), -1);
  int next = 0;
  auto start = [&](int i) {
    if (next >= opt.games) {
      game[size_t(i)] = -1;
      return;
    }
    game[size_t(i)] = next;
    uint64_t s = derive_seed(opt.seed, 0x6A3E, uint64_t(next));
    ve.env(i).reseed(s);
    ve.env(i).reset();
    ve.refresh_observations(i);
    for (int p = 0; p < 2; ++p) {
      rngs[p][size_t(i)].reseed(derive_seed(s, 0xAC7, p));
      if (hooks[p]) hooks[p]->on_episode_start(i, p);
    }
    ++next;
  };
  for (int i = 0; i < n; ++i) start(i);
  std::array<std::vector<float>, 2> act;
  for (int p = 0; p < 2; ++p) act[p].assign(size_t(n) * ve.action_dim(p), 0.f);
  nn::Mlp::Workspace ws;
  out.resize(size_t(opt.games));
  int done = 0;
  while (done < opt.games) {
    for (int p = 0; p < 2; ++p) {
      const int A = ve.action_dim(p), D = ve.policy_obs_dim(p);
      if (players[p]->policy) {
        Eigen::Map<const Eigen::MatrixXf> obs(ve.policy_obs(p), D, n);
        Eigen::MatrixXf a;
        players[p]->policy->act(obs, true, nullptr, a, ws);
        if (!players[p]->deterministic) {
          const auto& ls = players[p]->policy->log_std();
          for (int i = 0; i < n; ++i)
            for (int k = 0; k < A; ++k)
              a(k, i) = std::clamp(a(k, i) + std::exp(ls[k]) * float(rngs[p][size_t(i)].normal()),
                                   -1.f, 1.f);
        }
        std::copy(a.data(), a.data() + size_t(n) * A, act[p].begin());
      } else {
        scripted[p]->act(ve, p, act[p].data());
      }
    }
    ve.step({act[0].data(), act[1].data()}, {hooks[0].get(), hooks[1].get()});
    for (int p = 0; p < 2; ++p)
      if (scripted[p]) scripted[p]->after_step(ve);
    if (opt.observer)
      for (int i = 0; i < n; ++i)
        if (game[size_t(i)] >= 0 && !ve.done()[i])
          opt.observer(game[size_t(i)], ve.env(i), ve.executed(0) + size_t(i) * ve.action_dim(0),
                       ve.executed(1) + size_t(i) * ve.action_dim(1),
                       hooks[0] ? &hooks[0]->last(i) : nullptr);
    for (const auto& [i, sum] : ve.finished()) {
      int g = game[size_t(i)];
      if (g < 0) continue;
      out[size_t(g)] = GameResult{g, derive_seed(opt.seed, 0x6A3E, uint64_t(g)), sum};
      if (opt.on_end) opt.on_end(g, sum);
      ++done;
      start(i);
    }
  }
  return out;
}

}  // namespace s2c::arena
