#include "annloc/experiments/localize_run.h"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/io/atomic_file.h"
#include "annloc/io/carmen.h"
#include "annloc/io/posed_scans.h"
#include "annloc/io/report.h"
#include "annloc/io/world_file.h"
#include "annloc/learned/known_pose_mapper.h"
#include "annloc/sim/simulator.h"

namespace annloc {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

LaserScan ScanOf(const LaserOptions& laser, std::vector<float> ranges) {
  LaserScan s;
  s.angle_min = laser.angle_min();
  s.angle_increment = laser.angle_increment();
  s.max_range = laser.max_range;
  s.min_range = laser.min_range;
  s.ranges = std::move(ranges);
  return s;
}

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

}  // namespace

std::vector<LocalizeRecord> MakeRecords(const std::vector<double>& times,
                                        const std::vector<Pose2D>& odometry,
                                        const std::vector<std::vector<float>>& ranges,
                                        const std::vector<Pose2D>& truth, const LaserOptions& laser,
                                        const std::string& who) {
  Require(times.size() == odometry.size() && ranges.size() == odometry.size() &&
              (truth.empty() || truth.size() == odometry.size()),
          who + ": times, odometry, scans and truth differ in length");
  std::vector<LocalizeRecord> out;
  out.reserve(odometry.size());
  for (size_t i = 0; i < odometry.size(); ++i) {
    Require(static_cast<int>(ranges[i].size()) == laser.beams,
            who + ": scan " + std::to_string(i) + " has " + std::to_string(ranges[i].size()) +
                " beams, laser 'beams' is " + std::to_string(laser.beams));
    LocalizeRecord r;
    r.time = times[i];
    r.odometry = {i == 0 ? odometry[0] : odometry[i - 1], odometry[i]};
    r.odometry_pose = odometry[i];
    r.scan = ScanOf(laser, ranges[i]);
    if (!truth.empty()) r.truth = truth[i];
    out.push_back(std::move(r));
  }
  return out;
}

size_t DriveRecords(const WorldSpec& spec, const std::string& path, double duration_s,
                    uint64_t seed, const PathOptions& path_options, double offset_s, int scan_every,
                    const std::function<void(const LocalizeRecord&)>& on_record) {
  Require(scan_every >= 1, "DriveRecords: scan_every must be >= 1");
  SimulatorOptions so;
  so.laser_noise = true;
  size_t kept = 0, count = 0;  // steps at or after the offset, records made
  double t0 = 0.0;
  LocalizeRecord r;
  DriveEach(
      spec, path, duration_s, seed,
      [&](const RunStep& st) {
        if (st.ranges.empty() || st.time < offset_s) return;
        if (kept++ % static_cast<size_t>(scan_every) != 0) return;
        Require(static_cast<int>(st.ranges.size()) == spec.laser.beams,
                "localize: scan " + std::to_string(count) + " has " +
                    std::to_string(st.ranges.size()) + " beams, laser 'beams' is " +
                    std::to_string(spec.laser.beams));
        if (count == 0) t0 = st.time;
        r.time = st.time - t0;
        r.odometry = {count == 0 ? st.odom_pose : r.odometry_pose, st.odom_pose};
        r.odometry_pose = st.odom_pose;
        r.scan = ScanOf(spec.laser, st.ranges);
        r.truth = st.true_pose;
        on_record(r);
        ++count;
      },
      path_options, so);
  return count;
}

std::vector<LocalizeRecord> RecordsFromCarmen(const io::CarmenLog& log, const LaserOptions& laser,
                                              const std::string& log_name,
                                              double truth_tolerance_s) {
  std::vector<LocalizeRecord> out;
  size_t odom_i = 0;
  std::optional<Pose2D> last_odom;
  std::optional<Pose2D> prev;
  size_t truth_i = 0;
  for (const io::CarmenLaser& l : log.lasers) {
    if (l.kind == io::CarmenLaser::Kind::kRlaser) continue;
    const double t = l.stamp.ipc_timestamp;
    while (odom_i < log.odometry.size() && log.odometry[odom_i].stamp.line < l.stamp.line) {
      last_odom = log.odometry[odom_i].pose;
      ++odom_i;
    }
    Pose2D odom;
    if (l.has_pose) {
      odom = l.odom;
    } else if (last_odom) {
      odom = *last_odom;
    } else {
      continue;  // no odometry yet
    }
    const std::string where = log_name + ":" + std::to_string(l.stamp.line) + ": ";
    if (static_cast<int>(l.scan.ranges.size()) != laser.beams) {
      throw InputError(where + "scan has " + std::to_string(l.scan.ranges.size()) +
                       " beams, the world's laser has " + std::to_string(laser.beams) +
                       " (give a matching laser, e.g. --beams)");
    }
    const double first_beam = l.mount.theta + l.scan.angle_min;
    if (std::abs(NormalizeAngle(first_beam - (laser.mount.theta + laser.angle_min()))) > 1e-5) {
      throw InputError(where + "scan's first beam is at " + std::to_string(RadToDeg(first_beam)) +
                       " deg (robot frame), the laser's at " +
                       std::to_string(RadToDeg(laser.mount.theta + laser.angle_min())) + " deg");
    }
    if (std::abs(l.scan.angle_increment - laser.angle_increment()) > 1e-5) {
      throw InputError(where + "scan's angle increment is " +
                       std::to_string(RadToDeg(l.scan.angle_increment)) + " deg, the laser's " +
                       std::to_string(RadToDeg(laser.angle_increment())) + " deg");
    }
    if (std::abs(l.scan.max_range - laser.max_range) > 1e-6) {
      throw InputError(where + "scan's max range is " + std::to_string(l.scan.max_range) +
                       " m, the laser's 'max_range' " + std::to_string(laser.max_range) + " m");
    }
    LocalizeRecord r;
    r.time = t;
    r.odometry = {prev.value_or(odom), odom};
    r.odometry_pose = odom;
    r.scan = l.scan;
    r.scan.angle_min = laser.angle_min();
    r.scan.angle_increment = laser.angle_increment();
    r.scan.max_range = laser.max_range;
    if (!log.true_poses.empty()) {
      while (truth_i + 1 < log.true_poses.size() &&
             std::abs(log.true_poses[truth_i + 1].stamp.ipc_timestamp - t) <=
                 std::abs(log.true_poses[truth_i].stamp.ipc_timestamp - t)) {
        ++truth_i;
      }
      if (std::abs(log.true_poses[truth_i].stamp.ipc_timestamp - t) <= truth_tolerance_s) {
        r.truth = log.true_poses[truth_i].true_pose;
      }
    }
    prev = odom;
    out.push_back(std::move(r));
  }
  Require(!out.empty(), log_name + ": no front laser scans with odometry");
  return out;
}

LaserOptions LaserFromCarmen(const io::CarmenLog& log, const LaserOptions& base,
                             const std::string& log_name) {
  const auto it = std::find_if(log.lasers.begin(), log.lasers.end(), [](const io::CarmenLaser& l) {
    return l.kind != io::CarmenLaser::Kind::kRlaser;
  });
  Require(it != log.lasers.end(), log_name + ": no front laser scans");
  const LaserScan& scan = it->scan;
  LaserOptions o = base;
  o.beams = static_cast<int>(scan.size());
  const double span = scan.angle_increment * o.beams;
  o.fov = std::abs(span - 2 * kPi) < 1e-4 ? 2 * kPi : scan.angle_increment * (o.beams - 1);
  o.max_range = scan.max_range;
  if (!(o.min_range < o.max_range)) o.min_range = 0.0;
  o.mount = it->mount * Pose2D{0.0, 0.0, scan.angle_min - o.angle_min()};
  o.Validate();
  return o;
}

std::vector<LocalizeRecord> KidnapRecords(const std::vector<LocalizeRecord>& drive, size_t start,
                                          size_t n, size_t* kidnap_index) {
  const size_t half = n / 2;
  Require(n >= 2 && start + half <= drive.size() && drive.size() >= (n - half) + 1,
          "kidnap: the drive (" + std::to_string(drive.size()) + " scans) is too short for " +
              std::to_string(n) + " scans from scan " + std::to_string(start));
  std::vector<LocalizeRecord> out(drive.begin() + start, drive.begin() + start + half);
  const Pose2D here = out.empty() ? *drive[start].truth : *out.back().truth;
  size_t best = 1;
  double bd = -1;
  for (size_t i = 1; i + (n - half) <= drive.size(); ++i) {
    const double d = Distance(*drive[i].truth, here);
    if (d > bd) {
      bd = d;
      best = i;
    }
  }
  const double dt = drive.size() > 1 ? drive[1].time - drive[0].time : 0.1;
  for (size_t i = best; out.size() < n; ++i) {
    LocalizeRecord r = drive[i];
    const Pose2D prev = out.empty() ? drive[i].odometry_pose : out.back().odometry_pose;
    r.odometry_pose =
        i == best ? prev : prev * Between(drive[i - 1].odometry_pose, drive[i].odometry_pose);
    r.odometry = {prev, r.odometry_pose};
    r.time = out.empty() ? drive[i].time : out.back().time + dt;
    out.push_back(std::move(r));
  }
  if (kidnap_index) *kidnap_index = half;
  return out;
}

// ---------------------------------------------------------------------------

std::vector<std::string> LocalizeMethods() {
  return {"dr", "markov", "mcl", "ekf", "ann", "hybrid"};
}

void CheckMethod(const std::string& method, const std::string& where) {
  const std::vector<std::string> m = LocalizeMethods();
  if (std::find(m.begin(), m.end(), method) == m.end()) {
    throw InputError(where + "unknown method '" + method + "' (valid: " + Join(m) + ")");
  }
}

NetworkLocalizer::NetworkLocalizer(const LaserOptions& laser, PoseMeasurementSource* source,
                                   size_t network_bytes)
    : laser_(laser), source_(source), network_bytes_(network_bytes) {
  Require(source_ != nullptr, "ann: a network is required");
}

PoseEstimate NetworkLocalizer::Update(const OdometryPair& /*odom*/, const LaserScan& scan) {
  CheckScan(scan, laser_, "ann");
  std::optional<PoseEstimate> m = source_->Measure(scan);
  if (!m) return {};
  m->valid = true;
  return *m;
}

namespace {

// diag(stddev_xy^2, stddev_xy^2, stddev_theta^2) of a network source, after
// checking its options (InputError).
Eigen::Matrix3d SourceCovariance(double stddev_xy_m, double stddev_theta_rad,
                                 double min_probability) {
  Require(stddev_xy_m > 0 && stddev_theta_rad > 0,
          "network source: standard deviations must be > 0");
  Require(min_probability >= 0 && min_probability <= 1,
          "network source: min_probability must be in [0, 1]");
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  cov(0, 0) = cov(1, 1) = stddev_xy_m * stddev_xy_m;
  cov(2, 2) = stddev_theta_rad * stddev_theta_rad;
  return cov;
}

}  // namespace

ResponsibleNetsSource::ResponsibleNetsSource(const ResponsibleNets& nets, double stddev_xy_m,
                                             double stddev_theta_rad, int max_hypotheses,
                                             double min_probability)
    : nets_(nets),
      cov_(SourceCovariance(stddev_xy_m, stddev_theta_rad, min_probability)),
      max_hypotheses_(max_hypotheses),
      min_probability_(min_probability) {
  Require(max_hypotheses >= 1, "network source: max_hypotheses must be >= 1");
}

PoseEstimate ResponsibleNetsSource::ToMeasurement(const ResponsibleEstimate& e) const {
  PoseEstimate p;
  p.pose = e.pose;
  p.covariance = cov_;
  p.confidence = std::clamp(e.confidence, 0.0, 1.0);
  p.valid = true;
  return p;
}

std::optional<PoseEstimate> ResponsibleNetsSource::Measure(const LaserScan& scan) {
  if (static_cast<int>(scan.ranges.size()) != nets_.beams()) return std::nullopt;
  return ToMeasurement(nets_.Estimate(scan.ranges));
}

std::vector<PoseEstimate> ResponsibleNetsSource::Hypotheses(const LaserScan& scan) {
  std::vector<PoseEstimate> out;
  if (static_cast<int>(scan.ranges.size()) != nets_.beams()) return out;
  for (const ResponsibleEstimate& e :
       nets_.Hypotheses(scan.ranges, max_hypotheses_, min_probability_)) {
    out.push_back(ToMeasurement(e));
  }
  return out;
}

ResponsibleEnsembleSource::ResponsibleEnsembleSource(std::span<const ResponsibleNets> members,
                                                     double stddev_xy_m, double stddev_theta_rad,
                                                     int per_member, double min_probability)
    : members_(members),
      cov_(SourceCovariance(stddev_xy_m, stddev_theta_rad, min_probability)),
      per_member_(per_member),
      min_probability_(min_probability) {
  Require(!members.empty(), "network source: the ensemble has no members");
  Require(per_member >= 1, "network source: per_member must be >= 1");
}

PoseEstimate ResponsibleEnsembleSource::ToMeasurement(const EnsembleEstimate& e) const {
  PoseEstimate p;
  p.pose = e.pose;
  p.covariance = cov_;
  p.confidence = std::clamp(e.score / static_cast<double>(members_.size()), 0.0, 1.0);
  p.valid = true;
  return p;
}

std::optional<PoseEstimate> ResponsibleEnsembleSource::Measure(const LaserScan& scan) {
  if (static_cast<int>(scan.ranges.size()) != members_[0].beams()) return std::nullopt;
  return ToMeasurement(EstimateByEnsemble(members_, scan.ranges));
}

std::vector<PoseEstimate> ResponsibleEnsembleSource::Hypotheses(const LaserScan& scan) {
  std::vector<PoseEstimate> out;
  if (static_cast<int>(scan.ranges.size()) != members_[0].beams()) return out;
  for (const EnsembleEstimate& e :
       EnsembleHypotheses(members_, scan.ranges, per_member_, min_probability_)) {
    out.push_back(ToMeasurement(e));
  }
  return out;
}

std::unique_ptr<Localizer> MakeMethod(const std::string& method, const OccupancyGrid& grid,
                                      const LaserOptions& laser, const LocalizerOptions& options,
                                      uint64_t seed, PoseMeasurementSource* source,
                                      std::shared_ptr<const DistanceMap> distance_map,
                                      size_t network_bytes) {
  CheckMethod(method);
  if (method == "ekf" || method == "ann" || method == "hybrid") {
    Require(source != nullptr, method + ": needs a network (--net, or a trained one)");
  }
  if (method == "ann") return std::make_unique<NetworkLocalizer>(laser, source, network_bytes);
  return MakeLocalizer(method, grid, laser, options, seed, source, std::move(distance_map));
}

// ---------------------------------------------------------------------------

double ThreadCpuMicros() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e6 + ts.tv_nsec * 1e-3;
}

PoseEstimate UpdateTimed(Localizer& loc, const LocalizeRecord& record, double* update_us) {
  if (auto* timed = dynamic_cast<SequenceLocalizer*>(&loc)) timed->SetTime(record.time);
  const double t0 = ThreadCpuMicros();
  PoseEstimate e = loc.Update(record.odometry, record.scan);
  *update_us = ThreadCpuMicros() - t0;
  return e;
}

LocalizeTrace RunLocalizer(Localizer& loc, const std::vector<LocalizeRecord>& records,
                           const LocalizeObserver& observe) {
  LocalizeTrace t;
  t.method = loc.name();
  t.estimates.reserve(records.size());
  t.update_us.reserve(records.size());
  for (const LocalizeRecord& r : records) {
    double us = 0.0;
    t.estimates.push_back(UpdateTimed(loc, r, &us));
    t.update_us.push_back(us);
    if (observe) observe(t.estimates.size() - 1, loc, t.estimates.back());
  }
  t.runtime_bytes = loc.RuntimeBytes();
  return t;
}

void LocalizeScoring::Validate() const {
  Require(position_m > 0 && std::isfinite(position_m), "scoring: 'position_m' must be > 0");
  Require(heading_deg > 0 && std::isfinite(heading_deg), "scoring: 'heading_deg' must be > 0");
  Require(hold_scans >= 1, "scoring: 'hold_scans' must be >= 1");
}

LocalizeScorer::LocalizeScorer(const LocalizeScoring& scoring, size_t from)
    : scoring_(scoring), from_(from), run_start_(from) {
  scoring_.Validate();
}

void LocalizeScorer::Add(size_t index, const LocalizeRecord& record, const PoseEstimate& e) {
  // Consecutive good scans among those with a truth; records without a truth
  // neither extend nor break the run. run_start_: record index of its first.
  if (index < from_ || !record.truth) return;
  const Pose2D& truth = *record.truth;
  const double pe = e.valid ? Distance(e.pose, truth) : kInf;
  const double he = e.valid ? HeadingErrorDeg(e.pose.theta, truth.theta) : kInf;
  score_.position_error_m.push_back(pe);
  score_.heading_error_deg.push_back(he);
  if (pe <= scoring_.position_m && he <= scoring_.heading_deg) {
    if (run_++ == 0) run_start_ = index;
    if (run_ == scoring_.hold_scans && !score_.time_to_localize) {
      score_.time_to_localize = static_cast<int>(run_start_ - from_);
    }
  } else {
    run_ = 0;
  }
}

LocalizeScore LocalizeScorer::Score(const std::vector<double>& update_us) const {
  LocalizeScore s = score_;
  s.position = Summarize(s.position_error_m);
  s.heading = Summarize(s.heading_error_deg);
  s.success = s.time_to_localize.has_value();
  const ErrorStats us = Summarize(update_us);
  s.update_us_median = us.count ? us.median : kNaN;
  return s;
}

LocalizeScore ScoreTrace(const LocalizeTrace& trace, const std::vector<LocalizeRecord>& records,
                         const LocalizeScoring& scoring, size_t from) {
  LocalizeScorer scorer(scoring, from);
  Require(trace.estimates.size() == records.size(),
          "ScoreTrace: the trace and the records differ in length");
  for (size_t i = from; i < records.size(); ++i) scorer.Add(i, records[i], trace.estimates[i]);
  return scorer.Score(trace.update_us);
}

nlohmann::json ScoreJson(const LocalizeScore& score, size_t runtime_bytes, size_t scans) {
  nlohmann::json j;
  j["position_error_m"] = ToJson(score.position);
  j["heading_error_deg"] = ToJson(score.heading);
  j["time_to_localize_scans"] =
      score.time_to_localize ? nlohmann::json(*score.time_to_localize) : nlohmann::json(nullptr);
  j["success"] = score.success;
  j["update_us_median"] = score.update_us_median;
  j["runtime_bytes"] = runtime_bytes;
  j["scans"] = scans;
  return j;
}

nlohmann::json ScoreJson(const LocalizeScore& score, const LocalizeTrace& trace) {
  return ScoreJson(score, trace.runtime_bytes, trace.estimates.size());
}

TrajectoryCsvWriter::TrajectoryCsvWriter(const std::filesystem::path& path)
    : csv_(path,
           {"time", "truth_x", "truth_y", "truth_theta_deg", "odom_x", "odom_y", "odom_theta_deg",
            "est_x", "est_y", "est_theta_deg", "confidence", "valid", "update_us"}) {}

void TrajectoryCsvWriter::Add(const LocalizeRecord& r, const PoseEstimate& e, double update_us) {
  csv_.AddRow({r.time, r.truth ? r.truth->x : kNaN, r.truth ? r.truth->y : kNaN,
               r.truth ? RadToDeg(r.truth->theta) : kNaN, r.odometry_pose.x, r.odometry_pose.y,
               RadToDeg(r.odometry_pose.theta), e.valid ? e.pose.x : kNaN,
               e.valid ? e.pose.y : kNaN, e.valid ? RadToDeg(e.pose.theta) : kNaN, e.confidence,
               e.valid ? 1.0 : 0.0, update_us});
}

void WriteTrajectoryCsv(const std::filesystem::path& path,
                        const std::vector<LocalizeRecord>& records, const LocalizeTrace& trace) {
  Require(trace.estimates.size() == records.size(),
          "WriteTrajectoryCsv: the trace and the records differ in length");
  TrajectoryCsvWriter w(path);
  for (size_t i = 0; i < records.size(); ++i) {
    w.Add(records[i], trace.estimates[i], i < trace.update_us.size() ? trace.update_us[i] : kNaN);
  }
  w.Commit();
}

// ---------------------------------------------------------------------------

io::ViewHeader LocalizeViewRecorder::Header(const std::string& title, const LaserOptions& laser,
                                            const std::string& method,
                                            std::vector<std::pair<std::string, std::string>> info) {
  io::ViewHeader h;
  h.title = title;
  io::ViewAgent robot;
  robot.methods = {method};
  robot.laser = laser;
  h.agents = {robot};
  h.info = std::move(info);
  return h;
}

LocalizeViewRecorder::LocalizeViewRecorder(const std::filesystem::path& dir,
                                           const std::string& title, const World& world,
                                           const LaserOptions& laser,
                                           const std::vector<LocalizeRecord>& records,
                                           const std::string& method, PoseMeasurementSource* source,
                                           std::vector<std::pair<std::string, std::string>> info,
                                           const io::RunViewOptions& options,
                                           const std::string& stem)
    : records_(&records),
      source_(source),
      options_(options),
      recorder_(dir, stem, Header(title, laser, method, std::move(info)), world, records.size(),
                options) {
  if (!records.empty()) {
    const Pose2D start = records.front().truth.value_or(records.front().odometry_pose);
    odometry_anchor_ = start * records.front().odometry_pose.inverse();
  }
}

LocalizeViewRecorder::LocalizeViewRecorder(
    const std::filesystem::path& dir, const std::string& title, const World& world,
    const LaserOptions& laser, size_t count, const LocalizeRecord& first, const std::string& method,
    PoseMeasurementSource* source, std::vector<std::pair<std::string, std::string>> info,
    const io::RunViewOptions& options, const std::string& stem)
    : source_(source),
      options_(options),
      recorder_(dir, stem, Header(title, laser, method, std::move(info)), world, count, options) {
  const Pose2D start = first.truth.value_or(first.odometry_pose);
  odometry_anchor_ = start * first.odometry_pose.inverse();
}

LocalizeObserver LocalizeViewRecorder::Observer() {
  return [this](size_t i, const Localizer& loc, const PoseEstimate& e) {
    Observe(i, (*records_)[i], loc, e);
  };
}

void LocalizeViewRecorder::Observe(size_t i, const LocalizeRecord& r, const Localizer& loc,
                                   const PoseEstimate& e) {
  if (!recorder_.Wants(i)) return;
  io::ViewFrame f;
  f.time = r.time;
  f.index = i;
  io::ViewAgentFrame a;
  a.truth = r.truth;
  a.odometry = odometry_anchor_ * r.odometry_pose;
  a.ranges = r.scan.ranges;
  io::ViewEstimate ve;
  ve.valid = e.valid;
  ve.pose = e.pose;
  ve.confidence = e.confidence;
  ve.particles = io::SampleParticles(loc, options_.max_particles);
  if (source_ != nullptr) ve.candidates = io::Candidates(*source_, r.scan, options_.max_candidates);
  a.estimates = {std::move(ve)};
  f.agents = {std::move(a)};
  recorder_.Add(f);
}

// ---------------------------------------------------------------------------

namespace {

bool HasLogSuffix(const std::string& s) {
  for (const char* suffix : {".log", ".log.gz", ".clf", ".clf.gz", ".gz"}) {
    const std::string x(suffix);
    if (s.size() >= x.size() && s.compare(s.size() - x.size(), x.size(), x) == 0) return true;
  }
  return false;
}

}  // namespace

ModelSource ModelSourceFromLog(const io::CarmenLog& log, const std::string& source,
                               const std::optional<LaserOptions>& laser) {
  ModelSource out;
  out.name = source;
  const std::vector<PosedScan> scans =
      io::PosedScansFromCarmen(log, source, io::MapPoseSource::kAuto);
  KnownPoseMapperOptions mo;
  mo.resolution = 0.05;
  mo.max_range = kLogMapMaxRange;
  out.grid = BuildKnownPoseMap(scans, mo).grid;
  LaserOptions base;
  base.range_noise_stddev = 0.03;
  out.laser = LaserFromCarmen(log, base, source);
  if (laser) {
    const LaserOptions& l = *laser;
    Require(l.beams == out.laser.beams && std::abs(l.fov - out.laser.fov) < 1e-4,
            source + ": the log's laser has " + std::to_string(out.laser.beams) + " beams over " +
                std::to_string(RadToDeg(out.laser.fov)) + " deg, the laser given has " +
                std::to_string(l.beams) + " over " + std::to_string(RadToDeg(l.fov)) + " deg");
  }
  out.from_log = true;
  return out;
}

ModelSource LoadModelSource(const std::string& source, const std::optional<LaserOptions>& laser) {
  std::error_code ec;
  if (HasLogSuffix(source) && std::filesystem::is_regular_file(source, ec)) {
    io::CarmenReadOptions ro;
    ro.skip_bad_lines = true;
    return ModelSourceFromLog(io::ReadCarmenLog(source, ro), source, laser);
  }
  ModelSource out;
  out.name = source;
  const WorldSpec spec = io::LoadWorld(source);
  out.grid = spec.world.grid;
  out.laser = laser.value_or(spec.laser);
  return out;
}

}  // namespace annloc
