#ifndef ANNLOC_LEARNED_METRICS_H_
#define ANNLOC_LEARNED_METRICS_H_

// Error statistics shared by the experiments: the same percentile definition
// and the same JSON shape everywhere, so reports compare like with like.

#include <cstddef>
#include <vector>

#include "annloc/geometry/pose2d.h"
#include "nlohmann/json.hpp"

namespace annloc {

// Summary of a sample of errors (any unit; the caller names it in the JSON
// key, e.g. "position_error_m"). Non-finite values are not summarised but
// counted in 'non_finite', so a diverged estimate is visible. With no finite
// value every statistic is NaN (written as null in metrics.json).
struct ErrorStats {
  double median = 0.0;
  double p95 = 0.0;  // 95th percentile
  double max = 0.0;
  double mean = 0.0;
  double rmse = 0.0;           // sqrt(mean(x^2))
  std::size_t count = 0;       // finite values summarised
  std::size_t non_finite = 0;  // NaN/inf values left out
};

// Percentile 'p' in [0, 100] of 'values' (need not be sorted; non-finite
// values must have been removed), by linear interpolation between closest
// ranks: rank = p/100 * (n - 1) (numpy.percentile's default "linear"
// method, Hyndman & Fan type 7). NaN for an empty sample.
double Percentile(std::vector<double> values, double p);

ErrorStats Summarize(std::vector<double> values);

// {"median":..,"p95":..,"max":..,"mean":..,"rmse":..,"count":..} plus
// "non_finite" when it is not zero.
nlohmann::json ToJson(const ErrorStats& stats);

// Absolute heading error in degrees, [0, 180], with wrap-around
// (359 deg vs 1 deg is 2 deg). Angles in radians.
inline double HeadingErrorDeg(double estimate_rad, double truth_rad) {
  return std::abs(RadToDeg(AngleDiff(estimate_rad, truth_rad)));
}
// Element-wise HeadingErrorDeg. Contract: equal sizes.
std::vector<double> HeadingErrorsDeg(const std::vector<double>& estimate_rad,
                                     const std::vector<double>& truth_rad);
// Element-wise position error (m) between poses. Contract: equal sizes.
std::vector<double> PositionErrors(const std::vector<Pose2D>& estimate,
                                   const std::vector<Pose2D>& truth);
// Element-wise heading error (deg) between poses. Contract: equal sizes.
std::vector<double> HeadingErrorsDeg(const std::vector<Pose2D>& estimate,
                                     const std::vector<Pose2D>& truth);

}  // namespace annloc

#endif  // ANNLOC_LEARNED_METRICS_H_
