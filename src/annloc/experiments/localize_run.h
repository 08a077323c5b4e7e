#ifndef ANNLOC_EXPERIMENTS_LOCALIZE_RUN_H_
#define ANNLOC_EXPERIMENTS_LOCALIZE_RUN_H_

// Running a localizer over a recorded or simulated sequence of (odometry,
// scan, truth?) records and scoring it: the shared core of the `compare`
// experiment, the `annloc localize` / `annloc replay` commands and the
// real-data experiment.
//
//   std::vector<LocalizeRecord> recs = RecordsFromSteps(DriveScans(...), laser);
//   std::unique_ptr<Localizer> loc = MakeMethod("hybrid", grid, laser, opts,
//                                               seed, &source, dmap);
//   loc->ResetGlobal();
//   LocalizeTrace trace = RunLocalizer(*loc, recs);
//   LocalizeScore score = ScoreTrace(trace, recs, {});
//
// Scoring (per run): position error (m) and heading error (deg, wrapped) at
// every scan that has a truth and a valid estimate (scans without a valid
// estimate count as errors of +infinity, so they show in ErrorStats'
// non_finite count and in the percentiles' absence rather than vanishing);
// the time to localize: the index (in records, counted from 'from') of the
// first of 'hold_scans' consecutive scans within 'position_m' and
// 'heading_deg' of the truth (the "first of 10 consecutive scans
// within 0.5 m / 10 degrees"), where "consecutive" counts only the records
// that have a truth (records without one neither extend nor break a run);
// success = the run localized at all.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "annloc/geometry/pose2d.h"
#include "annloc/io/carmen.h"
#include "annloc/io/report.h"
#include "annloc/io/run_view.h"
#include "annloc/learned/localization_model.h"
#include "annloc/learned/metrics.h"
#include "annloc/learned/responsible_nets.h"
#include "annloc/localization/factory.h"
#include "annloc/localization/localizer.h"
#include "annloc/sensor/laser.h"
#include "annloc/sim/paths.h"
#include "annloc/sim/world_spec.h"
#include "annloc/world/distance_map.h"
#include "nlohmann/json.hpp"

namespace annloc {

// One scan with the odometry step that led to it.
struct LocalizeRecord {
  double time = 0.0;      // s
  OdometryPair odometry;  // odometry at the previous record -> now
  LaserScan scan;
  std::optional<Pose2D> truth;  // map frame, when known
  Pose2D odometry_pose;         // raw odometry pose (odometry frame), for plots
};

// Records from a scan sequence in the robot's odometry frame: record i gets
// the pair (odometry[i-1], odometry[i]) (the first one a zero motion).
// 'truth' may be empty (no truth) or the same size as 'odometry'. Throws
// InputError when a scan does not match 'laser' (beam count first:
// "<who>: scan N has B beams, laser 'beams' is M") or sizes differ.
std::vector<LocalizeRecord> MakeRecords(const std::vector<double>& times,
                                        const std::vector<Pose2D>& odometry,
                                        const std::vector<std::vector<float>>& ranges,
                                        const std::vector<Pose2D>& truth, const LaserOptions& laser,
                                        const std::string& who);

// Records from a CARMEN log: the front laser messages (FLASER, ROBOTLASER1,
// RAWLASER1; RLASER is skipped) in file order, with their odometry fields
// (RAWLASER1, which has none, takes the last ODOM before it) and, when the
// log has TRUEPOS messages, the truth of the nearest one in time (within
// 'truth_tolerance_s', else none). Every scan must have the laser's beam
// count, and in the robot frame its first beam angle (message mount
// rotation + angle_min) and angle increment (both within 1e-5 rad: logs
// print angles with 6 decimals) and its max range (within 1e-6 m); else
// InputError "<log>:<line>: scan has B beams, the world's laser has M" (or
// naming the differing field). The records' scans are re-expressed in the
// laser's frame (angle_min = laser.angle_min(), angle_increment =
// laser.angle_increment()), so that they pass the localizers' CheckScan.
// The laser's mount position is used as given (the message's is not
// compared).
std::vector<LocalizeRecord> RecordsFromCarmen(const io::CarmenLog& log, const LaserOptions& laser,
                                              const std::string& log_name,
                                              double truth_tolerance_s = 0.05);

// 'base' with the beam geometry of the log's first front laser message
// (FLASER, ROBOTLASER1 or RAWLASER1): beams, fov (angle_increment * beams
// for a full circle, else * (beams - 1)), max_range, and the mount (the
// message's mount, turned so that mount.theta + BeamAngle(i) is the
// message's beam angle i in the robot frame); min_range is kept when below
// max_range, else 0; noise and dropout are kept. InputError "<log>: no
// front laser scans" when there is none.
LaserOptions LaserFromCarmen(const io::CarmenLog& log, const LaserOptions& base,
                             const std::string& log_name);

// The records of a simulated drive (the named path driven for 'duration_s'
// with the world's laser and odometry noise on, sim/simulator.h's
// DriveEach), made as the simulator goes and handed to 'on_record' one by
// one, so that memory does not grow with the duration: from the first step
// at or after 'offset_s' (s), every 'scan_every'-th step (>= 1), times
// counted from that first step, odometry pairs as MakeRecords' (the first a
// zero motion). The same records as MakeRecords over the steps of
// DriveScans. Returns their count. InputError when a scan does not have the
// laser's beam count.
size_t DriveRecords(const WorldSpec& spec, const std::string& path, double duration_s,
                    uint64_t seed, const PathOptions& path_options, double offset_s, int scan_every,
                    const std::function<void(const LocalizeRecord&)>& on_record);

// A kidnapped run cut from a drive: records [start, start + n/2) of 'drive',
// then, from the record farthest (by truth) from the last of those, as many
// as make n records: the true pose jumps, the odometry reports no motion
// across the jump and continues with the drive's relative motion. Times
// continue at the drive's spacing. *kidnap_index (may be null) receives n/2,
// the index of the first record after the jump. Contract: every record has
// a truth; InputError when the drive is too short (start + n/2 > size, or
// no place left for the second half).
std::vector<LocalizeRecord> KidnapRecords(const std::vector<LocalizeRecord>& drive, size_t start,
                                          size_t n, size_t* kidnap_index = nullptr);

// ---------------------------------------------------------------------------
// Methods

// The methods the compare experiment and the CLI accept: the localization
// layer's ("dr", "markov", "mcl", "ekf", "hybrid") plus "ann" (the network
// alone), in the order dr, markov, mcl, ekf, ann, hybrid.
std::vector<std::string> LocalizeMethods();
// Throws InputError "<where>unknown method 'x' (valid: dr, markov, ...)".
void CheckMethod(const std::string& method, const std::string& where = "");

// The network alone as a localizer: every Update returns the source's
// measurement of the scan (odometry ignored; invalid when the source has no
// opinion). Reset/ResetGlobal do nothing. The source must outlive it.
class NetworkLocalizer : public Localizer {
 public:
  NetworkLocalizer(const LaserOptions& laser, PoseMeasurementSource* source, size_t network_bytes);
  std::string name() const override { return "ann"; }
  void Reset(const Pose2D& /*initial*/, const Eigen::Matrix3d& /*cov*/) override {}
  void ResetGlobal() override {}
  PoseEstimate Update(const OdometryPair& odom, const LaserScan& scan) override;
  size_t RuntimeBytes() const override { return network_bytes_; }

 private:
  LaserOptions laser_;
  PoseMeasurementSource* source_;
  size_t network_bytes_;
};

// Responsible networks (one or more regions) as a pose measurement: pose =
// ResponsibleNets::Estimate(ranges) (no prediction), covariance = diag(
// stddev_xy^2, stddev_xy^2, stddev_theta^2), confidence = the estimate's.
// Hypotheses() adds the next regions' answers (ResponsibleNets::Hypotheses,
// at most max_hypotheses >= 1 in all, probability >= min_probability).
// Thread-compatible; 'nets' must outlive it.
class ResponsibleNetsSource : public PoseMeasurementSource {
 public:
  ResponsibleNetsSource(const ResponsibleNets& nets, double stddev_xy_m, double stddev_theta_rad,
                        int max_hypotheses = 4, double min_probability = 0.02);
  std::optional<PoseEstimate> Measure(const LaserScan& scan) override;
  std::vector<PoseEstimate> Hypotheses(const LaserScan& scan) override;

 private:
  PoseEstimate ToMeasurement(const ResponsibleEstimate& e) const;

  const ResponsibleNets& nets_;
  Eigen::Matrix3d cov_;
  int max_hypotheses_;
  double min_probability_;
};

// An ensemble of responsible networks (EstimateByEnsemble) as a pose
// measurement: Measure() is the ensemble's answer, Hypotheses() its
// EnsembleHypotheses (at most per_member >= 1 per member, region
// probability >= min_probability); covariance = diag(stddev_xy^2,
// stddev_xy^2, stddev_theta^2), confidence = score / members. Thread-
// compatible; 'members' must outlive it and not be empty.
class ResponsibleEnsembleSource : public PoseMeasurementSource {
 public:
  ResponsibleEnsembleSource(std::span<const ResponsibleNets> members, double stddev_xy_m,
                            double stddev_theta_rad, int per_member = 2,
                            double min_probability = 0.02);
  std::optional<PoseEstimate> Measure(const LaserScan& scan) override;
  std::vector<PoseEstimate> Hypotheses(const LaserScan& scan) override;

 private:
  PoseEstimate ToMeasurement(const EnsembleEstimate& e) const;

  std::span<const ResponsibleNets> members_;
  Eigen::Matrix3d cov_;
  int per_member_;
  double min_probability_;
};

// MakeLocalizer for the layer's methods; "ann" builds a NetworkLocalizer
// (then 'source' is required and 'network_bytes' is its RuntimeBytes).
// Throws InputError for an unknown method (listing LocalizeMethods()) or a
// missing source for ekf/ann/hybrid.
std::unique_ptr<Localizer> MakeMethod(const std::string& method, const OccupancyGrid& grid,
                                      const LaserOptions& laser, const LocalizerOptions& options,
                                      uint64_t seed, PoseMeasurementSource* source,
                                      std::shared_ptr<const DistanceMap> distance_map,
                                      size_t network_bytes = 0);

// ---------------------------------------------------------------------------
// Running and scoring

struct LocalizeTrace {
  std::string method;
  std::vector<PoseEstimate> estimates;  // one per record
  std::vector<double> update_us;        // thread CPU time of each Update (us)
  size_t runtime_bytes = 0;             // Localizer::RuntimeBytes() at the end
};

// The calling thread's CPU time (CLOCK_THREAD_CPUTIME_ID), in microseconds.
double ThreadCpuMicros();

// Called after each Update with the record index, the localizer (its state
// after the update, e.g. the particles) and the estimate; not timed.
using LocalizeObserver =
    std::function<void(size_t index, const Localizer& loc, const PoseEstimate& estimate)>;

// loc.Update on one record, timed with the thread's CPU clock (the time in
// *update_us, us); a SequenceLocalizer is told the record's time first.
PoseEstimate UpdateTimed(Localizer& loc, const LocalizeRecord& record, double* update_us);

// Calls loc.Update once per record, in order, timing each call with the
// thread's CPU clock (CLOCK_THREAD_CPUTIME_ID), then 'observe' (if set); a
// SequenceLocalizer is told each record's time first. The caller resets it
// first.
LocalizeTrace RunLocalizer(Localizer& loc, const std::vector<LocalizeRecord>& records,
                           const LocalizeObserver& observe = nullptr);

struct LocalizeScoring {
  double position_m = 0.5;    // "localized" radius (m, > 0)
  double heading_deg = 10.0;  // and heading tolerance (deg, > 0)
  int hold_scans = 10;        // consecutive scans within both, >= 1
  void Validate() const;      // InputError naming the field
};

struct LocalizeScore {
  std::vector<double> position_error_m;  // per record with truth (+inf: no estimate)
  std::vector<double> heading_error_deg;
  ErrorStats position, heading;
  // Scans from 'from' to the first of hold_scans consecutive good scans;
  // nullopt when that never happens.
  std::optional<int> time_to_localize;
  bool success = false;
  double update_us_median = 0.0;
};

// ScoreTrace record by record, for a run whose records are not kept: Add
// each record (index from 0, in order) with its estimate; Score() gives
// what ScoreTrace gives for the same records, estimates and update times.
// Keeps two numbers per record with a truth.
class LocalizeScorer {
 public:
  explicit LocalizeScorer(const LocalizeScoring& scoring, size_t from = 0);
  void Add(size_t index, const LocalizeRecord& record, const PoseEstimate& estimate);
  LocalizeScore Score(const std::vector<double>& update_us) const;

 private:
  LocalizeScoring scoring_;
  size_t from_;
  int run_ = 0;
  size_t run_start_;
  LocalizeScore score_;
};

// Scores 'trace' against the truths of 'records' (same length). Errors are
// summarised over the records from 'from' on that have a truth.
LocalizeScore ScoreTrace(const LocalizeTrace& trace, const std::vector<LocalizeRecord>& records,
                         const LocalizeScoring& scoring, size_t from = 0);

// {"position_error_m": ToJson, "heading_error_deg": ToJson,
//  "time_to_localize_scans": n | null, "success": bool,
//  "update_us_median": us, "runtime_bytes": n, "scans": n}.
nlohmann::json ScoreJson(const LocalizeScore& score, const LocalizeTrace& trace);
// The same from the run's figures alone.
nlohmann::json ScoreJson(const LocalizeScore& score, size_t runtime_bytes, size_t scans);

// WriteTrajectoryCsv's file written row by row as a run goes (through an
// AtomicFile: nothing under the final name before Commit), the same bytes.
class TrajectoryCsvWriter {
 public:
  explicit TrajectoryCsvWriter(const std::filesystem::path& path);
  void Add(const LocalizeRecord& record, const PoseEstimate& estimate, double update_us);
  void Commit() { csv_.Commit(); }

 private:
  io::CsvStreamWriter csv_;
};

// CSV: time, truth_x, truth_y, truth_theta_deg (NaN without truth),
// odom_x, odom_y, odom_theta_deg, est_x, est_y, est_theta_deg,
// confidence, valid, update_us. Written atomically.
void WriteTrajectoryCsv(const std::filesystem::path& path,
                        const std::vector<LocalizeRecord>& records, const LocalizeTrace& trace);

// ---------------------------------------------------------------------------
// Replay page

// Records the replay page of one localizer run (io/run_view.h, stem "view"
// in 'dir'): the truth, the odometry (in the map frame, anchored at the
// first record's truth when it has one), the scan, the estimate, up to
// options.max_particles particles and, with a source, its candidates for
// the scan, for the kept records.
//
//   LocalizeViewRecorder view(out, "mcl on rooms", world, laser, recs, "mcl");
//   LocalizeTrace trace = RunLocalizer(*loc, recs, view.Observer());
//   fs::path page = view.Finish();
//
// 'records', 'source' and the recorder must outlive the run.
class LocalizeViewRecorder {
 public:
  LocalizeViewRecorder(const std::filesystem::path& dir, const std::string& title,
                       const World& world, const LaserOptions& laser,
                       const std::vector<LocalizeRecord>& records, const std::string& method,
                       PoseMeasurementSource* source = nullptr,
                       std::vector<std::pair<std::string, std::string>> info = {},
                       const io::RunViewOptions& options = {}, const std::string& stem = "view");
  // The same for a run whose records are not kept: 'count' records, the
  // first of which is 'first'; each is given to Observe as the run goes.
  LocalizeViewRecorder(const std::filesystem::path& dir, const std::string& title,
                       const World& world, const LaserOptions& laser, size_t count,
                       const LocalizeRecord& first, const std::string& method,
                       PoseMeasurementSource* source = nullptr,
                       std::vector<std::pair<std::string, std::string>> info = {},
                       const io::RunViewOptions& options = {}, const std::string& stem = "view");
  // An observer of the records given to the first constructor.
  LocalizeObserver Observer();
  // Record 'index' after the localizer's update with it.
  void Observe(size_t index, const LocalizeRecord& record, const Localizer& loc,
               const PoseEstimate& estimate);
  // Writes the page; returns its path.
  std::filesystem::path Finish() { return recorder_.Finish(); }

 private:
  static io::ViewHeader Header(const std::string& title, const LaserOptions& laser,
                               const std::string& method,
                               std::vector<std::pair<std::string, std::string>> info);
  const std::vector<LocalizeRecord>* records_ = nullptr;
  PoseMeasurementSource* source_;
  io::RunViewOptions options_;
  Pose2D odometry_anchor_;
  io::ViewRecorder recorder_;
};

// What a model is trained from

// A map and the laser that scans it.
struct ModelSource {
  OccupancyGrid grid;
  LaserOptions laser;
  std::string name;  // the source as given
  bool from_log = false;
};

// Usable range (m) of maps built from logs and of the scans the map-based
// localizers read on them: the known-pose mapper keeps what it saw within it.
inline constexpr double kLogMapMaxRange = 20.0;

// 'source' is a CARMEN log (.log, .clf, .gz, ...: the map is built at the
// log's poses by the known-pose mapper, 0.05 m cells, kLogMapMaxRange; the
// laser is the log's first front laser's), or a built-in world, world file
// or map_server YAML (io::LoadWorld; the laser is 'laser' when given, else
// the world's). InputError when the log's laser differs from 'laser'.
ModelSource LoadModelSource(const std::string& source, const std::optional<LaserOptions>& laser);
// The same for a log already read ('name' names it).
ModelSource ModelSourceFromLog(const io::CarmenLog& log, const std::string& name,
                               const std::optional<LaserOptions>& laser);

}  // namespace annloc

#endif  // ANNLOC_EXPERIMENTS_LOCALIZE_RUN_H_
