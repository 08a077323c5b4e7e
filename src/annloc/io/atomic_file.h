#ifndef ANNLOC_IO_ATOMIC_FILE_H_
#define ANNLOC_IO_ATOMIC_FILE_H_

#include <filesystem>
#include <fstream>
#include <string>

namespace annloc::io {

// Writes a file all or nothing: the content goes to a temporary file beside
// the target, which is renamed over the target by Commit(). Destroying the
// object without Commit() removes the temporary, so a failed or interrupted
// run leaves no partial output. Streams are imbued with the classic "C"
// locale, so numbers always use '.' as the decimal separator.
class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ostream& stream() { return out_; }
  const std::filesystem::path& path() const { return path_; }
  // Flushes, checks for write errors, and renames into place. Throws
  // InputError naming the file on failure.
  void Commit();

 private:
  std::filesystem::path path_;
  std::filesystem::path tmp_;
  std::ofstream out_;
  bool committed_ = false;
};

// Writes 'content' to 'path' atomically.
void WriteFileAtomic(const std::filesystem::path& path, const std::string& content);

// Reads a whole file; throws InputError "cannot read 'path'" if it cannot.
std::string ReadFile(const std::filesystem::path& path);

// Creates 'dir' and its parents; throws InputError naming it on failure.
void EnsureDirectory(const std::filesystem::path& dir);

}  // namespace annloc::io

#endif  // ANNLOC_IO_ATOMIC_FILE_H_
