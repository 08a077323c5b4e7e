// The model manifest (model.json of a model directory, io/model_io.h): each
// input replaces model.json in a directory that holds a real, tiny model
// (one member of two regions on a 16-beam laser in a 4 x 3 m arena, made
// at start-up), then ReadModel reads the directory. ANNLOC_FUZZ_WRITE_SEED=FILE
// writes that model's own model.json to FILE (a seed whose checksums match).
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "annloc/common/error.h"
#include "annloc/io/atomic_file.h"
#include "annloc/io/model_io.h"
#include "annloc/io/output_guard.h"
#include "annloc/learned/localization_model.h"
#include "annloc/sim/collection.h"
#include "annloc/sim/test_worlds.h"
#include "fuzz/fuzz_util.h"

namespace {

std::filesystem::path model_dir;

void MakeModel() {
  using namespace annloc;
  WorldSpec spec = sim_testing::MakeArena(4.0, 3.0, /*items=*/true, /*rooms=*/false, 0.1);
  spec.laser.beams = 16;
  spec.laser.max_range = 5.0;
  CollectionSpec c;
  c.pattern = "grid";
  c.grid.spacing = 1.0;
  c.grid.headings = 2;
  c.margin = 0.2;
  const Dataset train = Collect(spec, c, 5);
  ResponsibleNetsOptions o = ModelMemberOptions(spec.laser, /*quick=*/true, /*regions=*/2);
  o.region_net.hidden = {3};
  o.region_net.trainer.max_epochs = 2;
  o.classifier.hidden = {3};
  o.classifier.trainer.max_epochs = 2;
  LocalizationModel m;
  m.laser = spec.laser;
  m.map = IdentifyMap(spec.world.grid);
  m.members.push_back(ResponsibleNets::Train(train, o));
  m.encoding = m.members[0].region_codec(0).features;
  m.sequence = ModelSequenceDefaults();
  model_dir = "/tmp/annloc-fuzz-model-" + std::to_string(::getpid());
  std::filesystem::remove_all(model_dir);
  io::WriteModel(model_dir, m, &spec.world.grid);
  io::KeepOutputs();
  if (const char* seed = std::getenv("ANNLOC_FUZZ_WRITE_SEED")) {
    io::WriteFileAtomic(seed, io::ReadFile(model_dir / "model.json"));
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  annloc::fuzz::Init();
  MakeModel();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  FILE* f = std::fopen((model_dir / "model.json").c_str(), "wb");
  if (f == nullptr) __builtin_trap();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) __builtin_trap();
  std::fclose(f);
  annloc::fuzz::Expect([&] { annloc::io::ReadModel(model_dir); });
  return 0;
}
