#ifndef ANNLOC_IO_DATASETS_H_
#define ANNLOC_IO_DATASETS_H_

// Where the real datasets are: 'configured' if not empty, else
// $ANNLOC_DATASETS_DIR if set, else an installed annloc's share/annloc/data
// (found from the executable), else ANNLOC_SOURCE_DIR "/data" (the logs
// shipped with annloc, each folder with its PROVENANCE.md). The first that
// is a directory, made canonical; none: InputError naming every place tried.

#include <filesystem>
#include <string>

namespace annloc::io {

std::filesystem::path FindDatasetsDirectory(const std::string& configured);

// Where the experiments' shipped configs (<name>.yaml) are: $ANNLOC_CONFIGS_DIR
// if set, else an installed annloc's share/annloc/configs (found from the
// executable), else ANNLOC_SOURCE_DIR "/configs". The first that is a
// directory; none: the last candidate (a config read from it is then missing).
std::filesystem::path FindConfigsDirectory();

}  // namespace annloc::io

#endif  // ANNLOC_IO_DATASETS_H_
