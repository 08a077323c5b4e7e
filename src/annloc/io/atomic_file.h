#ifndef ANNLOC_IO_ATOMIC_FILE_H_
#define ANNLOC_IO_ATOMIC_FILE_H_

#include <filesystem>
#include <fstream>
#include <string>

namespace annloc::io {

// Writes a file all or nothing: the content goes to a temporary file beside
// the target, which is renamed over the target by Commit(). A target that
// exists and is not a regular file (a device, a directory, a FIFO) is
// refused with InputError; a file Commit() creates is recorded for
// io::RollbackOutputs (output_guard.h). Destroying the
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

// Throws InputError "cannot read 'path': ..." unless 'path' is a regular
// file (or a symlink to one): devices, FIFOs and directories are refused,
// since reading them may never end.
void RequireReadableFile(const std::filesystem::path& path);

// Reads a whole regular file; throws InputError "cannot read 'path'" if it
// cannot, or if its size exceeds io::MemoryLimit().
std::string ReadFile(const std::filesystem::path& path);

// Creates 'dir' and its parents (each one it creates is recorded for
// io::RollbackOutputs); throws InputError naming it on failure, or when it
// exists and is not a directory.
void EnsureDirectory(const std::filesystem::path& dir);

}  // namespace annloc::io

#endif  // ANNLOC_IO_ATOMIC_FILE_H_
