// annloc datasets (the text written by `annloc collect`).
#include "annloc/io/dataset_io.h"
#include "fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  annloc::fuzz::Init();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  annloc::fuzz::Expect([&] { annloc::io::ParseDataset(text, "fuzz"); });
  return 0;
}
