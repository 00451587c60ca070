// The single-sample paths must not touch the heap: malloc is interposed in
// this test binary (glibc) and counted while the calls run.
#include <gtest/gtest.h>

#include <cstdlib>

#include "backend/nn/mlp.h"
#include "backend/nn/normalizer.h"

// Sanitizers interpose malloc themselves; tests/nn/CMakeLists.txt does not
// build this binary under S2C_SANITIZE.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#error "test_noalloc counts glibc mallocs and cannot run under a sanitizer"
#endif

extern "C" void* __libc_malloc(size_t);
extern "C" void* __libc_calloc(size_t, size_t);
extern "C" void* __libc_realloc(void*, size_t);
static thread_local bool g_counting = false;
static thread_local long g_allocations = 0;
extern "C" void* malloc(size_t n) {
  if (g_counting) ++g_allocations;
  return __libc_malloc(n);
}
extern "C" void* calloc(size_t n, size_t m) {
  if (g_counting) ++g_allocations;
  return __libc_calloc(n, m);
}
extern "C" void* realloc(void* p, size_t n) {
  if (g_counting) ++g_allocations;
  return __libc_realloc(p, n);
}

namespace s2c::nn {
namespace {

template <class F>
long count_allocations(F&& f) {
  g_allocations = 0;
  g_counting = true;
  f();
  g_counting = false;
  return g_allocations;
}

TEST(NoAlloc, CounterSeesAnAllocation) {
  // The counter itself must work, or the tests below prove nothing.
  const long n = count_allocations([] {
    Eigen::VectorXf v(1000);
    v.setZero();
    EXPECT_EQ(v.sum(), 0.0f);
  });
  EXPECT_GE(n, 1);
}

TEST(NoAlloc, SingleSampleForwardAndInputGradient) {
  for (Activation a : {Activation::elu, Activation::sin}) {
    Mlp net(MlpSpec::make(62, {512, 256, 128}, 12, a, Activation::tanh));
    Rng rng(1);
    net.init_orthogonal(rng);
    Mlp::SingleWorkspace ws(net);
    Eigen::VectorXf x = Eigen::VectorXf::Random(62), w = Eigen::VectorXf::Ones(12), y(12);
    RunningNormalizer norm(62);
    norm.update(Eigen::MatrixXf::Random(62, 10));
    const long n = count_allocations([&] {
      for (int i = 0; i < 100; ++i) {
        norm.normalize(x);
        y = net.forward1(x, ws);
        x.head(12) += 1e-3f * net.input_gradient1(x, w, ws).head(12);
      }
    });
    EXPECT_EQ(n, 0) << activation_name(a);
    EXPECT_TRUE(y.allFinite());
  }
}

TEST(NoAlloc, BatchedPassesReuseTheirWorkspace) {
  Mlp net(MlpSpec::make(20, {64}, 4, Activation::relu));
  Rng rng(2);
  net.init_orthogonal(rng);
  const Eigen::MatrixXf X = Eigen::MatrixXf::Random(20, 100), R = Eigen::MatrixXf::Random(4, 100);
  Mlp::Workspace ws;
  net.forward(X, ws);  // sizes the workspace
  net.backward(ws, R);
  const long n = count_allocations([&] {
    net.forward(X, ws);
    net.backward(ws, R);
  });
  EXPECT_EQ(n, 0);
}

}  // namespace
}  // namespace s2c::nn
