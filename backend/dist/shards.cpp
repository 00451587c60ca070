#include "backend/dist/shards.h"

#include <chrono>
#include <cstring>
#include <stdexcept>

#include "backend/base/blob.h"
#include "backend/base/error.h"
#include "backend/dist/dist.h"

namespace s2c::dist {

ShardGroup::ShardGroup(bool data_parallel, int shards, const std::string& key) : shards_(shards) {
  if (data_parallel && active()) {
    rank_ = dist::rank();
    size_ = dist::size();
  }
  if (shards % size_ != 0)
    throw InputError(bad_value("config", key, std::to_string(shards),
                               "must be a multiple of the number of MPI ranks (" + std::to_string(size_) +
                                   "): every rank holds shards / ranks of them"));
}

std::vector<std::string> ShardGroup::gather(std::vector<std::string> mine) {
  if (size_ == 1) return mine;
  const auto t0 = std::chrono::steady_clock::now();
  BlobWriter w;
  for (const std::string& m : mine) w.put_array(m.data(), m.size());
  std::vector<std::string> all;
  all.reserve(size_t(shards_));
  for (const std::string& b : dist::allgather(w.take())) {
    BlobReader rd(b);
    for (int k = 0; k < local_shards(); ++k) {
      std::vector<char> v;
      rd.get_vector(v);
      all.emplace_back(v.begin(), v.end());
    }
  }
  seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ++count_;
  return all;
}

namespace {

template <class T>
std::vector<T> shard_order_sum(const std::vector<std::vector<T>>& mine, int rank, int size, int local) {
  if (int(mine.size()) != local) throw std::invalid_argument("ShardGroup::sum: one vector per local shard expected");
  const size_t n = mine.empty() ? 0 : mine.front().size();
  for (const auto& v : mine)
    if (v.size() != n) throw std::invalid_argument("ShardGroup::sum: vectors of different lengths");
  auto add_all = [](const std::vector<const T*>& parts, size_t len, T* out) {
    for (size_t i = 0; i < len; ++i) {
      T s = parts[0][i];
      for (size_t k = 1; k < parts.size(); ++k) s += parts[k][i];
      out[i] = s;
    }
  };
  if (size == 1) {
    std::vector<T> out(n);
    std::vector<const T*> parts;
    for (const auto& v : mine) parts.push_back(v.data());
    if (!parts.empty()) add_all(parts, n, out.data());
    return out;
  }
  const size_t K = size_t(size);
  auto lo = [&](size_t j) { return j * n / K; };
  // To rank j: slice j of each of this rank's shards, in shard order.
  std::vector<std::string> to(K);
  for (size_t j = 0; j < K; ++j) {
    const size_t len = lo(j + 1) - lo(j);
    to[j].resize(mine.size() * len * sizeof(T));
    for (size_t k = 0; k < mine.size(); ++k)
      std::memcpy(to[j].data() + k * len * sizeof(T), mine[k].data() + lo(j), len * sizeof(T));
  }
  const std::vector<std::string> from = dist::alltoall(to);
  // Slice `rank` of every shard: rank r's shards come r-th, so the order is the shards'.
  const size_t me = size_t(rank), len = lo(me + 1) - lo(me);
  std::vector<const T*> parts;
  for (size_t r = 0; r < K; ++r) {
    if (from[r].size() != size_t(local) * len * sizeof(T))
      throw std::runtime_error("ShardGroup::sum: rank " + std::to_string(r) + " sent a slice of another length");
    for (int k = 0; k < local; ++k) parts.push_back(reinterpret_cast<const T*>(from[r].data()) + size_t(k) * len);
  }
  std::string slice(len * sizeof(T), '\0');
  if (len) add_all(parts, len, reinterpret_cast<T*>(slice.data()));
  const std::vector<std::string> all = dist::allgather(slice);
  std::vector<T> out(n);
  for (size_t j = 0; j < K; ++j) std::memcpy(out.data() + lo(j), all[j].data(), all[j].size());
  return out;
}

}  // namespace

std::vector<float> ShardGroup::sum(const std::vector<std::vector<float>>& mine) {
  const auto t0 = std::chrono::steady_clock::now();
  auto out = shard_order_sum(mine, rank_, size_, local_shards());
  if (size_ > 1) seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), ++count_;
  return out;
}

std::vector<double> ShardGroup::sum(const std::vector<std::vector<double>>& mine) {
  const auto t0 = std::chrono::steady_clock::now();
  auto out = shard_order_sum(mine, rank_, size_, local_shards());
  if (size_ > 1) seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), ++count_;
  return out;
}

ShardExchange local_exchange() {
  ShardExchange e;
  e.gather = [](std::vector<std::string> m) { return m; };
  e.sum_floats = [](const std::vector<std::vector<float>>& v) { return shard_order_sum(v, 0, 1, int(v.size())); };
  e.sum_doubles = [](const std::vector<std::vector<double>>& v) { return shard_order_sum(v, 0, 1, int(v.size())); };
  return e;
}

ShardExchange ShardGroup::exchange() {
  ShardExchange e;
  e.gather = [this](std::vector<std::string> m) { return gather(std::move(m)); };
  e.sum_floats = [this](const std::vector<std::vector<float>>& v) { return sum(v); };
  e.sum_doubles = [this](const std::vector<std::vector<double>>& v) { return sum(v); };
  return e;
}

void ShardGroup::broadcast(std::string& bytes) {
  if (size_ == 1) return;
  const auto t0 = std::chrono::steady_clock::now();
  dist::broadcast(bytes, 0);
  seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ++count_;
}

}  // namespace s2c::dist
