#ifndef ANNLOC_EXPERIMENTS_LIVE_RUN_H_
#define ANNLOC_EXPERIMENTS_LIVE_RUN_H_

// Live runs (thesis Figs 4.7, 4.9-4.12, 4.15-4.16): the robot drives a named
// path in the simulator with laser and odometry noise; at every scan a set of
// named estimators (e.g. a trained network, an EKF on it) is asked for the
// pose, beside the truth and the odometry (dead reckoning from the known
// start: the simulator's odometry frame starts at the true start pose).
//
//   LiveRunOptions o;  o.path = "rotate";  o.duration_s = 30;
//   std::vector<NamedEstimator> est = {{"network", [&](const LiveInput& in) {
//       LiveEstimate e;  e.theta = codec.Predict(net, in.scan.ranges).theta;
//       return e; }}};
//   LiveTrace trace = RunLive(spec, o, est);
//   nlohmann::json m = LiveErrorsJson(trace);  // {"odometry": {...}, "network": {...}}
//   auto figs = WriteLiveFigures(trace, spec.world, out_dir, "live", {...});

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "Eigen/Core"
#include "annloc/experiments/experiment.h"
#include "annloc/geometry/pose2d.h"
#include "annloc/learned/metrics.h"
#include "annloc/localization/localizer.h"
#include "annloc/sensor/laser.h"
#include "annloc/sim/paths.h"
#include "annloc/sim/world_spec.h"
#include "nlohmann/json.hpp"

namespace annloc {

// What an estimator sees at one scan.
struct LiveInput {
  double time = 0.0;      // s since the start
  const LaserScan& scan;  // noisy scan from the true pose
  OdometryPair odometry;  // odometry at the previous scan -> now
  Pose2D dead_reckoning;  // odometry pose (map frame; starts at the truth)
  bool first = false;     // the first scan of the run (odometry.previous == current)
};

// An estimate; components an estimator does not produce stay nullopt (e.g.
// a heading-only network), and are not scored.
struct LiveEstimate {
  LiveEstimate() = default;
  LiveEstimate(std::optional<double> x_m, std::optional<double> y_m,
               std::optional<double> theta_rad, double confidence_01 = 1.0)
      : x(x_m), y(y_m), theta(theta_rad), confidence(confidence_01) {}

  std::optional<double> x, y;   // map frame (m)
  std::optional<double> theta;  // rad
  double confidence = 1.0;      // [0, 1], recorded as is
  // For the replay page only: the estimator's candidate poses (map frame)
  // with their scores in [0, 1], best first, and its particles; empty for
  // estimators that have none.
  std::vector<std::pair<Pose2D, double>> candidates;
  std::vector<Pose2D> particles;
};

using LiveEstimator = std::function<std::optional<LiveEstimate>(const LiveInput&)>;
struct NamedEstimator {
  std::string name;  // [A-Za-z0-9_-]+, not "truth"/"odometry"; a CSV/JSON key
  LiveEstimator fn;
};

struct LiveRunOptions {
  std::string path = "rotate";  // PathNames(): rotate, line, loop, lawnmower, spiral
  PathOptions path_options;
  // Run length (s, > 0); the run ends earlier when the path is done.
  double duration_s = 60.0;
  uint64_t seed = 1;
  bool laser_noise = true;     // the world's laser noise and dropouts
  bool odometry_noise = true;  // the world's robot odometry noise (else exact)
  // Multiplies the odometry noise alphas (>= 0), e.g. 4 for a worse robot.
  double odometry_noise_scale = 1.0;
  // Run the estimators every this many simulation steps (>= 1).
  int scan_every = 1;
  // Keep each scan's ranges in the trace (4 bytes per beam and scan), so
  // the replay page draws the beams from each estimate.
  bool keep_scans = true;

  // Throws InputError naming the bad field ("live: ...").
  void Validate() const;
};

struct LiveRecord {
  double time = 0.0;
  Pose2D truth;
  Pose2D odometry;
  std::vector<std::optional<LiveEstimate>> estimates;  // per estimator
  std::vector<float> ranges;  // the noisy scan (m); empty unless keep_scans
};

struct LiveTrace {
  std::string world;
  std::string path;
  uint64_t seed = 0;
  LaserOptions laser;                // the robot's laser
  std::vector<std::string> names;    // estimator names
  std::vector<LiveRecord> records;   // one per scan
  std::vector<double> estimator_us;  // median wall time per call, per estimator
  bool completed = false;            // the path finished within the duration
  int collisions = 0;
};

// Drives the path and runs the estimators at every scan. Throws InputError
// for bad options or names, and what the estimators throw.
LiveTrace RunLive(const WorldSpec& spec, const LiveRunOptions& options,
                  const std::vector<NamedEstimator>& estimators);

// Errors of one estimate source over a trace, each on the scans where the
// components exist: position (needs x and y), x, y (m), heading (deg, wrapped).
struct LiveErrors {
  std::string name;
  ErrorStats position_m, x_m, y_m, heading_deg;
  size_t scans = 0;      // records in the trace
  size_t estimates = 0;  // records with an estimate
};
// Index 0 is "odometry", then the estimators in order.
std::vector<LiveErrors> SummarizeLive(const LiveTrace& trace);

// {"scans": N, "duration_s": T, "odometry": E, "<name>": E, ...} with
// E = {"position_error_m", "x_error_m", "y_error_m", "heading_error_deg"}
// (each ToJson(ErrorStats); keys whose component the source lacks are left
// out) plus "estimates" (count) and, for estimators, "us_per_call".
nlohmann::json LiveErrorsJson(const LiveTrace& trace);

// Writes the trace as CSV: time, truth_x/y/theta_deg, odometry_x/y/theta_deg,
// then <name>_x/_y/_theta_deg/_confidence per estimator (NaN where missing).
void WriteLiveCsv(const LiveTrace& trace, const std::filesystem::path& path);

struct LiveFigureOptions {
  std::string title = "live run";  // prefix of the figure titles
  bool x = true;                   // x over time
  bool y = false;                  // y over time
  bool heading = true;             // heading over time (deg in [0, 360), breaks at wraps)
  bool errors = true;              // position / heading error over time
  bool map = true;                 // the trajectories drawn on the map (RenderWorld PNG)
  int map_scale = 4;               // pixels per grid cell for the map, [1, 16]
  bool view = true;                // the replay page <stem>_view.html (WriteLiveView)
};
// The replay page of a live run (io/run_view.h, stem "<stem>_view" in
// out_dir): truth, odometry and every estimator with a position (x and y;
// heading from the truth when the estimator gives none) with its
// candidates and particles, and the scan when the trace kept it, thinned
// to io::RunViewOptions' frame cap. Returns the page's path.
std::filesystem::path WriteLiveView(const LiveTrace& trace, const World& world,
                                    const std::filesystem::path& out_dir, const std::string& stem);

// Writes <stem>_x, <stem>_y, <stem>_heading, <stem>_position_error,
// <stem>_heading_error (gnuplot figures with their CSV) and <stem>_map.png
// into out_dir, and the replay page (WriteLiveView); returns the figures
// with captions.
std::vector<FigureRef> WriteLiveFigures(const LiveTrace& trace, const World& world,
                                        const std::filesystem::path& out_dir,
                                        const std::string& stem,
                                        const LiveFigureOptions& options = {});

}  // namespace annloc

#endif  // ANNLOC_EXPERIMENTS_LIVE_RUN_H_
