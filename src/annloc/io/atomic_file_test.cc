#include "annloc/io/atomic_file.h"

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "annloc/common/error.h"
#include "annloc/io/limits.h"
#include "annloc/io/output_guard.h"
#include "gtest/gtest.h"

namespace annloc::io {
namespace {

namespace fs = std::filesystem;

TEST(AtomicFileTest, CommitWritesAndAbandonLeavesNothing) {
  const fs::path dir = fs::temp_directory_path() / "annloc_atomic_test";
  fs::remove_all(dir);
  {
    AtomicFile f(dir / "a.txt");
    f.stream() << 1.5 << "\n";
    EXPECT_FALSE(fs::exists(dir / "a.txt"));
    f.Commit();
  }
  EXPECT_EQ(ReadFile(dir / "a.txt"), "1.5\n");
  {
    AtomicFile f(dir / "b.txt");
    f.stream() << "partial";
  }
  EXPECT_FALSE(fs::exists(dir / "b.txt"));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
  EXPECT_THROW(ReadFile(dir / "missing.txt"), InputError);
  fs::remove_all(dir);
}

fs::path Fresh(const std::string& tag) {
  const fs::path dir =
      fs::temp_directory_path() / ("annloc_guard_" + tag + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}

// The message of the InputError 'f' throws ("" if it throws none).
template <typename F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(OutputGuardTest, RefusesDevicesDirectoriesAndFifosAsTargets) {
  const fs::path dir = Fresh("targets");
  EnsureDirectory(dir);
  ASSERT_EQ(::mkfifo((dir / "fifo").c_str(), 0600), 0);
  EXPECT_NE(ErrorOf([] { AtomicFile f("/dev/null"); }).find("is a character device"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { AtomicFile f(dir); }).find("is a directory"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { AtomicFile f(dir / "fifo"); }).find("is a FIFO"), std::string::npos);
  EXPECT_TRUE(fs::is_fifo(dir / "fifo"));
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
  // Reading them is refused too (it might never end).
  EXPECT_NE(ErrorOf([&] { ReadFile(dir / "fifo"); }).find("not a regular file"), std::string::npos);
  EXPECT_NE(ErrorOf([] { ReadFile("/dev/zero"); }).find("character device"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { ReadFile(dir); }).find("directory"), std::string::npos);
  // A file where a directory is asked for.
  WriteFileAtomic(dir / "file", "x");
  EXPECT_NE(ErrorOf([&] { EnsureDirectory(dir / "file"); }).find("exists and is a regular file"),
            std::string::npos);
  KeepOutputs();
  fs::remove_all(dir);
}

TEST(OutputGuardTest, OutputsMustDifferFromInputsAndEachOther) {
  const fs::path dir = Fresh("same");
  EnsureDirectory(dir);
  WriteFileAtomic(dir / "in.data", "1 1 1\n0\n0\n");
  fs::create_hard_link(dir / "in.data", dir / "link.data");
  fs::create_symlink(dir / "in.data", dir / "sym.data");
  const std::string in = (dir / "in.data").string();
  for (const char* out : {"in.data", "link.data", "sym.data", "./in.data"}) {
    const std::string e = ErrorOf([&] {
      CheckOutputs({{"-o", dir / out}}, {{"DATA", dir / "in.data"}});
    });
    EXPECT_NE(e.find("(-o) is the input '" + in + "' (DATA); refusing"), std::string::npos)
        << out << ": " << e;
  }
  EXPECT_NE(ErrorOf([&] {
              CheckOutputs({{"-o", dir / "new"}, {"--fann", dir / "sub/../new"}});
            }).find("are the same file"),
            std::string::npos);
  EXPECT_EQ(ErrorOf([&] {
              CheckOutputs({{"-o", dir / "a"}, {"--fann", dir / "b"}, {"--x", ""}},
                           {{"DATA", dir / "in.data"}});
            }),
            "");
  EXPECT_NE(ErrorOf([&] {
              CheckOutputDirectories({{"-o", dir / "in.data"}});
            }).find("is a regular file, not a directory"),
            std::string::npos);
  KeepOutputs();
  fs::remove_all(dir);
}

TEST(OutputGuardTest, RollbackRemovesWhatTheRunCreatedAndKeepsTheRest) {
  const fs::path dir = Fresh("rollback");
  EnsureDirectory(dir);
  WriteFileAtomic(dir / "old.txt", "old");
  KeepOutputs();                                      // what existed before the "run"
  WriteFileAtomic(dir / "old.txt", "new");            // replaced: kept
  WriteFileAtomic(dir / "a/b/new.txt", "x");          // created with its dirs
  EnsureDirectory(dir / "c/d");                       // empty dirs
  WriteFileAtomic(dir / "e/kept-by-other.txt", "x");  // dir made non-empty below
  KeepOutputs();
  WriteFileAtomic(dir / "f.txt", "x");
  EnsureDirectory(dir / "e/sub");
  RollbackOutputs();
  EXPECT_FALSE(fs::exists(dir / "f.txt"));
  EXPECT_FALSE(fs::exists(dir / "e/sub"));
  EXPECT_TRUE(fs::exists(dir / "e/kept-by-other.txt"));
  EXPECT_TRUE(fs::exists(dir / "a/b/new.txt"));  // kept by the earlier KeepOutputs
  // Now the whole thing as one failed run.
  WriteFileAtomic(dir / "g/h/i.txt", "x");
  EnsureDirectory(dir / "j/k");
  RollbackOutputs();
  EXPECT_FALSE(fs::exists(dir / "g"));
  EXPECT_FALSE(fs::exists(dir / "j"));
  EXPECT_EQ(ReadFile(dir / "old.txt"), "new");
  fs::remove_all(dir);
}

TEST(MemoryLimitTest, CostsAboveTheLimitNameWhatAsksAndTheLimit) {
  const uint64_t saved = MemoryLimit();
  EXPECT_EQ(saved, kDefaultMemoryLimit);
  SetMemoryLimit(uint64_t{100} << 20);
  EXPECT_NO_THROW(CheckMemoryCost("--count 5", 100.0 * (1 << 20)));
  const std::string e = ErrorOf([] { CheckMemoryCost("--count 9", 101.0 * (1 << 20)); });
  EXPECT_EQ(e,
            "--count 9 needs about 101 MB of memory, above the limit of 100 MB (raise it with "
            "annloc --max-memory MB)");
  // ReadFile checks the file's size before it allocates.
  const fs::path dir = Fresh("limit");
  SetMemoryLimit(uint64_t{1} << 20);
  WriteFileAtomic(dir / "big", std::string((1 << 20) + 1, 'x'));
  EXPECT_NE(ErrorOf([&] { ReadFile(dir / "big"); }).find("above the limit of 1 MB"),
            std::string::npos);
  EXPECT_THROW(SetMemoryLimit(1000), InputError);
  SetMemoryLimit(saved);
  KeepOutputs();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace annloc::io
