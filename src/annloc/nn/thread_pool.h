#ifndef ANNLOC_NN_THREAD_POOL_H_
#define ANNLOC_NN_THREAD_POOL_H_

#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace annloc::nn {

// A fixed set of worker threads, created once and reused for every job (a
// Trainer runs one job per epoch). Run(fn) calls fn(0) on the calling thread
// and fn(1) .. fn(size()-1) on the workers, and returns when all are done.
// Workers sleep on a condition variable between jobs (no spinning: the
// machines this runs on are often shared; a bounded 100 us spin before
// sleeping was measured 23% slower for 2-thread RPROP with a third process
// on the 2 cores). Not reentrant; one job at a time.
class ThreadPool {
 public:
  explicit ThreadPool(int threads) {
    for (int t = 1; t < threads; ++t) workers_.emplace_back([this, t] { Loop(t); });
  }
  ~ThreadPool() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      stop_ = true;
    }
    wake_.notify_all();
    for (auto& w : workers_) w.join();
  }
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return static_cast<int>(workers_.size()) + 1; }

  // Runs fn(t) for t in [0, n), n <= size(); t = 0 on the caller.
  void Run(int n, const std::function<void(int)>& fn) {
    if (n <= 1 || workers_.empty()) {
      fn(0);
      return;
    }
    {
      std::lock_guard<std::mutex> lock(mu_);
      job_ = &fn;
      active_ = n;
      pending_ = n - 1;
      ++generation_;
    }
    wake_.notify_all();
    fn(0);
    std::unique_lock<std::mutex> lock(mu_);
    done_.wait(lock, [this] { return pending_ == 0; });
    job_ = nullptr;
  }

 private:
  void Loop(int t) {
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
      (*job)(t);
      bool last = false;
      {
        std::lock_guard<std::mutex> lock(mu_);
        last = --pending_ == 0;
      }
      if (last) done_.notify_one();
    }
  }

  std::vector<std::thread> workers_;
  std::mutex mu_;
  std::condition_variable wake_, done_;
  const std::function<void(int)>* job_ = nullptr;
  int active_ = 0, pending_ = 0;
  uint64_t generation_ = 0;
  bool stop_ = false;
};

}  // namespace annloc::nn

#endif  // ANNLOC_NN_THREAD_POOL_H_
