// The processes of one data-parallel run (stage 2's train.ppo.shards, stage
// 1's synthesis.shards; docs/CLUSTER.md, "Run level"): rank r of K holds the
// shards [r S / K, (r + 1) S / K), and what the shards share travels as
// bytes, every rank's part gathered on every rank by one allgather, so
// every rank ends with every shard's part in shard order whatever K is. Without MPI (or when the run is
// not data-parallel) one process holds every shard and nothing is sent.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace s2c::dist {

// How the shards of a data-parallel update talk, as plain functions (the
// update's maths does not see MPI): `gather` hands every shard's bytes, in
// shard order, to every process (the argument: this process's shards'
// bytes, in order); `sum_floats` / `sum_doubles` give the element-wise sum of
// one vector per shard, added in shard order.
struct ShardExchange {
  std::function<std::vector<std::string>(std::vector<std::string>)> gather;
  std::function<std::vector<float>(const std::vector<std::vector<float>>&)> sum_floats;
  std::function<std::vector<double>(const std::vector<std::vector<double>>&)> sum_doubles;
};

// One process holding every shard: the gathers return their input, the
// sums add the vectors in order here.
ShardExchange local_exchange();

class ShardGroup {
 public:
  // `key` names the config key of S in the error when K does not divide it.
  ShardGroup(bool data_parallel, int shards, const std::string& key);
  int rank() const { return rank_; }
  int size() const { return size_; }
  bool root() const { return rank_ == 0; }
  int first_shard() const { return rank_ * (shards_ / size_); }
  int local_shards() const { return shards_ / size_; }
  // Time spent in gather and broadcast (waiting for the other ranks
  // included), and the number of those calls.
  double exchange_seconds() const { return seconds_; }
  int64_t exchanges() const { return count_; }

  // Every shard's bytes, in shard order, on every rank (`mine`: this rank's
  // shards', in order).
  std::vector<std::string> gather(std::vector<std::string> mine);
  // Rank 0's bytes on every rank.
  void broadcast(std::string& bytes);
  // The element-wise sum of one vector per shard, in shard order (shard 0 +
  // shard 1 + ...), on every rank; `mine`: this rank's shards' vectors, in
  // order, all of one length. Rank j adds slice j of the vectors over every
  // shard, then every rank gathers the slices: about (local shards + 1)
  // vectors move per rank, however many shards there are, and the bits are
  // those of one process adding the S vectors in order, on any K.
  std::vector<float> sum(const std::vector<std::vector<float>>& mine);
  std::vector<double> sum(const std::vector<std::vector<double>>& mine);
  // gather and sum of this group (it must outlive the functions).
  ShardExchange exchange();

 private:
  int shards_ = 1, rank_ = 0, size_ = 1;
  double seconds_ = 0;
  int64_t count_ = 0;
};

}  // namespace s2c::dist
