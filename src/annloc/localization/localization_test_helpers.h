#ifndef ANNLOC_LOCALIZATION_LOCALIZATION_TEST_HELPERS_H_
#define ANNLOC_LOCALIZATION_LOCALIZATION_TEST_HELPERS_H_

// Test-only: a small asymmetric world, a simulated run through it (truth,
// odometry, scans) and a noisy pose oracle standing in for the network.

#include <cmath>
#include <optional>
#include <vector>

#include "annloc/common/random.h"
#include "annloc/localization/localizer.h"
#include "annloc/sensor/laser.h"
#include "annloc/sensor/ray_caster.h"
#include "annloc/sim/motion_model.h"
#include "annloc/world/occupancy_grid.h"
#include "annloc/world/world.h"

namespace annloc {
namespace testing_util {

// 8 m x 6 m at 0.1 m, walled, with four obstacles placed without symmetry.
inline OccupancyGrid AsymmetricWorld(double resolution = 0.1) {
  const int w = static_cast<int>(std::lround(8.0 / resolution));
  const int h = static_cast<int>(std::lround(6.0 / resolution));
  OccupancyGrid g(w, h, resolution);
  for (int x = 0; x < w; ++x) {
    g.Set({x, 0}, CellState::kOccupied);
    g.Set({x, h - 1}, CellState::kOccupied);
  }
  for (int y = 0; y < h; ++y) {
    g.Set({0, y}, CellState::kOccupied);
    g.Set({w - 1, y}, CellState::kOccupied);
  }
  auto box = [](double x, double y, double sx, double sy, double th) {
    Item it;
    it.shape = Item::Shape::kRectangle;
    it.pose = {x, y, th};
    it.size = {sx, sy};
    return it;
  };
  Item circle;
  circle.shape = Item::Shape::kCircle;
  circle.pose = {6.5, 4.6, 0};
  circle.radius = 0.35;
  return DrawItems(g, {box(2.0, 4.5, 1.6, 0.4, 0.0), box(5.5, 1.5, 0.6, 1.2, 0.3),
                       box(3.5, 1.0, 0.2, 2.0, 0.0), circle});
}

// 360 degrees, 180 beams, 8 m, 1 cm noise.
inline LaserOptions TestLaser() {
  LaserOptions o;
  o.beams = 180;
  o.max_range = 8.0;
  o.range_noise_stddev = 0.01;
  return o;
}

struct Step {
  Pose2D truth;
  OdometryPair odom;
  LaserScan scan;
};

// A loop through AsymmetricWorld's free space (robot radius 0.2 m).
inline std::vector<Eigen::Vector2d> LoopWaypoints() {
  return {{1.0, 1.0}, {1.0, 3.4}, {6.5, 3.4}, {6.8, 0.8}, {4.5, 0.8}, {4.5, 2.8}, {1.0, 2.8}};
}

// Drives a unicycle from 'start' through the waypoints (cyclically) for
// 'steps' steps of at most 0.1 m / 0.35 rad. The odometry integrates the
// commanded motion; the truth executes it with 'true_noise'
// (SampleOdometryDelta). At step 'kidnap_at' (if >= 0) the truth jumps to
// 'kidnap_to' without any odometry.
inline std::vector<Step> SimulateRun(const OccupancyGrid& grid, const LaserOptions& lo,
                                     const Pose2D& start, int steps, uint64_t seed,
                                     const OdometryNoise& true_noise = {}, int kidnap_at = -1,
                                     Pose2D kidnap_to = {}) {
  Rng rng(seed);
  const RayCaster caster(grid);
  const Laser laser(lo);
  const std::vector<Eigen::Vector2d> wp = LoopWaypoints();
  std::vector<Step> run;
  Pose2D truth = start, odom{10.0, -3.0, 1.0};  // arbitrary odometry frame
  size_t target = 0;
  for (int s = 0; s < steps; ++s) {
    if (s == kidnap_at) truth = kidnap_to;
    Eigen::Vector2d d = wp[target] - truth.translation();
    if (d.norm() < 0.15) {
      target = (target + 1) % wp.size();
      d = wp[target] - truth.translation();
    }
    const double err = AngleDiff(std::atan2(d.y(), d.x()), truth.theta);
    const double turn = std::clamp(err, -0.35, 0.35);
    const double move = std::abs(err) < 0.2 ? std::min(0.1, d.norm()) : 0.0;
    const OdometryDelta cmd{turn, move, 0.0};
    const Pose2D odom_next = cmd.ApplyTo(odom);
    truth = SampleOdometryDelta(cmd, true_noise, rng).ApplyTo(truth);
    run.push_back({truth, {odom, odom_next}, laser.Scan(caster, truth, &rng)});
    odom = odom_next;
  }
  return run;
}

// Stands in for the network: the true pose plus Gaussian noise, and with
// probability 'garbage' a uniform pose in the grid's bounding box reported
// with the same confidence.
class NoisyOracle : public PoseMeasurementSource {
 public:
  NoisyOracle(const OccupancyGrid& grid, double sigma_xy, double sigma_theta, double garbage,
              uint64_t seed)
      : grid_(grid), sxy_(sigma_xy), sth_(sigma_theta), garbage_(garbage), rng_(seed) {}
  void set_truth(const Pose2D& p) { truth_ = p; }

  std::optional<PoseEstimate> Measure(const LaserScan&) override {
    PoseEstimate e;
    e.valid = true;
    e.confidence = 0.9;
    e.covariance = Eigen::Vector3d(sxy_ * sxy_, sxy_ * sxy_, sth_ * sth_).asDiagonal();
    if (UniformUnit(rng_) < garbage_) {
      const Eigen::Vector2d lo = grid_.MinCorner(), hi = grid_.MaxCorner();
      e.pose = {Uniform(rng_, lo.x(), hi.x()), Uniform(rng_, lo.y(), hi.y()),
                Uniform(rng_, -kPi, kPi)};
      ++garbage_count_;
    } else {
      e.pose = {truth_.x + Gaussian(rng_, 0, sxy_), truth_.y + Gaussian(rng_, 0, sxy_),
                NormalizeAngle(truth_.theta + Gaussian(rng_, 0, sth_))};
    }
    return e;
  }
  int garbage_count() const { return garbage_count_; }

 private:
  const OccupancyGrid& grid_;
  double sxy_, sth_, garbage_;
  Rng rng_;
  Pose2D truth_;
  int garbage_count_ = 0;
};

inline double PositionError(const PoseEstimate& e, const Pose2D& truth) {
  return Distance(e.pose, truth);
}
inline double HeadingError(const PoseEstimate& e, const Pose2D& truth) {
  return std::abs(AngleDiff(e.pose.theta, truth.theta));
}

}  // namespace testing_util
}  // namespace annloc

#endif  // ANNLOC_LOCALIZATION_LOCALIZATION_TEST_HELPERS_H_
