#include "annloc/sensor/laser.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/sensor/ray_caster.h"

namespace annloc {

double LaserOptions::angle_min() const { return -0.5 * fov; }

double LaserOptions::angle_increment() const {
  if (beams <= 1) return 0.0;
  // A full circle must not measure the same direction twice.
  const bool full_circle = fov >= 2 * kPi - 1e-9;
  return full_circle ? fov / beams : fov / (beams - 1);
}

void LaserOptions::Validate() const {
  Require(std::isfinite(fov) && fov > 0 && fov <= 2 * kPi + 1e-9,
          "laser: 'fov' must be in (0, 360] degrees");
  Require(beams >= 1 && beams <= 100000, "laser: 'beams' must be in [1, 100000]");
  Require(std::isfinite(min_range) && min_range >= 0, "laser: 'min_range' must be >= 0");
  Require(std::isfinite(max_range) && max_range > min_range,
          "laser: 'max_range' must be > min_range");
  Require(mount.IsFinite(), "laser: 'mount' must be finite");
  Require(std::isfinite(range_noise_stddev) && range_noise_stddev >= 0,
          "laser: 'noise' must be >= 0");
  Require(
      std::isfinite(dropout_probability) && dropout_probability >= 0 && dropout_probability <= 1,
      "laser: 'dropout' must be in [0, 1]");
}

LaserOptions LaserPreset(const std::string& name) {
  LaserOptions o;
  if (name == "360") {
    return o;
  }
  if (name == "sick") {
    o.fov = kPi;
    o.beams = 181;
    o.max_range = 8.0;
    return o;
  }
  if (name == "hokuyo") {
    o.fov = DegToRad(239.77);
    o.beams = 682;
    o.min_range = 0.02;
    o.max_range = 5.6;
    return o;
  }
  throw InputError("unknown laser preset '" + name + "' (valid: 360, sick, hokuyo)");
}

std::vector<std::string> LaserPresetNames() { return {"360", "sick", "hokuyo"}; }

Laser::Laser(LaserOptions options) : options_(std::move(options)) {
  options_.Validate();
  cos_.resize(options_.beams);
  sin_.resize(options_.beams);
  for (int i = 0; i < options_.beams; ++i) {
    cos_[i] = std::cos(options_.BeamAngle(i));
    sin_[i] = std::sin(options_.BeamAngle(i));
  }
}

LaserScan Laser::MakeScan() const {
  LaserScan scan;
  scan.angle_min = options_.angle_min();
  scan.angle_increment = options_.angle_increment();
  scan.max_range = options_.max_range;
  scan.min_range = options_.min_range;
  scan.ranges.assign(options_.beams, static_cast<float>(options_.max_range));
  return scan;
}

LaserScan Laser::Scan(const RayCaster& caster, const Pose2D& robot_pose, Rng* rng) const {
  LaserScan scan = MakeScan();
  ScanInto(caster, robot_pose, rng, scan.ranges.data());
  return scan;
}

void Laser::ScanInto(const RayCaster& caster, const Pose2D& robot_pose, Rng* rng,
                     float* ranges) const {
  ScanInto(caster, robot_pose, rng, ranges, {});
}

void Laser::ScanInto(const RayCaster& caster, const Pose2D& robot_pose, Rng* rng, float* ranges,
                     std::span<const Disc> discs) const {
  const Pose2D sensor = robot_pose * options_.mount;
  const Eigen::Vector2d origin = sensor.translation();
  const double max_range = options_.max_range;
  // Exact ranges for the whole fan (the caster shares the per-ray set-up),
  // shortened by the discs in one pass, then noise and dropouts drawn beam by
  // beam in order. The buffer is per thread, so concurrent scans never share it.
  thread_local std::vector<double> exact;
  exact.resize(static_cast<size_t>(options_.beams));
  caster.CastFan(origin, sensor.theta, cos_.data(), sin_.data(), options_.beams, max_range,
                 exact.data());
  if (!discs.empty()) {
    OccludeByDiscs(origin, sensor.theta, options_.BeamAngle(0), options_.angle_increment(),
                   options_.beams, discs, exact.data());
  }
  for (int k = 0; k < options_.beams; ++k) {
    double r = exact[k];
    if (rng != nullptr && r < max_range) {
      if (options_.dropout_probability > 0 && UniformUnit(*rng) < options_.dropout_probability) {
        r = max_range;
      } else if (options_.range_noise_stddev > 0) {
        r = std::clamp(r + Gaussian(*rng, 0.0, options_.range_noise_stddev), 0.0, max_range);
      }
    }
    if (r < options_.min_range) r = max_range;
    ranges[k] = static_cast<float>(r);
  }
}

LaserOptions LaserForScan(const LaserScan& scan, double noise_stddev, double dropout) {
  LaserOptions o;
  o.beams = static_cast<int>(scan.size());
  o.fov = scan.angle_increment * (o.beams - 1);
  o.mount = Pose2D{0.0, 0.0, scan.angle_min + 0.5 * o.fov};
  o.max_range = scan.max_range;
  o.min_range = std::min(scan.min_range, 0.5 * scan.max_range);
  o.range_noise_stddev = noise_stddev;
  o.dropout_probability = dropout;
  return o;
}

}  // namespace annloc
