#include "annloc/learned/metrics.h"

#include <cmath>
#include <limits>

#include "gtest/gtest.h"

namespace annloc {
namespace {

TEST(PercentileTest, MatchesNumpyLinear) {
  // numpy.percentile([1, 2, 3, 4], q) = 1 + q/100 * 3 on the sorted ranks.
  const std::vector<double> v = {4, 1, 3, 2};
  EXPECT_DOUBLE_EQ(Percentile(v, 0), 1.0);
  EXPECT_DOUBLE_EQ(Percentile(v, 50), 2.5);
  EXPECT_DOUBLE_EQ(Percentile(v, 95), 3.85);  // rank 2.85: 3 + 0.85 * (4 - 3)
  EXPECT_DOUBLE_EQ(Percentile(v, 100), 4.0);
  EXPECT_DOUBLE_EQ(Percentile({7}, 95), 7.0);
  EXPECT_TRUE(std::isnan(Percentile({}, 50)));
  EXPECT_THROW(Percentile(v, 101), std::invalid_argument);
}

TEST(SummarizeTest, HandComputedValues) {
  // 1..10: median 5.5, p95 at rank 8.55 -> 9.55, mean 5.5,
  // rmse sqrt(385 / 10).
  std::vector<double> v;
  for (int i = 10; i >= 1; --i) v.push_back(i);
  const ErrorStats s = Summarize(v);
  EXPECT_DOUBLE_EQ(s.median, 5.5);
  EXPECT_DOUBLE_EQ(s.p95, 9.55);
  EXPECT_DOUBLE_EQ(s.max, 10.0);
  EXPECT_DOUBLE_EQ(s.mean, 5.5);
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(38.5));
  EXPECT_EQ(s.count, 10u);
  EXPECT_EQ(s.non_finite, 0u);
}

TEST(SummarizeTest, NonFiniteValuesAreCountedNotSummarised) {
  const ErrorStats s = Summarize({1.0, std::nan(""), 3.0, std::numeric_limits<double>::infinity()});
  EXPECT_EQ(s.count, 2u);
  EXPECT_EQ(s.non_finite, 2u);
  EXPECT_DOUBLE_EQ(s.median, 2.0);
  EXPECT_DOUBLE_EQ(s.max, 3.0);
  const nlohmann::json j = ToJson(s);
  EXPECT_EQ(j["non_finite"], 2);
  EXPECT_DOUBLE_EQ(j["median"].get<double>(), 2.0);
}

TEST(SummarizeTest, EmptySampleIsNaN) {
  const ErrorStats s = Summarize({});
  EXPECT_EQ(s.count, 0u);
  EXPECT_TRUE(std::isnan(s.median));
  EXPECT_TRUE(std::isnan(s.p95));
  const nlohmann::json j = ToJson(s);
  EXPECT_EQ(j.size(), 6u);  // median p95 max mean rmse count
  EXPECT_FALSE(j.contains("non_finite"));
}

TEST(HeadingErrorTest, WrapsAround) {
  EXPECT_NEAR(HeadingErrorDeg(DegToRad(359), DegToRad(1)), 2.0, 1e-9);
  EXPECT_NEAR(HeadingErrorDeg(DegToRad(1), DegToRad(359)), 2.0, 1e-9);
  EXPECT_NEAR(HeadingErrorDeg(DegToRad(-170), DegToRad(170)), 20.0, 1e-9);
  EXPECT_NEAR(HeadingErrorDeg(DegToRad(90), DegToRad(-90)), 180.0, 1e-9);
  EXPECT_NEAR(HeadingErrorDeg(0.3, 0.3), 0.0, 1e-12);
  const auto e = HeadingErrorsDeg(std::vector<double>{0, DegToRad(350)},
                                  std::vector<double>{DegToRad(10), DegToRad(20)});
  ASSERT_EQ(e.size(), 2u);
  EXPECT_NEAR(e[0], 10.0, 1e-9);
  EXPECT_NEAR(e[1], 30.0, 1e-9);
  EXPECT_THROW(HeadingErrorsDeg(std::vector<double>{0}, std::vector<double>{}),
               std::invalid_argument);
}

TEST(PoseErrorsTest, PositionAndHeading) {
  const std::vector<Pose2D> est = {{3, 4, DegToRad(179)}, {0, 0, 0}};
  const std::vector<Pose2D> truth = {{0, 0, DegToRad(-179)}, {0, 0, 0}};
  const auto d = PositionErrors(est, truth);
  EXPECT_DOUBLE_EQ(d[0], 5.0);
  EXPECT_DOUBLE_EQ(d[1], 0.0);
  const auto h = HeadingErrorsDeg(est, truth);
  EXPECT_NEAR(h[0], 2.0, 1e-9);
  EXPECT_NEAR(h[1], 0.0, 1e-12);
}

}  // namespace
}  // namespace annloc
