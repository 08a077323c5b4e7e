#include "annloc/io/limits.h"

#include <atomic>
#include <cmath>
#include <cstdio>

#include "annloc/common/error.h"

namespace annloc::io {
namespace {

std::atomic<uint64_t> g_memory_limit{kDefaultMemoryLimit};

}  // namespace

uint64_t MemoryLimit() { return g_memory_limit.load(std::memory_order_relaxed); }

void SetMemoryLimit(uint64_t bytes) {
  Require(bytes >= (uint64_t{1} << 20), "--max-memory: the memory limit must be at least 1 MB");
  g_memory_limit.store(bytes, std::memory_order_relaxed);
}

std::string FormatMegabytes(double bytes) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.0f MB", std::ceil(bytes / (1 << 20)));
  return buf;
}

void CheckMemoryCost(const std::string& what, double bytes) {
  const double limit = static_cast<double>(MemoryLimit());
  if (!(bytes <= limit)) {
    throw InputError(what + " needs about " + FormatMegabytes(bytes) +
                     " of memory, above the limit of " + FormatMegabytes(limit) +
                     " (raise it with annloc --max-memory MB)");
  }
}

}  // namespace annloc::io
