// CARMEN logs read from a file: gzip (or plain) streamed line by line.
#include "annloc/io/carmen.h"
#include "fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  annloc::fuzz::Init();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = annloc::fuzz::ScratchFile(data, size, ".log.gz");
  annloc::io::CarmenReadOptions o;
  o.skip_bad_lines = true;
  annloc::fuzz::Expect([&] { annloc::io::ReadCarmenLog(path, o); });
  return 0;
}
