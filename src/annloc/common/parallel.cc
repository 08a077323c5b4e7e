#include "annloc/common/parallel.h"

#include <algorithm>
#include <atomic>

namespace annloc {

ThreadPool::ThreadPool(int threads) {
  for (int t = 1; t < threads; ++t) workers_.emplace_back([this, t] { Loop(t); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  wake_.notify_all();
  for (auto& w : workers_) w.join();
}

void ThreadPool::Record(std::exception_ptr e) {
  std::lock_guard<std::mutex> lock(mu_);
  if (!error_) error_ = std::move(e);
}

void ThreadPool::Run(int n, const std::function<void(int)>& fn) {
  if (n <= 1 || workers_.empty()) {
    fn(0);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    job_ = &fn;
    active_ = std::min(n, size());
    pending_ = active_ - 1;
    error_ = nullptr;
    ++generation_;
  }
  wake_.notify_all();
  try {
    fn(0);
  } catch (...) {
    Record(std::current_exception());
  }
  std::exception_ptr error;
  {
    std::unique_lock<std::mutex> lock(mu_);
    done_.wait(lock, [this] { return pending_ == 0; });
    job_ = nullptr;
    error = std::move(error_);
    error_ = nullptr;
  }
  if (error) std::rethrow_exception(error);
}

void ThreadPool::Loop(int t) {
  uint64_t seen = 0;
  while (true) {
    const std::function<void(int)>* job = nullptr;
    {
      std::unique_lock<std::mutex> lock(mu_);
      wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      if (t < active_) job = job_;
    }
    if (!job) continue;
    try {
      (*job)(t);
    } catch (...) {
      Record(std::current_exception());
    }
    bool last = false;
    {
      std::lock_guard<std::mutex> lock(mu_);
      last = --pending_ == 0;
    }
    if (last) done_.notify_one();
  }
}

void ParallelFor(int n, int threads, const std::function<void(int)>& job) {
  if (n <= 0) return;
  const int t = std::max(1, std::min(threads, n));
  std::atomic<int> next{0};
  std::exception_ptr error;
  std::mutex mu;
  // Each thread takes the next index until none is left; a job's exception
  // is kept (the first one) and the thread goes on with the next index.
  auto worker = [&](int) {
    for (int i = next++; i < n; i = next++) {
      try {
        job(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mu);
        if (!error) error = std::current_exception();
      }
    }
  };
  ThreadPool pool(t);
  pool.Run(t, worker);
  if (error) std::rethrow_exception(error);
}

}  // namespace annloc
