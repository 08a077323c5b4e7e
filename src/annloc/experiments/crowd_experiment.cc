#include "annloc/experiments/crowd_experiment.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/common/log.h"
#include "annloc/common/parallel.h"
#include "annloc/common/progress.h"
#include "annloc/common/random.h"
#include "annloc/experiments/localize_run.h"
#include "annloc/io/plot.h"
#include "annloc/io/report.h"
#include "annloc/io/world_entities.h"
#include "annloc/io/world_file.h"
#include "annloc/learned/localization_model.h"
#include "annloc/sim/multi_simulator.h"
#include "annloc/sim/paths.h"
#include "annloc/sim/scene.h"
#include "annloc/world/distance_map.h"

namespace annloc {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
const char* const kScenarios[] = {"tracking", "global"};

// Config keys (defaults; the 'quick' map of configs/crowd.yaml has those of
// --quick runs):
//   worlds: [rooms, willow]; --world W replaces the list by W.
//   people: [0, 5, 20, 50]: crowd sizes, each in [0, 500].
//   methods: [dr, mcl, hybrid, ann, sequence].
//   seeds: 10, [1, 1000]: runs per world, crowd size, method and scenario.
//   scans: 60, [20, 100000]: records per run; scan_every: 4 simulation steps
//     (robot dt each) per record.
//   path: loop: the driven path (PlanPath names).
//   person_radius: 0.25 m, (0, 1]; person_speed: 1.0 m/s, [0, 3];
//     person_clearance: 1.0 m, [0, 10]: no person starts nearer the robot.
//   particles: 3000, [10, 1e6] (mcl and hybrid); beams: 60 (likelihood field).
//   beam_skip: true: AMCL's beam skipping in mcl and hybrid, which drops the
//     beams that fit the map at too few particles (the people's).
//   tracking_stddev_m: 0.1, tracking_stddev_deg: 5: tracking start noise.
//   within_scans: 10: the "localized within N scans" share.
//   training: {poses: 30000, quick: false, occlusion: 0}: the model's
//     training scans (TrainModel; quick: ModelTrainingOptions::Quick() with
//     these poses) and the share of them with simulated people in front of
//     the laser ([0, 1], ModelTrainingOptions::occlusion).
//   two_robots: true: the two-robot runs in the first world.
struct Settings {
  std::vector<std::string> worlds;
  std::vector<int> people;
  std::vector<std::string> methods;
  int seeds = 10;
  int scans = 60;
  int scan_every = 4;
  std::string path = "loop";
  double person_radius = 0.25, person_speed = 1.0, person_clearance = 1.0;
  int particles = 3000;
  int beams = 60;
  bool beam_skip = true;
  double tracking_stddev_m = 0.1, tracking_stddev_deg = 5.0;
  int within_scans = 10;
  int training_poses = 30000;
  bool training_quick = false;
  double training_occlusion = ModelTrainingOptions{}.occlusion.probability;
  bool two_robots = true;
};

struct WorldData {
  std::string name;
  WorldSpec spec;
  std::unique_ptr<FreeSpace> free_space;
  PathPlan plan;
  std::shared_ptr<const DistanceMap> distance_map;
  LocalizationModel model;
};

// One localization run's records and tracking start.
struct CrowdDrive {
  std::vector<LocalizeRecord> records;
  Pose2D tracking_start;
};

// One (world or two-robot case, crowd, seed) drive: the records of each of
// its robots.
struct DriveKey {
  size_t world = 0;
  size_t crowd = 0;  // index into Settings::people; two robots: none
  int seed = 0;
  bool two_robots = false;
};

struct CrowdItem {
  size_t drive = 0;  // index into the drives
  size_t robot = 0;  // which robot's records
  size_t scenario = 0;
  std::string method;
};

struct ItemResult {
  std::vector<double> errors;  // per scored scan (+inf: no estimate)
  bool within = false;
};

LocalizerOptions MakeOptions(const Settings& s) {
  LocalizerOptions o;
  for (MclOptions* m : {&o.mcl, &o.hybrid.mcl}) {
    m->max_particles = s.particles;
    m->sensor.max_beams = s.beams;
    m->sensor.beam_skip = s.beam_skip;
    // Every record is an update: the records are thinned already.
    m->update_min_d = 0.0;
    m->update_min_a = 0.0;
  }
  o.mcl.recovery_alpha_slow = 0.001;  // AMCL's suggested values
  o.mcl.recovery_alpha_fast = 0.1;
  return o;
}

// The records of robot 'r' of 'run', every scan_every-th step from step
// 'first' on, 'scans' of them; the first without motion.
std::vector<LocalizeRecord> ToRecords(const MultiRun& run, size_t r, size_t first, int scan_every,
                                      int scans, const LaserOptions& laser,
                                      const std::string& who) {
  std::vector<double> t;
  std::vector<Pose2D> odo, truth;
  std::vector<std::vector<float>> ranges;
  const std::vector<RunStep>& steps = run.robots[r].steps;
  for (size_t k = first; k < steps.size() && static_cast<int>(t.size()) < scans;
       k += static_cast<size_t>(scan_every)) {
    t.push_back(steps[k].time);
    odo.push_back(steps[k].odom_pose);
    truth.push_back(steps[k].true_pose);
    ranges.push_back(steps[k].ranges);
  }
  Require(static_cast<int>(t.size()) == scans,
          who + ": the drive gave only " + std::to_string(t.size()) + " scans of " +
              std::to_string(scans) + " (lower 'scans' or 'scan_every')");
  std::vector<LocalizeRecord> recs = MakeRecords(t, odo, ranges, truth, laser, who);
  recs.front().odometry.previous = recs.front().odometry.current;
  return recs;
}

Pose2D NoisyStart(const Pose2D& truth, const Settings& s, Rng& rng) {
  return {truth.x + Gaussian(rng, 0, s.tracking_stddev_m),
          truth.y + Gaussian(rng, 0, s.tracking_stddev_m),
          NormalizeAngle(truth.theta + Gaussian(rng, 0, DegToRad(s.tracking_stddev_deg)))};
}

// The waypoints of 'plan' from index 'from' on, wrapping, reversed when
// 'reverse': the loop driven from another place, or the other way round.
std::vector<Eigen::Vector2d> LoopFrom(const PathPlan& plan, size_t from, bool reverse, int laps) {
  std::vector<Eigen::Vector2d> w;
  const size_t n = plan.waypoints.size();
  for (int lap = 0; lap < laps; ++lap) {
    for (size_t i = 0; i < n; ++i) {
      const size_t k = reverse ? (from + n - i) % n : (from + i) % n;
      w.push_back(plan.waypoints[k].position);
    }
  }
  return w;
}

// Drives the world's path for one seed: robot 0 from the plan's start (and,
// for the two-robot case, robot 1 the other way from the loop's middle);
// the records start at a seeded random step.
std::vector<CrowdDrive> MakeDrive(const Settings& s, const WorldData& w, const DriveKey& key,
                                  uint64_t root_seed, MultiRun* run_out) {
  const uint64_t ds = DeriveSeed(root_seed, 7000 + key.world * 1000 + key.seed);
  const double dt = w.spec.robot.dt;
  const int need = 2 * s.scans * s.scan_every;
  const double duration = need * dt + 1.0;
  std::vector<SceneRobot> robots(key.two_robots ? 2 : 1);
  for (size_t i = 0; i < robots.size(); ++i) {
    SceneRobot& r = robots[i];
    r.name = i == 0 ? "robot" : "other";
    r.robot = w.spec.robot;
    r.laser = w.spec.laser;
    const size_t from = i == 0 ? 0 : w.plan.waypoints.size() / 2;
    r.path = LoopFrom(w.plan, from, i == 1, 20);
    r.start = i == 0 ? w.plan.start : Pose2D{r.path.front().x(), r.path.front().y(), 0.0};
    if (i == 1) r.path.erase(r.path.begin());
  }
  std::vector<PersonOptions> people;
  if (!key.two_robots) {
    Rng prng(DeriveSeed(ds, 1));
    std::vector<Eigen::Vector2d> keep;
    for (const SceneRobot& r : robots) keep.push_back(r.start.translation());
    people = RandomPeople(*w.free_space, s.people[key.crowd], s.person_radius, s.person_speed, keep,
                          s.person_clearance, prng);
  }
  const MultiRun run = DriveScene(w.spec, robots, people, duration, DeriveSeed(ds, 2));
  Rng rng(DeriveSeed(ds, 3));
  const size_t span = static_cast<size_t>(s.scans) * s.scan_every;
  size_t shortest = run.robots[0].steps.size();
  for (const SimRun& r : run.robots) shortest = std::min(shortest, r.steps.size());
  Require(shortest > span, "crowd: the drive on '" + w.name + "' is too short");
  const size_t first = UniformIndex(rng, (shortest - span) / s.scan_every) * s.scan_every;
  std::vector<CrowdDrive> out;
  for (size_t i = 0; i < run.robots.size(); ++i) {
    CrowdDrive d;
    d.records = ToRecords(run, i, first, s.scan_every, s.scans, w.spec.laser, "crowd: " + w.name);
    d.tracking_start = NoisyStart(*d.records.front().truth, s, rng);
    out.push_back(std::move(d));
  }
  if (run_out != nullptr) *run_out = run;
  return out;
}

ItemResult RunItem(const Settings& s, const WorldData& w, const CrowdDrive& d, const CrowdItem& it,
                   uint64_t seed) {
  ResponsibleEnsembleSource source(w.model.members, w.model.stddev_xy_m, w.model.stddev_theta_rad);
  std::unique_ptr<Localizer> loc;
  if (it.method == "sequence") {
    loc = std::make_unique<SequenceLocalizer>(w.model, &w.spec.world.grid);
  } else {
    loc = MakeMethod(it.method, w.spec.world.grid, w.spec.laser, MakeOptions(s), seed, &source,
                     w.distance_map, w.model.ByteSize());
  }
  if (it.scenario == 1) {
    loc->ResetGlobal();
  } else {
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    cov(0, 0) = cov(1, 1) = s.tracking_stddev_m * s.tracking_stddev_m;
    cov(2, 2) = std::pow(DegToRad(s.tracking_stddev_deg), 2);
    loc->Reset(d.tracking_start, cov);
  }
  const LocalizeTrace trace = RunLocalizer(*loc, d.records);
  const LocalizeScore score = ScoreTrace(trace, d.records, LocalizeScoring{});
  ItemResult r;
  r.errors = score.position_error_m;
  r.within = score.time_to_localize.has_value() && *score.time_to_localize <= s.within_scans;
  return r;
}

// Percentile p in [0, 1] of values that may hold +inf (linear between ranks;
// +inf when either rank is infinite).
double PercentileWithInf(std::vector<double> v, double p) {
  if (v.empty()) return kInf;
  std::sort(v.begin(), v.end());
  const double rank = p * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(rank));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  if (!std::isfinite(v[lo]) || !std::isfinite(v[hi])) return kInf;
  return v[lo] + (rank - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

nlohmann::json Number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

nlohmann::json Aggregate(const std::vector<const ItemResult*>& runs,
                         const std::string& within_key) {
  std::vector<double> e;
  int within = 0;
  for (const ItemResult* r : runs) {
    e.insert(e.end(), r->errors.begin(), r->errors.end());
    within += r->within;
  }
  nlohmann::json j;
  j["position_error_m"] = {{"median", Number(PercentileWithInf(e, 0.5))},
                           {"p95", Number(PercentileWithInf(e, 0.95))}};
  j[within_key] = runs.empty() ? 0.0 : static_cast<double>(within) / runs.size();
  j["seeds"] = runs.size();
  return j;
}

std::string Fmt(const nlohmann::json& v, bool two_decimals = false) {
  if (!v.is_number()) return "inf";
  char b[32];
  if (two_decimals) {
    std::snprintf(b, sizeof b, "%.2f", v.get<double>());
  } else {
    std::snprintf(b, sizeof b, "%.3g", v.get<double>());
  }
  return b;
}

}  // namespace

ExperimentResult RunCrowd(const ExperimentContext& ctx) {
  ConfigReader cfg = ctx.Config();
  Settings s;
  s.worlds = cfg.Get("worlds", std::vector<std::string>{"rooms", "willow"});
  if (!ctx.world.empty()) s.worlds = {ctx.world};
  s.people = cfg.Get("people", std::vector<int>{0, 5, 20, 50});
  s.methods =
      cfg.Get("methods", std::vector<std::string>{"dr", "mcl", "hybrid", "ann", "sequence"});
  s.seeds = cfg.Get("seeds", s.seeds, 1, 1000);
  s.scans = cfg.Get("scans", s.scans, 20, 100000);
  s.scan_every = cfg.Get("scan_every", s.scan_every, 1, 1000);
  s.path = cfg.GetChoice("path", s.path, PathNames());
  s.person_radius = cfg.Get("person_radius", s.person_radius, 1e-3, 1.0);
  s.person_speed = cfg.Get("person_speed", s.person_speed, 0.0, 3.0);
  s.person_clearance = cfg.Get("person_clearance", s.person_clearance, 0.0, 10.0);
  s.particles = cfg.Get("particles", s.particles, 10, 1000000);
  s.beams = cfg.Get("beams", s.beams, 1, 100000);
  s.beam_skip = cfg.Get("beam_skip", s.beam_skip);
  s.tracking_stddev_m = cfg.Get("tracking_stddev_m", s.tracking_stddev_m, 0.0, 10.0);
  s.tracking_stddev_deg = cfg.Get("tracking_stddev_deg", s.tracking_stddev_deg, 0.0, 180.0);
  s.within_scans = cfg.Get("within_scans", s.within_scans, 1, 100000);
  {
    ConfigReader& t = cfg.Section("training");
    s.training_poses = t.Get("poses", s.training_poses, 100, 10000000);
    s.training_quick = t.Get("quick", s.training_quick);
    s.training_occlusion = t.Get("occlusion", s.training_occlusion, 0.0, 1.0);
  }
  s.two_robots = cfg.Get("two_robots", s.two_robots);
  cfg.Finish();
  Require(!s.worlds.empty(), cfg.Where("worlds") + "'worlds' is empty");
  for (int n : s.people) {
    Require(n >= 0 && n <= 500, cfg.Where("people") + "'people' counts must be in [0, 500]");
  }
  const std::vector<std::string> valid = {"dr", "mcl", "hybrid", "ann", "sequence", "ekf"};
  for (const std::string& m : s.methods) {
    Require(std::find(valid.begin(), valid.end(), m) != valid.end(),
            cfg.Where("methods") + "unknown method '" + m +
                "' (valid: dr, mcl, hybrid, ann, sequence, ekf)");
  }
  Require(s.scans >= s.within_scans + LocalizeScoring{}.hold_scans,
          cfg.Where("scans") + "'scans' must be at least within_scans + 10");
  ExperimentResult r;
  r.config_used = cfg.Effective();
  const std::string within_key = "localized_within_" + std::to_string(s.within_scans) + "_rate";

  // Worlds and their models, trained on the empty map.
  std::vector<WorldData> worlds(s.worlds.size());
  for (size_t wi = 0; wi < s.worlds.size(); ++wi) {
    WorldData& w = worlds[wi];
    w.spec = io::LoadWorld(s.worlds[wi]);
    w.name = w.spec.world.name;
    w.free_space = std::make_unique<FreeSpace>(w.spec.world.grid);
    PathOptions po;
    w.plan = PlanPath(s.path, *w.free_space, w.spec.robot.radius, po);
    Require(w.plan.waypoints.size() >= 2,
            "crowd: the path '" + s.path + "' has no waypoints on '" + w.name + "'");
    w.distance_map = std::make_shared<const DistanceMap>(
        w.spec.world.grid, LocalizerOptions{}.mcl.sensor.max_distance,
        LocalizerOptions{}.mcl.sensor.unknown_is_occupied);
    ModelTrainingOptions mo =
        s.training_quick ? ModelTrainingOptions::Quick() : ModelTrainingOptions{};
    mo.poses = s.training_poses;
    mo.occlusion.probability = s.training_occlusion;
    mo.seed = DeriveSeed(ctx.seed, 100 + wi);
    mo.threads = ctx.threads;
    log::Infof("crowd: training the model of '%s' on the empty map (%d poses)", w.name.c_str(),
               mo.poses);
    w.model = TrainModel(w.spec.world.grid, w.spec.laser, mo, s.worlds[wi]);
  }

  // Drives: per world, crowd size and seed; then the two-robot drives.
  std::vector<DriveKey> keys;
  for (size_t wi = 0; wi < worlds.size(); ++wi) {
    for (size_t c = 0; c < s.people.size(); ++c) {
      for (int k = 0; k < s.seeds; ++k) keys.push_back({wi, c, k, false});
    }
  }
  if (s.two_robots) {
    for (int k = 0; k < s.seeds; ++k) keys.push_back({0, 0, k, true});
  }
  std::vector<std::vector<CrowdDrive>> drives(keys.size());
  MultiRun two_robot_view;
  ParallelFor(static_cast<int>(keys.size()), ctx.threads, [&](int i) {
    const DriveKey& key = keys[i];
    const bool view = key.two_robots && key.seed == 0;
    drives[i] = MakeDrive(s, worlds[key.world], key, ctx.seed, view ? &two_robot_view : nullptr);
  });

  // Localization runs.
  std::vector<CrowdItem> items;
  for (size_t d = 0; d < keys.size(); ++d) {
    for (size_t robot = 0; robot < drives[d].size(); ++robot) {
      for (size_t sc = 0; sc < 2; ++sc) {
        for (const std::string& m : s.methods) {
          if (m == "dr" && sc == 1) continue;  // dead reckoning cannot start unknown
          if (keys[d].two_robots && m != "mcl" && m != "hybrid") continue;
          items.push_back({d, robot, sc, m});
        }
      }
    }
  }
  std::vector<ItemResult> results(items.size());
  {
    Progress progress("crowd", static_cast<long>(items.size()));
    std::atomic<long> done{0};
    std::mutex mu;
    ParallelFor(static_cast<int>(items.size()), ctx.threads, [&](int i) {
      const CrowdItem& it = items[i];
      const DriveKey& key = keys[it.drive];
      const uint64_t seed = DeriveSeed(ctx.seed, 200000 + static_cast<uint64_t>(i));
      results[i] = RunItem(s, worlds[key.world], drives[it.drive][it.robot], it, seed);
      const long n = ++done;
      std::lock_guard<std::mutex> lock(mu);
      progress.Update(n);
    });
    progress.Finish();
  }

  // Metrics, table and figures.
  io::ReportTable table;
  table.caption =
      "Position error among people the map does not show: median / p95 over the "
      "scans of " +
      std::to_string(s.seeds) +
      " seeds (m; inf: the run had no "
      "estimate there), and the share of seeds localized within " +
      std::to_string(s.within_scans) +
      " scans (10 consecutive scans within 0.5 m "
      "and 10 deg).";
  table.header = {"world", "people", "method", "scenario", "pos med", "pos p95", "within"};
  auto select = [&](auto pred) {
    std::vector<const ItemResult*> out;
    for (size_t i = 0; i < items.size(); ++i) {
      if (pred(items[i], keys[items[i].drive])) out.push_back(&results[i]);
    }
    return out;
  };
  for (size_t wi = 0; wi < worlds.size(); ++wi) {
    for (size_t sc = 0; sc < 2; ++sc) {
      std::vector<std::pair<std::string, std::vector<double>>> ys;
      for (const std::string& m : s.methods) {
        if (m == "dr" && sc == 1) continue;
        std::vector<double> med;
        for (size_t c = 0; c < s.people.size(); ++c) {
          const auto runs = select([&](const CrowdItem& it, const DriveKey& k) {
            return !k.two_robots && k.world == wi && k.crowd == c && it.method == m &&
                   it.scenario == sc;
          });
          nlohmann::json j = Aggregate(runs, within_key);
          table.rows.push_back({worlds[wi].name, std::to_string(s.people[c]), m, kScenarios[sc],
                                Fmt(j["position_error_m"]["median"]),
                                Fmt(j["position_error_m"]["p95"]), Fmt(j[within_key], true)});
          const nlohmann::json& mj = j["position_error_m"]["median"];
          med.push_back(mj.is_number() ? std::max(mj.get<double>(), 1e-3)
                                       : std::numeric_limits<double>::quiet_NaN());
          r.metrics["worlds"][worlds[wi].name][m][kScenarios[sc]]
                   ["people_" + std::to_string(s.people[c])] = std::move(j);
        }
        ys.push_back({m, std::move(med)});
      }
      std::vector<double> x;
      const double area =
          static_cast<double>(worlds[wi].spec.world.grid.CountState(CellState::kFree)) *
          std::pow(worlds[wi].spec.world.grid.resolution(), 2);
      for (int n : s.people) x.push_back(100.0 * n / area);
      io::Figure fig = io::LinePlot(
          "crowd: " + worlds[wi].name + ", " + kScenarios[sc] + " - median position error",
          "people per 100 m^2 of free space", "position error (m)", x, ys,
          io::SeriesStyle::kLinesPoints);
      fig.log_y = true;
      const std::string stem = "error_" + worlds[wi].name + "_" + kScenarios[sc];
      r.figures.push_back(FigureRef::From(
          io::WriteFigure(fig, ctx.Path(stem + ".png")),
          "Median position error (m, log scale) against the crowd density (people per 100 m^2 "
          "of free space; 0, 5, 20, 50 people) in " +
              worlds[wi].name + ", " + kScenarios[sc] +
              " scenario, per method; gaps: the median scan had no estimate."));
    }
  }
  if (s.two_robots) {
    for (const std::string& m : {std::string("mcl"), std::string("hybrid")}) {
      if (std::find(s.methods.begin(), s.methods.end(), m) == s.methods.end()) continue;
      for (size_t sc = 0; sc < 2; ++sc) {
        const auto runs = select([&](const CrowdItem& it, const DriveKey& k) {
          return k.two_robots && it.method == m && it.scenario == sc;
        });
        nlohmann::json j = Aggregate(runs, within_key);
        table.rows.push_back({worlds[0].name + " (2 robots)", "0", m, kScenarios[sc],
                              Fmt(j["position_error_m"]["median"]),
                              Fmt(j["position_error_m"]["p95"]), Fmt(j[within_key], true)});
        r.metrics["two_robots"][m][kScenarios[sc]] = std::move(j);
      }
    }
    io::WriteSceneView(ctx.out_dir, "two_robots_view", "two robots on " + worlds[0].name,
                       worlds[0].spec.world, two_robot_view);
    r.notes.push_back("two_robots_view.html replays seed 0 of the two-robot drive.");
  }
  {
    io::CsvWriter csv(ctx.Path("crowd_table.csv"), table.header);
    for (const auto& row : table.rows) csv.AddRow(std::vector<io::CsvCell>(row.begin(), row.end()));
    csv.Commit();
    r.tables.push_back({table, "crowd_table.csv"});
  }
  const std::string rooms_key = "/worlds/rooms/";
  if (std::find(s.worlds.begin(), s.worlds.end(), "rooms") != s.worlds.end() &&
      std::find(s.people.begin(), s.people.end(), 20) != s.people.end()) {
    r.targets.push_back({rooms_key + "mcl/tracking/people_20/position_error_m/median",
                         Comparison::kLessEqual, 0.05,
                         "goal: MCL tracking <= 5 cm median among 20 people in rooms"});
    r.targets.push_back({rooms_key + "hybrid/global/people_20/" + within_key,
                         Comparison::kGreaterEqual, 0.95,
                         "goal: hybrid global localization within 10 scans in >= 95% of seeds "
                         "among 20 people in rooms"});
  }
  r.notes.push_back(
      "Each run: " + std::to_string(s.scans) + " scans, one every " + std::to_string(s.scan_every) +
      " simulation steps along the '" + s.path +
      "' path, from a seeded random step of the drive; the people random-walk at " +
      Fmt(nlohmann::json(s.person_speed)) + " m/s (radius " + Fmt(nlohmann::json(s.person_radius)) +
      " m) and every laser sees them; the map and the "
      "model's training scans do not. MCL reads the likelihood field (Thrun, Burgard, Fox, "
      "Probabilistic Robotics, section 6.4), whose z_rand term bounds the penalty of each beam "
      "that ends on a person" +
      std::string(s.beam_skip ? ", with AMCL's beam skipping." : "."));
  return r;
}

void RegisterCrowd() {
  RegisterExperiment("crowd", "dr, mcl, hybrid, ann, sequence among 0-50 people; two robots",
                     RunCrowd);
}

}  // namespace annloc
