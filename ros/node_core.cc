// node_core.h on annloc's localizers (C++20; no ROS here).
#include "ros/node_core.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/common/random.h"
#include "annloc/experiments/grid_experiment.h"
#include "annloc/experiments/localize_run.h"
#include "annloc/io/map_server.h"
#include "annloc/io/model_io.h"
#include "annloc/learned/localization_model.h"
#include "annloc/learned/metrics.h"
#include "annloc/learned/responsible_nets.h"
#include "annloc/localization/factory.h"
#include "annloc/localization/hybrid.h"
#include "annloc/localization/mcl.h"
#include "annloc/localization/sensor_model.h"
#include "annloc/sensor/laser.h"
#include "annloc/sim/world_spec.h"
#include "annloc/world/distance_map.h"

namespace annloc::node {
namespace {

// ROS occupancy (percent) -> cell state, with map_server's default
// thresholds (free_thresh 0.196, occupied_thresh 0.65).
CellState StateOf(int8_t v) {
  if (v < 0) return CellState::kUnknown;
  if (v >= 65) return CellState::kOccupied;
  if (v <= 19) return CellState::kFree;
  return CellState::kUnknown;
}

Eigen::Matrix3d ToEigen(const Covariance& c) {
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) m(r, k) = c[static_cast<size_t>(3 * r + k)];
  }
  return m;
}

Pose ToPose(const Pose2D& p) { return {p.x, p.y, p.theta}; }

void RequireParam(bool ok, const std::string& name, const std::string& what) {
  if (!ok) throw InputError("parameter '~" + name + "' " + what);
}

// Records the candidates a PoseMeasurementSource gives, for ~candidates.
class RecordingSource : public PoseMeasurementSource {
 public:
  explicit RecordingSource(PoseMeasurementSource* inner) : inner_(inner) {}
  std::optional<PoseEstimate> Measure(const LaserScan& scan) override {
    asked_ = true;
    std::optional<PoseEstimate> z = inner_->Measure(scan);
    last_.clear();
    if (z) last_.push_back(z->pose);
    return z;
  }
  std::vector<PoseEstimate> Hypotheses(const LaserScan& scan) override {
    asked_ = true;
    std::vector<PoseEstimate> h = inner_->Hypotheses(scan);
    last_.clear();
    for (const PoseEstimate& e : h) last_.push_back(e.pose);
    return h;
  }
  // Whether the source was asked since the last call, and its answers.
  bool TakeAsked() {
    const bool a = asked_;
    asked_ = false;
    return a;
  }
  const std::vector<Pose2D>& last() const { return last_; }

 private:
  PoseMeasurementSource* inner_;
  bool asked_ = false;
  std::vector<Pose2D> last_;
};

std::string Geometry(const LaserScan& s) {
  char buf[160];
  std::snprintf(buf, sizeof(buf), "%zu beams from %.3f deg every %.4f deg, range max %.2f m",
                s.ranges.size(), RadToDeg(s.angle_min), RadToDeg(s.angle_increment), s.max_range);
  return buf;
}

class CoreImpl : public Core {
 public:
  CoreImpl(const Params& p, OccupancyGrid grid, std::unique_ptr<LocalizationModel> model)
      : params_(p), grid_(std::move(grid)), model_(std::move(model)) {
    MclOptions m;
    m.min_particles = p.min_particles;
    m.max_particles = p.max_particles;
    m.global_particles = p.global_particles;
    m.kld_err = p.kld_err;
    m.kld_z = p.kld_z;
    m.update_min_d = p.update_min_d;
    m.update_min_a = p.update_min_a;
    m.resample_interval = p.resample_interval;
    m.recovery_alpha_slow = p.recovery_alpha_slow;
    m.recovery_alpha_fast = p.recovery_alpha_fast;
    m.sensor.max_beams = p.laser_max_beams;
    m.sensor.z_hit = p.laser_z_hit;
    m.sensor.z_rand = p.laser_z_rand;
    m.sensor.sigma_hit = p.laser_sigma_hit;
    m.sensor.max_distance = p.laser_likelihood_max_dist;
    m.motion = {p.odom_alpha1, p.odom_alpha2, p.odom_alpha3, p.odom_alpha4};
    m.seed = p.seed;
    options_.mcl = m;
    // The hybrid's filter: the same settings (its own defaults only where
    // amcl has no parameter).
    options_.hybrid.mcl = m;
    options_.mcl.Validate();
    options_.hybrid.Validate();
    have_map_ = grid_.width() > 0;
    if (have_map_) dmap_ = std::make_shared<const DistanceMap>(grid_, m.sensor.max_distance);
    method_ = p.method;
  }

  void SetPose(const Pose& pose, const Covariance& cov) override {
    const Eigen::Matrix3d c = ToEigen(cov);
    CheckCovariance(c, "initialpose covariance");
    pending_pose_ = Pose2D{pose.x, pose.y, pose.theta};
    pending_cov_ = c;
    pending_global_ = false;
    if (loc_) ApplyPending();
  }

  void GlobalLocalization() override {
    pending_pose_.reset();
    pending_global_ = true;
    if (loc_) ApplyPending();
  }

  void RequestNoMotionUpdate() override {
    if (auto* m = dynamic_cast<MclLocalizer*>(loc_.get())) m->ForceUpdate();
    force_pending_ = !loc_;
  }

  Estimate Update(const Pose& odom, const Scan& in, const Pose& mount,
                  std::string* error) override {
    LaserScan scan = ToScan(in);
    const Pose2D mount2{mount.x, mount.y, mount.theta};
    if (!loc_) {
      Build(scan, mount2, method_, error);
    } else if (!SameGeometry(scan, mount2)) {
      const std::string msg = "scan geometry (" + Geometry(scan) + ") does not match the " +
                              method_ + " localizer's laser (" + Geometry(geometry_) +
                              "); continuing with MCL alone on the new geometry";
      if (error) *error = msg;
      fallback_ = msg;
      const PoseEstimate last = loc_->Update({odom_prev_, odom_prev_}, Reexpress(geometry_));
      Build(scan, mount2, "mcl", nullptr);
      if (last.valid) {
        pending_pose_ = last.pose;
        pending_cov_ = last.covariance + Eigen::Matrix3d::Identity() * 1e-4;
        ApplyPending();
      }
    }
    const Pose2D o{odom.x, odom.y, odom.theta};
    // A scan older than the last one: the clock jumped back (a bag played
    // again, a restarted simulation), so the odometry starts anew.
    if (have_odom_ && in.stamp < stamp_prev_) have_odom_ = false;
    const OdometryPair pair{have_odom_ ? odom_prev_ : o, o};
    odom_prev_ = o;
    stamp_prev_ = in.stamp;
    have_odom_ = true;
    if (auto* seq = dynamic_cast<SequenceLocalizer*>(loc_.get())) seq->SetTime(in.stamp);
    const double t0 = ThreadCpuMicros();
    const PoseEstimate e = loc_->Update(pair, Reexpress(scan));
    status_.update_ms = (ThreadCpuMicros() - t0) / 1000.0;
    ++status_.updates;
    status_.network_asked = recorder_ && recorder_->TakeAsked();
    if (const auto* m = dynamic_cast<const MclLocalizer*>(loc_.get())) {
      status_.filter_updated = m->stats().filter_updated;
      status_.particles = m->particles().size();
    } else {
      status_.filter_updated = true;
      status_.particles = 0;
    }
    CheckFit();
    if (const auto* h = dynamic_cast<const HybridLocalizer*>(loc_.get())) {
      status_.network_measurements = h->hybrid_stats().measurements;
      status_.network_injections = h->hybrid_stats().injections;
    }
    estimate_ = e;
    return estimate();
  }

  Estimate estimate() const override {
    Estimate out;
    out.valid = estimate_.valid;
    out.pose = ToPose(estimate_.pose);
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) {
        out.covariance[static_cast<size_t>(3 * r + k)] = estimate_.covariance(r, k);
      }
    }
    out.confidence = estimate_.confidence;
    return out;
  }

  std::vector<Pose> Particles() const override {
    std::vector<Pose> out;
    if (const auto* m = dynamic_cast<const MclLocalizer*>(loc_.get())) {
      out.reserve(m->particles().size());
      for (const Pose2D& p : m->particles()) out.push_back(ToPose(p));
    }
    return out;
  }

  std::vector<Pose> Candidates() const override {
    std::vector<Pose> out;
    if (recorder_) {
      for (const Pose2D& p : recorder_->last()) out.push_back(ToPose(p));
    } else if (loc_ && loc_->name() == "sequence" && estimate_.valid) {
      out.push_back(ToPose(estimate_.pose));  // the vote's answer
    }
    return out;
  }

  Status status() const override {
    Status s = status_;
    s.method = loc_ ? loc_->name() : method_;
    s.fallback = fallback_;
    s.model = model_ ? params_.model : "";
    return s;
  }

 private:
  LaserScan ToScan(const Scan& in) const {
    LaserScan s;
    s.angle_min = in.angle_min;
    s.angle_increment = in.angle_increment;
    const double max_r = params_.laser_max_range > 0 ? params_.laser_max_range : in.range_max;
    const double min_r = params_.laser_min_range >= 0 ? params_.laser_min_range : in.range_min;
    s.max_range = max_r;
    s.min_range = std::clamp(min_r, 0.0, 0.5 * max_r);
    s.ranges.resize(in.ranges.size());
    const float fmax = static_cast<float>(max_r);
    for (size_t i = 0; i < in.ranges.size(); ++i) {
      const float r = in.ranges[i];
      const bool ok = std::isfinite(r) && r >= in.range_min && r <= in.range_max && r < fmax &&
                      r >= static_cast<float>(s.min_range);
      s.ranges[i] = ok ? r : fmax;
    }
    return s;
  }

  bool SameGeometry(const LaserScan& s, const Pose2D& mount) const {
    return s.ranges.size() == geometry_.ranges.size() &&
           std::abs(s.angle_min - geometry_.angle_min) < 1e-6 &&
           std::abs(s.angle_increment - geometry_.angle_increment) < 1e-7 &&
           std::abs(s.max_range - geometry_.max_range) < 1e-6 && Distance(mount, mount_) < 1e-6 &&
           std::abs(NormalizeAngle(mount.theta - mount_.theta)) < 1e-6;
  }

  // 'scan' in the frame of laser_ (LaserForScan turns the mount so that the
  // laser's beams are symmetric about its x axis).
  LaserScan Reexpress(const LaserScan& scan) const {
    LaserScan s = scan;
    s.angle_min = laser_.angle_min();
    s.angle_increment = laser_.angle_increment();
    s.max_range = laser_.max_range;
    s.min_range = laser_.min_range;
    return s;
  }

  // The localizer for 'method' on this laser. A model whose laser differs
  // from the scan's: MCL instead, and 'error' (if set) says why.
  void Build(const LaserScan& scan, const Pose2D& mount, std::string method, std::string* error) {
    Require(scan.ranges.size() >= 2 && scan.angle_increment > 0 && scan.max_range > 0,
            "scan: " + Geometry(scan) + " is not a usable laser");
    geometry_ = scan;
    mount_ = mount;
    laser_ = LaserForScan(scan, 0.01, 0.0);
    laser_.mount = mount * laser_.mount;
    {
      const SensorModelOptions& so = options_.mcl.sensor;
      perfect_fit_ =
          std::pow(LikelihoodFieldBeamProbability(0.0, so, laser_.max_range), so.exponent);
    }
    if (method != "mcl" && model_) {
      try {
        CheckModelLaser(*model_, laser_, params_.model, "the scans");
        model_->laser.max_range = laser_.max_range;
      } catch (const InputError& e) {
        fallback_ = std::string(e.what()) + "; continuing with MCL alone";
        if (error) *error = fallback_;
        method = "mcl";
      }
    }
    Require(have_map_ || MapFreeMethod(method),
            "no map to run " + method + " on (give ~map_file or publish map)");
    const bool nets = method == "hybrid" || method == "ann";
    if (nets && !model_ && !nets_) TrainNets();
    if (nets && model_ && !ensemble_) {
      ensemble_ = std::make_unique<ResponsibleEnsembleSource>(model_->members, model_->stddev_xy_m,
                                                              model_->stddev_theta_rad);
    }
    PoseMeasurementSource* src = nullptr;
    if (nets) {
      recorder_.emplace(model_ ? static_cast<PoseMeasurementSource*>(ensemble_.get())
                               : static_cast<PoseMeasurementSource*>(source_.get()));
      src = &*recorder_;
    } else {
      recorder_.reset();
    }
    const size_t bytes = model_ ? model_->ByteSize() : nets_ ? nets_->ByteSize() : 0;
    if (method == "sequence") {
      loc_ = std::make_unique<SequenceLocalizer>(*model_, have_map_ ? &grid_ : nullptr);
    } else {
      loc_ = MakeMethod(method, grid_, laser_, options_, params_.seed, src, dmap_, bytes);
    }
    if (!pending_pose_ && !pending_global_) pending_global_ = true;
    ApplyPending();
    if (force_pending_) RequestNoMotionUpdate();
    force_pending_ = false;
  }

  // The relocalization check (Params::relocalize_fit): after a filter
  // update, the per-beam likelihood of the scan (MclStats::w_avg, the
  // particles' average, as augmented MCL's) as a share of a perfect fit's
  // (every beam endpoint on an obstacle); relocalize_updates updates in a
  // row below relocalize_fit restart the filter as global_localization does
  // (the hybrid's networks then propose). Unlike amcl's w_fast / w_slow, the
  // level is absolute, so a wrong tracking start, after which both averages
  // begin at the wrong place's likelihood, is caught too.
  void CheckFit() {
    auto* m = dynamic_cast<MclLocalizer*>(loc_.get());
    if (!m || !m->stats().filter_updated) return;
    status_.scan_fit = m->stats().w_avg / perfect_fit_;
    if (params_.relocalize_fit <= 0) return;
    misfit_run_ = status_.scan_fit < params_.relocalize_fit ? misfit_run_ + 1 : 0;
    if (misfit_run_ < params_.relocalize_updates) return;
    misfit_run_ = 0;
    loc_->ResetGlobal();
    ++status_.relocalizations;
  }

  void ApplyPending() {
    misfit_run_ = 0;
    if (pending_pose_) {
      loc_->Reset(*pending_pose_, pending_cov_);
    } else if (pending_global_) {
      loc_->ResetGlobal();
    }
    pending_pose_.reset();
    pending_global_ = false;
  }

  // Responsible networks trained on scans simulated in the map with this
  // laser (as `annloc localize` trains them without --net).
  void TrainNets() {
    const auto t0 = std::chrono::steady_clock::now();
    WorldSpec spec;
    spec.world.name = "map";
    spec.world.grid = grid_;
    spec.laser = laser_;
    spec.source = "map";
    LatticeOptions lo;
    lo.spacing_m = params_.net_spacing;
    lo.headings = 8;
    lo.max_points = params_.net_max_poses;
    ResponsibleNetsOptions o;
    o.split.regions = params_.net_regions;
    o.region_net.hidden = {32};
    o.region_net.trainer.max_epochs = 150;
    o.classifier.trainer.max_epochs = 100;
    o.seed = DeriveSeed(params_.seed, 2);
    nets_.emplace(ResponsibleNets::Train(CollectLattice(spec, lo, DeriveSeed(params_.seed, 1)), o));
    const Dataset test = CollectTestPoses(spec, 100, 0.1, DeriveSeed(params_.seed, 3));
    const PoseErrors err = EvaluateNets(*nets_, test);
    const ErrorStats pe = Summarize(err.position_m), he = Summarize(err.heading_deg);
    const double sxy = std::max(0.05, std::isfinite(pe.median) ? pe.median : 1.0);
    const double sth = DegToRad(std::max(2.0, std::isfinite(he.median) ? he.median : 30.0));
    source_ = std::make_unique<ResponsibleNetsSource>(*nets_, sxy, sth);
    status_.network_train_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }

  Params params_;
  OccupancyGrid grid_;
  LocalizerOptions options_;
  std::shared_ptr<const DistanceMap> dmap_;
  std::string method_;
  std::string fallback_;
  bool have_map_ = false;
  std::unique_ptr<LocalizationModel> model_;
  std::unique_ptr<ResponsibleEnsembleSource> ensemble_;
  std::optional<ResponsibleNets> nets_;
  std::unique_ptr<ResponsibleNetsSource> source_;
  std::optional<RecordingSource> recorder_;
  std::unique_ptr<Localizer> loc_;
  LaserScan geometry_;
  Pose2D mount_;
  LaserOptions laser_;
  std::optional<Pose2D> pending_pose_;
  Eigen::Matrix3d pending_cov_ = Eigen::Matrix3d::Identity();
  bool pending_global_ = false;
  bool force_pending_ = false;
  double perfect_fit_ = 1.0;  // per-beam likelihood of a perfect fit (CheckFit)
  int misfit_run_ = 0;        // filter updates in a row below relocalize_fit
  Pose2D odom_prev_;
  bool have_odom_ = false;
  double stamp_prev_ = 0.0;  // s, the last scan's
  PoseEstimate estimate_;
  Status status_;
};

}  // namespace

Grid LoadMapFile(const std::string& yaml_path) {
  const OccupancyGrid g = io::LoadMapServer(yaml_path);
  Grid out;
  out.width = g.width();
  out.height = g.height();
  out.resolution = g.resolution();
  out.origin = ToPose(g.origin());
  out.data.resize(g.states().size());
  for (size_t i = 0; i < out.data.size(); ++i) {
    const CellState c = g.states()[i];
    out.data[i] = c == CellState::kFree ? 0 : c == CellState::kOccupied ? 100 : -1;
  }
  return out;
}

std::vector<std::string> NodeMethods() { return {"hybrid", "mcl", "ann", "sequence"}; }

bool MapFreeMethod(const std::string& method) { return method == "ann" || method == "sequence"; }

std::unique_ptr<Core> Core::Create(const Params& p, const Grid& g) {
  const std::vector<std::string> methods = NodeMethods();
  RequireParam(std::find(methods.begin(), methods.end(), p.method) != methods.end(), "method",
               "is '" + p.method + "' (valid: hybrid, mcl, ann, sequence)");
  RequireParam(p.method != "sequence" || !p.model.empty(), "method",
               "'sequence' needs a model (~model, a directory written by `annloc train`)");
  RequireParam(p.min_particles >= 1, "min_particles", "must be >= 1");
  RequireParam(p.max_particles >= p.min_particles && p.max_particles <= 10000000, "max_particles",
               "must be in [min_particles, 10^7]");
  RequireParam(p.kld_err > 0, "kld_err", "must be > 0");
  RequireParam(p.kld_z > 0, "kld_z", "must be > 0");
  RequireParam(p.update_min_d >= 0, "update_min_d", "must be >= 0");
  RequireParam(p.update_min_a >= 0, "update_min_a", "must be >= 0");
  RequireParam(p.resample_interval >= 1, "resample_interval", "must be >= 1");
  RequireParam(p.recovery_alpha_slow >= 0 && p.recovery_alpha_fast <= 1 &&
                   (p.recovery_alpha_slow < p.recovery_alpha_fast ||
                    (p.recovery_alpha_slow == 0 && p.recovery_alpha_fast == 0)),
               "recovery_alpha_slow",
               "and ~recovery_alpha_fast must satisfy 0 <= slow < fast <= 1 "
               "(or both 0)");
  RequireParam(p.laser_max_beams >= 1, "laser_max_beams", "must be >= 1");
  RequireParam(p.laser_z_hit > 0 && p.laser_z_hit <= 1, "laser_z_hit", "must be in (0, 1]");
  RequireParam(p.laser_z_rand >= 0 && p.laser_z_rand <= 1, "laser_z_rand", "must be in [0, 1]");
  RequireParam(p.laser_sigma_hit > 0, "laser_sigma_hit", "must be > 0");
  RequireParam(p.laser_likelihood_max_dist > 0, "laser_likelihood_max_dist", "must be > 0");
  RequireParam(p.odom_alpha1 >= 0, "odom_alpha1", "must be >= 0");
  RequireParam(p.odom_alpha2 >= 0, "odom_alpha2", "must be >= 0");
  RequireParam(p.odom_alpha3 >= 0, "odom_alpha3", "must be >= 0");
  RequireParam(p.odom_alpha4 >= 0, "odom_alpha4", "must be >= 0");
  RequireParam(p.global_particles == 0 || p.global_particles >= p.min_particles, "global_particles",
               "must be 0 or >= min_particles");
  RequireParam(std::isfinite(p.relocalize_fit) && p.relocalize_fit >= 0 && p.relocalize_fit < 1,
               "relocalize_fit", "must be in [0, 1)");
  RequireParam(p.relocalize_updates >= 1 && p.relocalize_updates <= 1000, "relocalize_updates",
               "must be in [1, 1000]");
  RequireParam(p.net_regions >= 1, "net_regions", "must be >= 1");
  RequireParam(p.net_spacing > 0, "net_spacing", "must be > 0");
  RequireParam(p.net_max_poses >= 10, "net_max_poses", "must be >= 10");
  std::unique_ptr<LocalizationModel> model;
  std::optional<OccupancyGrid> model_map;
  if (!p.model.empty()) {
    try {
      io::LoadedModel loaded = io::ReadModel(p.model);
      model = std::make_unique<LocalizationModel>(std::move(loaded.model));
      model_map = std::move(loaded.map);
    } catch (const InputError& e) {
      throw InputError("parameter '~model': " + std::string(e.what()));
    }
  }
  OccupancyGrid grid;
  if (g.width == 0 && g.height == 0 && g.data.empty() && model && MapFreeMethod(p.method)) {
    // Map-free on a model: its own map, if any, for the MCL fallback.
    if (model_map) grid = std::move(*model_map);
  } else {
    Require(g.width > 0 && g.height > 0 && g.resolution > 0 &&
                g.data.size() == static_cast<size_t>(g.width) * static_cast<size_t>(g.height),
            "map: " + std::to_string(g.width) + " x " + std::to_string(g.height) + " cells at " +
                std::to_string(g.resolution) + " m with " + std::to_string(g.data.size()) +
                " values is not a usable grid");
    grid = OccupancyGrid(g.width, g.height, g.resolution,
                         Pose2D{g.origin.x, g.origin.y, g.origin.theta});
    for (int y = 0; y < g.height; ++y) {
      for (int x = 0; x < g.width; ++x) {
        const int8_t v = g.data[static_cast<size_t>(y) * g.width + x];
        grid.Set({x, y}, StateOf(v), v);
      }
    }
    Require(grid.CountState(CellState::kFree) > 0, "map: no free cell");
    if (model) {
      const std::string here = IdentifyMap(grid).hash;
      RequireParam(p.allow_other_map || here == model->map.hash, "model",
                   "'" + p.model + "' was trained on map " + model->map.hash +
                       ", the map given is map " + here + " (~allow_other_map to run anyway)");
    }
  }
  return std::make_unique<CoreImpl>(p, std::move(grid), std::move(model));
}

}  // namespace annloc::node
