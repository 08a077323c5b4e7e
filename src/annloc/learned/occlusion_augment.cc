#include "annloc/learned/occlusion_augment.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/sensor/discs.h"

namespace annloc {

void OcclusionAugmentOptions::Validate() const {
  Require(std::isfinite(probability) && probability >= 0 && probability <= 1,
          "train: occlusion: 'probability' must be in [0, 1]");
  try {
    discs.Validate();
  } catch (const InputError& e) {
    throw InputError(std::string("train: ") + e.what());
  }
  Require(probability == 0 || discs.max_discs >= 1,
          "train: occlusion: 'max_discs' must be >= 1 when 'probability' > 0");
}

bool AugmentOcclusion(std::span<float> ranges, const Pose2D& robot_pose, const LaserOptions& laser,
                      const OcclusionAugmentOptions& options, double noise_stddev_m, Rng& rng) {
  Require(static_cast<int>(ranges.size()) == laser.beams,
          "occlusion: the scan has " + std::to_string(ranges.size()) + " ranges, the laser " +
              std::to_string(laser.beams) + " beams");
  if (options.probability <= 0 || !(UniformUnit(rng) < options.probability)) return false;
  const Pose2D sensor = robot_pose * laser.mount;
  // 1 to max_discs discs: an occluded scan is never the map alone.
  const int n =
      1 + static_cast<int>(UniformIndex(rng, static_cast<uint64_t>(options.discs.max_discs)));
  std::vector<Disc> discs;
  for (int i = 0; i < n; ++i)
    discs.push_back(RandomOccluder(options.discs, sensor.translation(), rng));
  thread_local std::vector<double> exact;
  exact.assign(ranges.begin(), ranges.end());
  OccludeByDiscs(sensor.translation(), sensor.theta, laser.BeamAngle(0), laser.angle_increment(),
                 laser.beams, discs, exact.data());
  for (size_t k = 0; k < ranges.size(); ++k) {
    if (!(exact[k] < ranges[k])) continue;
    double r = exact[k];
    if (noise_stddev_m > 0) r = Gaussian(rng, r, noise_stddev_m);
    r = std::clamp(r, 0.0, laser.max_range);
    if (r < laser.min_range) r = laser.max_range;
    ranges[k] = static_cast<float>(r);
  }
  return true;
}

int AugmentOcclusions(Dataset& data, const OcclusionAugmentOptions& options, double noise_stddev_m,
                      uint64_t seed) {
  options.Validate();
  Require(std::isfinite(noise_stddev_m) && noise_stddev_m >= 0,
          "occlusion: the noise must be >= 0 m");
  int occluded = 0;
  for (size_t i = 0; i < data.samples.size(); ++i) {
    Sample& s = data.samples[i];
    Rng rng(DeriveSeed(seed, i));
    occluded += AugmentOcclusion(s.ranges, s.pose, data.meta.laser, options, noise_stddev_m, rng);
  }
  return occluded;
}

}  // namespace annloc
