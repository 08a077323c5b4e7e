#include "annloc/io/atomic_file.h"

#include <unistd.h>

#include <locale>
#include <sstream>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/io/limits.h"
#include "annloc/io/output_guard.h"

namespace annloc::io {

namespace fs = std::filesystem;

AtomicFile::AtomicFile(fs::path path) : path_(std::move(path)) {
  RequireReplaceableFile(path_);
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
  const bool existed = fs::exists(fs::symlink_status(path_, ec));
  RequireReplaceableFile(path_);
  fs::rename(tmp_, path_, ec);
  if (ec) {
    throw InputError("cannot write '" + path_.string() + "': " + ec.message());
  }
  committed_ = true;
  if (!existed) NoteCreatedFile(path_);
}

void WriteFileAtomic(const fs::path& path, const std::string& content) {
  AtomicFile f(path);
  f.stream() << content;
  f.Commit();
}

void RequireReadableFile(const fs::path& path) {
  const std::string type = DescribeFileType(path);
  if (type.empty()) throw InputError("cannot read '" + path.string() + "': no such file");
  if (type != "a regular file") {
    throw InputError("cannot read '" + path.string() + "': it is " + type + ", not a regular file");
  }
}

std::string ReadFile(const fs::path& path) {
  RequireReadableFile(path);
  std::error_code ec;
  const uintmax_t size = fs::file_size(path, ec);
  if (ec) throw InputError("cannot read '" + path.string() + "': " + ec.message());
  CheckMemoryCost("reading '" + path.string() + "'", static_cast<double>(size));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot read '" + path.string() + "'");
  std::string data(static_cast<size_t>(size), '\0');
  in.read(data.data(), static_cast<std::streamsize>(size));
  if (in.gcount() != static_cast<std::streamsize>(size)) {
    throw InputError("cannot read '" + path.string() + "': short read");
  }
  return data;
}

void EnsureDirectory(const fs::path& dir) {
  std::error_code ec;
  const std::string type = DescribeFileType(dir);
  if (type == "a directory") return;
  if (!type.empty()) {
    throw InputError("cannot create directory '" + dir.string() + "': it exists and is " + type);
  }
  // The ancestors that do not exist yet, outermost first, so a failed run
  // can remove exactly the directories it made.
  std::vector<fs::path> missing;
  for (fs::path p = dir; !p.empty() && !fs::exists(fs::symlink_status(p, ec));
       p = p.parent_path()) {
    missing.push_back(p);
    if (p == p.parent_path()) break;
  }
  fs::create_directories(dir, ec);
  if (ec) throw InputError("cannot create directory '" + dir.string() + "': " + ec.message());
  for (auto it = missing.rbegin(); it != missing.rend(); ++it) NoteCreatedDirectory(*it);
}

}  // namespace annloc::io
