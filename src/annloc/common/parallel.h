#ifndef ANNLOC_COMMON_PARALLEL_H_
#define ANNLOC_COMMON_PARALLEL_H_

#include <functional>

namespace annloc {

// Runs job(0) .. job(n - 1) on up to 'threads' threads (the caller's thread
// is one of them; threads < 1 counts as 1), each index exactly once, in no
// fixed order. Waits for all; rethrows the first exception a job threw (the
// other jobs still run).
void ParallelFor(int n, int threads, const std::function<void(int)>& job);

}  // namespace annloc

#endif  // ANNLOC_COMMON_PARALLEL_H_
