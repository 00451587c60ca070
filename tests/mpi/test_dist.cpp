// backend/dist: folder packs and message fields (no MPI), one process without
// a launcher (rank 0 of 1, nothing of MPI called), and the same binary under
// `mpirun -np 2` (the DistRanks suite, registered as mpi_dist_np2): messages
// of every size between the ranks, broadcast, waiting, barrier, and the
// rank-ordered sum.
#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "backend/base/fileio.h"
#include "backend/dist/dist.h"
#include "backend/dist/pack.h"
#include "backend/dist/shards.h"

namespace fs = std::filesystem;
using namespace s2c;

namespace {

std::string temp_dir(const std::string& name) {
  std::string d = (fs::temp_directory_path() / ("s2c_test_dist_" + name + "_" + std::to_string(::getpid()))).string();
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string bytes(size_t n, unsigned seed) {
  std::string s(n, '\0');
  for (size_t i = 0; i < n; ++i) s[i] = char((i * 131 + seed * 7 + (i >> 9)) & 0xff);
  return s;
}

}  // namespace

TEST(Pack, FolderRoundTripKeepsEveryFileAndByte) {
  const std::string a = temp_dir("a"), b = temp_dir("b");
  write_file_atomic(a + "/train.json", "{}\n");
  fs::create_directories(a + "/checkpoints/deep");
  write_file_atomic(a + "/checkpoints/iter_000001.ckpt", bytes(100000, 1));
  write_file_atomic(a + "/checkpoints/deep/empty", "");
  write_file_atomic(a + "/skipped.txt", "x");
  const std::string p = dist::pack_dir(a, {"skipped.txt"});
  EXPECT_EQ(dist::pack_paths(p),
            (std::vector<std::string>{"checkpoints/deep/empty", "checkpoints/iter_000001.ckpt", "train.json"}));
  write_file_atomic(b + "/kept", "mine");
  EXPECT_EQ(dist::unpack_dir(p, b), 3);
  EXPECT_EQ(read_file(b + "/checkpoints/iter_000001.ckpt"), bytes(100000, 1));
  EXPECT_EQ(read_file(b + "/checkpoints/deep/empty"), "");
  EXPECT_EQ(read_file(b + "/train.json"), "{}\n");
  EXPECT_FALSE(fs::exists(b + "/skipped.txt"));
  EXPECT_EQ(read_file(b + "/kept"), "mine");  // files the pack does not name stay
  // The same folder packs to the same bytes; a missing folder to an empty pack.
  EXPECT_EQ(dist::pack_dir(a, {"skipped.txt"}), p);
  EXPECT_TRUE(dist::pack_paths(dist::pack_dir(a + "/nosuch")).empty());
  EXPECT_EQ(dist::pack_paths(dist::pack_files(a, {"train.json"})), std::vector<std::string>{"train.json"});
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST(Pack, DamagedOrHostilePacksWriteNothing) {
  const std::string d = temp_dir("bad");
  const std::string good = dist::pack_dir(d);  // the header alone
  auto file = [](const std::string& path, const std::string& data) {
    return dist::Writer().str(path).str(data).bytes();
  };
  EXPECT_THROW(dist::unpack_dir("not a pack", d), std::runtime_error);
  for (const char* path : {"/etc/passwd", "../out", "a/../../b", "a//b", "", "./a", "a/"})
    EXPECT_THROW(dist::unpack_dir(good + file(path, "x"), d), std::runtime_error) << path;
  // Truncated: the second file's bytes are cut; the first is not written either.
  std::string two = good + file("first", "1") + file("second", "22222");
  EXPECT_THROW(dist::unpack_dir(two.substr(0, two.size() - 2), d), std::runtime_error);
  EXPECT_FALSE(fs::exists(d + "/first"));
  EXPECT_EQ(dist::unpack_dir(two, d), 2);
  EXPECT_EQ(read_file(d + "/second"), "22222");
  EXPECT_THROW(dist::pack_files(d, {"../x"}), std::runtime_error);
  fs::remove_all(d);
}

TEST(Pack, MessageFieldsReadBackInOrderAndTruncationIsAnError) {
  dist::Writer w;
  w.u64(0).u64(~uint64_t(0)).i64(-5).f64(-0.1).str("").str(std::string("a\0b", 3));
  dist::Reader r(w.bytes(), "test");
  EXPECT_EQ(r.u64(), 0u);
  EXPECT_EQ(r.u64(), ~uint64_t(0));
  EXPECT_EQ(r.i64(), -5);
  EXPECT_EQ(r.f64(), -0.1);
  EXPECT_EQ(r.str(), "");
  EXPECT_EQ(r.str(), std::string("a\0b", 3));
  EXPECT_TRUE(r.done());
  try {
    r.u64();
    FAIL() << "read past the end";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("message test: truncated"), std::string::npos) << e.what();
  }
  dist::Reader big(dist::Writer().u64(1000).bytes(), "len");
  EXPECT_THROW(big.str(), std::runtime_error);  // a length beyond the message
}

TEST(Dist, WithoutALauncherOneProcessIsRankZeroOfOneAndCallsNoMpi) {
  if (dist::launched_by_mpi()) GTEST_SKIP() << "under mpirun";
  dist::Session s;
  EXPECT_EQ(dist::rank(), 0);
  EXPECT_EQ(dist::size(), 1);
  EXPECT_FALSE(dist::active());
  std::string b = "unchanged";
  dist::broadcast(b);
  EXPECT_EQ(b, "unchanged");
  dist::barrier();
  std::vector<double> x{1.5, -2};
  dist::allreduce_sum(x);
  EXPECT_EQ(x, (std::vector<double>{1.5, -2}));
  // Point-to-point needs MPI: a clear error, not a crash.
  EXPECT_THROW(dist::send(0, 1, "x"), std::logic_error);
}

namespace {
// Four shards' vectors whose float sum depends on the order of the additions
// (1e8 + 1 - 1e8 is 0 in float, 1e8 - 1e8 + 1 is 1), and that sum in shard order.
std::vector<std::vector<float>> four_shards() {
  return {{1e8f, 3.f, 0.5f, 7.f, -2.f}, {1.f, -3.f, 0.25f, 0.f, 1.f}, {-1e8f, 1e-3f, 0.125f, 1.f, 2.f},
          {1.f, 2.f, -0.875f, -8.f, 4.f}};
}
std::vector<float> in_order(const std::vector<std::vector<float>>& v) {
  std::vector<float> s = v[0];
  for (size_t k = 1; k < v.size(); ++k)
    for (size_t i = 0; i < s.size(); ++i) s[i] += v[k][i];
  return s;
}
}  // namespace

TEST(Dist, OneProcessSumsItsShardsInShardOrder) {
  if (dist::launched_by_mpi()) GTEST_SKIP() << "under mpirun";
  dist::ShardGroup g(true, 4, "k");
  EXPECT_EQ(g.size(), 1);
  const auto v = four_shards();
  EXPECT_EQ(g.sum(v), in_order(v));
  EXPECT_EQ(g.sum(v)[0], 1.f);  // (1e8 + 1) - 1e8 + 1 in float
  EXPECT_EQ(g.sum(std::vector<std::vector<double>>{{1.5}, {2}, {-1}, {0.25}}), (std::vector<double>{2.75}));
  EXPECT_THROW(g.sum(std::vector<std::vector<float>>{{1.f}}), std::invalid_argument);  // not one per shard
  EXPECT_EQ(dist::alltoall({"self"}), (std::vector<std::string>{"self"}));
}

// Item i's numbers: i itself and i squared, as many as i % 3 + 1 (items of
// different lengths).
std::vector<double> item(int i) { return std::vector<double>(size_t(i % 3 + 1), double(i) * double(i) + 0.5); }

TEST(Dist, OneProcessSharesEveryItemWithItself) {
  if (dist::launched_by_mpi()) GTEST_SKIP() << "under mpirun";
  const auto got = dist::share(7, 2, item);
  ASSERT_EQ(got.size(), 7u);
  for (int i = 0; i < 7; ++i) EXPECT_EQ(got[size_t(i)], item(i)) << i;
  EXPECT_TRUE(dist::share(0, 1, item).empty());
}

TEST(Dist, TheLauncherIsRecognizedByItsEnvironmentAndS2cMpiOverridesIt) {
  if (dist::launched_by_mpi()) GTEST_SKIP() << "under mpirun";
  ::setenv("PMIX_RANK", "0", 1);
  EXPECT_TRUE(dist::launched_by_mpi());
  ::setenv("S2C_MPI", "0", 1);
  EXPECT_FALSE(dist::launched_by_mpi());
  ::unsetenv("PMIX_RANK");
  ::setenv("S2C_MPI", "1", 1);
  EXPECT_TRUE(dist::launched_by_mpi());
  ::unsetenv("S2C_MPI");
  EXPECT_FALSE(dist::launched_by_mpi());
}

// --- under mpirun -np 2 (mpi_dist_np2) -------------------------------------
class DistRanks : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { session_ = new dist::Session; }
  static void TearDownTestSuite() {
    delete session_;
    session_ = nullptr;
  }
  void SetUp() override {
    if (!dist::active()) GTEST_SKIP() << "needs mpirun -np 2 (ctest: mpi_dist_np2)";
  }
  static dist::Session* session_;
};
dist::Session* DistRanks::session_ = nullptr;

TEST_F(DistRanks, BlobsOfEverySizeTravelBothWaysInOrder) {
  ASSERT_EQ(dist::size(), 2);
  const int me = dist::rank(), other = 1 - me;
  for (size_t n : {size_t(0), size_t(1), size_t(4096), size_t(3) << 20}) {
    if (me == 0) {
      dist::send(other, 5, bytes(n, 1));
      dist::send(other, 5, bytes(n + 1, 2));  // same tag: arrives second
      int from = -1;
      EXPECT_EQ(dist::recv(dist::kAnySource, 6, &from), bytes(n, 3));
      EXPECT_EQ(from, 1);
    } else {
      EXPECT_EQ(dist::recv(0, 5), bytes(n, 1));
      EXPECT_EQ(dist::recv(0, 5), bytes(n + 1, 2));
      dist::send(0, 6, bytes(n, 3));
    }
  }
}

TEST_F(DistRanks, BroadcastGivesEveryRankTheRootsBytes) {
  for (int root = 0; root < 2; ++root) {
    std::string b = dist::rank() == root ? bytes(100000 + size_t(root), 9) : "something else";
    dist::broadcast(b, root);
    EXPECT_EQ(b, bytes(100000 + size_t(root), 9));
  }
  std::string empty = dist::rank() == 0 ? "" : "not empty";
  dist::broadcast(empty);
  EXPECT_EQ(empty, "");
}

TEST_F(DistRanks, WaitingSeesAMessageOnlyOnceItIsSent) {
  if (dist::rank() == 1) {
    EXPECT_FALSE(dist::waiting(7));  // rank 0 sends only after the barrier
    dist::barrier();
    std::string got = dist::recv(0, 7);
    EXPECT_EQ(got, "ping");
    dist::barrier();
  } else {
    dist::barrier();
    dist::send(1, 7, "ping");
    dist::barrier();
  }
  EXPECT_FALSE(dist::waiting(7));
}

TEST_F(DistRanks, AllreduceSumAddsInRankOrderOnEveryRank) {
  // 1e16 + 1 - 1e16: in rank order ((r0 + r1) over the elements) the same bits everywhere.
  std::vector<double> x = dist::rank() == 0 ? std::vector<double>{1e16, 0.1, 3} : std::vector<double>{1.0, 0.2, -3};
  dist::allreduce_sum(x);
  EXPECT_EQ(x[0], 1e16 + 1.0);
  EXPECT_EQ(x[1], 0.1 + 0.2);
  EXPECT_EQ(x[2], 0.0);
  std::vector<double> big(300000, dist::rank() + 1.0);
  dist::allreduce_sum(big);
  for (double v : big) ASSERT_EQ(v, 3.0);
}

TEST_F(DistRanks, AllgatherGivesEveryRankEveryRanksBytesInRankOrder) {
  // Different sizes per rank, one of them empty, then a few megabytes.
  for (size_t n : {size_t(0), size_t(1), size_t(70000), size_t(3) << 20}) {
    const std::string mine = dist::rank() == 0 ? bytes(n, 4) : bytes(n / 3 + 7, 5);
    const auto all = dist::allgather(mine);
    ASSERT_EQ(all.size(), 2u);
    EXPECT_EQ(all[0], bytes(n, 4)) << n;
    EXPECT_EQ(all[1], bytes(n / 3 + 7, 5)) << n;
  }
}

TEST_F(DistRanks, AlltoallDeliversEachRanksMessageToItsDestination) {
  const int me = dist::rank();
  for (size_t n : {size_t(0), size_t(5), size_t(2) << 20}) {
    std::vector<std::string> to = {bytes(n + size_t(me), unsigned(10 * me)), bytes(n / 2 + size_t(me), unsigned(10 * me + 1))};
    const auto got = dist::alltoall(to);
    ASSERT_EQ(got.size(), 2u);
    for (int r = 0; r < 2; ++r) {
      const size_t len = me == 0 ? n + size_t(r) : n / 2 + size_t(r);
      EXPECT_EQ(got[size_t(r)], bytes(len, unsigned(10 * r + me))) << "from " << r << " n " << n;
    }
  }
}

TEST_F(DistRanks, ShardSumsAreTheOneProcessShardOrderSumOnEveryRank) {
  // Four shards on two ranks: rank r holds shards 2r and 2r + 1.
  dist::ShardGroup g(true, 4, "k");
  ASSERT_EQ(g.size(), 2);
  const auto all = four_shards();
  const std::vector<std::vector<float>> mine = {all[size_t(2 * g.rank())], all[size_t(2 * g.rank() + 1)]};
  EXPECT_EQ(g.sum(mine), in_order(all));
  EXPECT_EQ(g.sum(mine)[0], 1.f) << "added in shard order, not per rank first";
  // Long vectors (slices of unequal lengths) and doubles.
  std::vector<std::vector<double>> dv(2, std::vector<double>(100001));
  for (int k = 0; k < 2; ++k)
    for (size_t i = 0; i < dv[size_t(k)].size(); ++i) dv[size_t(k)][i] = double(i % 7) + 0.5 * (2 * g.rank() + k);
  const auto ds = g.sum(dv);
  ASSERT_EQ(ds.size(), 100001u);
  for (size_t i = 0; i < ds.size(); i += 997) EXPECT_EQ(ds[i], 4.0 * double(i % 7) + 0.5 * (0 + 1 + 2 + 3)) << i;
  EXPECT_GT(g.exchanges(), 0);
}

TEST_F(DistRanks, ShareComputesEachItemOnceAndReturnsThemAllInOrder) {
  for (int n : {0, 1, 5, 500}) {
    std::atomic<int> here{0};
    const auto got = dist::share(n, 2, [&](int i) {
      ++here;
      return item(i);
    });
    ASSERT_EQ(got.size(), size_t(n));
    for (int i = 0; i < n; ++i) EXPECT_EQ(got[size_t(i)], item(i)) << i;
    // This rank computed its part only: [r n / 2, (r + 1) n / 2).
    EXPECT_EQ(here.load(), (dist::rank() + 1) * n / 2 - dist::rank() * n / 2) << n;
  }
}
