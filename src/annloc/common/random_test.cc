#include "annloc/common/random.h"

#include <cmath>
#include <vector>

#include "gtest/gtest.h"

namespace annloc {
namespace {

TEST(RandomTest, SameSeedSameSequence) {
  Rng a(42), b(42);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(StandardNormal(a), StandardNormal(b));
}

TEST(RandomTest, DerivedSeedsDiffer) {
  EXPECT_NE(DeriveSeed(1, 0), DeriveSeed(1, 1));
  EXPECT_NE(DeriveSeed(1, 0), DeriveSeed(2, 0));
  EXPECT_EQ(DeriveSeed(7, 3), DeriveSeed(7, 3));
}

TEST(RandomTest, UniformIndexInRangeAndRoughlyFlat) {
  Rng rng(1);
  std::vector<int> counts(10, 0);
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const uint64_t k = UniformIndex(rng, 10);
    ASSERT_LT(k, 10u);
    ++counts[k];
  }
  // Each count is Binomial(n, 0.1): sd = 94.9; 6 sd bound keeps the false
  // alarm rate below 1e-8 per bin.
  for (int c : counts) EXPECT_NEAR(c, n / 10, 6 * 94.9);
}

TEST(RandomTest, NormalMomentsMatch) {
  Rng rng(2);
  const int n = 200000;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const double x = Gaussian(rng, 3.0, 2.0);
    sum += x;
    sum2 += x * x;
  }
  const double mean = sum / n;
  const double var = sum2 / n - mean * mean;
  // Standard error of the mean is 2/sqrt(n) = 0.0045; of the variance about
  // 4*sqrt(2/n) = 0.0126. Bounds at 6 standard errors.
  EXPECT_NEAR(mean, 3.0, 0.027);
  EXPECT_NEAR(var, 4.0, 0.076);
}

}  // namespace
}  // namespace annloc
