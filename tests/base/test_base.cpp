#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include <atomic>
#include <filesystem>
#include <set>

#include "backend/base/csv.h"
#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "backend/base/hash.h"
#include "backend/base/rng.h"
#include "backend/base/thread_pool.h"

using namespace s2c;

TEST(Hash, Sha256KnownValue) {
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(Rng, DeterministicAndStatesResume) {
  Rng a(42), b(42);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(a.next(), b.next());
  auto st = a.state();
  double x = a.normal();
  a.set_state(st);
  EXPECT_EQ(a.normal(), x);
  EXPECT_NE(derive_seed(1, 0), derive_seed(1, 1));
  EXPECT_NE(derive_seed(1, 0, 0), derive_seed(1, 0, 1));
  double s = 0, s2 = 0;
  Rng r(7);
  for (int i = 0; i < 100000; ++i) {
    double v = r.normal();
    s += v;
    s2 += v * v;
  }
  EXPECT_NEAR(s / 1e5, 0.0, 0.02);
  EXPECT_NEAR(s2 / 1e5, 1.0, 0.02);
}

TEST(ThreadPool, CoversEveryIndexOnceAndPropagatesErrors) {
  ThreadPool pool(2);
  std::vector<std::atomic<int>> hits(1000);
  pool.parallel_for(1000, [&](int b, int e, int) {
    for (int i = b; i < e; ++i) hits[i]++;
  });
  for (auto& h : hits) EXPECT_EQ(h.load(), 1);
  EXPECT_THROW(pool.parallel_for(10, [](int b, int, int) {
                 if (b > 0) throw std::runtime_error("boom");
               }),
               std::runtime_error);
  // Still usable afterwards.
  std::atomic<int> n{0};
  pool.parallel_for(3, [&](int b, int e, int) { n += e - b; });
  EXPECT_EQ(n.load(), 3);
}

TEST(ThreadPool, RunEachRunsEveryJobOnceAtMostSoManyAtATime) {
  std::vector<std::atomic<int>> hits(7);
  std::atomic<int> running{0}, most{0};
  run_each(7, 3, [&](int i) {
    const int now = ++running;
    for (int seen = most.load(); now > seen && !most.compare_exchange_weak(seen, now);) {
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    hits[size_t(i)]++;
    --running;
  });
  for (auto& h : hits) EXPECT_EQ(h.load(), 1);
  EXPECT_LE(most.load(), 3);
  EXPECT_GE(most.load(), 2) << "the jobs overlapped";
  // One at a time: in order, on the calling thread.
  std::vector<int> order;
  const auto caller = std::this_thread::get_id();
  run_each(4, 1, [&](int i) {
    EXPECT_EQ(std::this_thread::get_id(), caller);
    order.push_back(i);
  });
  EXPECT_EQ(order, (std::vector<int>{0, 1, 2, 3}));
  // A job that throws: no new job starts after it, the error comes back.
  std::atomic<int> started{0};
  EXPECT_THROW(run_each(50, 2,
                        [&](int i) {
                          ++started;
                          if (i == 1) throw std::runtime_error("boom");
                          std::this_thread::sleep_for(std::chrono::milliseconds(5));
                        }),
               std::runtime_error);
  EXPECT_LT(started.load(), 50);
}

TEST(Files, AtomicWriteReplacesWholeFile) {
  auto dir = std::filesystem::temp_directory_path() / "s2c_test_files";
  std::filesystem::remove_all(dir);
  std::string p = (dir / "sub" / "a.txt").string();
  write_file_atomic(p, "one");
  write_file_atomic(p, "two two");
  EXPECT_EQ(read_file(p), "two two");
  for (auto& e : std::filesystem::directory_iterator(dir / "sub"))
    EXPECT_EQ(e.path().filename(), "a.txt") << "no temporary left behind";
  EXPECT_THROW(read_file((dir / "missing").string()), InputError);
}

TEST(Csv, QuotesAndParsesBack) {
  std::string l = csv_line({"a", "b,c", "say \"hi\"", ""});
  auto rows = csv_parse(l + "1,2,3,4\n");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0][1], "b,c");
  EXPECT_EQ(rows[0][2], "say \"hi\"");
  EXPECT_EQ(rows[0][3], "");
  EXPECT_EQ(rows[1][3], "4");
}
