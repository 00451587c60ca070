// `s2c bench nn`: speed of backend/nn at the paper's policy size
// (62 → 512 → 256 → 128 → 12, ELU, float): batch-1 inference latency,
// batch-B forward, and batch-B training step (forward + backward + grad clip +
// Adam), with 1 and 2 threads; next to each, the raw Eigen matrix products of
// the same shapes measured in the same run, as the reference.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "app/bench.h"
#include "backend/base/rng.h"
#include "backend/base/thread_pool.h"
#include "backend/nn/mlp.h"
#include "backend/nn/optim.h"
#include "backend/nn/parallel.h"

namespace s2c::app {

namespace {

struct NnBenchOptions {
  int batch = 4096;
};

nn::MlpSpec paper_spec() { return nn::MlpSpec::make(62, {512, 256, 128}, 12, nn::Activation::elu); }

// Multiply-adds × 2 of the matrix products only (activations, bias and Adam
// are timed but not counted, so achieved GFLOP/s is a lower bound).
double forward_flops(const nn::MlpSpec& s, double batch) {
  const auto w = s.sizes();
  double f = 0;
  for (size_t l = 0; l + 1 < w.size(); ++l) f += 2.0 * w[l] * w[l + 1] * batch;
  return f;
}
// Forward + dW for every layer + dX for every layer but the first.
double step_flops(const nn::MlpSpec& s, double batch) {
  const auto w = s.sizes();
  return 3 * forward_flops(s, batch) - 2.0 * w[0] * w[1] * batch;
}

nn::Mlp make_net() {
  nn::Mlp net(paper_spec());
  Rng rng(1);
  net.init_orthogonal(rng);
  return net;
}

Eigen::MatrixXf random_matrix(Eigen::Index r, Eigen::Index c, uint64_t seed) {
  Rng rng(seed);
  Eigen::MatrixXf m(r, c);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = float(rng.normal());
  return m;
}

// Runs body once untimed (workspaces sized, pages touched), then the timed
// loop, and sets a GFLOP/s counter from wall-clock time.
template <class F>
void timed_loop(benchmark::State& st, double flops_per_iteration, F&& body) {
  body();
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : st) body();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  st.counters["GFLOP/s"] = flops_per_iteration * double(st.iterations()) / s * 1e-9;
}

void infer_b1(benchmark::State& st) {
  nn::set_threads(1);
  const nn::Mlp net = make_net();
  nn::Mlp::SingleWorkspace ws(net);
  const Eigen::VectorXf x = random_matrix(62, 1, 2);
  timed_loop(st, forward_flops(net.spec(), 1), [&] {
    const Eigen::VectorXf& y = net.forward1(x, ws);
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
  });
}

// The same four matrix-vector products, no bias, no activation.
void eigen_gemv_b1(benchmark::State& st) {
  const nn::Mlp net = make_net();
  std::vector<Eigen::VectorXf> h;
  for (int w : net.spec().sizes()) h.push_back(random_matrix(w, 1, 3));
  timed_loop(st, forward_flops(net.spec(), 1), [&] {
    for (int l = 0; l < net.layers(); ++l) h[size_t(l) + 1].noalias() = net.weight(l) * h[size_t(l)];
    benchmark::DoNotOptimize(h.back().data());
    benchmark::ClobberMemory();
  });
}

void forward_batch(benchmark::State& st, int batch) {
  nn::set_threads(int(st.range(0)));
  const nn::Mlp net = make_net();
  nn::Mlp::Workspace ws;
  const Eigen::MatrixXf X = random_matrix(62, batch, 4);
  timed_loop(st, forward_flops(net.spec(), batch), [&] {
    benchmark::DoNotOptimize(net.forward(X, ws).data());
    benchmark::ClobberMemory();
  });
  nn::set_threads(1);
}

// One PPO-style update on a minibatch: forward, dL/dY of an MSE, zero grads,
// backward, clip the gradient norm to 0.5, Adam step (eps 1e-5).
void step_batch(benchmark::State& st, int batch) {
  nn::set_threads(int(st.range(0)));
  nn::Mlp net = make_net();
  nn::Adam opt(net.num_params(), nn::AdamConfig{3e-4, 0.9, 0.999, 1e-5});
  nn::Mlp::Workspace ws;
  const Eigen::MatrixXf X = random_matrix(62, batch, 5), target = random_matrix(12, batch, 6);
  Eigen::MatrixXf dY(12, batch);
  const float scale = 2.0f / float(dY.size());
  timed_loop(st, step_flops(net.spec(), batch), [&] {
    const Eigen::MatrixXf& y = net.forward(X, ws);
    dY = (y - target) * scale;
    net.zero_grad();
    net.backward(ws, dY);
    nn::clip_grad_norm(net.grads(), 0.5f);
    opt.step(net.params(), net.grads());
    benchmark::ClobberMemory();
  });
  nn::set_threads(1);
}

// The raw products of one step at the same shapes, column-split over the
// same number of threads (each thread its own dW, no reduction): the ceiling
// for the nn implementation.
struct RawStep {
  std::vector<Eigen::MatrixXf> W, A, D, dW;
};

void raw_step_products(RawStep& r, Eigen::Index c0, Eigen::Index n, std::vector<Eigen::MatrixXf>& dW) {
  const size_t L = r.W.size();
  for (size_t l = 0; l < L; ++l) r.A[l + 1].middleCols(c0, n).noalias() = r.W[l] * r.A[l].middleCols(c0, n);
  for (size_t l = L; l-- > 0;) {
    dW[l].noalias() += r.D[l + 1].middleCols(c0, n) * r.A[l].middleCols(c0, n).transpose();
    if (l > 0) r.D[l].middleCols(c0, n).noalias() = r.W[l].transpose() * r.D[l + 1].middleCols(c0, n);
  }
}

void eigen_gemm_step(benchmark::State& st, int batch) {
  const int threads = int(st.range(0));
  const auto w = paper_spec().sizes();
  RawStep r;
  for (size_t l = 0; l < w.size(); ++l) {
    r.A.push_back(random_matrix(w[l], batch, 10 + l));
    r.D.push_back(random_matrix(w[l], batch, 20 + l));
  }
  for (size_t l = 0; l + 1 < w.size(); ++l) r.W.push_back(random_matrix(w[l + 1], w[l], 30 + l) * 0.05f);
  std::vector<std::vector<Eigen::MatrixXf>> dW(static_cast<size_t>(threads));
  for (auto& d : dW)
    for (size_t l = 0; l + 1 < w.size(); ++l) d.push_back(Eigen::MatrixXf::Zero(w[l + 1], w[l]));
  ThreadPool pool(threads);
  timed_loop(st, step_flops(paper_spec(), batch), [&] {
    pool.parallel_for(threads, [&](int b, int e, int) {
      for (int i = b; i < e; ++i) {
        Eigen::Index c0, n;
        nn::detail::chunk_range(batch, threads, i, c0, n);
        raw_step_products(r, c0, n, dW[size_t(i)]);
      }
    });
    benchmark::ClobberMemory();
  });
}

void print_line(const char* what, const BenchResult* ours, const BenchResult* ref, const char* goal, double goal_s,
                const char* ref_name) {
  if (!ours) return;
  const bool us = ours->seconds < 1e-3;
  const double unit = us ? 1e6 : 1e3;
  std::printf("  %-28s %8.2f %s (cpu %7.2f)", what, ours->seconds * unit, us ? "us" : "ms", ours->cpu_seconds * unit);
  if (goal_s > 0)
    std::printf("  goal < %-5s %-4s", goal, ours->seconds < goal_s ? "met" : "MISS");
  else
    std::printf("  %-15s", "");
  const auto g = ours->counters.find("GFLOP/s");
  if (g != ours->counters.end()) std::printf("  %6.1f GFLOP/s", g->second);
  if (ref && g != ours->counters.end()) {
    const auto rg = ref->counters.find("GFLOP/s");
    if (rg != ref->counters.end() && rg->second > 0)
      std::printf(" = %.2f x %s (%.1f)", g->second / rg->second, ref_name, rg->second);
  }
  std::printf("\n");
}

void summarize(const BenchResults& res, int batch) {
  const nn::MlpSpec s = paper_spec();
  std::printf("\nnn summary: network %s (float32), %lld parameters, hardware threads %d\n", s.describe().c_str(),
              static_cast<long long>(nn::Mlp(s).num_params()), ThreadPool::hardware_threads());
  double load[1] = {0};
  if (getloadavg(load, 1) == 1 && load[0] > 0.75 * ThreadPool::hardware_threads())
    std::printf("  machine busy (load average %.1f on %d hardware threads): wall times are inflated; the\n"
                "  ratios to the reference (measured in this run) and the cpu times say more.\n",
                load[0], ThreadPool::hardware_threads());
  const std::string b = std::to_string(batch);
  print_line("batch-1 inference", find_result(res, "nn/infer_b1"), find_result(res, "nn/eigen_gemv_b1"), "10 us",
             10e-6, "raw Eigen GEMV");
  for (int t : {1, 2}) {
    const std::string th = "/threads:" + std::to_string(t);
    const std::string label_f = "batch-" + b + " forward, " + std::to_string(t) + " thr";
    const std::string label_s = "batch-" + b + " step, " + std::to_string(t) + " thr";
    const BenchResult* ref = find_result(res, "nn/eigen_gemm_step_b" + b + th);
    print_line(label_f.c_str(), find_result(res, "nn/forward_b" + b + th), ref, "", 0, "raw Eigen GEMM step");
    print_line(label_s.c_str(), find_result(res, "nn/step_b" + b + th), ref, "40 ms",
               (t == 1 && batch == 4096) ? 40e-3 : 0, "raw Eigen GEMM step");
  }
  const BenchResult* s1 = find_result(res, "nn/step_b" + b + "/threads:1");
  const BenchResult* s2 = find_result(res, "nn/step_b" + b + "/threads:2");
  if (s1 && s2) std::printf("  2-thread speed-up of the step: %.2fx\n", s1->seconds / s2->seconds);
  std::printf("  (wall time per call; cpu = CPU time of the calling thread. \"step\" = forward + backward +\n"
              "   grad-norm clip + Adam; the reference is the raw matrix products of one step, split over the\n"
              "   same threads, measured in this run; GFLOP/s count matrix products only.)\n");
}

}  // namespace

BenchSuite bench_nn() {
  auto opts = std::make_shared<NnBenchOptions>();
  BenchSuite s;
  s.name = "nn";
  s.help = "neural networks: batch-1 inference, batch-4096 training step, 1 and 2 threads";
  s.details =
      "Network 62-512-256-128-12 ELU in float (the paper's policy). Benchmarks:\n"
      "  nn/infer_b1                 single-sample forward (allocation-free path)\n"
      "  nn/eigen_gemv_b1            reference: the same 4 matrix-vector products\n"
      "  nn/forward_bB/threads:T     batched forward\n"
      "  nn/step_bB/threads:T        forward + backward + clip + Adam\n"
      "  nn/eigen_gemm_step_bB/...   reference: the raw matrix products of one step\n"
      "Goals: batch-1 inference < 10 us; batch-4096 step < 40 ms on one thread.";
  s.add_options = [opts](CLI::App& cmd) {
    cmd.add_option("--batch", opts->batch, "batch size B of the forward and step benchmarks")
        ->check(CLI::Range(1, 1 << 20));
  };
  s.register_benchmarks = [opts] {
    const int b = opts->batch;
    const std::string bs = std::to_string(b);
    benchmark::RegisterBenchmark("nn/infer_b1", infer_b1)->Unit(benchmark::kMicrosecond)->UseRealTime();
    benchmark::RegisterBenchmark("nn/eigen_gemv_b1", eigen_gemv_b1)->Unit(benchmark::kMicrosecond)->UseRealTime();
    benchmark::RegisterBenchmark(("nn/forward_b" + bs).c_str(), [b](benchmark::State& st) { forward_batch(st, b); })
        ->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
    benchmark::RegisterBenchmark(("nn/step_b" + bs).c_str(), [b](benchmark::State& st) { step_batch(st, b); })
        ->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
    benchmark::RegisterBenchmark(("nn/eigen_gemm_step_b" + bs).c_str(),
                                 [b](benchmark::State& st) { eigen_gemm_step(st, b); })
        ->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
  };
  s.summarize = [opts](const BenchResults& r) { summarize(r, opts->batch); };
  return s;
}

}  // namespace s2c::app
