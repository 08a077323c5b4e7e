#ifndef ANNLOC_SENSOR_LASER_H_
#define ANNLOC_SENSOR_LASER_H_

#include <span>
#include <string>
#include <vector>

#include "annloc/common/random.h"
#include "annloc/geometry/pose2d.h"
#include "annloc/sensor/discs.h"

namespace annloc {

class RayCaster;

// A 2-D laser range finder. Beams are evenly spaced over the field of view,
// counter-clockwise from angle_min = -fov/2 (relative to the sensor's x axis);
// for a 360-degree scanner the last beam stops one step short of +pi.
struct LaserOptions {
  // Field of view (rad), (0, 2*pi]. Default: 360 degrees.
  double fov = 2 * kPi;
  // Number of beams, >= 1.
  int beams = 360;
  // Readings below min_range are reported as max_range (no return) (m, >= 0).
  double min_range = 0.05;
  // Maximum range (m, > min_range). Rays that reach it report max_range.
  double max_range = 8.0;
  // Pose of the sensor in the robot frame (m, rad).
  Pose2D mount;
  // Standard deviation of additive Gaussian range noise (m, >= 0).
  double range_noise_stddev = 0.01;
  // Probability that a beam drops out and reports max_range, [0, 1].
  double dropout_probability = 0.0;

  double angle_min() const;
  double angle_increment() const;
  // Angle of beam 'i' in the sensor frame (rad).
  double BeamAngle(int i) const { return angle_min() + i * angle_increment(); }
  // Throws InputError naming the bad field.
  void Validate() const;
};

// Named presets: "360" (360 deg, 360 beams, 8 m), "sick" (180 deg, 181 beams,
// 1 deg apart, 8 m, like a SICK LMS200 at 1 deg), "hokuyo" (240 deg, 682
// beams, 5.6 m, URG-04LX). Throws InputError listing the names if unknown.
LaserOptions LaserPreset(const std::string& name);
std::vector<std::string> LaserPresetNames();

// One scan: ranges in metres, beam i at angle_min + i * angle_increment in the
// sensor frame. A reading equal to max_range means "no return".
struct LaserScan {
  double angle_min = 0.0;
  double angle_increment = 0.0;
  double max_range = 0.0;
  double min_range = 0.0;
  std::vector<float> ranges;

  double BeamAngle(size_t i) const { return angle_min + i * angle_increment; }
  size_t size() const { return ranges.size(); }
};

// Simulates a laser on a ray caster: exact ranges from the sensor pose, then
// noise and dropouts drawn from 'rng' (when not null). Values are clamped to
// [0, max_range]; returns below min_range read as max_range.
class Laser {
 public:
  explicit Laser(LaserOptions options);
  const LaserOptions& options() const { return options_; }

  // Scan from the robot at 'robot_pose' (map frame). With rng == nullptr the
  // scan is noise-free.
  LaserScan Scan(const RayCaster& caster, const Pose2D& robot_pose, Rng* rng) const;
  // Same, into a preallocated buffer of options().beams floats.
  void ScanInto(const RayCaster& caster, const Pose2D& robot_pose, Rng* rng, float* ranges) const;
  // Same, with moving obstacles the map does not hold (people, other robots):
  // each beam reads the nearer of the map and the discs (OccludeByDiscs)
  // before noise and dropouts. With no discs it equals the overload above,
  // draw for draw.
  void ScanInto(const RayCaster& caster, const Pose2D& robot_pose, Rng* rng, float* ranges,
                std::span<const Disc> discs) const;
  // An empty scan with this laser's geometry.
  LaserScan MakeScan() const;

 private:
  LaserOptions options_;
  std::vector<double> cos_;
  std::vector<double> sin_;
};

// A LaserOptions with the beam geometry of 'scan' (fov, beams, mount
// rotation so that BeamAngle(i) == scan.BeamAngle(i); max_range the scan's)
// and the given range noise (m, >= 0) and dropout probability ([0, 1]): the
// laser a recorded scan implies.
LaserOptions LaserForScan(const LaserScan& scan, double noise_stddev, double dropout);

}  // namespace annloc

#endif  // ANNLOC_SENSOR_LASER_H_
