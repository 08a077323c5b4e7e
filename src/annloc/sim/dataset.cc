#include "annloc/sim/dataset.h"

#include <algorithm>
#include <cmath>

#include "annloc/common/error.h"

namespace annloc {

void NormalizeScan(std::span<const float> ranges, double max_range, std::span<float> out,
                   ScanScale scale) {
  Require(max_range > 0 && std::isfinite(max_range), "NormalizeScan: max_range must be > 0");
  Require(out.size() == ranges.size(), "NormalizeScan: output size " + std::to_string(out.size()) +
                                           " != number of ranges " + std::to_string(ranges.size()));
  const double inv = 1.0 / max_range;
  for (size_t i = 0; i < ranges.size(); ++i) {
    const double r =
        std::isnan(ranges[i]) ? max_range : std::clamp<double>(ranges[i], 0.0, max_range);
    const double u = r * inv;
    out[i] = static_cast<float>(scale == ScanScale::kSymmetric ? 2.0 * u - 1.0 : u);
  }
}

}  // namespace annloc
