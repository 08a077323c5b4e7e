#ifndef ANNLOC_COMMON_PARALLEL_H_
#define ANNLOC_COMMON_PARALLEL_H_

#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace annloc {

// A fixed set of worker threads, created once and reused for every job (a
// trainer runs one job per epoch). Run(n, fn) calls fn(0) on the calling
// thread and fn(1) .. fn(n - 1) on the workers, and returns when all are
// done; if any of them threw, it then rethrows the first exception caught
// (the others still run to the end; the pool stays usable). Workers sleep on
// a condition variable between jobs: no spinning, as the machines this runs
// on are often shared with other processes. Not reentrant; one job at a time.
class ThreadPool {
 public:
  // threads < 1 counts as 1 (no workers: Run calls fn(0) on the caller).
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return static_cast<int>(workers_.size()) + 1; }

  // Runs fn(t) for t in [0, n), n <= size(); t = 0 on the caller.
  void Run(int n, const std::function<void(int)>& fn);

 private:
  void Loop(int t);
  void Record(std::exception_ptr e);

  std::vector<std::thread> workers_;
  std::mutex mu_;
  std::condition_variable wake_, done_;
  const std::function<void(int)>* job_ = nullptr;
  int active_ = 0, pending_ = 0;
  uint64_t generation_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
};

// Runs job(0) .. job(n - 1) on up to 'threads' threads (the caller's thread
// is one of them; threads < 1 counts as 1), each index exactly once, in no
// fixed order. Waits for all; rethrows the first exception a job threw (the
// other jobs still run).
void ParallelFor(int n, int threads, const std::function<void(int)>& job);

}  // namespace annloc

#endif  // ANNLOC_COMMON_PARALLEL_H_
