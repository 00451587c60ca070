// Communication costs of backend/dist on this machine (docs/BENCHMARKS.md,
// "MPI"): the rank-ordered allreduce at the gradient sizes of the planar and
// go2 trainers, and blobs the experiment moves (a tournament cell's CSV, a
// stage-2 run folder). Run: mpirun -np 2 build/tests/mpi/bench_dist
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "backend/dist/dist.h"

using Clock = std::chrono::steady_clock;
using namespace s2c;

namespace {

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Median-free and simple: the mean of `reps` repetitions after one warm-up.
template <class F>
double mean_seconds(int reps, F&& f) {
  f();
  dist::barrier();
  auto t0 = Clock::now();
  for (int i = 0; i < reps; ++i) f();
  dist::barrier();
  return seconds_since(t0) / reps;
}

}  // namespace

int main() {
  dist::Session session;
  const bool root = dist::rank() == 0;
  if (root) std::printf("ranks: %d\n\n| what | size | time per call |\n|---|---|---|\n", dist::size());
  // Gradients: PPO actor + critic of both seats (planar [64, 64] ~ 25k
  // parameters; go2 [512, 256, 128] ~ 780k), as doubles.
  for (size_t n : {size_t(25000), size_t(780000)}) {
    std::vector<double> g(n, 1.0 + dist::rank());
    double t = mean_seconds(n > 100000 ? 20 : 200, [&] { dist::allreduce_sum(g); });
    if (root) std::printf("| allreduce_sum (rank order) | %zu doubles (%.1f MB) | %.3f ms |\n", n, n * 8 / 1e6, 1e3 * t);
  }
  // Blobs rank 1 -> rank 0 (a result) and broadcasts (the filter, the pool).
  for (size_t n : {size_t(20) << 10, size_t(8) << 20, size_t(256) << 20}) {
    std::string b(n, 'x');
    const int reps = n > (size_t(64) << 20) ? 3 : 20;
    double t = mean_seconds(reps, [&] {
      if (dist::size() < 2) return;
      if (dist::rank() == 1) dist::send(0, 3, b);
      else if (root) b = dist::recv(1, 3);
    });
    if (root && dist::size() > 1)
      std::printf("| send + recv | %.2f MB | %.3f ms (%.0f MB/s) |\n", n / 1e6, 1e3 * t, n / 1e6 / t);
    t = mean_seconds(reps, [&] { dist::broadcast(b); });
    if (root) std::printf("| broadcast | %.2f MB | %.3f ms (%.0f MB/s) |\n", n / 1e6, 1e3 * t, n / 1e6 / t);
  }
  return 0;
}
