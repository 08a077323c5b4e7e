#include "annloc/learned/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace annloc {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double SortedPercentile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return kNaN;
  const double rank = p / 100.0 * static_cast<double>(sorted.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(rank));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  const double frac = rank - static_cast<double>(lo);
  return sorted[lo] + frac * (sorted[hi] - sorted[lo]);
}

void CheckSizes(std::size_t a, std::size_t b, const char* what) {
  if (a != b) throw std::invalid_argument(std::string(what) + ": size mismatch");
}
}  // namespace

double Percentile(std::vector<double> values, double p) {
  if (!(p >= 0.0 && p <= 100.0)) throw std::invalid_argument("Percentile: p not in [0, 100]");
  std::sort(values.begin(), values.end());
  return SortedPercentile(values, p);
}

ErrorStats Summarize(std::vector<double> values) {
  ErrorStats s;
  const auto end =
      std::remove_if(values.begin(), values.end(), [](double v) { return !std::isfinite(v); });
  s.non_finite = static_cast<std::size_t>(values.end() - end);
  values.erase(end, values.end());
  s.count = values.size();
  if (values.empty()) {
    s.median = s.p95 = s.max = s.mean = s.rmse = kNaN;
    return s;
  }
  std::sort(values.begin(), values.end());
  double sum = 0.0, sum_sq = 0.0;
  for (double v : values) {
    sum += v;
    sum_sq += v * v;
  }
  const double n = static_cast<double>(values.size());
  s.median = SortedPercentile(values, 50.0);
  s.p95 = SortedPercentile(values, 95.0);
  s.max = values.back();
  s.mean = sum / n;
  s.rmse = std::sqrt(sum_sq / n);
  return s;
}

nlohmann::json ToJson(const ErrorStats& s) {
  nlohmann::json j = {{"median", s.median}, {"p95", s.p95},   {"max", s.max},
                      {"mean", s.mean},     {"rmse", s.rmse}, {"count", s.count}};
  if (s.non_finite) j["non_finite"] = s.non_finite;
  return j;
}

std::vector<double> HeadingErrorsDeg(const std::vector<double>& estimate_rad,
                                     const std::vector<double>& truth_rad) {
  CheckSizes(estimate_rad.size(), truth_rad.size(), "HeadingErrorsDeg");
  std::vector<double> out(estimate_rad.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i] = HeadingErrorDeg(estimate_rad[i], truth_rad[i]);
  }
  return out;
}

std::vector<double> PositionErrors(const std::vector<Pose2D>& estimate,
                                   const std::vector<Pose2D>& truth) {
  CheckSizes(estimate.size(), truth.size(), "PositionErrors");
  std::vector<double> out(estimate.size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = Distance(estimate[i], truth[i]);
  return out;
}

std::vector<double> HeadingErrorsDeg(const std::vector<Pose2D>& estimate,
                                     const std::vector<Pose2D>& truth) {
  CheckSizes(estimate.size(), truth.size(), "HeadingErrorsDeg");
  std::vector<double> out(estimate.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i] = HeadingErrorDeg(estimate[i].theta, truth[i].theta);
  }
  return out;
}

}  // namespace annloc
