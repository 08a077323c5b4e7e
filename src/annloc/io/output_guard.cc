#include "annloc/io/output_guard.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <mutex>

#include "annloc/common/error.h"

namespace annloc::io {
namespace {

namespace fs = std::filesystem;

std::mutex& Mutex() {
  static std::mutex m;
  return m;
}
std::vector<fs::path>& CreatedFiles() {
  static std::vector<fs::path> v;
  return v;
}
std::vector<fs::path>& CreatedDirs() {
  static std::vector<fs::path> v;
  return v;
}

std::string Named(const NamedPath& p) {
  return "'" + p.path.string() + "'" + (p.flag.empty() ? "" : " (" + p.flag + ")");
}

bool SameFile(const fs::path& a, const fs::path& b) {
  struct stat sa {};
  struct stat sb {};
  if (::stat(a.c_str(), &sa) != 0 || ::stat(b.c_str(), &sb) != 0) {
    // One does not exist: the same path only if they name the same place.
    std::error_code ec1, ec2;
    const fs::path ca = fs::weakly_canonical(a, ec1);
    const fs::path cb = fs::weakly_canonical(b, ec2);
    return !ec1 && !ec2 && ca == cb;
  }
  return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

}  // namespace

std::string DescribeFileType(const fs::path& path) {
  std::error_code ec;
  const fs::file_status s = fs::status(path, ec);
  switch (s.type()) {
    case fs::file_type::not_found:
    case fs::file_type::none:
      return fs::is_symlink(fs::symlink_status(path, ec)) ? "a dangling symbolic link" : "";
    case fs::file_type::regular:
      return "a regular file";
    case fs::file_type::directory:
      return "a directory";
    case fs::file_type::character:
      return "a character device";
    case fs::file_type::block:
      return "a block device";
    case fs::file_type::fifo:
      return "a FIFO";
    case fs::file_type::socket:
      return "a socket";
    default:
      return "not a regular file";
  }
}

void RequireReplaceableFile(const fs::path& path, const std::string& what) {
  const std::string type = DescribeFileType(path);
  if (type.empty() || type == "a regular file") return;
  throw InputError("'" + path.string() + "'" + (what.empty() ? "" : " (" + what + ")") + " is " +
                   type + ", not a regular file; refusing to replace it");
}

void RequireWritableLocation(const fs::path& path, const std::string& what) {
  // The nearest ancestor that exists must be a directory we can create a
  // file in (checked by creating and removing one).
  fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  std::error_code ec;
  while (!dir.empty() && !fs::exists(fs::symlink_status(dir, ec)) && dir != dir.parent_path()) {
    dir = dir.parent_path();
  }
  if (dir.empty()) dir = ".";
  const std::string named = "'" + path.string() + "'" + (what.empty() ? "" : " (" + what + ")");
  if (!fs::is_directory(dir, ec)) {
    throw InputError("cannot write " + named + ": '" + dir.string() + "' is not a directory");
  }
  const fs::path probe = dir / (".annloc-probe" + std::to_string(::getpid()));
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
  if (fd < 0) {
    throw InputError("cannot write " + named + ": " +
                     std::error_code(errno, std::generic_category()).message());
  }
  ::close(fd);
  ::unlink(probe.c_str());
}

void CheckOutputs(const std::vector<NamedPath>& outputs, const std::vector<NamedPath>& inputs) {
  for (size_t i = 0; i < outputs.size(); ++i) {
    const NamedPath& out = outputs[i];
    if (out.path.empty()) continue;
    RequireReplaceableFile(out.path, out.flag);
    RequireWritableLocation(out.path, out.flag);
    for (const NamedPath& in : inputs) {
      if (!in.path.empty() && SameFile(out.path, in.path)) {
        throw InputError("the output " + Named(out) + " is the input " + Named(in) +
                         "; refusing to overwrite an input");
      }
    }
    for (size_t j = 0; j < i; ++j) {
      if (!outputs[j].path.empty() && SameFile(out.path, outputs[j].path)) {
        throw InputError("the outputs " + Named(outputs[j]) + " and " + Named(out) +
                         " are the same file; give each its own path");
      }
    }
  }
}

void CheckOutputDirectories(const std::vector<NamedPath>& dirs,
                            const std::vector<NamedPath>& inputs) {
  for (const NamedPath& d : dirs) {
    if (d.path.empty()) continue;
    const std::string type = DescribeFileType(d.path);
    if (!type.empty() && type != "a directory") {
      throw InputError("the output directory " + Named(d) + " is " + type +
                       ", not a directory; refusing to replace it");
    }
    for (const NamedPath& in : inputs) {
      if (!in.path.empty() && SameFile(d.path, in.path)) {
        throw InputError("the output directory " + Named(d) + " is the input " + Named(in));
      }
    }
  }
}

void NoteCreatedFile(const fs::path& path) {
  std::lock_guard<std::mutex> lock(Mutex());
  CreatedFiles().push_back(path);
}

void NoteCreatedDirectory(const fs::path& path) {
  std::lock_guard<std::mutex> lock(Mutex());
  CreatedDirs().push_back(path);
}

void RollbackOutputs() {
  std::lock_guard<std::mutex> lock(Mutex());
  std::error_code ec;
  auto& files = CreatedFiles();
  for (auto it = files.rbegin(); it != files.rend(); ++it) fs::remove(*it, ec);
  files.clear();
  auto& dirs = CreatedDirs();
  for (auto it = dirs.rbegin(); it != dirs.rend(); ++it) {
    if (fs::is_directory(*it, ec) && fs::is_empty(*it, ec)) fs::remove(*it, ec);
  }
  dirs.clear();
}

void KeepOutputs() {
  std::lock_guard<std::mutex> lock(Mutex());
  CreatedFiles().clear();
  CreatedDirs().clear();
}

}  // namespace annloc::io
