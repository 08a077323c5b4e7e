#include "annloc/localization/particle_filter.h"

#include <cmath>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/localization/localizer.h"
#include "gtest/gtest.h"

namespace annloc {
namespace {

std::vector<int> Copies(const std::vector<uint32_t>& idx, size_t n) {
  std::vector<int> c(n, 0);
  for (uint32_t i : idx) ++c[i];
  return c;
}

TEST(LowVarianceResampleTest, CopiesAreFloorOrCeilOfMW) {
  // Table 4.4 is systematic: particle i gets floor(M w_i) or ceil(M w_i)
  // copies whatever the random offset.
  const std::vector<double> w = {0.05, 0.3, 0.15, 0.1, 0.4};  // sums to 1
  for (uint64_t seed = 1; seed <= 50; ++seed) {
    Rng rng(seed);
    std::vector<uint32_t> idx;
    LowVarianceResample(w, 7, rng, &idx);
    ASSERT_EQ(idx.size(), 7u);
    ASSERT_TRUE(std::is_sorted(idx.begin(), idx.end()));
    const std::vector<int> c = Copies(idx, w.size());
    for (size_t i = 0; i < w.size(); ++i) {
      EXPECT_GE(c[i], std::floor(7 * w[i]) - 1e-9) << seed << " " << i;
      EXPECT_LE(c[i], std::ceil(7 * w[i]) + 1e-9) << seed << " " << i;
    }
  }
}

TEST(LowVarianceResampleTest, ExpectedCopiesAreMTimesW) {
  // Unbiasedness: E[copies_i] = M w_i. Copies take the two values floor and
  // ceil of M w_i, so their variance is f (1 - f) <= 1/4 with f the fraction
  // of M w_i; over R = 4000 fixed-seed runs the mean has standard deviation
  // <= 0.5 / sqrt(4000) = 0.0079. Tolerance 0.045 = 5.7 sigma: false-alarm
  // probability < 1e-7 per particle, < 1e-6 for the test. Unnormalised
  // weights on purpose.
  const std::vector<double> w = {1.0, 6.0, 3.0, 2.0, 8.0};  // total 20
  const size_t m = 7;
  const int runs = 4000;
  std::vector<double> mean(w.size(), 0.0);
  Rng rng(2024);
  std::vector<uint32_t> idx;
  for (int r = 0; r < runs; ++r) {
    LowVarianceResample(w, m, rng, &idx);
    const std::vector<int> c = Copies(idx, w.size());
    for (size_t i = 0; i < w.size(); ++i) mean[i] += c[i] / static_cast<double>(runs);
  }
  for (size_t i = 0; i < w.size(); ++i) {
    EXPECT_NEAR(mean[i], m * w[i] / 20.0, 0.045) << i;
  }
}

TEST(LowVarianceResampleTest, ZeroWeightsAreNeverDrawnAndBadInputThrows) {
  Rng rng(3);
  std::vector<uint32_t> idx;
  LowVarianceResample({0.0, 1.0, 0.0, 1.0, 0.0}, 100, rng, &idx);
  const std::vector<int> c = Copies(idx, 5);
  EXPECT_EQ(c[0] + c[2] + c[4], 0);
  EXPECT_EQ(c[1], 50);
  EXPECT_EQ(c[3], 50);
  EXPECT_THROW(LowVarianceResample({0.0, 0.0}, 3, rng, &idx), InputError);
  EXPECT_THROW(LowVarianceResample({}, 3, rng, &idx), InputError);
}

TEST(KldBoundTest, MatchesTheFormulaOnHandComputedValues) {
  // n = (k-1)/(2 eps) * (1 - 2/(9(k-1)) + sqrt(2/(9(k-1))) z)^3.
  // k = 2, eps = 0.05, z = 2.326: b = 2/9 = 0.222222, sqrt(b) = 0.471405,
  // x = 1 - 0.222222 + 1.096487 = 1.874264, x^3 = 6.584045, n = 10 * x^3
  // = 65.84 -> 66.
  EXPECT_EQ(KldBound(2, 0.05, 2.326), 66u);
  // k = 10, eps = 0.01, z = 0.99 (AMCL's defaults): b = 0.024691, x = 1 -
  // 0.024691 + 0.157135 * 0.99 = 1.130872, x^3 = 1.446240, n = 450 * x^3 =
  // 650.81 -> 651.
  EXPECT_EQ(KldBound(10, 0.01, 0.99), 651u);
  // k = 50, eps = 0.01, z = 0.99: 2935.66 -> 2936.
  EXPECT_EQ(KldBound(50, 0.01, 0.99), 2936u);
  // One bin (or none) needs no samples by the bound.
  EXPECT_EQ(KldBound(1, 0.01, 0.99), 0u);
  EXPECT_EQ(KldBound(0, 0.01, 0.99), 0u);
}

TEST(KldBoundTest, IsTheWilsonHilfertyChiSquareQuantile) {
  // Fox 2003: n = chi2_{k-1, 1-delta} / (2 eps). chi2 with 99 degrees of
  // freedom at 0.99 is 134.642 (tables), z_{0.99} = 2.326: n ~ 1346.4.
  const double n = static_cast<double>(KldBound(100, 0.05, 2.326));
  EXPECT_NEAR(n, 134.642 / (2 * 0.05), 0.002 * n);
  // Monotone in k.
  size_t prev = 0;
  for (size_t k = 2; k < 500; ++k) {
    const size_t b = KldBound(k, 0.05, 0.99);
    EXPECT_GT(b, prev);
    prev = b;
  }
}

TEST(PoseBinSetTest, CountsDistinctBinsAndWrapsTheta) {
  PoseBinSet bins(0.5, DegToRad(10.0));
  EXPECT_EQ(bins.bins_theta(), 36);
  EXPECT_TRUE(bins.Insert(0.1, 0.1, 0.0));
  EXPECT_FALSE(bins.Insert(0.4, 0.2, DegToRad(5.0)));  // same bin
  EXPECT_TRUE(bins.Insert(0.6, 0.1, 0.0));             // next x bin
  EXPECT_TRUE(bins.Insert(-0.1, 0.1, 0.0));            // negative x
  EXPECT_TRUE(bins.Insert(0.1, 0.1, kPi - 0.01));
  EXPECT_FALSE(bins.Insert(0.1, 0.1, -kPi - 0.01));  // wraps to the same bin
  EXPECT_EQ(bins.size(), 4u);
  bins.Clear();
  EXPECT_EQ(bins.size(), 0u);
  EXPECT_TRUE(bins.Insert(0.1, 0.1, 0.0));
  // Growing past the reserved size keeps every bin.
  PoseBinSet many(0.5, DegToRad(10.0));
  for (int i = 0; i < 5000; ++i) EXPECT_TRUE(many.Insert(i * 0.5 + 0.1, 0.1, 0.0));
  EXPECT_EQ(many.size(), 5000u);
  for (int i = 0; i < 5000; ++i) EXPECT_FALSE(many.Insert(i * 0.5 + 0.2, 0.2, 0.01));
}

TEST(ClusterPosesTest, SeparatesGroupsAndJoinsAcrossPi) {
  PoseBinSet bins(0.5, DegToRad(10.0));
  std::vector<Pose2D> poses = {{0.1, 0.1, kPi - 0.02},
                               {0.2, 0.1, -kPi + 0.02},
                               {0.7, 0.2, kPi - 0.05},  // neighbour bin in x
                               {5.0, 5.0, 0.0},
                               {5.2, 5.1, 0.1}};
  int count = 0;
  const std::vector<int> label = ClusterPoses(poses, bins, &count);
  EXPECT_EQ(count, 2);
  EXPECT_EQ(label[0], label[1]);
  EXPECT_EQ(label[0], label[2]);
  EXPECT_EQ(label[3], label[4]);
  EXPECT_NE(label[0], label[3]);
}

TEST(WeightedPoseMomentsTest, CircularMeanAndWrappedVariance) {
  const PoseMoments m =
      WeightedPoseMoments({{1.0, 2.0, kPi - 0.1}, {3.0, 2.0, -kPi + 0.1}}, {1.0, 1.0});
  EXPECT_NEAR(m.mean.x, 2.0, 1e-12);
  EXPECT_NEAR(std::abs(m.mean.theta), kPi, 1e-9);
  EXPECT_NEAR(m.covariance(0, 0), 1.0, 1e-12);
  EXPECT_NEAR(m.covariance(1, 1), 0.0, 1e-12);
  EXPECT_NEAR(m.covariance(2, 2), 0.01, 1e-9);  // not (2 pi - 0.2)^2 / 4
  EXPECT_NEAR(m.covariance(0, 2), 0.1, 1e-9);   // x grows as theta wraps up
  // Weights 3:1.
  const PoseMoments w = WeightedPoseMoments({{0, 0, 0}, {4, 0, 0}}, {3.0, 1.0});
  EXPECT_NEAR(w.mean.x, 1.0, 1e-12);
  EXPECT_NEAR(w.covariance(0, 0), 3.0, 1e-12);  // (3*1 + 1*9) / 4
}

}  // namespace
}  // namespace annloc
