#ifndef ANNLOC_LOCALIZATION_SCAN_MATCHER_H_
#define ANNLOC_LOCALIZATION_SCAN_MATCHER_H_

// Local scan matching of a pose against a map's distance field: moves a
// pose that is already near the truth to where the scan's endpoints lie on
// the map's walls. The cost is the sum over the scan's returns of the
// squared distance from the endpoint to the nearest occupied cell (the
// likelihood field of Thrun, Burgard & Fox, "Probabilistic Robotics", 2005,
// section 6.4, as a least-squares cost), bilinearly interpolated between
// cell centres so that it has a gradient, minimised by Gauss-Newton steps
// as in Hector SLAM's scan matcher (Kohlbrecher et al., "A flexible and
// scalable SLAM system with full 3D motion estimation", SSRR 2011); a
// local refinement, like the fine stage of Olson's correlative matcher
// (ICRA 2009). Endpoints farther from a wall than a gate are outliers (a
// person, a door, a region the map does not hold) and count as the gate;
// the gate shrinks over the iterations, so the first steps pull from afar
// and the last ones fit closely.

#include <span>
#include <vector>

#include "annloc/geometry/pose2d.h"
#include "annloc/sensor/laser.h"
#include "annloc/world/distance_map.h"
#include "annloc/world/occupancy_grid.h"

namespace annloc {

struct ScanMatcherOptions {
  // Gauss-Newton iterations per refinement (>= 0; 0: the pose is kept).
  int iterations = 12;
  // Outlier gate of the first and of the last iteration (m, 0 < last <=
  // first); in between it shrinks geometrically. An endpoint beyond the
  // gate from every wall adds gate^2 and no pull.
  double gate_first_m = 0.6;
  double gate_last_m = 0.15;
  // Beams used, an even subset of the scan (>= 1).
  int max_beams = 180;
  // Returns beyond this range are not matched (m, > 0): far endpoints
  // carry a heading error as a large shift.
  double max_range_m = 20.0;
  // Largest move from the starting pose (m and rad, > 0): a refinement
  // that goes farther keeps the start (it slid along a corridor or to
  // another wall).
  double max_shift_m = 1.0;
  double max_turn_rad = 0.35;
  // Least share of the used returns within gate_last_m of a wall at the
  // refined pose (in [0, 1]); below it the start is kept (the scan does
  // not fit the map there).
  double min_inliers = 0.3;

  void Validate() const;  // InputError naming the field ("scan_matcher.iterations", ...)
};

struct ScanMatch {
  Pose2D pose;  // refined pose (map frame), the start when not accepted
  bool accepted = false;
  double inliers = 0;  // share of used returns within gate_last_m, at 'pose'
};

class ScanMatcher {
 public:
  // 'laser' gives the beam geometry (angles, mount) of the scans to match.
  // Throws InputError for bad options or laser.
  ScanMatcher(const OccupancyGrid& grid, const LaserOptions& laser,
              ScanMatcherOptions options = {});

  // Refines 'start' (map frame) for the scan 'ranges' (laser.beams
  // readings; max-range readings and non-finite ones are no returns).
  // Deterministic; thread-safe for concurrent calls.
  ScanMatch Refine(const Pose2D& start, std::span<const float> ranges) const;

  // The interpolated distance (m) from map point (x, y) to the nearest
  // occupied cell centre, capped at the first gate, and its gradient.
  double WallDistance(double x, double y, double* dx = nullptr, double* dy = nullptr) const;

  const ScanMatcherOptions& options() const { return options_; }

 private:
  ScanMatcherOptions options_;
  LaserOptions laser_;
  DistanceMap distance_;
  Pose2D origin_;
  double resolution_;
  std::vector<int> beams_;
  std::vector<float> cos_, sin_;  // beam directions in the robot frame
};

}  // namespace annloc

#endif  // ANNLOC_LOCALIZATION_SCAN_MATCHER_H_
