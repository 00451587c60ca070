#include "training/ppo/pool.h"

#include <algorithm>
#include <stdexcept>

namespace s2c::ppo {

int64_t OpponentPool::add(int seat, policy::TaskPolicy p, int64_t iteration) {
  Member m;
  m.id = next_id_++;
  m.iteration = iteration;
  m.policy = std::move(p);
  members_[seat].push_back(std::move(m));
  return members_[seat].back().id;
}

void OpponentPool::evict(int seat, size_t max_size, const std::vector<int64_t>& in_use) {
  auto& ms = members_[seat];
  for (auto it = ms.begin(); ms.size() > max_size && it != ms.end();) {
    if (std::find(in_use.begin(), in_use.end(), it->id) == in_use.end())
      it = ms.erase(it);
    else
      ++it;
  }
}

double OpponentPool::win_probability(int seat, int64_t id) const {
  const Member& m = member(seat, id);
  return (m.score + 0.5 * prior_) / (m.games + prior_ + 1e-12);
}

int64_t OpponentPool::sample(int seat, Rng& rng) const {
  const auto& ms = members_[seat];
  if (ms.empty()) throw std::logic_error("opponent pool: no member to sample");
  if (uniform_) return ms[std::min(ms.size() - 1, size_t(rng.uniform() * double(ms.size())))].id;
  std::vector<double> w;
  double total = 0;
  for (const auto& m : ms) {
    double x = (m.score + 0.5 * prior_) / (m.games + prior_ + 1e-12);
    w.push_back(pfsp_weight(x) + 1e-3);
    total += w.back();
  }
  double u = rng.uniform() * total;
  for (size_t k = 0; k < ms.size(); ++k) {
    u -= w[k];
    if (u <= 0) return ms[k].id;
  }
  return ms.back().id;
}

void OpponentPool::record(int seat, int64_t id, double s) {
  for (auto& m : members_[seat])
    if (m.id == id) {
      m.score += s;
      m.games += 1;
      return;
    }
}

const OpponentPool::Member& OpponentPool::member(int seat, int64_t id) const {
  for (const auto& m : members_[seat])
    if (m.id == id) return m;
  throw std::logic_error("opponent pool: no member " + std::to_string(id));
}

void OpponentPool::save(nn::Checkpoint& ck, const std::string& p) const {
  std::vector<int64_t> head = {next_id_, int64_t(members_[0].size()), int64_t(members_[1].size())};
  ck.put_i64(p + "/head", head);
  for (int s = 0; s < 2; ++s)
    for (size_t k = 0; k < members_[s].size(); ++k) {
      const auto& m = members_[s][k];
      std::string q = p + "/" + std::to_string(s) + "/" + std::to_string(k);
      std::vector<int64_t> ids = {m.id, m.iteration};
      ck.put_i64(q + "/ids", ids);
      std::vector<double> st = {m.score, m.games};
      ck.put_f64(q + "/stats", st);
      m.policy.save(ck, q + "/policy");
    }
}

void OpponentPool::load(const nn::Checkpoint& ck, const std::string& p) {
  auto head = ck.i64(p + "/head");
  next_id_ = head.at(0);
  for (int s = 0; s < 2; ++s) {
    members_[s].clear();
    for (int64_t k = 0; k < head.at(1 + s); ++k) {
      std::string q = p + "/" + std::to_string(s) + "/" + std::to_string(k);
      Member m;
      auto ids = ck.i64(q + "/ids");
      m.id = ids.at(0);
      m.iteration = ids.at(1);
      auto st = ck.f64(q + "/stats");
      m.score = st.at(0);
      m.games = st.at(1);
      m.policy = policy::TaskPolicy::load(ck, q + "/policy");
      members_[s].push_back(std::move(m));
    }
  }
}

}  // namespace s2c::ppo
