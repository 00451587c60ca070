#include "backend/dist/dist.h"

// The C API only: without these, OpenMPI's mpi.h pulls in its deprecated C++ bindings.
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>

#include <algorithm>
#include <climits>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <stdexcept>

#include "backend/base/thread_pool.h"

namespace s2c::dist {
namespace {

bool g_mpi = false;
bool g_stop_together = false;  // MPI_Init ran in this process (and MPI_Finalize did not yet)
int g_rank = 0, g_size = 1;

// MPI counts are int: larger messages travel in chunks of this many bytes.
constexpr size_t kChunk = size_t(1) << 30;

void check(int rc, const char* what) {
  if (rc == MPI_SUCCESS) return;
  char msg[MPI_MAX_ERROR_STRING];
  int len = 0;
  MPI_Error_string(rc, msg, &len);
  throw std::runtime_error(std::string("mpi: ") + what + " failed on rank " + std::to_string(g_rank) + ": " +
                           std::string(msg, size_t(len)));
}

void need_mpi(const char* what) {
  if (!g_mpi) throw std::logic_error(std::string("dist: ") + what + " needs MPI (run under mpirun)");
}

}  // namespace

bool launched_by_mpi() {
  if (const char* f = std::getenv("S2C_MPI")) {
    if (std::strcmp(f, "0") == 0) return false;
    if (std::strcmp(f, "1") == 0) return true;
  }
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
    if (std::getenv(v)) return true;
  return false;
}

Session::Session() {
  if (g_mpi || !launched_by_mpi()) return;  // one Session per process starts MPI
  int inited = 0;
  MPI_Initialized(&inited);
  if (inited) return;
  int provided = 0;
  if (MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS)
    throw std::runtime_error("mpi: MPI_Init_thread failed");
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_size);
  g_mpi = started_ = true;
}

Session::~Session() {
  if (!started_) return;
  // An exception on one rank while the others wait: MPI_Finalize would wait
  // for them forever. Leaving without it lets the launcher end the job.
  if (std::uncaught_exceptions() > 0 && !g_stop_together && g_size > 1) return;
  MPI_Finalize();
  g_mpi = false;
  g_rank = 0;
  g_size = 1;
  g_stop_together = false;
}

void stop_together() { g_stop_together = true; }

int rank() { return g_rank; }
int size() { return g_size; }
bool active() { return g_mpi && g_size > 1; }

void send(int dest, int tag, const std::string& bytes) {
  need_mpi("send");
  uint64_t n = bytes.size();
  check(MPI_Send(&n, 1, MPI_UINT64_T, dest, tag, MPI_COMM_WORLD), "MPI_Send");
  for (size_t off = 0; off < bytes.size(); off += kChunk) {
    const int len = int(std::min(kChunk, bytes.size() - off));
    check(MPI_Send(bytes.data() + off, len, MPI_BYTE, dest, tag, MPI_COMM_WORLD), "MPI_Send");
  }
}

std::string recv(int source, int tag, int* from) {
  need_mpi("recv");
  MPI_Status st;
  uint64_t n = 0;
  check(MPI_Recv(&n, 1, MPI_UINT64_T, source == kAnySource ? MPI_ANY_SOURCE : source, tag, MPI_COMM_WORLD, &st),
        "MPI_Recv");
  const int src = st.MPI_SOURCE;  // the chunks follow from the same rank, in order
  std::string out(size_t(n), '\0');
  for (size_t off = 0; off < out.size(); off += kChunk) {
    const int len = int(std::min(kChunk, out.size() - off));
    check(MPI_Recv(out.data() + off, len, MPI_BYTE, src, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE), "MPI_Recv");
  }
  if (from) *from = src;
  return out;
}

bool waiting(int tag, int* from) {
  need_mpi("waiting");
  int flag = 0;
  MPI_Status st;
  check(MPI_Iprobe(MPI_ANY_SOURCE, tag, MPI_COMM_WORLD, &flag, &st), "MPI_Iprobe");
  if (flag && from) *from = st.MPI_SOURCE;
  return flag != 0;
}

void broadcast(std::string& bytes, int root) {
  if (!g_mpi || g_size == 1) return;
  uint64_t n = bytes.size();
  check(MPI_Bcast(&n, 1, MPI_UINT64_T, root, MPI_COMM_WORLD), "MPI_Bcast");
  bytes.resize(size_t(n));
  for (size_t off = 0; off < bytes.size(); off += kChunk) {
    const int len = int(std::min(kChunk, bytes.size() - off));
    check(MPI_Bcast(bytes.data() + off, len, MPI_BYTE, root, MPI_COMM_WORLD), "MPI_Bcast");
  }
}

std::vector<std::string> allgather(const std::string& bytes) {
  if (!g_mpi || g_size == 1) return {bytes};
  const size_t K = size_t(g_size);
  std::vector<uint64_t> sizes(K);
  uint64_t mine = bytes.size();
  check(MPI_Allgather(&mine, 1, MPI_UINT64_T, sizes.data(), 1, MPI_UINT64_T, MPI_COMM_WORLD), "MPI_Allgather");
  std::vector<std::string> out(K);
  uint64_t longest = 0;
  for (size_t r = 0; r < K; ++r) {
    out[r].resize(size_t(sizes[r]));
    longest = std::max(longest, sizes[r]);
  }
  // Each round moves up to `per` bytes of every rank: the round's total and
  // displacements stay within int.
  const size_t per = std::min(kChunk, size_t(INT32_MAX) / K);
  std::vector<int> counts(K), displs(K);
  std::string round;
  for (size_t off = 0; off < longest; off += per) {
    int total = 0;
    for (size_t r = 0; r < K; ++r) {
      counts[r] = int(sizes[r] > off ? std::min<uint64_t>(per, sizes[r] - off) : 0);
      displs[r] = total;
      total += counts[r];
    }
    round.resize(size_t(total));
    const size_t me = size_t(g_rank);
    check(MPI_Allgatherv(bytes.data() + std::min<size_t>(off, bytes.size()), counts[me], MPI_BYTE, round.data(),
                         counts.data(), displs.data(), MPI_BYTE, MPI_COMM_WORLD),
          "MPI_Allgatherv");
    for (size_t r = 0; r < K; ++r)
      if (counts[r]) std::memcpy(out[r].data() + off, round.data() + displs[r], size_t(counts[r]));
  }
  return out;
}

std::vector<std::string> alltoall(const std::vector<std::string>& to) {
  if (!g_mpi || g_size == 1) {
    if (to.size() != 1) throw std::invalid_argument("dist::alltoall: one message per rank expected");
    return {to[0]};
  }
  const size_t K = size_t(g_size);
  if (to.size() != K) throw std::invalid_argument("dist::alltoall: one message per rank expected");
  std::vector<uint64_t> send_sizes(K), recv_sizes(K);
  for (size_t j = 0; j < K; ++j) send_sizes[j] = to[j].size();
  check(MPI_Alltoall(send_sizes.data(), 1, MPI_UINT64_T, recv_sizes.data(), 1, MPI_UINT64_T, MPI_COMM_WORLD),
        "MPI_Alltoall");
  std::vector<std::string> out(K);
  uint64_t longest = 0;
  for (size_t r = 0; r < K; ++r) {
    out[r].resize(size_t(recv_sizes[r]));
    longest = std::max({longest, recv_sizes[r], send_sizes[r]});
  }
  uint64_t global = 0;
  check(MPI_Allreduce(&longest, &global, 1, MPI_UINT64_T, MPI_MAX, MPI_COMM_WORLD), "MPI_Allreduce");
  // Each round moves up to `per` bytes of every message: the totals stay within int.
  const size_t per = std::min(kChunk, size_t(INT32_MAX) / K);
  std::vector<int> sc(K), sd(K), rc(K), rd(K);
  std::string sbuf, rbuf;
  for (size_t off = 0; off < global; off += per) {
    int st = 0, rt = 0;
    for (size_t j = 0; j < K; ++j) {
      sc[j] = int(send_sizes[j] > off ? std::min<uint64_t>(per, send_sizes[j] - off) : 0);
      sd[j] = st;
      st += sc[j];
      rc[j] = int(recv_sizes[j] > off ? std::min<uint64_t>(per, recv_sizes[j] - off) : 0);
      rd[j] = rt;
      rt += rc[j];
    }
    sbuf.resize(size_t(st));
    for (size_t j = 0; j < K; ++j)
      if (sc[j]) std::memcpy(sbuf.data() + sd[j], to[j].data() + off, size_t(sc[j]));
    rbuf.resize(size_t(rt));
    check(MPI_Alltoallv(sbuf.data(), sc.data(), sd.data(), MPI_BYTE, rbuf.data(), rc.data(), rd.data(), MPI_BYTE,
                        MPI_COMM_WORLD),
          "MPI_Alltoallv");
    for (size_t r = 0; r < K; ++r)
      if (rc[r]) std::memcpy(out[r].data() + off, rbuf.data() + rd[r], size_t(rc[r]));
  }
  return out;
}

std::vector<std::vector<double>> share(int n, int threads, const std::function<std::vector<double>(int)>& one) {
  const int K = g_mpi ? g_size : 1, me = g_mpi ? g_rank : 0;
  const int lo = int(int64_t(n) * me / K), hi = int(int64_t(n) * (me + 1) / K);
  std::vector<std::vector<double>> mine(size_t(std::max(0, hi - lo)));
  ThreadPool pool(threads);
  pool.parallel_for(hi - lo, [&](int b, int e, int) {
    for (int i = b; i < e; ++i) mine[size_t(i)] = one(lo + i);
  });
  if (K == 1) return mine;
  // [count, then per item: its length and its numbers], one part per rank.
  std::string part;
  auto put = [&part](uint64_t x) { part.append(reinterpret_cast<const char*>(&x), sizeof x); };
  put(mine.size());
  for (const auto& v : mine) {
    put(v.size());
    part.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(double));
  }
  std::vector<std::vector<double>> out;
  out.reserve(size_t(std::max(0, n)));
  for (const std::string& p : allgather(part)) {
    size_t at = 0;
    auto get = [&](void* dst, size_t bytes) {
      if (at + bytes > p.size()) throw std::runtime_error("dist::share: a rank's part is cut short");
      std::memcpy(dst, p.data() + at, bytes);
      at += bytes;
    };
    uint64_t count = 0;
    get(&count, sizeof count);
    for (; count > 0; --count) {
      uint64_t len = 0;
      get(&len, sizeof len);
      std::vector<double> v(static_cast<size_t>(len));
      get(v.data(), size_t(len) * sizeof(double));
      out.push_back(std::move(v));
    }
  }
  if (out.size() != size_t(std::max(0, n)))
    throw std::runtime_error("dist::share: " + std::to_string(out.size()) + " of " + std::to_string(n) +
                             " items came back");
  return out;
}

void barrier() {
  if (!g_mpi || g_size == 1) return;
  check(MPI_Barrier(MPI_COMM_WORLD), "MPI_Barrier");
}

void allreduce_sum(std::vector<double>& x) {
  if (!g_mpi || g_size == 1) return;
  // Reduce-scatter, then allgather: rank j receives slice j of every rank's
  // vector, adds them in rank order (r0 + r1 + ...), and every rank gathers
  // the summed slices. The sum does not depend on MPI's reduction algorithm,
  // and each rank moves about 2 |x| doubles whatever the number of ranks.
  const size_t K = size_t(g_size), me = size_t(g_rank);
  constexpr size_t kElems = kChunk / sizeof(double);
  std::vector<int> counts(K), displs(K), recv_counts(K), recv_displs(K);
  std::vector<double> parts, mine;
  for (size_t off = 0; off < x.size(); off += kElems) {
    const size_t len = std::min(kElems, x.size() - off);
    // Slice j of this round: [j len / K, (j + 1) len / K).
    for (size_t j = 0; j < K; ++j) {
      displs[j] = int(j * len / K);
      counts[j] = int((j + 1) * len / K) - displs[j];
    }
    const int my_len = counts[me];
    for (size_t r = 0; r < K; ++r) {
      recv_counts[r] = my_len;
      recv_displs[r] = int(r) * my_len;
    }
    parts.assign(size_t(my_len) * K, 0.0);
    check(MPI_Alltoallv(x.data() + off, counts.data(), displs.data(), MPI_DOUBLE, parts.data(), recv_counts.data(),
                        recv_displs.data(), MPI_DOUBLE, MPI_COMM_WORLD),
          "MPI_Alltoallv");
    mine.assign(size_t(my_len), 0.0);
    for (int i = 0; i < my_len; ++i) {
      double s = parts[size_t(i)];
      for (size_t r = 1; r < K; ++r) s += parts[r * size_t(my_len) + size_t(i)];
      mine[size_t(i)] = s;
    }
    check(MPI_Allgatherv(mine.data(), my_len, MPI_DOUBLE, x.data() + off, counts.data(), displs.data(), MPI_DOUBLE,
                         MPI_COMM_WORLD),
          "MPI_Allgatherv");
  }
}

}  // namespace s2c::dist
