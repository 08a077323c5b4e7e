// Map images: PGM (P2/P5, 8 and 16 bit) and PNG, decoded and turned into a
// grid with map_server semantics.
#include "annloc/io/image.h"
#include "annloc/io/map_server.h"
#include "fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  annloc::fuzz::Init();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  annloc::fuzz::Expect([&] {
    const annloc::io::RawImage img = annloc::io::DecodeImage(bytes, "fuzz");
    annloc::io::MapMetadata meta;
    meta.mode = static_cast<annloc::io::MapMode>(size % 3);
    annloc::io::ImageToGrid(img, meta, "fuzz");
  });
  return 0;
}
