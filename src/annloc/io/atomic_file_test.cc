#include "annloc/io/atomic_file.h"

#include <filesystem>

#include "annloc/common/error.h"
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

}  // namespace
}  // namespace annloc::io
