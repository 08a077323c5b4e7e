#include "annloc/common/random.h"

#include <cmath>

namespace annloc {

__extension__ using u128 = unsigned __int128;

uint64_t UniformIndex(Rng& rng, uint64_t n) {
  // Lemire, "Fast Random Integer Generation in an Interval", TOMACS 2019.
  u128 m = static_cast<u128>(rng()) * n;
  uint64_t low = static_cast<uint64_t>(m);
  if (low < n) {
    const uint64_t threshold = (0 - n) % n;
    while (low < threshold) {
      m = static_cast<u128>(rng()) * n;
      low = static_cast<uint64_t>(m);
    }
  }
  return static_cast<uint64_t>(m >> 64);
}

double StandardNormal(Rng& rng) {
  double u, v, s;
  do {
    u = 2.0 * UniformUnit(rng) - 1.0;
    v = 2.0 * UniformUnit(rng) - 1.0;
    s = u * u + v * v;
  } while (s >= 1.0 || s == 0.0);
  return u * std::sqrt(-2.0 * std::log(s) / s);
}

}  // namespace annloc
