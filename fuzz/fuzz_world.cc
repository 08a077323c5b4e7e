// annloc world files (YAML with a map, items, rooms, laser and robot). The
// map image is a fixed 8 x 8 PGM beside the scratch file, so items, rooms
// and the drawing of items onto the grid are reached.
#include <cstdio>

#include "annloc/io/world_file.h"
#include "fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  annloc::fuzz::Init();
  FILE* f = std::fopen("/tmp/fuzz.pgm", "wb");
  if (f == nullptr) return 0;
  std::fprintf(f, "P5\n8 8\n255\n");
  for (int i = 0; i < 64; ++i) std::fputc(i % 9 == 0 ? 0 : 254, f);
  std::fclose(f);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = annloc::fuzz::ScratchFile(data, size, ".yaml");
  annloc::fuzz::Expect([&] { annloc::io::LoadWorldFile(path); });
  return 0;
}
