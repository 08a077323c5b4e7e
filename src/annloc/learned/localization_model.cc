#include "annloc/learned/localization_model.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <utility>

#include "annloc/common/error.h"
#include "annloc/common/hash.h"
#include "annloc/common/parallel.h"
#include "annloc/common/progress.h"
#include "annloc/common/random.h"
#include "annloc/learned/scan_net.h"
#include "annloc/sensor/ray_caster.h"
#include "annloc/sim/world_spec.h"
#include "annloc/version.h"
#include "annloc/world/distance_map.h"

namespace annloc {

MapIdentity IdentifyMap(const OccupancyGrid& grid) {
  MapIdentity id;
  id.resolution = grid.resolution();
  id.origin = grid.origin();
  id.width = grid.width();
  id.height = grid.height();
  Fnv1a64 h;
  h.UpdateU64(static_cast<uint64_t>(id.width));
  h.UpdateU64(static_cast<uint64_t>(id.height));
  // Micrometres, nanometres and microradians: what a map_server YAML keeps.
  h.UpdateU64(static_cast<uint64_t>(std::llround(id.resolution * 1e9)));
  h.UpdateU64(static_cast<uint64_t>(std::llround(id.origin.x * 1e6)));
  h.UpdateU64(static_cast<uint64_t>(std::llround(id.origin.y * 1e6)));
  h.UpdateU64(static_cast<uint64_t>(std::llround(id.origin.theta * 1e6)));
  for (int y = 0; y < grid.height(); ++y) {
    for (int x = 0; x < grid.width(); ++x) {
      const unsigned char s = static_cast<unsigned char>(grid.state(x, y));
      h.Update(&s, 1);
    }
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "fnv1a64:%016llx", static_cast<unsigned long long>(h.value()));
  id.hash = buf;
  return id;
}

ScanFeatures EncodingForLaser(const LaserOptions& laser) {
  const bool full_circle = std::abs(laser.fov - 2 * kPi) < 1e-9;
  return full_circle ? ScanFeatures::kAlignedFourier : ScanFeatures::kWallAligned;
}

LaserOptions ModelLaserPreset(const std::string& name) {
  LaserOptions o;
  o.range_noise_stddev = 0.03;
  if (name == "sick-lms-1deg" || name == "sick-lms-0.5deg") {
    o.fov = kPi;
    o.beams = name == "sick-lms-1deg" ? 181 : 361;
    o.max_range = 50.0;
    return o;
  }
  if (name == "hokuyo-utm30lx") {
    o.fov = DegToRad(270.0);
    o.beams = 1081;
    o.min_range = 0.1;
    o.max_range = 30.0;
    return o;
  }
  if (name == "scan360") {
    o.fov = 2 * kPi;
    o.beams = 360;
    o.max_range = 8.0;
    return o;
  }
  std::string list;
  for (const std::string& n : ModelLaserPresetNames()) list += (list.empty() ? "" : ", ") + n;
  throw InputError("--laser: unknown laser '" + name + "' (valid: " + list + ")");
}

std::vector<std::string> ModelLaserPresetNames() {
  return {"sick-lms-1deg", "sick-lms-0.5deg", "hokuyo-utm30lx", "scan360"};
}

ModelTrainingOptions ModelTrainingOptions::Quick() {
  ModelTrainingOptions o;
  o.poses = 1500;
  o.members = 1;
  o.regions = 4;
  o.sequence_regions = 8;
  o.profile_positions = 3000;
  o.profile.split.regions = 8;
  o.profile.net.trainer.max_epochs = 20;
  o.profile.net.hidden = {16, 16};
  o.quick = true;
  return o;
}

void ModelTrainingOptions::Validate() const {
  Require(poses >= 100 && poses <= 10000000, "train: 'poses' must be in [100, 1e7]");
  Require(clearance_m >= 0 && clearance_m <= 5, "train: 'clearance_m' must be in [0, 5]");
  Require(noise_stddev_m >= 0 && noise_stddev_m <= 1, "train: 'noise_stddev_m' must be in [0, 1]");
  Require(network_max_range_m > 0 && network_max_range_m <= 200,
          "train: 'network_max_range_m' must be in (0, 200]");
  Require(members >= 1 && members <= 16, "train: 'members' must be in [1, 16]");
  Require(regions >= 1 && regions <= kMaxRegions, "train: 'regions' must be in [1, 256]");
  Require(sequence_regions >= 1 && sequence_regions <= kMaxRegions,
          "train: 'sequence_regions' must be in [1, 256]");
  Require(profile_positions >= 100 && profile_positions <= 10000000,
          "train: 'profile_positions' must be in [100, 1e7]");
  Require(threads >= 1 && threads <= 256, "train: 'threads' must be in [1, 256]");
  profile.Validate();
  occlusion.Validate();
}

size_t LocalizationModel::ByteSize() const {
  size_t b = 0;
  for (const ResponsibleNets& m : members) b += m.ByteSize();
  for (const ResponsibleNets& m : sequence_members) b += m.ByteSize();
  if (profile) {
    for (int k = 0; k < profile->split().size(); ++k) b += profile->region_network(k).ByteSize();
  }
  return b;
}

CandidateCheck LocalizationModel::Check() const {
  if (!profile) return {};
  return [this](const Pose2D& pose, std::span<const float> ranges) {
    return profile->Check(pose, ranges, laser, check_tolerance_m, check_stride);
  };
}

SequenceVoteOptions ModelSequenceDefaults() {
  SequenceVoteOptions s;
  s.jump_cost_per_m = 1.5;
  s.check_weight = 20.0;
  s.refine_evaluations = 48;
  s.carry = 8;
  return s;
}

namespace {

double MedianOf(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

ResponsibleNetsOptions ModelMemberOptions(const LaserOptions& laser, bool quick, int regions) {
  // The same networks for every field of view; a full circle reads the
  // aligned DFT instead of the wall-aligned ring.
  ResponsibleNetsOptions d = WallAlignedNets(quick, regions);
  d.features = EncodingForLaser(laser);
  return d;
}

LocalizationModel TrainModel(const OccupancyGrid& grid, const LaserOptions& laser,
                             const ModelTrainingOptions& options, const std::string& source) {
  options.Validate();
  laser.Validate();
  const auto t0 = std::chrono::steady_clock::now();
  LocalizationModel m;
  m.laser = laser;
  m.laser.range_noise_stddev = options.noise_stddev_m;
  m.laser.dropout_probability = 0.0;
  m.map = IdentifyMap(grid);
  m.encoding = EncodingForLaser(laser);
  m.sequence = ModelSequenceDefaults();
  const uint64_t seed = options.seed;
  Progress progress("train", 5);
  progress.Update(0, "free space");

  // Poses where a robot can stand.
  const DistanceMap clearance(grid, options.clearance_m + grid.resolution(), true);
  std::vector<CellIndex> free;
  for (int y = 0; y < grid.height(); ++y) {
    for (int x = 0; x < grid.width(); ++x) {
      if (grid.state(x, y) == CellState::kFree && clearance.At({x, y}) >= options.clearance_m) {
        free.push_back({x, y});
      }
    }
  }
  Require(!free.empty(), "train: the map has no free cell with " +
                             std::to_string(options.clearance_m) + " m clearance");
  const auto free_poses = [&](int count, Rng& rng) {
    std::vector<Pose2D> poses;
    const double half = 0.5 * grid.resolution();
    for (int k = 0; k < count; ++k) {
      const Eigen::Vector2d c = grid.CellCenter(free[UniformIndex(rng, free.size())]);
      poses.push_back({c.x() + Uniform(rng, -half, half), c.y() + Uniform(rng, -half, half),
                       Uniform(rng, -kPi, kPi)});
    }
    return poses;
  };
  WorldSpec world;
  world.source = source;
  world.world.name = source;
  world.world.grid = grid;
  world.laser = m.laser;
  const double net_range = std::min(laser.max_range, options.network_max_range_m);

  // The responsible networks' scans.
  progress.Update(1, "simulating scans");
  Rng pose_rng(DeriveSeed(seed, 1));
  Dataset train = ScanPoses(world, free_poses(options.poses, pose_rng), true, DeriveSeed(seed, 2));
  AugmentOcclusions(train, options.occlusion, options.noise_stddev_m, DeriveSeed(seed, 8));
  train.meta.laser.max_range = net_range;

  const ResponsibleNetsOptions base = ModelMemberOptions(laser, options.quick, options.regions);
  const auto train_members = [&](int regions, uint64_t seed_base) {
    std::vector<std::optional<ResponsibleNets>> trained(options.members);
    ParallelFor(options.members, options.threads, [&](int k) {
      ResponsibleNetsOptions o = base;
      o.split.regions = regions;
      o.seed = DeriveSeed(DeriveSeed(seed, 3), seed_base + static_cast<uint64_t>(k));
      o.threads = options.members == 1 ? options.threads : 1;
      trained[k] = ResponsibleNets::Train(train, o);
    });
    std::vector<ResponsibleNets> out;
    for (std::optional<ResponsibleNets>& t : trained) out.push_back(std::move(*t));
    return out;
  };
  progress.Update(1, "per-scan ensemble");
  m.members = train_members(options.regions, 0);
  if (options.sequence_regions != options.regions) {
    progress.Update(2, "sequence ensemble");
    m.sequence_members = train_members(options.sequence_regions, 1000);
  }

  // The range-profile check: ray casts at free positions.
  progress.Update(3, "range-profile check");
  {
    RangeProfileNetsOptions po = options.profile;
    po.max_range = net_range;
    po.seed = DeriveSeed(seed, 4);
    po.threads = options.threads;
    Rng rng(DeriveSeed(seed, 5));
    std::vector<Eigen::Vector2d> positions;
    for (const Pose2D& p : free_poses(options.profile_positions, rng)) {
      positions.push_back(p.translation());
    }
    const RayCaster caster(grid);
    std::vector<std::vector<float>> profiles(positions.size(), std::vector<float>(po.bearings));
    ParallelFor(static_cast<int>(positions.size()), options.threads, [&](int i) {
      for (int j = 0; j < po.bearings; ++j) {
        profiles[i][j] =
            static_cast<float>(caster.Cast(positions[i], 2 * kPi * j / po.bearings, net_range));
      }
    });
    m.profile = RangeProfileNets::Train(positions, profiles, po);
  }

  // Measurement noise of the per-scan ensemble on held-out simulated scans.
  progress.Update(4, "validation");
  const int validation = options.quick ? 50 : 300;
  {
    Rng rng(DeriveSeed(seed, 6));
    const Dataset val = ScanPoses(world, free_poses(validation, rng), true, DeriveSeed(seed, 7));
    std::vector<double> ep, eh;
    for (const Sample& s : val.samples) {
      const EnsembleEstimate e = EstimateByEnsemble(m.members, s.ranges);
      ep.push_back(Distance(e.pose, s.pose));
      eh.push_back(std::abs(RadToDeg(NormalizeAngle(e.pose.theta - s.pose.theta))));
    }
    m.stddev_xy_m = std::max(0.3, MedianOf(ep));
    m.stddev_theta_rad = DegToRad(std::max(5.0, MedianOf(eh)));
  }
  progress.Update(5);
  progress.Finish();

  m.provenance.seed = seed;
  m.provenance.poses = options.poses;
  m.provenance.profile_positions = options.profile_positions;
  m.provenance.validation_poses = validation;
  m.provenance.threads = options.threads;
  m.provenance.annloc_version = ANNLOC_VERSION;
  m.provenance.source = source;
  m.provenance.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return m;
}

LocalizerOptions ProductLocalizerOptions() {
  LocalizerOptions lo;
  MclOptions mcl;
  mcl.min_particles = 2000;
  mcl.max_particles = 5000;
  mcl.global_particles = 20000;
  mcl.sensor.max_beams = 60;
  mcl.update_min_d = 0.0;
  mcl.update_min_a = 0.0;
  mcl.resample_interval = 1;
  mcl.motion = {0.2, 0.2, 0.2, 0.2};
  lo.mcl = mcl;
  lo.hybrid.mcl.motion = mcl.motion;
  lo.hybrid.mcl.sensor = mcl.sensor;
  lo.hybrid.mcl.min_particles = 2000;
  lo.hybrid.mcl.max_particles = 2000;
  lo.hybrid.mcl.global_particles = 20000;
  lo.hybrid.mcl.update_min_d = 0.0;
  lo.hybrid.mcl.update_min_a = 0.0;
  lo.hybrid.settle_updates = 20;
  // ProductCandidateOptions: 8 regions from each fine member; a fixed small
  // floor per candidate so that many candidates share the proposals.
  lo.hybrid.max_hypotheses = 30;
  lo.hybrid.min_hypothesis_share = 0.02;
  return lo;
}

ProductCandidates ProductCandidateOptions() { return {}; }

SequenceLocalizer::SequenceLocalizer(const LocalizationModel& model, const OccupancyGrid* map)
    : model_(model),
      matcher_(map ? std::make_optional<ScanMatcher>(*map, model.laser) : std::nullopt),
      vote_(model.VoteMembers(), model.sequence, model.Check(),
            matcher_ ? PoseRefiner([this](const Pose2D& p, std::span<const float> r) {
              return matcher_->Refine(p, r).pose;
            })
                     : PoseRefiner()) {}

PoseEstimate SequenceLocalizer::Update(const OdometryPair& /*odom*/, const LaserScan& scan) {
  Require(static_cast<int>(scan.ranges.size()) == model_.laser.beams,
          "sequence: scan has " + std::to_string(scan.ranges.size()) + " beams, the model reads " +
              std::to_string(model_.laser.beams));
  double dt = 0.2;
  if (time_ && last_time_) dt = std::max(0.0, *time_ - *last_time_);
  last_time_ = time_;
  const EnsembleEstimate e = vote_.Update(scan.ranges, dt);
  PoseEstimate out;
  out.pose = e.pose;
  out.covariance = Eigen::Matrix3d::Zero();
  out.covariance(0, 0) = out.covariance(1, 1) = model_.stddev_xy_m * model_.stddev_xy_m;
  out.covariance(2, 2) = model_.stddev_theta_rad * model_.stddev_theta_rad;
  const double members = static_cast<double>(model_.VoteMembers().size());
  out.confidence = std::clamp(e.score / (members + model_.sequence.check_weight), 0.0, 1.0);
  out.valid = true;
  return out;
}

std::string DescribeLaserGeometry(const LaserOptions& laser) {
  char buf[160];
  std::snprintf(buf, sizeof buf,
                "%d beams, %.1f deg field of view, first beam %.2f deg, step %.3f deg", laser.beams,
                RadToDeg(laser.fov), RadToDeg(laser.mount.theta + laser.angle_min()),
                RadToDeg(laser.angle_increment()));
  return buf;
}

void CheckModelLaser(const LocalizationModel& model, const LaserOptions& laser,
                     const std::string& model_name, const std::string& what) {
  const LaserOptions& a = model.laser;
  const double tol = 1e-4;
  const bool same = a.beams == laser.beams && std::abs(a.fov - laser.fov) < tol &&
                    std::abs(NormalizeAngle((a.mount.theta + a.angle_min()) -
                                            (laser.mount.theta + laser.angle_min()))) < tol &&
                    std::abs(a.angle_increment() - laser.angle_increment()) < tol;
  Require(same, "the model '" + model_name + "' reads " + DescribeLaserGeometry(a) + "; " + what +
                    " has " + DescribeLaserGeometry(laser));
}

}  // namespace annloc
