// Durable I/O off the console's 50 Hz tick thread.
//
// The trial store commits with fsync (SQLite WAL, synchronous=FULL) and a
// round log fsyncs when it closes: on a busy disk either can take hundreds of
// milliseconds, during which a tick thread doing it would send no ROBOT_CMD.
// The console therefore hands every store write, store read a command needs,
// export and log close to one worker thread, in order, and learns how each
// went at its next tick:
//
//   io.post([=](trial::TrialStore& s) { s.finish_round(id, o); },   // worker thread
//           [this, ev](const IoResult& r) { ...; publish(ev); });   // loop thread, poll()
//
// Work runs in the order it was posted (a round is created before it is
// started, started before it is finished). A `done` runs on the thread that
// calls poll() (the console's loop), never on the worker, so it may touch the
// console's state. The destructor finishes the work already posted (nothing
// the console accepted is lost) and drops the completions not yet polled.
#pragma once

#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

#include "backend/trial/store.h"

namespace s2c::console {

struct IoResult {
  std::string error;        // "" when the work succeeded
  bool input_error = false; // the work threw s2c::InputError (the request was bad, not the disk)
  bool ok() const { return error.empty(); }
};

class IoWorker {
 public:
  using Work = std::function<void(trial::TrialStore&)>;
  using Done = std::function<void(const IoResult&)>;

  explicit IoWorker(trial::TrialStore& store);
  ~IoWorker();
  IoWorker(const IoWorker&) = delete;
  IoWorker& operator=(const IoWorker&) = delete;

  // Queues `work` behind everything posted before it; `done` (may be empty)
  // runs at the first poll() after the work finished.
  void post(Work work, Done done = {});
  // Runs the completions of finished work on the calling thread; returns how many.
  int poll();
  // Waits until everything posted so far has run, then poll()s.
  void flush();
  // Work posted and not yet finished.
  size_t backlog() const;

 private:
  struct Item {
    Work work;
    Done done;
  };
  struct Finished {
    Done done;
    IoResult result;
  };
  void run();

  trial::TrialStore& store_;
  mutable std::mutex mu_;
  std::condition_variable wake_, idle_;
  std::deque<Item> queue_;
  std::deque<Finished> finished_;
  size_t busy_ = 0;  // items taken off the queue and still running
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace s2c::console
