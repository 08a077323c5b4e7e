// Particle filters on a real log, annloc's MCL against MRPT's
// CMonteCarloLocalization2D (standard proposal with KLD-sampling, the
// closest to AMCL) in one run: the raw MIT CSAIL log (data/mit-csail/
// mit-csail.clf.gz, raw odometry and raw scans, every scan from the first
// to the last one paired with a corrected pose), the map built from the
// corrected log at 5 cm (known-pose mapping, 20 m), tracking from the first
// reference pose with a N(0, 0.1 m, 0.1 m, 5 deg) cloud. Both filters get:
//   - the same particle budget: KLD-sampling over 0.5 m x 10 degree bins,
//     error 0.01, between 2000 and N particles (N = 5000 and 20000),
//   - the same beams: every k-th of the 361 (k = beams / 60), cut at 20 m,
//   - the same likelihood field: sigma_hit 0.2 m, z_hit 0.95, z_rand 0.05,
//     distances capped at 2 m (annloc's unknown cells count as obstacles,
//     MRPT's as unknown: see RunMrpt),
//   - the same motion noise (Thrun et al. 2005, Table 5.6, alphas 0.2 in
//     annloc's variance form: std = sqrt(a1 rot^2 + a2 trans^2); MRPT's
//     Thrun model takes unsquared factors: std = a1 |rot| + a2 trans, so it
//     gets sqrt(0.2) each, its extra noise floor at 1 mm / 0.05 deg),
//   - a filter update and a resampling on every scan.
// Per filter and budget: the median wall time per scan (the whole update:
// motion, sensor, resampling, estimate) and the position error of the mean
// at the reference poses (median and 95th percentile).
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
#include <vector>

#include "annloc/learned/known_pose_mapper.h"
#include "annloc/io/carmen.h"
#include "annloc/io/csail_pairing.h"
#include "annloc/io/posed_scans.h"
#include "annloc/localization/mcl.h"
#include "annloc/sensor/laser.h"
#include "annloc/source_dir.h"
#include "bench/bench_util.h"

namespace {

using annloc::bench::LoadAverage;
using annloc::bench::Now;
using annloc::bench::Quantile;

using annloc::Pose2D;

struct Record {
  annloc::OdometryPair odometry;
  annloc::LaserScan scan;
  std::optional<Pose2D> truth;
};

struct Run {
  std::vector<double> seconds, errors;
  double particles = 0;  // mean over scans
};

constexpr double kMaxRange = 20.0;
constexpr double kAlpha = 0.2;
constexpr int kMinParticles = 2000;
constexpr int kBeamTarget = 60;

Run RunAnnloc(const annloc::OccupancyGrid& grid, const std::vector<Record>& recs, int particles,
              int beam_step) {
  annloc::MclOptions o;
  o.min_particles = kMinParticles;
  o.max_particles = particles;
  o.kld_err = 0.01;
  o.motion = {kAlpha, kAlpha, kAlpha, kAlpha};
  o.sensor.max_beams = (static_cast<int>(recs.front().scan.size()) - 1) / beam_step + 1;
  o.sensor.sigma_hit = 0.2;
  o.sensor.z_hit = 0.95;
  o.sensor.z_rand = 0.05;
  o.sensor.max_distance = 2.0;
  o.update_min_d = 0;
  o.update_min_a = 0;
  o.resample_interval = 1;
  const annloc::LaserOptions laser = annloc::LaserForScan(recs.front().scan, 0.03, 0.0);
  annloc::MclLocalizer mcl(grid, laser, o);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  cov.diagonal() << 0.01, 0.01, annloc::DegToRad(5.0) * annloc::DegToRad(5.0);
  mcl.Reset(*recs.front().truth, cov);
  Run r;
  for (const Record& rec : recs) {
    const double t0 = Now();
    const annloc::PoseEstimate e = mcl.Update(rec.odometry, rec.scan);
    r.seconds.push_back(Now() - t0);
    r.particles += static_cast<double>(mcl.particles().size());
    if (rec.truth) r.errors.push_back(annloc::Distance(e.pose, *rec.truth));
  }
  r.particles /= static_cast<double>(recs.size());
  return r;
}

Run RunMrpt(const annloc::OccupancyGrid& g, const std::vector<Record>& recs, int particles,
            int beam_step) {
  using namespace mrpt;
  random::getRandomGenerator().randomize(1);
  // The grid (cell value = probability of free; unknown 0.5). MRPT's
  // likelihood field has no notion of a pose off the free space: with
  // unknown cells as obstacles its particles drift into the unmapped area
  // around the building, where every end point is near an "obstacle".
  const Eigen::Vector2d lo = g.MinCorner();
  const double res = g.resolution();
  auto grid = std::make_shared<maps::COccupancyGridMap2D>(
      static_cast<float>(lo.x()), static_cast<float>(lo.x() + g.width() * res),
      static_cast<float>(lo.y()), static_cast<float>(lo.y() + g.height() * res),
      static_cast<float>(res));
  for (int y = 0; y < g.height(); ++y) {
    for (int x = 0; x < g.width(); ++x) {
      const annloc::CellState st = g.state(x, y);
      grid->setCell(x, y,
                    st == annloc::CellState::kOccupied ? 0.0f
                    : st == annloc::CellState::kFree   ? 1.0f
                                                       : 0.5f);
    }
  }
  auto& lk = grid->likelihoodOptions;
  lk.likelihoodMethod = maps::COccupancyGridMap2D::lmLikelihoodField_Thrun;
  lk.LF_stdHit = 0.2f;
  lk.LF_zHit = 0.95f;
  lk.LF_zRandom = 0.05f;
  lk.LF_maxRange = static_cast<float>(kMaxRange);
  lk.LF_maxCorrsDistance = 2.0f;
  lk.LF_decimation = static_cast<uint32_t>(beam_step);

  slam::CMonteCarloLocalization2D pdf(static_cast<size_t>(particles));
  pdf.options.metricMap = grid;
  pdf.options.KLD_params.KLD_binSize_XY = 0.5;
  pdf.options.KLD_params.KLD_binSize_PHI = DEG2RAD(10.0);
  pdf.options.KLD_params.KLD_delta = 0.01;
  pdf.options.KLD_params.KLD_epsilon = 0.01;
  pdf.options.KLD_params.KLD_minSampleSize = kMinParticles;
  pdf.options.KLD_params.KLD_maxSampleSize = static_cast<unsigned>(particles);
  bayes::CParticleFilter pf;
  pf.m_options.PF_algorithm = bayes::CParticleFilter::pfStandardProposal;
  pf.m_options.adaptiveSampleSize = true;
  // MRPT's KLD-sampling draws multinomially (the only method it allows
  // with a dynamic particle count).
  pf.m_options.resamplingMethod = bayes::CParticleFilter::prMultinomial;
  pf.m_options.BETA = 1.1;  // resample on every update (ESS <= 1 always)
  // The same initial cloud as annloc's.
  const Pose2D s = *recs.front().truth;
  std::mt19937_64 gen(1);
  std::normal_distribution<double> n01;
  pdf.resetDeterministic(math::TPose2D(s.x, s.y, s.theta), static_cast<size_t>(particles));
  for (auto& p : pdf.m_particles) {
    p.d = math::TPose2D(s.x + 0.1 * n01(gen), s.y + 0.1 * n01(gen),
                        s.theta + annloc::DegToRad(5.0) * n01(gen));
  }
  obs::CActionRobotMovement2D::TMotionModelOptions mm;
  mm.modelSelection = obs::CActionRobotMovement2D::mmThrun;
  const float a = static_cast<float>(std::sqrt(kAlpha));
  mm.thrunModel.alfa1_rot_rot = a;
  mm.thrunModel.alfa2_rot_trans = a;
  mm.thrunModel.alfa3_trans_trans = a;
  mm.thrunModel.alfa4_trans_rot = a;
  mm.thrunModel.additional_std_XY = 0.001f;
  mm.thrunModel.additional_std_phi = static_cast<float>(DEG2RAD(0.05));

  Run r;
  for (const Record& rec : recs) {
    const annloc::LaserScan& sc = rec.scan;
    const size_t n = sc.size();
    const double t0 = Now();
    const Pose2D d = rec.odometry.previous.inverse() * rec.odometry.current;
    obs::CActionRobotMovement2D act;
    act.computeFromOdometry(poses::CPose2D(d.x, d.y, d.theta), mm);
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
    pf.executeOn(pdf, &acts, &sf);
    poses::CPose2D mean;
    pdf.getMean(mean);
    r.seconds.push_back(Now() - t0);
    r.particles += static_cast<double>(pdf.size());
    if (rec.truth)
      r.errors.push_back(annloc::Distance({mean.x(), mean.y(), mean.phi()}, *rec.truth));
  }
  r.particles /= static_cast<double>(recs.size());
  return r;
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
  const std::vector<annloc::PosedScan> scans =
      annloc::io::PosedScansFromCarmen(corrected, "csail-corrected", annloc::io::MapPoseSource::kLaserPose);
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
  std::printf("%-8s %-7s %10s %10s %10s %10s %10s\n", "filter", "budget", "particles", "ms/scan",
              "x MRPT", "err med m", "err p95 m");
  std::vector<int> budgets = {5000, 20000};
  if (quick) budgets = {5000};
  for (int n : budgets) {
    const Run a = RunAnnloc(grid, recs, n, beam_step);
    const Run m = RunMrpt(grid, recs, n, beam_step);
    const double ta = Quantile(a.seconds, 0.5), tm = Quantile(m.seconds, 0.5);
    std::printf("%-8s %-7d %10.0f %10.3f %10.1f %10.3f %10.3f\n", "annloc", n, a.particles,
                1e3 * ta, tm / ta, Quantile(a.errors, 0.5), Quantile(a.errors, 0.95));
    std::printf("%-8s %-7d %10.0f %10.3f %10s %10.3f %10.3f\n", "MRPT", n, m.particles, 1e3 * tm,
                "", Quantile(m.errors, 0.5), Quantile(m.errors, 0.95));
    std::printf(
        "ratio: annloc/MRPT | MCL time per scan, CSAIL raw log, KLD <= %d particles (median "
        "error annloc %.3f m, MRPT %.3f m) | %.3f ms | %.3f ms | %.1f\n",
        n, Quantile(a.errors, 0.5), Quantile(m.errors, 0.5), 1e3 * ta, 1e3 * tm, tm / ta);
    std::fflush(stdout);
  }
  std::printf("load average at end %.1f\n", LoadAverage());
  return 0;
}
