#include "annloc/experiments/compare_experiment.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/common/log.h"
#include "annloc/common/progress.h"
#include "annloc/common/random.h"
#include "annloc/experiments/grid_experiment.h"
#include "annloc/experiments/localize_run.h"
#include "annloc/experiments/run_pages.h"
#include "annloc/io/learned_io.h"
#include "annloc/io/plot.h"
#include "annloc/io/report.h"
#include "annloc/io/world_file.h"
#include "annloc/learned/metrics.h"
#include "annloc/learned/responsible_nets.h"
#include "annloc/localization/factory.h"
#include "annloc/localization/hybrid.h"
#include "annloc/world/distance_map.h"

namespace annloc {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

const std::vector<std::string> kScenarios = {"tracking", "global", "kidnapped"};

std::string Fmt(double v) {
  if (!std::isfinite(v)) return "-";
  char b[64];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

std::string Fmt2(double v) {
  if (!std::isfinite(v)) return "-";
  char b[64];
  std::snprintf(b, sizeof b, "%.2f", v);
  return b;
}

// Everything read from the config (see RunCompare for the keys).
struct Settings {
  std::vector<std::string> worlds;
  std::vector<std::string> methods;
  int seeds = 20;
  int scans = 100;
  int scan_every = 4;
  std::string path = "loop";
  int particles = 5000;
  int beams = 60;
  bool mcl_recovery = true;
  double tracking_stddev_xy = 0.1;
  double tracking_stddev_theta = DegToRad(5.0);
  double markov_max_cells = 2e6;
  int within_scans = 10;
  LocalizeScoring scoring;
  LatticeOptions lattice;
  ResponsibleNetsOptions nets;
  int test_poses = 200;
  HybridOptions hybrid;  // proposal keys only; the filter's come from above
};

// The name a world goes by in file names and metrics: a built-in world's
// name as it is, a world file or map_server map by its file's stem.
std::string WorldKey(const std::string& name_or_path) {
  const std::filesystem::path p(name_or_path);
  if (!p.has_extension() && name_or_path.find('/') == std::string::npos) return name_or_path;
  return p.stem().string();
}

// One world, prepared once and shared (read-only) by all runs.
struct WorldData {
  std::string name;  // WorldKey: file and metrics name
  WorldSpec spec;
  std::shared_ptr<const DistanceMap> distance_map;
  ResponsibleNets nets;
  double stddev_xy = 0.1, stddev_theta = DegToRad(3.0);
  nlohmann::json network_json;
  bool markov_ok = true;
  // Per seed and scenario: the records, and where scoring starts.
  std::vector<std::vector<std::vector<LocalizeRecord>>> records;  // [seed][scenario]
  std::vector<std::vector<size_t>> score_from;
  std::vector<Pose2D> tracking_start;  // per seed: the noisy start pose
};

struct RunSpec {
  size_t world = 0;
  int seed = 0;
  size_t scenario = 0;
  std::string method;
};

struct ItemResult {
  LocalizeScore score;
  std::vector<double> update_us;
  size_t localizer_bytes = 0;
  size_t network_bytes = 0;
  std::vector<double> error_over_time;  // per scan from score_from (+inf: none)
  // The hybrid's own account of the run (settling, waking); unset for the
  // other methods.
  std::optional<HybridStats> hybrid;
};

// The network's settings that decide its weights: the cache key.
nlohmann::json NetKey(const Settings& s, const std::string& world, uint64_t seed) {
  nlohmann::json j;
  j["world"] = world;
  j["seed"] = seed;
  j["lattice"] = {s.lattice.spacing_m, s.lattice.headings,
                  s.lattice.jitter_m,  s.lattice.random_heading_offset,
                  s.lattice.margin_m,  s.lattice.max_points};
  j["regions"] = s.nets.split.regions;
  j["region_area_m2"] = s.nets.split.region_area_m2;
  j["method"] = s.nets.split.method;
  j["overlap_m"] = s.nets.split.overlap_m;
  j["hidden"] = s.nets.region_net.hidden;
  j["epochs"] = s.nets.region_net.trainer.max_epochs;
  j["classifier_hidden"] = s.nets.classifier.hidden;
  j["classifier_epochs"] = s.nets.classifier.trainer.max_epochs;
  j["tie_margin"] = s.nets.tie_margin;
  j["consistency_stddev_m"] = s.nets.consistency_stddev_m;
  j["features"] = std::string(ScanFeaturesName(s.nets.features));
  j["fourier_terms"] = s.nets.fourier_terms;
  j["standardize"] = s.nets.standardize;
  j["heading_augment"] = s.nets.heading_augment;
  j["classifier_features"] =
      s.nets.classifier_features ? std::string(ScanFeaturesName(*s.nets.classifier_features)) : "";
  j["classifier_fourier_terms"] = s.nets.classifier_fourier_terms;
  j["test_poses"] = s.test_poses;
  return j;
}

// Trains (or loads from OUTDIR/nets/<world>) the world's networks and
// measures their held-out errors, which become the measurement noise.
void PrepareNetwork(const ExperimentContext& ctx, const Settings& s, size_t wi, WorldData* w) {
  const uint64_t seed = DeriveSeed(ctx.seed, 1000 + wi);
  const std::filesystem::path dir = ctx.Path("nets") / w->name;
  const nlohmann::json key = NetKey(s, w->name, seed);
  const std::filesystem::path key_file = dir / "compare_key.json";
  bool loaded = false;
  bool old_unreadable = false;
  if (std::filesystem::exists(key_file) && std::filesystem::exists(dir / "responsible.json")) {
    const nlohmann::json old = io::ReadJsonFile(key_file);
    if (old.contains("key") && old["key"] == key) {
      try {
        w->nets = io::ReadResponsibleNets(dir);
      } catch (const InputError& e) {
        // An unreadable cache is retrained (and overwritten), not fatal.
        log::Infof("compare: retraining '%s': %s", w->name.c_str(), e.what());
        old_unreadable = true;
      }
    }
    if (!old_unreadable && old.contains("key") && old["key"] == key) {
      w->network_json = old["network"];
      w->stddev_xy = old["stddev_xy_m"].get<double>();
      w->stddev_theta = old["stddev_theta_rad"].get<double>();
      w->network_json["cached"] = true;
      loaded = true;
    }
  }
  if (loaded) return;
  ResponsibleNetsOptions o = s.nets;
  o.seed = DeriveSeed(seed, 2);
  o.threads = ctx.threads;
  double spacing = 0;
  const Dataset train = CollectLattice(w->spec, s.lattice, DeriveSeed(seed, 1), &spacing);
  ResponsibleNetsTraining info;
  w->nets = ResponsibleNets::Train(train, o, nullptr, &info);
  io::WriteResponsibleNets(dir, w->nets);
  const Dataset test =
      CollectTestPoses(w->spec, s.test_poses, s.lattice.margin_m, DeriveSeed(seed, 3));
  const PoseErrors e = EvaluateNets(w->nets, test);
  const ErrorStats pe = Summarize(e.position_m), he = Summarize(e.heading_deg);
  // The measurement noise: the median held-out error (a robust scale; the
  // gross errors are left to the EKF's gate and the hybrid's weighting),
  // floored at 5 cm / 2 degrees.
  w->stddev_xy = std::max(0.05, std::isfinite(pe.median) ? pe.median : 1.0);
  w->stddev_theta = DegToRad(std::max(2.0, std::isfinite(he.median) ? he.median : 30.0));
  nlohmann::json nj;
  nj["position_error_m"] = ToJson(pe);
  nj["heading_error_deg"] = ToJson(he);
  nj["region_accuracy"] = e.region_accuracy;
  nj["region_top4_recall"] = e.region_top4_recall;
  nj["best_of_4_position_error_m"] = ToJson(Summarize(e.best_of4_position_m));
  nj["train_samples"] = train.size();
  nj["lattice_spacing_m"] = spacing;
  nj["regions"] = w->nets.regions();
  nj["network_bytes"] = w->nets.ByteSize();
  nj["training_wall_s"] = info.wall_time_s;
  nj["cached"] = false;
  w->network_json = nj;
  nlohmann::json stamp;
  stamp["key"] = key;
  stamp["network"] = nj;
  stamp["stddev_xy_m"] = w->stddev_xy;
  stamp["stddev_theta_rad"] = w->stddev_theta;
  io::WriteJsonFile(key_file, stamp);
}

std::vector<LocalizeRecord> ToRecords(const std::vector<ScanStep>& steps, const LaserOptions& laser,
                                      const std::string& who) {
  std::vector<double> t;
  std::vector<Pose2D> odo, truth;
  std::vector<std::vector<float>> r;
  for (const ScanStep& s : steps) {
    t.push_back(s.time);
    odo.push_back(s.odometry);
    truth.push_back(s.truth);
    r.push_back(s.ranges);
  }
  return MakeRecords(t, odo, r, truth, laser, who);
}

// The runs of one seed: a drive of the path, every scan_every-th scan; the
// tracking and global runs start at a random scan of it, the kidnapped run
// is teleported after half its scans to the scan farthest from the robot
// (odometry: no motion across the jump, as for a robot carried away).
void PrepareSeed(const Settings& s, uint64_t root_seed, int seed, WorldData* w) {
  const uint64_t ds = DeriveSeed(root_seed, 5000 + seed);
  PathOptions po;
  po.loop_laps = 20;
  po.lawnmower_spacing = 1.0;
  const double dt = w->spec.robot.dt;
  const int need = 3 * s.scans;
  const double duration = need * s.scan_every * dt + 1.0;
  const std::vector<ScanStep> all = DriveScans(w->spec, s.path, duration, ds, po);
  std::vector<ScanStep> drive;
  for (size_t i = 0; i < all.size(); i += s.scan_every) drive.push_back(all[i]);
  const size_t n = static_cast<size_t>(s.scans);
  Require(drive.size() >= n + 1, "compare: the drive on '" + w->name + "' gave only " +
                                     std::to_string(drive.size()) + " scans, 'scans' is " +
                                     std::to_string(n) + " (lower 'scans' or 'scan_every')");
  Rng rng(DeriveSeed(ds, 1));
  const size_t start = UniformIndex(rng, drive.size() - n + 1);
  const std::vector<LocalizeRecord> all_recs =
      ToRecords(drive, w->spec.laser, "compare: " + w->name);
  std::vector<std::vector<LocalizeRecord>> recs(3);
  recs[0].assign(all_recs.begin() + start, all_recs.begin() + start + n);
  recs[1] = recs[0];
  size_t half = 0;
  recs[2] = KidnapRecords(all_recs, start, n, &half);
  // The runs start at their first scan: no motion before it.
  for (auto& r : recs) r.front().odometry.previous = r.front().odometry.current;
  w->records.push_back(std::move(recs));
  w->score_from.push_back({0, 0, half});
  const Pose2D t0 = drive[start].truth;
  w->tracking_start.push_back(
      {t0.x + Gaussian(rng, 0, s.tracking_stddev_xy), t0.y + Gaussian(rng, 0, s.tracking_stddev_xy),
       NormalizeAngle(t0.theta + Gaussian(rng, 0, s.tracking_stddev_theta))});
}

LocalizerOptions MakeOptions(const Settings& s, bool fixed_particles) {
  LocalizerOptions o;
  o.mcl.max_particles = s.particles;
  o.mcl.sensor.max_beams = s.beams;
  // Every record is a filter update: the records are already thinned to
  // one per 'scan_every' simulation steps.
  o.mcl.update_min_d = 0.0;
  o.mcl.update_min_a = 0.0;
  if (s.mcl_recovery) {
    o.mcl.recovery_alpha_slow = 0.001;  // AMCL's suggested values
    o.mcl.recovery_alpha_fast = 0.1;
  }
  if (fixed_particles) {
    o.mcl.kld_sampling = false;
    o.mcl.recovery_alpha_slow = o.mcl.recovery_alpha_fast = 0.0;
  }
  const MclOptions hybrid_mcl = o.hybrid.mcl;
  o.hybrid = s.hybrid;
  o.hybrid.mcl = hybrid_mcl;
  o.hybrid.mcl.max_particles = s.particles;
  o.hybrid.mcl.sensor.max_beams = s.beams;
  o.hybrid.mcl.update_min_d = 0.0;
  o.hybrid.mcl.update_min_a = 0.0;
  o.markov.update_min_d = 0.0;
  o.markov.update_min_a = 0.0;
  o.markov.uniform_floor = 0.01;  // lets the grid recover from a kidnapping
  return o;
}

Eigen::Matrix3d TrackingCov(const Settings& s) {
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  c(0, 0) = c(1, 1) = s.tracking_stddev_xy * s.tracking_stddev_xy;
  c(2, 2) = s.tracking_stddev_theta * s.tracking_stddev_theta;
  return c;
}

ItemResult RunItem(const Settings& s, const ExperimentContext& ctx, const WorldData& w,
                   const RunSpec& it, MethodsView* view, size_t view_method) {
  ResponsibleNetsSource source(w.nets, w.stddev_xy, w.stddev_theta, s.hybrid.max_hypotheses,
                               s.hybrid.min_hypothesis_confidence);
  const LocalizerOptions opts = MakeOptions(s, false);
  const uint64_t seed = DeriveSeed(ctx.seed, 100000 + it.world * 1000 + it.seed);
  std::unique_ptr<Localizer> loc = MakeMethod(it.method, w.spec.world.grid, w.spec.laser, opts,
                                              seed, &source, w.distance_map, w.nets.ByteSize());
  if (it.scenario == 1) {
    loc->ResetGlobal();
  } else {
    loc->Reset(w.tracking_start[it.seed], TrackingCov(s));
  }
  const auto& recs = w.records[it.seed][it.scenario];
  const size_t from = w.score_from[it.seed][it.scenario];
  const bool uses_net = it.method == "ekf" || it.method == "ann" || it.method == "hybrid";
  const LocalizeTrace trace = RunLocalizer(
      *loc, recs, view ? view->Observer(view_method, uses_net ? &source : nullptr) : nullptr);
  ItemResult r;
  r.score = ScoreTrace(trace, recs, s.scoring, from);
  r.update_us = trace.update_us;
  r.network_bytes = uses_net ? w.nets.ByteSize() : 0;
  r.localizer_bytes = it.method == "ann" ? 0 : trace.runtime_bytes;
  r.error_over_time = r.score.position_error_m;
  if (const auto* h = dynamic_cast<const HybridLocalizer*>(loc.get())) r.hybrid = h->hybrid_stats();
  return r;
}

// Summary of the runs 'idx' of one method and scenario.
nlohmann::json Aggregate(const Settings& s, const std::vector<const ItemResult*>& runs) {
  std::vector<double> pe, he, ttl, us;
  int success = 0, within = 0;
  size_t lb = 0, nb = 0;
  for (const ItemResult* r : runs) {
    pe.insert(pe.end(), r->score.position_error_m.begin(), r->score.position_error_m.end());
    he.insert(he.end(), r->score.heading_error_deg.begin(), r->score.heading_error_deg.end());
    us.insert(us.end(), r->update_us.begin(), r->update_us.end());
    ttl.push_back(r->score.time_to_localize ? *r->score.time_to_localize : kInf);
    if (r->score.success) ++success;
    if (r->score.time_to_localize && *r->score.time_to_localize <= s.within_scans) ++within;
    lb = std::max(lb, r->localizer_bytes);
    nb = std::max(nb, r->network_bytes);
  }
  const double n = runs.empty() ? kNaN : static_cast<double>(runs.size());
  nlohmann::json j;
  const ErrorStats ps = Summarize(pe), hs = Summarize(he), ts = Summarize(ttl);
  j["position_error_m"] = {
      {"median", ps.median}, {"p95", ps.p95}, {"count", ps.count}, {"no_estimate", ps.non_finite}};
  j["heading_error_deg"] = {{"median", hs.median}, {"p95", hs.p95}};
  j["time_to_localize_scans"] = {{"median", ts.median}, {"p95", ts.p95}, {"never", ts.non_finite}};
  nlohmann::json per_seed = nlohmann::json::array();  // null: never localized
  for (double t : ttl) per_seed.push_back(std::isfinite(t) ? nlohmann::json(t) : nlohmann::json());
  j["time_to_localize_scans"]["per_seed"] = per_seed;
  j["success_rate"] = success / n;
  j["localized_within_" + std::to_string(s.within_scans) + "_rate"] = within / n;
  j["update_us"] = {{"median", Summarize(us).median}};
  j["runtime_bytes"] = {{"map", lb}, {"network", nb}, {"total", lb + nb}};
  j["seeds"] = runs.size();
  // The hybrid: the share of runs that ended settled (the network no longer
  // asked, HybridOptions::settle_updates) and the wakes per run.
  if (!runs.empty() && runs.front()->hybrid) {
    double settled = 0.0, wakes = 0.0;
    for (const ItemResult* r : runs) {
      settled += r->hybrid->settled_after_updates >= 0 ? 1.0 : 0.0;
      wakes += static_cast<double>(r->hybrid->wakes);
    }
    j["hybrid"] = {{"settled_rate", settled / n}, {"wakes_per_run", wakes / n}};
  }
  return j;
}

}  // namespace

// Config keys (defaults full / --quick):
//   worlds: [arena-items, rooms, willow] / [arena-items, rooms]; --world W
//     replaces the list by W. Built-in names, world files or map_server
//     maps; a file goes by its stem in the outputs.
//   methods: [dr, markov, mcl, ekf, ann, hybrid] (LocalizeMethods()).
//   seeds: 20 / 3, [1, 1000]: runs per world, method and scenario.
//   scans: 80 / 40, [12, 100000]: records per run (scans used).
//   scan_every: 4, [1, 1000]: simulation steps (robot dt each) per record.
//   path: loop (loop | lawnmower | spiral): the driven path.
//   particles: 5000, [10, 1e6]: max particles of mcl and hybrid (same budget).
//   beams: 60, [1, 100000]: beams used by the likelihood field.
//   mcl_recovery: true: plain MCL with augmented-MCL recovery (AMCL's
//     alpha_slow 0.001, alpha_fast 0.1); false = AMCL's default (off).
//   tracking_stddev_m: 0.1 (m, [0, 10]), tracking_stddev_deg: 5 ([0, 180]):
//     start noise and initial covariance of tracking and kidnapped runs.
//   markov_max_cells: 2e6: Markov is skipped on worlds whose histogram
//     (cells x 72 headings at 0.2 m) is larger (noted in the report).
//   within_scans: 10: the "localized within N scans" rate.
//   scoring: {position_m: 0.5, heading_deg: 10, hold_scans: 10}.
//   test_poses: 200 / 100: held-out poses that give the network's noise.
//   hybrid: {proposal_fraction: 0.3, min_source_confidence: 0.5,
//     max_hypotheses: 4, min_hypothesis_confidence: 0.02,
//     min_hypothesis_share: 0.1, disagree_mass: 1e-9, lost_hold_updates: 5,
//     lost_full_budget: true, disagree_hold_updates: 0,
//     uncertain_confidence: 0.3, settle_updates: 0, settle_confidence: 0.9,
//     wake_likelihood_ratio: 0.25, wake_updates: 2}: HybridOptions (their
//     ranges); the network
//     source offers that many candidates (its next regions).
//   lattice: see ReadLatticeOptions; networks: see ReadNetsOptions
//     (defaults: DefaultGridNets with regions from the area, as in grid).
ExperimentResult RunCompare(const ExperimentContext& ctx) {
  ConfigReader cfg = ctx.Config();
  Settings s;
  const std::vector<std::string> def_worlds =
      ctx.quick ? std::vector<std::string>{"arena-items", "rooms"}
                : std::vector<std::string>{"arena-items", "rooms", "willow"};
  s.worlds = cfg.Get("worlds", def_worlds);
  if (!ctx.world.empty()) s.worlds = {ctx.world};
  Require(!s.worlds.empty(), cfg.Where("worlds") + "'worlds' must not be empty");
  s.methods = cfg.Get("methods", LocalizeMethods());
  Require(!s.methods.empty(), cfg.Where("methods") + "'methods' must not be empty");
  for (const std::string& m : s.methods) CheckMethod(m, cfg.Where("methods") + "'methods': ");
  s.seeds = cfg.Get("seeds", ctx.quick ? 3 : 20, 1, 1000);
  s.scans = cfg.Get("scans", ctx.quick ? 40 : 80, 12, 100000);
  s.scan_every = cfg.Get("scan_every", 4, 1, 1000);
  s.path = cfg.GetChoice("path", "loop", {"loop", "lawnmower", "spiral"});
  s.particles = cfg.Get("particles", 5000, 10, 1000000);
  s.beams = cfg.Get("beams", 60, 1, 100000);
  s.mcl_recovery = cfg.Get("mcl_recovery", true);
  s.tracking_stddev_xy = cfg.Get("tracking_stddev_m", 0.1, 0.0, 10.0);
  s.tracking_stddev_theta = DegToRad(cfg.Get("tracking_stddev_deg", 5.0, 0.0, 180.0));
  s.markov_max_cells = cfg.Get("markov_max_cells", 2e6, 0.0, 1e12);
  s.within_scans = cfg.Get("within_scans", 10, 0, 100000);
  {
    ConfigReader& sc = cfg.Section("scoring");
    s.scoring.position_m = sc.Get("position_m", 0.5, 1e-6, 1e6);
    s.scoring.heading_deg = sc.Get("heading_deg", 10.0, 1e-6, 180.0);
    s.scoring.hold_scans = sc.Get("hold_scans", 10, 1, 100000);
  }
  {
    ConfigReader& hc = cfg.Section("hybrid");
    const HybridOptions hd;
    s.hybrid.proposal_fraction = hc.Get("proposal_fraction", hd.proposal_fraction, 1e-6, 1.0);
    s.hybrid.min_source_confidence =
        hc.Get("min_source_confidence", hd.min_source_confidence, 0.0, 1.0);
    s.hybrid.max_hypotheses = hc.Get("max_hypotheses", hd.max_hypotheses, 1, 100);
    s.hybrid.min_hypothesis_confidence =
        hc.Get("min_hypothesis_confidence", hd.min_hypothesis_confidence, 0.0, 1.0);
    s.hybrid.min_hypothesis_share =
        hc.Get("min_hypothesis_share", hd.min_hypothesis_share, 0.0, 1.0);
    s.hybrid.disagree_mass = hc.Get("disagree_mass", hd.disagree_mass, 0.0, 1.0);
    s.hybrid.lost_hold_updates = hc.Get("lost_hold_updates", hd.lost_hold_updates, 0, 1000);
    s.hybrid.lost_full_budget = hc.Get("lost_full_budget", hd.lost_full_budget);
    s.hybrid.disagree_hold_updates =
        hc.Get("disagree_hold_updates", hd.disagree_hold_updates, 0, 1000);
    s.hybrid.uncertain_confidence =
        hc.Get("uncertain_confidence", hd.uncertain_confidence, 0.0, 1.0);
    s.hybrid.settle_updates = hc.Get("settle_updates", hd.settle_updates, 0, 100000);
    s.hybrid.settle_confidence = hc.Get("settle_confidence", hd.settle_confidence, 0.0, 1.0);
    s.hybrid.wake_likelihood_ratio =
        hc.Get("wake_likelihood_ratio", hd.wake_likelihood_ratio, 0.0, 1.0);
    s.hybrid.wake_updates = hc.Get("wake_updates", hd.wake_updates, 1, 1000);
  }
  s.test_poses = cfg.Get("test_poses", ctx.quick ? 100 : 200, 1, 1000000);
  // The grid experiment's lattice and networks (aligned features for the
  // built-in worlds' 360-degree lasers; set networks.features=ranges and
  // lattice.headings for others).
  s.lattice = ReadLatticeOptions(cfg.Section("lattice"), ctx.quick, /*aligned=*/true);
  const ResponsibleNetsOptions nd = DefaultGridNets(LaserOptions{}, ctx.quick, 0);
  s.nets = ReadNetsOptions(cfg.Section("networks"), nd);
  cfg.Finish();
  Require(s.scans / 2 >= s.scoring.hold_scans,
          cfg.Where("scans") + "'scans' must be at least twice scoring.hold_scans");

  ExperimentResult r;
  r.config_used = cfg.Effective();

  // Worlds, networks, drives.
  std::vector<WorldData> worlds(s.worlds.size());
  for (size_t wi = 0; wi < s.worlds.size(); ++wi) {
    WorldData& w = worlds[wi];
    w.name = WorldKey(s.worlds[wi]);
    for (size_t other = 0; other < wi; ++other) {
      Require(worlds[other].name != w.name, cfg.Where("worlds") + "'worlds': '" + s.worlds[other] +
                                                "' and '" + s.worlds[wi] +
                                                "' go by the same name '" + w.name + "'");
    }
    w.spec = io::LoadWorld(s.worlds[wi]);
    w.distance_map = std::make_shared<const DistanceMap>(
        w.spec.world.grid, LocalizerOptions{}.mcl.sensor.max_distance,
        LocalizerOptions{}.mcl.sensor.unknown_is_occupied);
    const double cell = std::max(MarkovOptions{}.xy_resolution, w.spec.world.grid.resolution());
    const double cells =
        std::ceil(w.spec.world.grid.width() * w.spec.world.grid.resolution() / cell) *
        std::ceil(w.spec.world.grid.height() * w.spec.world.grid.resolution() / cell) *
        MarkovOptions{}.angle_bins;
    w.markov_ok = cells <= s.markov_max_cells;
    if (!w.markov_ok && std::count(s.methods.begin(), s.methods.end(), "markov")) {
      r.notes.push_back("markov skipped on '" + w.name + "': its histogram has " + Fmt(cells) +
                        " cells (> markov_max_cells " + Fmt(s.markov_max_cells) +
                        "); --set markov_max_cells=1e8 runs it (about 0.2 s per update)");
    }
    PrepareNetwork(ctx, s, wi, &w);
    for (int k = 0; k < s.seeds; ++k) PrepareSeed(s, ctx.seed, k, &w);
  }

  // The runs, spread over ctx.threads workers (each run is single-threaded
  // and seeded from its own indices, so the result does not depend on the
  // number of threads).
  std::vector<RunSpec> items;
  for (size_t wi = 0; wi < worlds.size(); ++wi) {
    for (const std::string& m : s.methods) {
      if (m == "markov" && !worlds[wi].markov_ok) continue;
      for (size_t sc = 0; sc < kScenarios.size(); ++sc) {
        for (int k = 0; k < s.seeds; ++k) items.push_back({wi, k, sc, m});
      }
    }
  }
  // The replay pages: every method on seed 0 of each world and scenario.
  std::vector<std::vector<std::unique_ptr<MethodsView>>> views(worlds.size());
  std::vector<std::vector<std::string>> view_methods(worlds.size());
  for (size_t wi = 0; wi < worlds.size(); ++wi) {
    for (const std::string& m : s.methods) {
      if (m != "markov" || worlds[wi].markov_ok) view_methods[wi].push_back(m);
    }
    for (size_t sc = 0; sc < kScenarios.size(); ++sc) {
      views[wi].push_back(
          std::make_unique<MethodsView>(worlds[wi].records[0][sc], view_methods[wi]));
    }
  }
  auto view_of = [&](const RunSpec& it) -> std::pair<MethodsView*, size_t> {
    if (it.seed != 0) return {nullptr, 0};
    const auto& ms = view_methods[it.world];
    const size_t m = std::find(ms.begin(), ms.end(), it.method) - ms.begin();
    return {views[it.world][it.scenario].get(), m};
  };
  std::vector<ItemResult> results(items.size());
  {
    Progress progress("compare", static_cast<long>(items.size()));
    std::atomic<size_t> next{0};
    std::atomic<long> done{0};
    std::mutex mu;
    std::exception_ptr error;
    auto worker = [&] {
      for (size_t i = next++; i < items.size(); i = next++) {
        try {
          const auto [view, view_method] = view_of(items[i]);
          results[i] = RunItem(s, ctx, worlds[items[i].world], items[i], view, view_method);
        } catch (...) {
          std::lock_guard<std::mutex> lock(mu);
          if (!error) error = std::current_exception();
          next = items.size();
        }
        const long d = ++done;
        std::lock_guard<std::mutex> lock(mu);
        progress.Update(d);
      }
    };
    const int nt = std::max(1, std::min<int>(ctx.threads, static_cast<int>(items.size())));
    std::vector<std::thread> pool;
    for (int t = 1; t < nt; ++t) pool.emplace_back(worker);
    worker();
    for (std::thread& t : pool) t.join();
    progress.Finish();
    if (error) std::rethrow_exception(error);
  }
  for (size_t wi = 0; wi < worlds.size(); ++wi) {
    for (size_t sc = 0; sc < kScenarios.size(); ++sc) {
      views[wi][sc]->Write(ctx.out_dir, worlds[wi].name + "_" + kScenarios[sc] + "_view",
                           "compare: " + kScenarios[sc] + " on " + worlds[wi].name + ", seed 0",
                           worlds[wi].spec.world, worlds[wi].spec.laser,
                           {{"scenario", kScenarios[sc]}, {"seed", "0"}});
    }
  }

  // In-experiment timing: MCL with a fixed 5000 particles (no KLD, no
  // recovery) and 'beams' beams, tracking seed 0 of every world, and the
  // network's candidates (as the hybrid asks for them) on the same scans.
  std::vector<double> mcl_us, net_us;
  for (const WorldData& w : worlds) {
    Settings fixed = s;
    fixed.particles = 5000;
    const LocalizerOptions o = MakeOptions(fixed, true);
    std::unique_ptr<Localizer> mcl = MakeMethod("mcl", w.spec.world.grid, w.spec.laser, o,
                                                DeriveSeed(ctx.seed, 77), nullptr, w.distance_map);
    mcl->Reset(w.tracking_start[0], TrackingCov(s));
    const LocalizeTrace t = RunLocalizer(*mcl, w.records[0][0]);
    mcl_us.insert(mcl_us.end(), t.update_us.begin(), t.update_us.end());
    // The hybrid's per-scan network cost: all its candidates.
    ResponsibleNetsSource src(w.nets, w.stddev_xy, w.stddev_theta, s.hybrid.max_hypotheses,
                              s.hybrid.min_hypothesis_confidence);
    for (const LocalizeRecord& rec : w.records[0][0]) {
      const double t0 = ThreadCpuMicros();
      const std::vector<PoseEstimate> h = src.Hypotheses(rec.scan);
      net_us.push_back(ThreadCpuMicros() - t0);
      Require(!h.empty(), "compare: the network gave no estimate");
    }
  }
  const double mcl_med = Summarize(mcl_us).median, net_med = Summarize(net_us).median;
  r.metrics["timing"] = {{"mcl_5000_update_us", mcl_med},
                         {"network_update_us", net_med},
                         {"network_cost_fraction", net_med / mcl_med}};

  // Metrics: pooled and per world.
  io::ReportTable table;
  table.caption = "Localizers per world and scenario over " + std::to_string(s.seeds) +
                  " seeds: median / p95 position error (m, all scored scans; no estimate = "
                  "+inf), median "
                  "heading error (deg), median time to localize (scans; first of " +
                  std::to_string(s.scoring.hold_scans) + " consecutive scans within " +
                  Fmt(s.scoring.position_m) + " m / " + Fmt(s.scoring.heading_deg) +
                  " deg; kidnapped: counted from the jump), success rate, localized "
                  "within " +
                  std::to_string(s.within_scans) +
                  " scans, CPU per update (us), runtime bytes (map + "
                  "network).";
  table.header = {"world",   "method",  "scenario", "pos med", "pos p95", "head med",
                  "ttl med", "success", "within",   "us/upd",  "bytes"};
  const std::string within_key = "localized_within_" + std::to_string(s.within_scans) + "_rate";
  auto add_row = [&](const std::string& world, const std::string& m, const std::string& sc,
                     const nlohmann::json& j) {
    auto num = [](const nlohmann::json& v) { return v.is_number() ? v.get<double>() : kNaN; };
    table.rows.push_back(
        {world, m, sc, Fmt(num(j["position_error_m"]["median"])),
         Fmt(num(j["position_error_m"]["p95"])), Fmt(num(j["heading_error_deg"]["median"])),
         Fmt(num(j["time_to_localize_scans"]["median"])), Fmt2(num(j["success_rate"])),
         Fmt2(num(j[within_key])), Fmt(num(j["update_us"]["median"])),
         std::to_string(j["runtime_bytes"]["total"].get<size_t>())});
  };
  for (const std::string& m : s.methods) {
    for (size_t sc = 0; sc < kScenarios.size(); ++sc) {
      std::vector<const ItemResult*> all;
      for (size_t wi = 0; wi < worlds.size(); ++wi) {
        std::vector<const ItemResult*> runs;
        for (size_t i = 0; i < items.size(); ++i) {
          if (items[i].world == wi && items[i].method == m && items[i].scenario == sc) {
            runs.push_back(&results[i]);
          }
        }
        if (runs.empty()) continue;
        all.insert(all.end(), runs.begin(), runs.end());
        nlohmann::json j = Aggregate(s, runs);
        add_row(worlds[wi].name, m, kScenarios[sc], j);
        r.metrics["worlds"][worlds[wi].name][m][kScenarios[sc]] = std::move(j);
      }
      if (!all.empty()) r.metrics[m][kScenarios[sc]] = Aggregate(s, all);
    }
  }
  for (const WorldData& w : worlds) r.metrics["worlds"][w.name]["network"] = w.network_json;
  {
    io::CsvWriter csv(ctx.Path("compare_table.csv"), table.header);
    for (const auto& row : table.rows) csv.AddRow(std::vector<io::CsvCell>(row.begin(), row.end()));
    csv.Commit();
    r.tables.push_back({table, "compare_table.csv"});
  }

  // Figures: median position error over the scan index per method (over
  // seeds and worlds), one per scenario; CPU per update.
  for (size_t sc = 0; sc < kScenarios.size(); ++sc) {
    std::vector<std::pair<std::string, std::vector<double>>> ys;
    size_t len = 0;
    for (const std::string& m : s.methods) {
      std::vector<std::vector<double>> per_scan;
      for (size_t i = 0; i < items.size(); ++i) {
        if (items[i].method != m || items[i].scenario != sc) continue;
        const auto& e = results[i].error_over_time;
        if (per_scan.size() < e.size()) per_scan.resize(e.size());
        for (size_t t = 0; t < e.size(); ++t) per_scan[t].push_back(e[t]);
      }
      std::vector<double> med;
      for (auto& v : per_scan) {
        std::sort(v.begin(), v.end());
        const double x = v.empty() ? kNaN : v[v.size() / 2];
        med.push_back(std::isfinite(x) ? std::max(x, 1e-3) : kNaN);
      }
      len = std::max(len, med.size());
      ys.push_back({m, std::move(med)});
    }
    std::vector<double> x(len);
    for (size_t t = 0; t < len; ++t) x[t] = static_cast<double>(t);
    for (auto& y : ys) y.second.resize(len, kNaN);
    io::Figure fig = io::LinePlot(
        "compare: " + kScenarios[sc] + " - median position error",
        "scan (from the start" + std::string(sc == 2 ? "; the kidnapping is at 0)" : ")"),
        "position error (m)", x, ys);
    fig.log_y = true;
    r.figures.push_back(
        FigureRef::From(io::WriteFigure(fig, ctx.Path("error_" + kScenarios[sc] + ".png")),
                        "Median position error (m, log scale) over " + std::to_string(s.seeds) +
                            " seeds and all worlds against the scan index, " + kScenarios[sc] +
                            " scenario; gaps: the median run has no estimate."));
  }
  {
    io::BarChartSpec bc;
    bc.title = "compare: CPU time per update";
    bc.x_label = "method";
    bc.y_label = "CPU per update (us, median)";
    bc.log_y = true;
    bc.categories = s.methods;
    for (const std::string& sc : kScenarios) {
      std::vector<double> v;
      for (const std::string& m : s.methods) {
        const nlohmann::json& j = r.metrics[m][sc]["update_us"]["median"];
        v.push_back(j.is_number() ? std::max(j.get<double>(), 1e-3) : kNaN);
      }
      bc.groups.push_back({sc, v});
    }
    r.figures.push_back(FigureRef::From(io::WriteBarChart(bc, ctx.Path("update_cpu.png")),
                                        "Median CPU time per update (us, thread CPU clock, log "
                                        "scale) per method and scenario, "
                                        "pooled over worlds and seeds."));
  }

  // Targets.
  r.targets.push_back({"/mcl/tracking/position_error_m/median", Comparison::kLessEqual, 0.05,
                       "goal: MCL tracking <= 5 cm in simulation"});
  r.targets.push_back({"/timing/mcl_5000_update_us", Comparison::kLessEqual, 2000.0,
                       "goal: MCL update <= 2 ms at 5000 particles, 60 "
                       "beams (bench 1.15 ms)"});
  for (const std::string& wn : {std::string("rooms"), std::string("willow")}) {
    r.targets.push_back({"/worlds/" + wn + "/hybrid/global/" + within_key,
                         Comparison::kGreaterEqual, 0.95,
                         "goal: hybrid localizes globally in >= 95% of "
                         "seeds within 10 scans"});
  }
  r.targets.push_back({"/hybrid/kidnapped/success_rate", Comparison::kGreaterEqual, 1.0,
                       "goal: the hybrid recovers from every kidnapping"});
  r.targets.push_back({"/timing/network_cost_fraction", Comparison::kLessEqual, 0.01,
                       "goal: network cost per scan <= 1% of an MCL update"});

  r.notes.push_back("Runs: " + std::to_string(s.scans) + " scans per run, one every " +
                    std::to_string(s.scan_every) + " simulation steps along the '" + s.path +
                    "' path, from a random scan of a fresh drive per seed; every scan is a "
                    "filter update "
                    "(update_min_d/a = 0). Tracking and kidnapped runs start at the truth "
                    "plus N(0, " +
                    Fmt(s.tracking_stddev_xy) + " m / " + Fmt(RadToDeg(s.tracking_stddev_theta)) +
                    " deg); the kidnapped run jumps after half its scans to the farthest "
                    "scan of the drive.");
  r.notes.push_back("mcl and hybrid share the particle budget (max " + std::to_string(s.particles) +
                    ", KLD-sampling on); mcl " + (s.mcl_recovery ? "with" : "without") +
                    " augmented-MCL recovery. timing/mcl_5000_update_us is a separate MCL "
                    "with "
                    "a fixed 5000 particles (no KLD) on the tracking records of seed 0.");
  r.notes.push_back("The network: responsible networks per world (regions " +
                    std::to_string(s.nets.split.regions) +
                    "), trained on the free-space lattice and cached in "
                    "nets/<world>/ (compare_key.json "
                    "holds the settings; a changed setting retrains). Its "
                    "measurement noise (ekf, hybrid) "
                    "is its median held-out error (worlds/<world>/network).");
  return r;
}

void RegisterCompare() {
  RegisterExperiment("compare",
                     "dr, markov, mcl, ekf, ann, hybrid: tracking, global, "
                     "kidnapped",
                     RunCompare);
}

}  // namespace annloc
