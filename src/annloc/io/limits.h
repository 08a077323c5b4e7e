#ifndef ANNLOC_IO_LIMITS_H_
#define ANNLOC_IO_LIMITS_H_

// The memory bound of a run. Every reader checks the sizes a file declares
// (image dimensions, counts) and every command the cost of the counts,
// durations and spacings a user gives against this bound before it
// allocates, so no input makes annloc grow past it.
//
//   io::CheckMemoryCost("--count 100000000", samples * bytes_per_sample);
//
// The bound is process-wide: the CLI sets it from `annloc --max-memory MB`.

#include <cstdint>
#include <string>

namespace annloc::io {

// Default memory bound (bytes): 2 GiB.
inline constexpr uint64_t kDefaultMemoryLimit = uint64_t{2} << 30;

// The current bound (bytes, >= 1 MiB).
uint64_t MemoryLimit();
// Sets the bound; REQUIRES: 'bytes' >= 1 MiB (throws InputError otherwise).
void SetMemoryLimit(uint64_t bytes);

// Throws InputError "'what' needs about N MB, above the memory limit of M MB
// (raise it with annloc --max-memory)" when 'bytes' exceeds MemoryLimit().
// 'what' names the flag, file or key that asks for the memory.
void CheckMemoryCost(const std::string& what, double bytes);

// "12.3 MB" style size (decimal megabytes, for messages).
std::string FormatMegabytes(double bytes);

}  // namespace annloc::io

#endif  // ANNLOC_IO_LIMITS_H_
