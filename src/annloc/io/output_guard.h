#ifndef ANNLOC_IO_OUTPUT_GUARD_H_
#define ANNLOC_IO_OUTPUT_GUARD_H_

// Outputs that never destroy inputs, devices or directories, and runs that
// leave nothing behind when they fail.
//
//   io::CheckOutputs({{"-o", out}}, {{"DATA", data}, {"NET", net}});
//   ...                     // writes with io::AtomicFile
//   // on error, main() calls io::RollbackOutputs()
//
// AtomicFile refuses a target that exists and is not a regular file (a
// device such as /dev/full, a directory, a FIFO, a socket), and records
// every file it creates; EnsureDirectory records every directory it
// creates. RollbackOutputs() removes them again, newest first, so a command
// that fails after writing some of its outputs leaves the file system as it
// found it (files it replaced keep their new content).

#include <filesystem>
#include <string>
#include <vector>

namespace annloc::io {

// A path given on the command line and the flag or argument that named it.
struct NamedPath {
  std::string flag;  // e.g. "-o", "--fann", "DATA"
  std::filesystem::path path;
};

// Throws InputError (exit 2) when an output
//  - exists and is not a regular file ("'/dev/full' (-o) is a character
//    device, not a regular file; refusing to replace it"),
//  - is the same file as an input (hard links and symlinks included), or
//  - is the same path as another output, or
//  - cannot be created (RequireWritableLocation).
// Outputs that are directories of results use CheckOutputDirectories.
void CheckOutputs(const std::vector<NamedPath>& outputs, const std::vector<NamedPath>& inputs = {});
// The same for output directories: each may exist as a directory, must not
// be (or hold, when 'inputs' are given) nothing else than a directory, and
// must not be an input file.
void CheckOutputDirectories(const std::vector<NamedPath>& dirs,
                            const std::vector<NamedPath>& inputs = {});

// Throws InputError "cannot write 'path': ..." unless a file can be
// created where 'path' goes (its nearest existing ancestor is a writable
// directory; tested by creating and removing a probe file).
void RequireWritableLocation(const std::filesystem::path& path, const std::string& what = "");

// Throws InputError unless 'path' does not exist or is a regular file (or
// a symlink to one). 'what' names the path in the message.
void RequireReplaceableFile(const std::filesystem::path& path, const std::string& what = "");

// What the file at 'path' is, in words ("a directory", "a FIFO", ...);
// "a regular file" for one; "" when it does not exist.
std::string DescribeFileType(const std::filesystem::path& path);

// Records a file / directory created by this process (thread-safe).
void NoteCreatedFile(const std::filesystem::path& path);
void NoteCreatedDirectory(const std::filesystem::path& path);
// Removes every recorded file, then every recorded directory that is empty,
// newest first, and forgets them. Errors are ignored (best effort).
void RollbackOutputs();
// Forgets the records (a command that succeeded keeps its outputs).
void KeepOutputs();

}  // namespace annloc::io

#endif  // ANNLOC_IO_OUTPUT_GUARD_H_
