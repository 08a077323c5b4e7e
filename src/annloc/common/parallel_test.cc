#include "annloc/common/parallel.h"

#include <atomic>
#include <stdexcept>
#include <vector>

#include "gtest/gtest.h"

namespace annloc {
namespace {

TEST(ParallelFor, RunsEveryIndexOnceAndRethrows) {
  for (int threads : {0, 1, 2, 8}) {
    std::vector<std::atomic<int>> hits(37);
    ParallelFor(37, threads, [&](int i) { ++hits[i]; });
    for (int i = 0; i < 37; ++i) EXPECT_EQ(hits[i].load(), 1) << threads << " " << i;
  }
  ParallelFor(0, 2, [](int) { FAIL(); });
  std::atomic<int> ran{0};
  EXPECT_THROW(ParallelFor(10, 2,
                           [&](int i) {
                             ++ran;
                             if (i == 3) throw std::runtime_error("job 3");
                           }),
               std::runtime_error);
  EXPECT_EQ(ran.load(), 10);  // the other jobs still ran
}

}  // namespace
}  // namespace annloc
