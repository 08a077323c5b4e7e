#ifndef ANNLOC_FUZZ_FUZZ_UTIL_H_
#define ANNLOC_FUZZ_FUZZ_UTIL_H_

// Shared by the libFuzzer targets: a small memory limit, a scratch file for
// the readers that take a path, and the one outcome a parser may have
// besides success (InputError).

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

#include "annloc/common/error.h"
#include "annloc/io/limits.h"

namespace annloc::fuzz {

// 256 MB: far below libFuzzer's RSS limit, so an allocation a file asks for
// beyond it is refused by the reader's check, not by the fuzzer.
inline void Init() { io::SetMemoryLimit(uint64_t{256} << 20); }

// A file in /tmp holding 'data' (one per process, rewritten every run).
inline std::string ScratchFile(const uint8_t* data, size_t size, const std::string& suffix) {
  static const std::string path = "/tmp/annloc-fuzz-" + std::to_string(::getpid()) + suffix;
  FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) __builtin_trap();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) __builtin_trap();
  std::fclose(f);
  return path;
}

// Runs 'parse'; InputError is the expected rejection, anything else escapes
// and libFuzzer reports it as a crash.
template <typename F>
void Expect(F&& parse) {
  try {
    parse();
  } catch (const InputError&) {
  }
}

}  // namespace annloc::fuzz

#endif  // ANNLOC_FUZZ_FUZZ_UTIL_H_
