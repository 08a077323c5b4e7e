// map_server YAML metadata (the image it names is not there: only the
// YAML is under test; fuzz_image covers the images).
#include "annloc/io/map_server.h"
#include "fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  annloc::fuzz::Init();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = annloc::fuzz::ScratchFile(data, size, ".yaml");
  annloc::fuzz::Expect([&] { annloc::io::LoadMapServer(path); });
  return 0;
}
