#include "backend/dist/shards.h"

#include <chrono>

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

void ShardGroup::broadcast(std::string& bytes) {
  if (size_ == 1) return;
  const auto t0 = std::chrono::steady_clock::now();
  dist::broadcast(bytes, 0);
  seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ++count_;
}

}  // namespace s2c::dist
