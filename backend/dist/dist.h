// One process among K (MPI): rank, size, and byte blobs between ranks.
//
// `mpirun -np K s2c ...` (or srun) starts K processes; a Session in each
// makes it one rank of the world communicator. Started without a launcher
// (no OMPI_COMM_WORLD_SIZE, PMIX_RANK or PMI_RANK in the environment), a
// Session calls no MPI function at all: rank 0 of 1, broadcast and barrier
// do nothing, so one process behaves exactly as before MPI existed.
// S2C_MPI=0 forces that even under a launcher; S2C_MPI=1 starts MPI always.
//
// Messages are byte strings (std::string) of any length; sizes above the
// int counts of MPI travel in chunks. Point-to-point messages between two
// ranks with one tag arrive in the order they were sent (MPI's rule).
// Calls are made from one thread per process (MPI_THREAD_FUNNELED).
#pragma once

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace s2c::dist {

constexpr int kAnySource = -1;

// Whether this process was started by an MPI launcher (or S2C_MPI=1).
bool launched_by_mpi();

class Session {
 public:
  Session();   // MPI_Init_thread when launched_by_mpi()
  ~Session();  // MPI_Finalize, unless an exception is unwinding on one rank only
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;


 private:
  bool started_ = false;
};

// Thrown on a rank that stops because another rank failed; the failing
// rank (usually 0) reports the error, so this one can leave quietly.
struct Stopped : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Every rank leaves through an error now, together (they all learnt of the
// failure over MPI): the Session finalizes MPI although an exception is in
// flight. Without this a rank whose exception unwinds alone exits without
// MPI_Finalize, which would wait for the others forever, and the launcher
// ends the job.
void stop_together();

// Of the running Session (0 and 1 without one or without MPI).
int rank();
int size();
bool active();  // MPI is running and size() > 1

void send(int dest, int tag, const std::string& bytes);
// Blocks until a message with `tag` arrives from `source` (or any rank);
// `from` receives the sender's rank.
std::string recv(int source, int tag, int* from = nullptr);
// Whether a message with `tag` from any rank is waiting (does not block).
bool waiting(int tag, int* from = nullptr);
// `bytes` of rank `root` reach every rank.
void broadcast(std::string& bytes, int root = 0);
void barrier();
// Every rank's bytes on every rank, in rank order (one MPI_Allgatherv per
// round; messages above the int counts travel in rounds). Without MPI: {bytes}.
std::vector<std::string> allgather(const std::string& bytes);
// Personalized exchange: `to[j]` of every rank reaches rank j (to.size() must
// be size()); entry r of the result is what rank r sent to this one (one
// MPI_Alltoallv per round). Without MPI: {to[0]}.
std::vector<std::string> alltoall(const std::vector<std::string>& to);
// Independent work items 0 .. n - 1 shared over the ranks: rank k computes
// [k n / K, (k + 1) n / K) on `threads` threads (0: one per core), and every
// rank returns every item's numbers in item order. `one(i)` must be a pure
// function of i (the bootstrap's replicates): the result is then one
// process's whatever K. Without MPI: every item here.
std::vector<std::vector<double>> share(int n, int threads, const std::function<std::vector<double>(int)>& one);
// Element-wise sum over the ranks in rank order (rank 0 + rank 1 + ...),
// the same on every rank and independent of MPI's reduction tree.
void allreduce_sum(std::vector<double>& x);

}  // namespace s2c::dist
