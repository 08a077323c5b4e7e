#ifndef ANNLOC_ROS_NODE_CORE_H_
#define ANNLOC_ROS_NODE_CORE_H_

// The localizer behind annloc_node: annloc's MCL or hybrid (MCL whose
// proposals come from scan -> pose networks), fed with ROS-style inputs.
//
// This header is the boundary between the node (C++17, because ROS 1's
// message headers do not compile as C++20) and annloc (C++20): it uses only
// the standard library. Poses follow REP 103 (metres, radians); the grid is
// a nav_msgs/OccupancyGrid's content; a scan is a sensor_msgs/LaserScan's.
//
// Parameters carry ROS amcl's names and meanings (docs/ros.md maps each to
// annloc's option). The laser is taken from the first scan (beam count,
// angles, range limits) and its mounting (from tf); a later scan of another
// geometry is an error the node reports once and survives: the core falls
// back to MCL on the new geometry (Status::fallback says why).

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace annloc::node {

struct Pose {
  double x = 0.0, y = 0.0, theta = 0.0;  // m, m, rad
};

// Row-major 3x3 covariance of (x, y, theta) (m^2, m*rad, rad^2).
using Covariance = std::array<double, 9>;

// A nav_msgs/OccupancyGrid: row-major from the origin cell, values -1
// (unknown) or 0..100 (occupancy probability in percent).
struct Grid {
  int width = 0, height = 0;
  double resolution = 0.05;  // m per cell
  Pose origin;               // pose of cell (0, 0)'s corner in the map frame
  std::vector<int8_t> data;
};

// A sensor_msgs/LaserScan's geometry and ranges.
struct Scan {
  double angle_min = 0.0, angle_increment = 0.0;  // rad, laser frame
  double range_min = 0.0, range_max = 0.0;        // m
  std::vector<float> ranges;  // m; NaN, +-Inf or outside [range_min, range_max]: no return
  double stamp = 0.0;         // s (the time between scans paces the sequence vote)
};

struct Params {
  // "hybrid" (MCL with the networks' proposals), "mcl", "ann" (the
  // per-scan ensemble alone) or "sequence" (the model's sequence vote); the
  // last two need no map for their answers, "sequence" needs a ~model.
  std::string method = "hybrid";
  // A model directory written by `annloc train` ("" : none; hybrid and ann
  // then train networks at the first scan). Its networks replace those.
  std::string model;
  // Run a model trained on another map than the one given (else an error
  // naming both map hashes).
  bool allow_other_map = false;
  // amcl: min_particles, max_particles, kld_err, kld_z.
  int min_particles = 100;
  int max_particles = 5000;
  double kld_err = 0.01;
  double kld_z = 0.99;
  // Particles spread by global_localization (0: max_particles, amcl's).
  int global_particles = 0;
  // amcl: update_min_d (m), update_min_a (rad), resample_interval.
  double update_min_d = 0.2;
  double update_min_a = 3.14159265358979323846 / 6.0;
  int resample_interval = 2;
  // amcl: recovery_alpha_slow, recovery_alpha_fast (0, 0: off).
  double recovery_alpha_slow = 0.0;
  double recovery_alpha_fast = 0.0;
  // Not amcl's: a filter (hybrid, mcl) whose scans fit the map worse than
  // relocalize_fit ([0, 1); 0: off) of a perfect fit, per beam, at
  // relocalize_updates filter updates in a row ([1, 1000]) is relocalized
  // globally, as by global_localization: the start from a wrong initialpose,
  // a kidnapping. A perfect fit is the likelihood field's value at an
  // obstacle (z_hit / (sqrt(2 pi) sigma_hit) + z_rand / max range); on the
  // MIT CSAIL log a correct track scores 0.46 or more, a start 10 m off
  // 0.12-0.26.
  double relocalize_fit = 0.3;
  int relocalize_updates = 3;
  // amcl: laser_max_beams, laser_z_hit, laser_z_rand, laser_sigma_hit (m),
  // laser_likelihood_max_dist (m), laser_max_range / laser_min_range (m;
  // -1: the scan's range_max / range_min).
  int laser_max_beams = 30;
  double laser_z_hit = 0.95;
  double laser_z_rand = 0.05;
  double laser_sigma_hit = 0.2;
  double laser_likelihood_max_dist = 2.0;
  double laser_max_range = -1.0;
  double laser_min_range = -1.0;
  // amcl: odom_alpha1..4 (the "diff-corrected" odometry model: rotation
  // noise from rotation and translation, translation noise from
  // translation and rotation), all >= 0.
  double odom_alpha1 = 0.2, odom_alpha2 = 0.2, odom_alpha3 = 0.2, odom_alpha4 = 0.2;
  // Seed of the filter (and the networks trained at start-up).
  uint64_t seed = 1;
  // Without a model: the networks of the hybrid / ann methods, trained at
  // the first scan on scans simulated in the map with that scan's laser:
  // regions (>= 1), lattice spacing (m, > 0) and at most this many lattice
  // poses (>= 10).
  int net_regions = 4;
  double net_spacing = 0.5;
  int net_max_poses = 400;
};

struct Estimate {
  bool valid = false;
  Pose pose;  // map frame
  Covariance covariance{};
  double confidence = 0.0;  // [0, 1]
};

struct Status {
  std::string method;           // the method running now ("mcl" after a fallback)
  std::string fallback;         // why the method fell back to MCL ("" when it did not)
  std::string model;            // the model directory in use ("" : none)
  size_t particles = 0;         // current particle count
  double update_ms = 0.0;       // CPU time of the last Update (ms)
  bool filter_updated = false;  // whether the last Update ran the filter
  bool network_asked = false;   // whether the networks were asked at the last update
  long network_measurements = 0;
  long network_injections = 0;
  double network_train_s = 0.0;  // wall time spent training the networks
  long updates = 0;              // Update calls
  // The last filter update's per-beam scan likelihood as a share of a
  // perfect fit's ([0, 1]; Params::relocalize_fit), and the global
  // relocalizations it started.
  double scan_fit = 0.0;
  long relocalizations = 0;
};

class Core {
 public:
  // Validates 'params' (InputError naming the amcl parameter) and the grid
  // (InputError when inconsistent, or empty unless a map-free method runs
  // on a model: then the model's own map, if it holds one, is the map),
  // and loads params.model (InputError naming the file; a model trained on
  // another map: InputError naming both hashes, unless allow_other_map).
  // The localizer itself is built at the first scan; a model whose laser
  // differs from that scan's makes it fall back to MCL (Update's 'error').
  static std::unique_ptr<Core> Create(const Params& params, const Grid& grid);
  virtual ~Core() = default;

  // Tracking start at 'pose' with 'cov' (applied now if the laser is known,
  // else at the first scan). Throws InputError for a bad covariance.
  virtual void SetPose(const Pose& pose, const Covariance& cov) = 0;
  // Spreads the particles over the free space (amcl's global_localization).
  virtual void GlobalLocalization() = 0;
  // Runs the filter on the next scan even without motion.
  virtual void RequestNoMotionUpdate() = 0;

  // One scan taken at odometry pose 'odom' (odom frame) by a laser mounted
  // at 'mount' (base frame). Returns the estimate after it. A scan stamped
  // before the previous one (the clock jumped back) carries no motion. A scan of
  // another geometry than the first one's makes the core fall back to MCL
  // (once; 'error' receives a message naming both geometries, else stays
  // empty).
  virtual Estimate Update(const Pose& odom, const Scan& scan, const Pose& mount,
                          std::string* error) = 0;

  virtual Estimate estimate() const = 0;
  // The particles (map frame); empty for "ann".
  virtual std::vector<Pose> Particles() const = 0;
  // The networks' candidate poses of the last update (empty for "mcl").
  virtual std::vector<Pose> Candidates() const = 0;
  virtual Status status() const = 0;
};

// A map_server map (YAML + PGM/PNG) as a grid of trinary values (0 free,
// 100 occupied, -1 unknown, as map_server publishes it in trinary mode).
// Throws InputError naming the file.
Grid LoadMapFile(const std::string& yaml_path);

// The methods Params::method accepts.
std::vector<std::string> NodeMethods();
// Whether 'method' answers without a map (ann, sequence).
bool MapFreeMethod(const std::string& method);

}  // namespace annloc::node

#endif  // ANNLOC_ROS_NODE_CORE_H_
