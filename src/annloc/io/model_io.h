#ifndef ANNLOC_IO_MODEL_IO_H_
#define ANNLOC_IO_MODEL_IO_H_

// The model directory (docs/model-format.md): model.json, the map it was
// trained on (map.yaml + map.pgm), and one FANN .net file per network, each
// loadable by libfann's fann_create_from_file on its own:
//
//   io::WriteModel("models/b3", model, &grid);
//   LoadedModel m = io::ReadModel("models/b3");
//
// model.json lists every other file with its FNV-1a 64 checksum; ReadModel
// checks them all first, so a missing, truncated or edited file is an
// InputError naming it, before anything is parsed.

#include <filesystem>
#include <optional>
#include <string>

#include "annloc/learned/localization_model.h"
#include "annloc/world/occupancy_grid.h"

namespace annloc::io {

inline constexpr int kModelFormatVersion = 2;

// "fnv1a64:<16 hex digits>" of a byte string.
std::string Fnv1aHex(const std::string& bytes);

// Writes the directory 'dir' all or nothing: everything goes to a temporary
// directory beside it, which then replaces 'dir' (an existing 'dir' must be
// a model directory, i.e. hold a model.json, or be empty). 'map' (may be
// null) is stored as map.yaml + map.pgm. Throws InputError naming the path.
void WriteModel(const std::filesystem::path& dir, const LocalizationModel& model,
                const OccupancyGrid* map);

struct LoadedModel {
  LocalizationModel model;
  std::optional<OccupancyGrid> map;  // when the directory holds one
};

// Reads what WriteModel wrote; strict: unknown format or version, a file
// listed in model.json missing or with another checksum, inconsistent
// sizes: InputError "<file>: ...".
LoadedModel ReadModel(const std::filesystem::path& dir);

}  // namespace annloc::io

#endif  // ANNLOC_IO_MODEL_IO_H_
