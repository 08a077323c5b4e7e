#include "annloc/io/atomic_file.h"

#include <unistd.h>

#include <locale>
#include <sstream>

#include "annloc/common/error.h"

namespace annloc::io {

namespace fs = std::filesystem;

AtomicFile::AtomicFile(fs::path path) : path_(std::move(path)) {
  const fs::path dir = path_.has_parent_path() ? path_.parent_path() : fs::path(".");
  if (!dir.empty() && !fs::exists(dir)) EnsureDirectory(dir);
  // Built with append(): GCC 12 at -O3 reports a false -Wrestrict on chained
  // operator+ of std::string (GCC bug 105329).
  std::string tmp_name = ".";
  tmp_name.append(path_.filename().string());
  tmp_name.append(".tmp");
  tmp_name.append(std::to_string(getpid()));
  tmp_ = dir / tmp_name;
  out_.imbue(std::locale::classic());
  out_.open(tmp_, std::ios::binary | std::ios::trunc);
  if (!out_) throw InputError("cannot write '" + path_.string() + "'");
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    out_.close();
    std::error_code ec;
    fs::remove(tmp_, ec);
  }
}

void AtomicFile::Commit() {
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  out_.close();
  if (!ok) throw InputError("error writing '" + path_.string() + "'");
  std::error_code ec;
  fs::rename(tmp_, path_, ec);
  if (ec) {
    throw InputError("cannot write '" + path_.string() + "': " + ec.message());
  }
  committed_ = true;
}

void WriteFileAtomic(const fs::path& path, const std::string& content) {
  AtomicFile f(path);
  f.stream() << content;
  f.Commit();
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in || fs::is_directory(path)) {
    throw InputError("cannot read '" + path.string() + "'");
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void EnsureDirectory(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError("cannot create directory '" + dir.string() + "': " + ec.message());
}

}  // namespace annloc::io
