// A fixed pool of worker threads for data-parallel loops.
//
// parallel_for(n, fn) splits [0, n) into contiguous chunks, one per thread,
// always the same split for the same (n, threads); fn(begin, end, worker) runs
// each chunk. Work that is independent per index (environments, games) gives
// results independent of the thread count.
#pragma once

#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace s2c {

class ThreadPool {
 public:
  // threads <= 0: one per hardware core.
  explicit ThreadPool(int threads = 0);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return static_cast<int>(workers_.size()) + 1; }

  // Runs fn over [0, n) split in size() chunks; the calling thread runs chunk 0.
  // Exceptions thrown by fn are rethrown here (the first one).
  void parallel_for(int n, const std::function<void(int begin, int end, int worker)>& fn);

  static int hardware_threads();

 private:
  void worker_main(int id);
  std::vector<std::thread> workers_;
  std::mutex mu_;
  std::condition_variable cv_start_, cv_done_;
  const std::function<void(int, int, int)>* job_ = nullptr;
  int job_n_ = 0;
  long generation_ = 0;
  int pending_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
};

// Runs fn(i) for every i in [0, n), at most `at_once` of them at a time,
// each on a thread of its own (a queue: a free thread takes the next i, in
// order). For independent jobs that have threads of their own (training runs
// of an experiment), not for data-parallel loops. After a job throws no new
// one starts; the first exception is rethrown once the running ones end.
// at_once <= 1 or n == 1: every job on the calling thread, in order.
void run_each(int n, int at_once, const std::function<void(int i)>& fn);

}  // namespace s2c
