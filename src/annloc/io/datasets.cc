#include "annloc/io/datasets.h"

#include <cstdlib>
#include <string>
#include <system_error>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/source_dir.h"

namespace annloc::io {
namespace {

namespace fs = std::filesystem;

// The places a shipped folder 'name' may be, in order: $env_var if set, an
// installed annloc's share/annloc/<name> (bin/annloc -> ../share), then
// <name> of the source tree.
std::vector<fs::path> ShippedFolderCandidates(const char* env_var, const char* name) {
  std::vector<fs::path> tried;
  if (const char* env = std::getenv(env_var); env != nullptr && *env != '\0') {
    tried.emplace_back(env);
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) tried.push_back(exe.parent_path().parent_path() / "share/annloc" / name);
  tried.push_back(fs::path(ANNLOC_SOURCE_DIR) / name);
  return tried;
}

// The first of 'tried' that is a directory, or nullptr.
const fs::path* FirstDirectory(const std::vector<fs::path>& tried) {
  for (const auto& p : tried) {
    std::error_code ec;
    if (fs::is_directory(p, ec)) return &p;
  }
  return nullptr;
}

}  // namespace

fs::path FindDatasetsDirectory(const std::string& configured) {
  const std::vector<fs::path> tried = configured.empty()
                                          ? ShippedFolderCandidates("ANNLOC_DATASETS_DIR", "data")
                                          : std::vector<fs::path>{configured};
  if (const fs::path* found = FirstDirectory(tried)) {
    std::error_code ec;
    return fs::weakly_canonical(*found, ec);
  }
  std::string list;
  for (const auto& p : tried) list += (list.empty() ? "'" : ", '") + p.string() + "'";
  throw InputError("no datasets folder (tried " + list +
                   "; set 'datasets_dir' or $ANNLOC_DATASETS_DIR)");
}

fs::path FindConfigsDirectory() {
  const std::vector<fs::path> tried = ShippedFolderCandidates("ANNLOC_CONFIGS_DIR", "configs");
  const fs::path* found = FirstDirectory(tried);
  return found != nullptr ? *found : tried.back();
}

}  // namespace annloc::io
