#include "annloc/io/datasets.h"

#include <cstdlib>
#include <string>
#include <system_error>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/source_dir.h"

namespace annloc::io {

std::filesystem::path FindDatasetsDirectory(const std::string& configured) {
  std::vector<std::filesystem::path> tried;
  if (!configured.empty()) {
    tried.emplace_back(configured);
  } else {
    if (const char* env = std::getenv("ANNLOC_DATASETS_DIR"); env != nullptr && *env != '\0') {
      tried.emplace_back(env);
    }
    // An installed annloc: bin/annloc -> share/annloc/data.
    std::error_code exe_ec;
    const auto exe = std::filesystem::read_symlink("/proc/self/exe", exe_ec);
    if (!exe_ec) tried.push_back(exe.parent_path().parent_path() / "share/annloc/data");
    tried.emplace_back(std::filesystem::path(ANNLOC_SOURCE_DIR) / "data");
  }
  for (const auto& p : tried) {
    std::error_code ec;
    if (std::filesystem::is_directory(p, ec)) return std::filesystem::weakly_canonical(p, ec);
  }
  std::string list;
  for (const auto& p : tried) list += (list.empty() ? "'" : ", '") + p.string() + "'";
  throw InputError("no datasets folder (tried " + list +
                   "; set 'datasets_dir' or $ANNLOC_DATASETS_DIR)");
}

}  // namespace annloc::io
