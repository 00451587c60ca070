#include "backend/nn/parallel.h"

#include <algorithm>
#include <atomic>
#include <memory>
#include <mutex>

#include "backend/base/thread_pool.h"

namespace s2c::nn {

namespace {
std::atomic<int> g_threads{1};
std::mutex g_pool_mu;  // held while the pool runs a job or is replaced
std::unique_ptr<ThreadPool> g_pool;
}  // namespace

void set_threads(int n) {
  if (n <= 0) n = ThreadPool::hardware_threads();
  std::lock_guard<std::mutex> l(g_pool_mu);
  if (n > 1 && (!g_pool || g_pool->size() != n)) g_pool = std::make_unique<ThreadPool>(n);
  if (n == 1) g_pool.reset();
  g_threads = n;
}

int threads() { return g_threads.load(); }

namespace detail {

int chunks_for(Eigen::Index batch) {
  const Eigen::Index by_size = std::max<Eigen::Index>(1, batch / kMinColumnsPerChunk);
  return static_cast<int>(std::min<Eigen::Index>(threads(), by_size));
}

void run_chunks_impl(int k, void (*call)(void*, int), void* ctx) {
  if (k <= 1) {
    call(ctx, 0);
    return;
  }
  std::unique_lock<std::mutex> l(g_pool_mu, std::try_to_lock);
  if (l.owns_lock() && g_pool && g_pool->size() >= k) {
    // Two pointers: small enough for std::function's local buffer.
    g_pool->parallel_for(k, [call, ctx](int b, int e, int) {
      for (int i = b; i < e; ++i) call(ctx, i);
    });
    return;
  }
  if (l.owns_lock()) l.unlock();
  for (int i = 0; i < k; ++i) call(ctx, i);
}

}  // namespace detail
}  // namespace s2c::nn
