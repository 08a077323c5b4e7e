#ifndef ANNLOC_BENCH_BENCH_UTIL_H_
#define ANNLOC_BENCH_BENCH_UTIL_H_

// Small helpers shared by the benchmark programs.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <numeric>
#include <vector>

namespace annloc::bench {

// Monotonic time in seconds.
inline double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// CPU time of the calling thread in seconds: unlike wall time, it does not
// count the time the thread waits for a core on a busy machine.
inline double CpuNow() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Mean of the values (NaN for none).
inline double Mean(const std::vector<double>& v) {
  if (v.empty()) return NAN;
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

// Median of the values (the mean of the middle two for an even count; NaN
// for none).
inline double Median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The value at rank floor(q * n) of the sorted values, q in [0, 1] (NaN for
// none).
inline double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))];
}

// The 1-minute load average (-1 if unknown): printed beside timings taken on
// a shared machine.
inline double LoadAverage() {
  std::ifstream f("/proc/loadavg");
  double l = -1;
  f >> l;
  return l;
}

}  // namespace annloc::bench

#endif  // ANNLOC_BENCH_BENCH_UTIL_H_
