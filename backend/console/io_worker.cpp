#include "backend/console/io_worker.h"

#include <exception>

#include "backend/base/error.h"

namespace s2c::console {

IoWorker::IoWorker(trial::TrialStore& store) : store_(store), thread_([this] { run(); }) {}

IoWorker::~IoWorker() {
  {
    std::lock_guard<std::mutex> lk(mu_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

void IoWorker::post(Work work, Done done) {
  {
    std::lock_guard<std::mutex> lk(mu_);
    queue_.push_back({std::move(work), std::move(done)});
  }
  wake_.notify_one();
}

int IoWorker::poll() {
  std::deque<Finished> ready;
  {
    std::lock_guard<std::mutex> lk(mu_);
    ready.swap(finished_);
  }
  int n = 0;
  for (auto& f : ready) {
    if (f.done) f.done(f.result);
    ++n;
  }
  return n;
}

void IoWorker::flush() {
  {
    std::unique_lock<std::mutex> lk(mu_);
    idle_.wait(lk, [&] { return queue_.empty() && busy_ == 0; });
  }
  // A completion may post more work (a failed ARM aborts its round): drain that too.
  while (poll() > 0) {
    std::unique_lock<std::mutex> lk(mu_);
    idle_.wait(lk, [&] { return queue_.empty() && busy_ == 0; });
  }
}

size_t IoWorker::backlog() const {
  std::lock_guard<std::mutex> lk(mu_);
  return queue_.size() + busy_;
}

void IoWorker::run() {
  std::unique_lock<std::mutex> lk(mu_);
  for (;;) {
    wake_.wait(lk, [&] { return stop_ || !queue_.empty(); });
    if (queue_.empty()) return;  // stopping, and everything posted has run
    Item item = std::move(queue_.front());
    queue_.pop_front();
    ++busy_;
    lk.unlock();
    IoResult r;
    try {
      item.work(store_);
    } catch (const InputError& e) {
      r.error = e.what();
      r.input_error = true;
    } catch (const std::exception& e) {
      r.error = e.what();
    } catch (...) {
      r.error = "unknown failure";
    }
    lk.lock();
    --busy_;
    finished_.push_back({std::move(item.done), std::move(r)});
    if (queue_.empty() && busy_ == 0) idle_.notify_all();
  }
}

}  // namespace s2c::console
