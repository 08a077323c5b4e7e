#ifndef ANNLOC_COMMON_RANDOM_H_
#define ANNLOC_COMMON_RANDOM_H_

#include <cstdint>
#include <random>

namespace annloc {

// The one random engine of annloc. Every component that draws random numbers
// takes a `Rng&` (injected, never a global), so every run is reproducible
// from its seed. std::mt19937_64's sequence is fixed by the C++ standard.
using Rng = std::mt19937_64;

// Derives an independent, reproducible child seed (splitmix64), e.g. one per
// worker thread or per experiment repetition, from a parent seed and an index.
inline uint64_t DeriveSeed(uint64_t seed, uint64_t index) {
  uint64_t z = seed + 0x9e3779b97f4a7c15ULL * (index + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// Portable draws: the standard library's distributions are not specified
// bit-for-bit across implementations, these are.
//
// Uniform double in [0, 1) from the top 53 bits.
inline double UniformUnit(Rng& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }
// Uniform double in [lo, hi).
inline double Uniform(Rng& rng, double lo, double hi) { return lo + (hi - lo) * UniformUnit(rng); }
// Uniform integer in [0, n), n > 0 (Lemire's nearly-divisionless method).
uint64_t UniformIndex(Rng& rng, uint64_t n);
// Standard normal deviate (Marsaglia polar method, one value per call).
double StandardNormal(Rng& rng);
// Normal deviate with the given mean and standard deviation (>= 0).
inline double Gaussian(Rng& rng, double mean, double stddev) {
  return mean + stddev * StandardNormal(rng);
}

}  // namespace annloc

#endif  // ANNLOC_COMMON_RANDOM_H_
