// The opponent pool of stage 2 (fictitious self-play): frozen snapshots of
// each seat's policy, added periodically, sampled with prioritized fictitious
// self-play toward a 50 % win rate (AlphaStar's PFSP weight x(1 - x), x the
// learner's estimated probability of beating the member, from a running win
// table with `prior` pseudo-games at 50 %). `uniform` (train.pool.sampling:
// uniform, an ablation) draws every member with the same probability instead.
#pragma once

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "backend/base/rng.h"
#include "backend/nn/checkpoint.h"
#include "backend/policy/task_policy.h"

namespace s2c::ppo {

class OpponentPool {
 public:
  struct Member {
    int64_t id = 0;
    int64_t iteration = 0;
    policy::TaskPolicy policy;
    double score = 0;  // learner's score against it: win 1, draw 0.5, loss 0
    double games = 0;
  };

  explicit OpponentPool(double prior = 2.0, bool uniform = false) : prior_(prior), uniform_(uniform) {}
  // Adds a snapshot for `seat` (the seat the member plays); returns its id.
  int64_t add(int seat, policy::TaskPolicy p, int64_t iteration);
  // Drops the oldest members above max_size that `in_use` does not name.
  void evict(int seat, size_t max_size, const std::vector<int64_t>& in_use);
  bool empty(int seat) const { return members_[seat].empty(); }
  size_t size(int seat) const { return members_[seat].size(); }
  // PFSP draw (or a uniform one): a member id for `seat`; one rng draw either way.
  int64_t sample(int seat, Rng& rng) const;
  // The learner's estimated win probability against a member.
  double win_probability(int seat, int64_t id) const;
  void record(int seat, int64_t id, double learner_score);
  const Member& member(int seat, int64_t id) const;
  const std::deque<Member>& members(int seat) const { return members_[seat]; }

  void save(nn::Checkpoint& ck, const std::string& prefix) const;
  void load(const nn::Checkpoint& ck, const std::string& prefix);

 private:
  double prior_;
  bool uniform_ = false;
  int64_t next_id_ = 1;
  std::deque<Member> members_[2];
};

// PFSP weight of a member with estimated win probability x.
inline double pfsp_weight(double x) { return x * (1.0 - x); }

}  // namespace s2c::ppo
