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

}  // namespace s2c
