#include "annloc/common/log.h"

#include <cstdio>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "gtest/gtest.h"

namespace annloc::log {
namespace {

// Everything written to a temporary stream.
std::string Capture(const std::function<void(std::FILE*)>& write) {
  std::FILE* f = std::tmpfile();
  write(f);
  std::fflush(f);
  std::rewind(f);
  std::string out;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) out.append(buf, n);
  std::fclose(f);
  return out;
}

class LogTest : public ::testing::Test {
 protected:
  LogTest() : saved_(GetLevel()) {}
  ~LogTest() override { SetLevel(saved_); }
  Level saved_;
};

TEST_F(LogTest, LevelsFilterAndPrefix) {
  SetLevel(Level::kWarning);
  const std::string out = Capture([](std::FILE* f) {
    Write(Level::kError, "bad", f);
    Write(Level::kWarning, "odd", f);
    Write(Level::kInfo, "busy", f);
    Write(Level::kDebug, "detail", f);
  });
  EXPECT_EQ(out, "annloc: error: bad\nannloc: warning: odd\n");
  SetLevel(Level::kInfo);
  EXPECT_EQ(Capture([](std::FILE* f) { Write(Level::kInfo, "wrote x", f); }), "annloc: wrote x\n");
  SetLevel(Level::kDebug);
  EXPECT_TRUE(Enabled(Level::kDebug));
  SetLevel(Level::kError);
  EXPECT_FALSE(Enabled(Level::kWarning));
  EXPECT_EQ(Capture([](std::FILE* f) { Write(Level::kWarning, "hidden", f); }), "");
  // Errors are never filtered.
  SetLevel(static_cast<Level>(-1));
  EXPECT_EQ(Capture([](std::FILE* f) { Write(Level::kError, "shown", f); }),
            "annloc: error: shown\n");
}

TEST_F(LogTest, ControlBytesAreEscaped) {
  SetLevel(Level::kInfo);
  EXPECT_EQ(Printable("a\x1b[2Jb\tc\n\x7f"), "a\\x1b[2Jb\tc\\x0a\\x7f");
  const std::string out =
      Capture([](std::FILE* f) { Write(Level::kInfo, std::string("x\0y", 3), f); });
  EXPECT_EQ(out, "annloc: x\\x00y\n");
}

TEST_F(LogTest, LinesFromThreadsDoNotInterleave) {
  SetLevel(Level::kInfo);
  const std::string out = Capture([](std::FILE* f) {
    std::vector<std::thread> threads;
    for (int t = 0; t < 4; ++t) {
      threads.emplace_back([f, t] {
        for (int i = 0; i < 200; ++i) Write(Level::kInfo, std::string(50, 'a' + t), f);
      });
    }
    for (auto& th : threads) th.join();
  });
  size_t lines = 0, pos = 0;
  while (pos < out.size()) {
    const size_t end = out.find('\n', pos);
    ASSERT_NE(end, std::string::npos);
    const std::string line = out.substr(pos, end - pos);
    ASSERT_EQ(line.size(), std::string("annloc: ").size() + 50) << line;
    const char c = line.back();
    EXPECT_EQ(line.find_first_not_of(c, std::string("annloc: ").size()), std::string::npos);
    ++lines;
    pos = end + 1;
  }
  EXPECT_EQ(lines, 800u);
}

}  // namespace
}  // namespace annloc::log
