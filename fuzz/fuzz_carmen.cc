// CARMEN logs from text in memory (every message type, the skip mode and
// the no-return inference).
#include "annloc/io/carmen.h"
#include "fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  annloc::fuzz::Init();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  annloc::io::CarmenReadOptions o;
  o.skip_bad_lines = size % 2 == 1;
  annloc::fuzz::Expect([&] {
    const annloc::io::CarmenLog log = annloc::io::ParseCarmenLog(text, "fuzz", o);
    annloc::io::CarmenWarnings(log);
  });
  return 0;
}
