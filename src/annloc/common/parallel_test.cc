#include "annloc/common/parallel.h"

#include <algorithm>
#include <atomic>
#include <stdexcept>
#include <string>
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

TEST(ThreadPool, RunsEachIndexOnceAndIsReusable) {
  for (int size : {0, 1, 2, 3}) {
    ThreadPool pool(size);
    EXPECT_EQ(pool.size(), std::max(1, size));
    for (int job = 0; job < 50; ++job) {
      std::vector<std::atomic<int>> hits(pool.size());
      pool.Run(pool.size(), [&](int t) { ++hits[t]; });
      for (int t = 0; t < pool.size(); ++t) EXPECT_EQ(hits[t].load(), 1) << size << " " << t;
    }
  }
}

TEST(ThreadPool, RethrowsAWorkersExceptionAndStaysUsable) {
  ThreadPool pool(3);
  for (int thrower : {0, 1, 2}) {
    std::atomic<int> ran{0};
    try {
      pool.Run(3, [&](int t) {
        ++ran;
        if (t == thrower) throw std::runtime_error("job " + std::to_string(t));
      });
      ADD_FAILURE() << "no exception from job " << thrower;
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()), "job " + std::to_string(thrower));
    }
    EXPECT_EQ(ran.load(), 3);  // the other jobs ran to the end
    std::atomic<int> after{0};
    pool.Run(3, [&](int) { ++after; });  // no stale exception, all workers back
    EXPECT_EQ(after.load(), 3);
  }
}

}  // namespace
}  // namespace annloc
