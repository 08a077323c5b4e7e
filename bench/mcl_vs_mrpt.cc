// Particle filters on a real log, annloc's MCL against MRPT's
// CMonteCarloLocalization2D (standard proposal with KLD-sampling, the
// closest to AMCL) in one run: the raw MIT CSAIL log (data/mit-csail/
// mit-csail.clf.gz, raw odometry and raw scans, every scan from the first
// to the last one paired with a corrected pose), the map built from the
// corrected log at 5 cm (known-pose mapping, 20 m), tracking from the first
// reference pose with a N(0, 0.1 m, 0.1 m, 5 deg) cloud. Both filters get:
//   - the same particle budget: KLD-sampling over 0.5 m x 10 degree bins,
//     error 0.01 and delta 0.01, between 2000 and N particles (N = 5000 and
//     20000),
//   - the same beams: every k-th of the 361 (k = beams / 60), cut at 20 m,
//   - the same likelihood field: sigma_hit 0.2 m, z_hit 0.95, z_rand 0.05,
//     distances to the occupied cells capped at 2 m (unknown cells are not
//     obstacles for either),
//   - the same motion noise (Thrun et al. 2005, Table 5.6, alphas 0.2 in
//     annloc's variance form: std = sqrt(a1 rot^2 + a2 trans^2); MRPT's
//     Thrun model takes unsquared factors: std = a1 |rot| + a2 trans, so it
//     gets sqrt(0.2) each, its extra noise floor at 1 mm / 0.05 deg),
//   - a filter update and a resampling on every scan.
// The two filters run interleaved, scan by scan, so that both see the same
// machine load. Per filter and budget: the CPU time per scan of the whole
// update (motion, sensor, resampling, estimate; mean and median, and the
// median wall time) and the position error of the mean at the reference
// poses (median and 95th percentile). The ratio is of the mean CPU times.
//
// Usage: mcl_vs_mrpt [--quick] [--scans N]
//   --scans N  only the first N scans (default: all, about 2000)
//   --quick    200 scans, 5000 particles only
// Lines starting with "ratio:" are collected by bench/run.sh.
#include <mrpt/bayes/CParticleFilter.h>
#include <mrpt/maps/COccupancyGridMap2D.h>
#include <mrpt/obs/CActionCollection.h>
#include <mrpt/obs/CActionRobotMovement2D.h>
#include <mrpt/obs/CObservation2DRangeScan.h>
#include <mrpt/obs/CSensoryFrame.h>
#include <mrpt/poses/CPose2D.h>
#include <mrpt/poses/CPose3D.h>
#include <mrpt/poses/CPosePDFParticles.h>
#include <mrpt/random/RandomGenerators.h>
#include <mrpt/slam/CMonteCarloLocalization2D.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "annloc/io/carmen.h"
#include "annloc/io/csail_pairing.h"
#include "annloc/io/posed_scans.h"
#include "annloc/learned/known_pose_mapper.h"
#include "annloc/localization/mcl.h"
#include "annloc/sensor/laser.h"
#include "annloc/sim/motion_model.h"
#include "annloc/source_dir.h"
#include "bench/bench_util.h"

namespace {

using annloc::bench::CpuNow;
using annloc::bench::LoadAverage;
using annloc::bench::Mean;
using annloc::bench::Now;
using annloc::bench::Quantile;

using annloc::Pose2D;

struct Record {
  annloc::OdometryPair odometry;
  annloc::LaserScan scan;
  std::optional<Pose2D> truth;
};

constexpr double kMaxRange = 20.0;
constexpr double kAlpha = 0.2;
constexpr int kMinParticles = 2000;
constexpr int kBeamTarget = 60;

// What one filter did on the log.
struct Run {
  std::vector<double> cpu_seconds, wall_seconds, errors;
  double particles = 0;  // summed over scans
};

// annloc's MCL with the settings of the file comment.
class AnnlocFilter {
 public:
  AnnlocFilter(const annloc::OccupancyGrid& grid, const Record& first, int particles, int beam_step)
      : mcl_(grid, annloc::LaserForScan(first.scan, 0.03, 0.0),
             Options(first, particles, beam_step)) {
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    cov.diagonal() << 0.01, 0.01, annloc::DegToRad(5.0) * annloc::DegToRad(5.0);
    mcl_.Reset(*first.truth, cov);
  }
  Pose2D Step(const Record& rec) { return mcl_.Update(rec.odometry, rec.scan).pose; }
  size_t size() const { return mcl_.particles().size(); }

 private:
  static annloc::MclOptions Options(const Record& first, int particles, int beam_step) {
    annloc::MclOptions o;
    o.min_particles = kMinParticles;
    o.max_particles = particles;
    o.kld_err = 0.01;
    o.kld_z = 2.326;  // the normal quantile of 1 - delta, delta = 0.01 (MRPT's KLD_delta)
    o.motion = {kAlpha, kAlpha, kAlpha, kAlpha};
    o.sensor.max_beams = (static_cast<int>(first.scan.size()) - 1) / beam_step + 1;
    o.sensor.sigma_hit = 0.2;
    o.sensor.z_hit = 0.95;
    o.sensor.z_rand = 0.05;
    o.sensor.max_distance = 2.0;
    o.sensor.unknown_is_occupied = false;  // obstacles are the occupied cells, as in MRPT
    o.update_min_d = 0;
    o.update_min_a = 0;
    o.resample_interval = 1;
    return o;
  }
  annloc::MclLocalizer mcl_;
};

// MRPT's CMonteCarloLocalization2D with the settings of the file comment.
class MrptFilter {
 public:
  MrptFilter(const annloc::OccupancyGrid& g, const Record& first, int particles, int beam_step)
      : pdf_(static_cast<size_t>(particles)) {
    using namespace mrpt;
    random::getRandomGenerator().randomize(1);
    // The grid (cell value = probability of free; unknown 0.5). MRPT's
    // likelihood field has no notion of a pose off the free space: with
    // unknown cells as obstacles its particles drift into the unmapped area
    // around the building, where every end point is near an "obstacle".
    const Eigen::Vector2d lo = g.MinCorner();
    const double res = g.resolution();
    grid_ = std::make_shared<maps::COccupancyGridMap2D>(
        static_cast<float>(lo.x()), static_cast<float>(lo.x() + g.width() * res),
        static_cast<float>(lo.y()), static_cast<float>(lo.y() + g.height() * res),
        static_cast<float>(res));
    for (int y = 0; y < g.height(); ++y) {
      for (int x = 0; x < g.width(); ++x) {
        const annloc::CellState st = g.state(x, y);
        grid_->setCell(x, y,
                       st == annloc::CellState::kOccupied ? 0.0f
                       : st == annloc::CellState::kFree   ? 1.0f
                                                          : 0.5f);
      }
    }
    // MRPT rounds the map's corner to a multiple of the cell size: the same
    // cells lie at an offset, by which poses are shifted into its frame.
    offset_ = {grid_->getXMin() - lo.x(), grid_->getYMin() - lo.y()};
    auto& lk = grid_->likelihoodOptions;
    lk.likelihoodMethod = maps::COccupancyGridMap2D::lmLikelihoodField_Thrun;
    lk.LF_stdHit = 0.2f;
    lk.LF_zHit = 0.95f;
    lk.LF_zRandom = 0.05f;
    lk.LF_maxRange = static_cast<float>(kMaxRange);
    lk.LF_maxCorrsDistance = 2.0f;
    lk.LF_decimation = static_cast<uint32_t>(beam_step);

    pdf_.options.metricMap = grid_;
    pdf_.options.KLD_params.KLD_binSize_XY = 0.5;
    pdf_.options.KLD_params.KLD_binSize_PHI = DEG2RAD(10.0);
    pdf_.options.KLD_params.KLD_delta = 0.01;
    pdf_.options.KLD_params.KLD_epsilon = 0.01;
    pdf_.options.KLD_params.KLD_minSampleSize = kMinParticles;
    pdf_.options.KLD_params.KLD_maxSampleSize = static_cast<unsigned>(particles);
    pf_.m_options.PF_algorithm = bayes::CParticleFilter::pfStandardProposal;
    pf_.m_options.adaptiveSampleSize = true;
    // MRPT's KLD-sampling draws multinomially (the only method it allows
    // with a dynamic particle count).
    pf_.m_options.resamplingMethod = bayes::CParticleFilter::prMultinomial;
    pf_.m_options.BETA = 1.1;  // resample on every update (ESS <= 1 always)
    // The same initial cloud as annloc's.
    const Pose2D s = *first.truth;
    std::mt19937_64 gen(1);
    std::normal_distribution<double> n01;
    pdf_.resetDeterministic(math::TPose2D(s.x, s.y, s.theta), static_cast<size_t>(particles));
    for (auto& p : pdf_.m_particles) {
      p.d = math::TPose2D(s.x + offset_.x() + 0.1 * n01(gen), s.y + offset_.y() + 0.1 * n01(gen),
                          s.theta + annloc::DegToRad(5.0) * n01(gen));
    }
    mm_.modelSelection = obs::CActionRobotMovement2D::mmThrun;
    const float a = static_cast<float>(std::sqrt(kAlpha));
    mm_.thrunModel.alfa1_rot_rot = a;
    mm_.thrunModel.alfa2_rot_trans = a;
    mm_.thrunModel.alfa3_trans_trans = a;
    mm_.thrunModel.alfa4_trans_rot = a;
    mm_.thrunModel.additional_std_XY = 0.001f;
    mm_.thrunModel.additional_std_phi = static_cast<float>(DEG2RAD(0.05));
  }

  Pose2D Step(const Record& rec) {
    using namespace mrpt;
    const annloc::LaserScan& sc = rec.scan;
    const size_t n = sc.size();
    // The increment in the robot frame, built from the same (rot1, trans,
    // rot2) decomposition as annloc's, so that no motion is exactly zero:
    // composing poses leaves a rounding residue whose atan2 MRPT's Thrun
    // model reads as a turn of up to pi, and so as metres of noise.
    const annloc::OdometryDelta d =
        annloc::OdometryDelta::Between(rec.odometry.previous, rec.odometry.current);
    obs::CActionRobotMovement2D act;
    act.computeFromOdometry(poses::CPose2D(d.trans * std::cos(d.rot1), d.trans * std::sin(d.rot1),
                                           annloc::NormalizeAngle(d.rot1 + d.rot2)),
                            mm_);
    // The Thrun model keeps the pose change as 300 samples with log-weight
    // 0; MRPT 2.5's CPosePDFParticles::drawSingleSample reads the weights as
    // summing to 1 and so returns the first sample on every draw: every
    // particle would get the same motion and the cloud would collapse to a
    // single pose. Weights that sum to 1 make each draw a uniform pick.
    if (auto* change = dynamic_cast<poses::CPosePDFParticles*>(act.poseChange.get())) {
      const double log_w = -std::log(static_cast<double>(change->m_particles.size()));
      for (auto& p : change->m_particles) p.log_w = log_w;
    }
    obs::CActionCollection acts;
    acts.insert(act);
    auto o = obs::CObservation2DRangeScan::Create();
    const double aperture = sc.angle_increment * static_cast<double>(n - 1);
    o->aperture = static_cast<float>(aperture);
    o->rightToLeft = true;
    o->maxRange = static_cast<float>(sc.max_range);
    o->sensorPose = poses::CPose3D(0, 0, 0, sc.angle_min + aperture / 2, 0, 0);
    o->resizeScan(n);
    for (size_t i = 0; i < n; ++i) {
      o->setScanRange(i, sc.ranges[i]);
      o->setScanRangeValidity(i, sc.ranges[i] < sc.max_range);
    }
    obs::CSensoryFrame sf;
    sf.insert(o);
    pf_.executeOn(pdf_, &acts, &sf);
    poses::CPose2D mean;
    pdf_.getMean(mean);
    return {mean.x() - offset_.x(), mean.y() - offset_.y(), mean.phi()};
  }
  size_t size() const { return pdf_.size(); }

 private:
  std::shared_ptr<mrpt::maps::COccupancyGridMap2D> grid_;
  Eigen::Vector2d offset_;
  mrpt::slam::CMonteCarloLocalization2D pdf_;
  mrpt::bayes::CParticleFilter pf_;
  mrpt::obs::CActionRobotMovement2D::TMotionModelOptions mm_;
};

// One update of 'filter', timed (CPU time of this thread and wall time).
template <class Filter>
void TimedStep(Filter& filter, const Record& rec, Run& run) {
  const double c0 = CpuNow(), w0 = Now();
  const Pose2D e = filter.Step(rec);
  run.cpu_seconds.push_back(CpuNow() - c0);
  run.wall_seconds.push_back(Now() - w0);
  run.particles += static_cast<double>(filter.size());
  if (rec.truth) run.errors.push_back(annloc::Distance(e, *rec.truth));
}

// Both filters on the log, interleaved scan by scan (the order alternating
// from scan to scan), so that both see the same machine load.
void RunBoth(const annloc::OccupancyGrid& grid, const std::vector<Record>& recs, int particles,
             int beam_step, Run& a, Run& m) {
  AnnlocFilter annloc_filter(grid, recs.front(), particles, beam_step);
  MrptFilter mrpt_filter(grid, recs.front(), particles, beam_step);
  for (size_t i = 0; i < recs.size(); ++i) {
    if (i % 2) {
      TimedStep(annloc_filter, recs[i], a);
      TimedStep(mrpt_filter, recs[i], m);
    } else {
      TimedStep(mrpt_filter, recs[i], m);
      TimedStep(annloc_filter, recs[i], a);
    }
  }
  a.particles /= static_cast<double>(recs.size());
  m.particles /= static_cast<double>(recs.size());
}

}  // namespace

int main(int argc, char** argv) {
  size_t max_scans = 0;
  bool quick = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--quick")) {
      quick = true;
      max_scans = 200;
    } else if (!std::strcmp(argv[i], "--scans") && i + 1 < argc) {
      max_scans = static_cast<size_t>(std::max(2, std::atoi(argv[++i])));
    } else {
      std::fprintf(stderr, "usage: mcl_vs_mrpt [--quick] [--scans N]\n");
      return 2;
    }
  }
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(ANNLOC_SOURCE_DIR) / "data" / "mit-csail";
  // The map: the corrected scans at their reference poses.
  std::vector<annloc::io::CsailPair> pairs =
      annloc::io::ReadCsailPairing(dir / "csail-corrected-to-raw.txt");
  annloc::io::CarmenReadOptions ro;
  ro.skip_bad_lines = true;
  const annloc::io::CarmenLog corrected =
      annloc::io::ReadCarmenLog(dir / "csail-corrected.log.gz", ro);
  const std::vector<annloc::PosedScan> scans = annloc::io::PosedScansFromCarmen(
      corrected, "csail-corrected", annloc::io::MapPoseSource::kLaserPose);
  while (!pairs.empty() && static_cast<size_t>(pairs.back().corrected_index) >= scans.size()) {
    pairs.pop_back();
  }
  std::vector<annloc::PosedScan> paired;
  for (const annloc::io::CsailPair& p : pairs) {
    paired.push_back(scans[static_cast<size_t>(p.corrected_index)]);
    paired.back().robot_pose = p.corrected;
  }
  annloc::KnownPoseMapperOptions mo;
  mo.resolution = 0.05;
  mo.max_range = kMaxRange;
  const annloc::OccupancyGrid grid = annloc::BuildKnownPoseMap(paired, mo).grid;
  // The raw records from the first to the last paired scan.
  annloc::io::CarmenReadOptions raw_ro;
  raw_ro.max_lasers = static_cast<size_t>(pairs.back().raw_index) + 1;
  const annloc::io::CarmenLog raw = annloc::io::ReadCarmenLog(dir / "mit-csail.clf.gz", raw_ro);
  std::vector<Record> recs;
  size_t next = 0;
  for (int ri = pairs.front().raw_index; ri <= pairs.back().raw_index; ++ri) {
    const annloc::io::CarmenLaser& l = raw.lasers[static_cast<size_t>(ri)];
    Record r;
    r.odometry = {recs.empty() ? l.odom : raw.lasers[static_cast<size_t>(ri) - 1].odom, l.odom};
    r.scan = l.scan;
    r.scan.max_range = std::min(r.scan.max_range, kMaxRange);
    for (float& v : r.scan.ranges) v = std::min(v, static_cast<float>(r.scan.max_range));
    if (next < pairs.size() && pairs[next].raw_index == ri) r.truth = pairs[next++].corrected;
    recs.push_back(std::move(r));
    if (max_scans && recs.size() >= max_scans) break;
  }
  const int beam_step = std::max(1, static_cast<int>(recs.front().scan.size()) / kBeamTarget);
  size_t refs = 0;
  for (const Record& r : recs) refs += r.truth.has_value();
  std::printf(
      "mcl_vs_mrpt: MIT CSAIL raw log, %zu scans (%zu with a reference pose), map %dx%d at "
      "%.2f m, %zu beams every %d-th; load average %.1f at start\n",
      recs.size(), refs, grid.width(), grid.height(), grid.resolution(), recs.front().scan.size(),
      beam_step, LoadAverage());
  std::printf("%-8s %-7s %10s %12s %12s %12s %8s %10s %10s\n", "filter", "budget", "particles",
              "cpu ms/scan", "cpu median", "wall median", "x MRPT", "err med m", "err p95 m");
  std::vector<int> budgets = {5000, 20000};
  if (quick) budgets = {5000};
  for (int n : budgets) {
    Run a, m;
    const double load = LoadAverage();
    RunBoth(grid, recs, n, beam_step, a, m);
    const double ta = Mean(a.cpu_seconds), tm = Mean(m.cpu_seconds);
    const double ea = Quantile(a.errors, 0.5), em = Quantile(m.errors, 0.5);
    for (const auto& [name, r, t] : {std::tuple{"annloc", &a, ta}, std::tuple{"MRPT", &m, tm}}) {
      std::printf("%-8s %-7d %10.0f %12.3f %12.3f %12.3f %8.1f %10.3f %10.3f\n", name, n,
                  r->particles, 1e3 * t, 1e3 * Quantile(r->cpu_seconds, 0.5),
                  1e3 * Quantile(r->wall_seconds, 0.5), tm / t, Quantile(r->errors, 0.5),
                  Quantile(r->errors, 0.95));
    }
    std::printf(
        "ratio: annloc/MRPT | MCL CPU time per scan, CSAIL raw log, KLD <= %d particles (median "
        "error annloc %.3f m, MRPT %.3f m: %s; load average %.1f) | %.3f ms | %.3f ms | %.1f\n",
        n, ea, em, ea <= em ? "annloc equal or better" : "annloc worse", load, 1e3 * ta, 1e3 * tm,
        tm / ta);
    std::fflush(stdout);
  }
  std::printf("load average at end %.1f\n", LoadAverage());
  return 0;
}
