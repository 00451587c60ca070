// How many threads the batched network passes use, and the chunked runner.
//
// A batched forward, backward or JVP over B samples is cut into K contiguous
// column chunks, K = min(threads(), B / 128) (at least 1), and the chunks run on
// a pool owned by s2c::nn. Results depend on (B, K) only: when the pool is busy
// (another thread is using it) the same K chunks run one after the other on
// the calling thread and give the same numbers. Default: 1 thread.
#pragma once

#include "backend/nn/eigen.h"

#include <type_traits>

namespace s2c::nn {

// Sets the number of threads for batched passes (n <= 0: one per core).
void set_threads(int n);
// The current setting (>= 1).
int threads();

namespace detail {
// Columns below which a chunk is not worth a thread.
constexpr Eigen::Index kMinColumnsPerChunk = 128;
// K for a batch of `batch` columns under the current setting.
int chunks_for(Eigen::Index batch);
// Runs call(ctx, 0) ... call(ctx, k-1), in parallel on the pool when it is free.
void run_chunks_impl(int k, void (*call)(void* ctx, int chunk), void* ctx);
// Runs fn(0) ... fn(k-1), in parallel on the pool when it is free (no heap
// allocation: fn is passed by address).
template <class F>
void run_chunks(int k, F&& fn) {
  using Fn = std::remove_reference_t<F>;
  run_chunks_impl(k, [](void* ctx, int i) { (*static_cast<Fn*>(ctx))(i); }, const_cast<void*>(static_cast<const void*>(&fn)));
}
// Column range [begin, begin + count) of chunk i of k over `batch` columns.
inline void chunk_range(Eigen::Index batch, int k, int i, Eigen::Index& begin, Eigen::Index& count) {
  begin = batch * i / k;
  count = batch * (i + 1) / k - begin;
}
}  // namespace detail

}  // namespace s2c::nn
