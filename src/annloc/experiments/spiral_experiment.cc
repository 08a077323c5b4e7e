#include "annloc/experiments/spiral_experiment.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <thread>

#include "annloc/common/error.h"
#include "annloc/common/log.h"
#include "annloc/common/progress.h"
#include "annloc/experiments/experiment.h"
#include "annloc/experiments/landmarks_experiment.h"
#include "annloc/io/image.h"
#include "annloc/io/learned_io.h"
#include "annloc/io/report.h"
#include "annloc/io/world_file.h"
#include "annloc/learned/metrics.h"
#include "annloc/sim/collection.h"
#include "annloc/sim/simulator.h"

namespace annloc {

SpiralOptions ReadSpiralOptions(ConfigReader& c, const SpiralOptions& d) {
  SpiralOptions o = d;
  o.linear_speed = c.Get("linear_speed", d.linear_speed, 1e-3, 10.0);
  o.start_radius = c.Get("start_radius", d.start_radius, 1e-3, 100.0);
  o.spacing = c.Get("spacing", d.spacing, 1e-3, 100.0);
  o.max_radius = c.Get("max_radius", d.max_radius, 1e-3, 1000.0);
  o.lookahead = c.Get("lookahead", d.lookahead, 1e-3, 100.0);
  o.side_margin = c.Get("side_margin", d.side_margin, 0.0, 10.0);
  o.avoid_angular_speed = c.Get("avoid_angular_speed", d.avoid_angular_speed, 1e-3, 100.0);
  o.Validate();
  return o;
}

namespace {

struct SpiralRun {
  SimRun run;
  std::vector<SearchObservation> obs;
  std::optional<int> recognised;
  int true_room = -1;  // classifier index of the room at recognition (-1: none)
  double distance_m = 0.0;
  double time_s = 0.0;
};

int ClassIndex(const WorldSpec& spec, const RoomClassifier& c, const Eigen::Vector2d& p) {
  const auto r = spec.world.RoomAt(p);
  if (!r) return -1;
  const auto& n = c.room_names();
  const auto it = std::find(n.begin(), n.end(), spec.world.rooms[*r].name);
  return it == n.end() ? -1 : static_cast<int>(it - n.begin());
}

io::Rgb ConfidenceColor(double c) {
  c = std::clamp(c, 0.0, 1.0);
  return {static_cast<uint8_t>(255 * (1 - c)), static_cast<uint8_t>(200 * c), 40};
}

// One search per start pose, on up to 'threads' threads.
std::vector<SpiralRun> Search(const WorldSpec& spec, const Simulator& sim, const RoomClassifier& cl,
                              const SpiralOptions& so, int consecutive,
                              const std::vector<Pose2D>& poses, double max_time, uint64_t seed,
                              int threads, const std::string& label) {
  std::vector<SpiralRun> runs(poses.size());
  Progress progress(label, static_cast<long>(poses.size()));
  std::atomic<long> finished{0};
  const int t = std::max(1, std::min<int>(threads, static_cast<int>(poses.size())));
  std::vector<std::thread> pool;
  for (int w = 0; w < t; ++w) {
    pool.emplace_back([&, w] {
      for (size_t i = w; i < poses.size(); i += t) {
        LandmarkSearchController c(cl, so, consecutive);
        SpiralRun& sr = runs[i];
        sr.run = sim.Drive(c, poses[i], max_time, DeriveSeed(seed, 100 + i));
        sr.obs = c.observations();
        sr.recognised = c.recognised();
        for (size_t k = 1; k < sr.run.steps.size(); ++k) {
          sr.distance_m += (sr.run.steps[k].true_pose.translation() -
                            sr.run.steps[k - 1].true_pose.translation())
                               .norm();
        }
        sr.time_s = sr.run.steps.empty() ? 0.0 : sr.run.steps.back().time;
        if (!sr.run.steps.empty()) {
          sr.true_room = ClassIndex(spec, cl, sr.run.steps.back().true_pose.translation());
        }
        ++finished;
      }
    });
  }
  for (auto& th : pool) th.join();
  progress.Update(finished.load());
  progress.Finish();
  return runs;
}

// Scores of a set of searches.
struct SearchScores {
  size_t success = 0, recognised = 0, wrong = 0;
  int collisions = 0;
  std::vector<double> dist, time;  // successful runs
  std::vector<double> outcome;     // per run: 1 right, 0 wrong, -1 none
  nlohmann::json Json(size_t n) const {
    const double d = n ? static_cast<double>(n) : 1.0;
    return {{"starts", n},
            {"success_rate", success / d},
            {"recognised_rate", recognised / d},
            {"wrong_rate", wrong / d},
            {"collisions", collisions},
            {"distance_to_recognition_m", ToJson(Summarize(dist))},
            {"time_to_recognition_s", ToJson(Summarize(time))}};
  }
};

SearchScores ScoreSearches(const WorldSpec& spec, const RoomClassifier& cl,
                           const std::vector<SpiralRun>& runs) {
  SearchScores sc;
  for (const SpiralRun& sr : runs) {
    sc.collisions += sr.run.collisions;
    double outcome = -1.0;
    if (sr.recognised && !sr.run.steps.empty()) {
      ++sc.recognised;
      // Right when the recognised room is the one the robot is in, or, in a
      // door zone, one of the rooms the doorway joins.
      const Eigen::Vector2d p = sr.run.steps.back().true_pose.translation();
      bool ok = sr.true_room == *sr.recognised;
      if (!ok && spec.world.DoorAt(p)) {
        for (int w : AcceptableRooms(spec.world, p)) {
          if (spec.world.rooms[w].name == cl.room_names()[*sr.recognised]) ok = true;
        }
      }
      if (ok) {
        ++sc.success;
        sc.dist.push_back(sr.distance_m);
        sc.time.push_back(sr.time_s);
      } else {
        ++sc.wrong;
      }
      outcome = ok ? 1.0 : 0.0;
    }
    sc.outcome.push_back(outcome);
  }
  return sc;
}

// The first 'count' runs on the map, coloured by the classifier's confidence.
void DrawSearches(const WorldSpec& spec, const std::vector<SpiralRun>& runs,
                  const std::vector<Pose2D>& poses, int count, const std::filesystem::path& png) {
  io::RenderOptions ro;
  ro.scale = 2;
  ro.line_width = 2;
  for (int k = 0; k < std::min<int>(count, static_cast<int>(runs.size())); ++k) {
    const SpiralRun& sr = runs[k];
    size_t o = 0;
    for (size_t i = 1; i < sr.run.steps.size(); ++i) {
      while (o + 1 < sr.obs.size() && sr.obs[o].time < sr.run.steps[i].time) ++o;
      const double c = sr.obs.empty() ? 0.0 : sr.obs[o].result.confidence;
      ro.trajectories.push_back(
          {{sr.run.steps[i - 1].true_pose.translation(), sr.run.steps[i].true_pose.translation()},
           ConfidenceColor(c),
           ""});
    }
    ro.points.push_back(poses[k].translation());
  }
  io::WritePng(png.string(), io::RenderWorld(spec.world, ro));
}

}  // namespace

ExperimentResult RunSpiralExperiment(const ExperimentContext& ctx) {
  ConfigReader cfg = ctx.Config();
  const std::string world_name = ctx.world.empty() ? "rooms" : ctx.world;
  RoomTrainingSettings s = ReadRoomTrainingSettings(cfg, ctx.quick, ctx.seed, ctx.threads);
  const int starts = cfg.Get("starts", ctx.quick ? 20 : 60, 1, 100000);
  const double max_time = cfg.Get("max_time_s", ctx.quick ? 60.0 : 120.0, 1.0, 1e6);
  const int consecutive = cfg.Get("consecutive", 5, 1, 10000);
  const int figure_runs = cfg.Get("figure_runs", 4, 0, 100);
  const std::string compare =
      cfg.GetChoice("compare_features", "ranges", {"none", "shape", "fourier", "ranges"});
  const WorldSpec spec = io::LoadWorld(world_name);
  SpiralOptions sd;
  sd.robot_radius = spec.robot.radius;
  SpiralOptions so = ReadSpiralOptions(cfg.Section("spiral"), sd);
  so.duration = max_time;
  cfg.Finish();
  ExperimentResult r;
  r.config_used = cfg.Effective();
  RequireRooms(spec, "spiral");
  log::Info("spiral: world " + world_name + ", seed " + std::to_string(ctx.seed));

  const TrainedRooms tr = TrainRoomClassifier(spec, s, ctx.seed);
  const RoomClassifier& cl = tr.classifier;
  io::WriteRoomClassifier(ctx.Path("rooms_classifier.net"), cl);

  // Unknown random starts, clear of walls.
  const FreeSpace fs(spec.world.grid);
  CollectionSpec cs;
  cs.pattern = "random";
  cs.random.count = starts;
  cs.margin = 0.1;
  Rng start_rng(DeriveSeed(ctx.seed, 10));
  const std::vector<Pose2D> poses =
      CollectionPoses(spec.world, fs, spec.robot.radius, cs, start_rng);
  SimulatorOptions simo;
  simo.steer_by_odometry = true;  // the spiral integrates the heading from odometry
  const Simulator sim(spec, simo);
  const std::vector<SpiralRun> runs =
      Search(spec, sim, cl, so, consecutive, poses, max_time, ctx.seed, ctx.threads, "spiral runs");
  const SearchScores sc = ScoreSearches(spec, cl, runs);
  r.metrics = sc.Json(runs.size());
  r.metrics["features"] = RoomFeaturesName(cl.options().features);
  r.metrics["consecutive"] = consecutive;
  r.metrics["unknown_threshold"] = cl.options().unknown_threshold;
  std::vector<double> col_dist, col_time;
  for (const SpiralRun& sr : runs) {
    col_dist.push_back(sr.distance_m);
    col_time.push_back(sr.time_s);
  }
  io::WriteCsvColumns(ctx.Path("runs.csv"),
                      {"start_x", "start_y", "start_theta", "distance_m", "time_s",
                       "outcome(1 right, 0 wrong, -1 none)"},
                      {[&] {
                         std::vector<double> v;
                         for (auto& p : poses) v.push_back(p.x);
                         return v;
                       }(),
                       [&] {
                         std::vector<double> v;
                         for (auto& p : poses) v.push_back(p.y);
                         return v;
                       }(),
                       [&] {
                         std::vector<double> v;
                         for (auto& p : poses) v.push_back(p.theta);
                         return v;
                       }(),
                       col_dist, col_time, sc.outcome});

  const int drawn = std::min<int>(figure_runs, static_cast<int>(runs.size()));
  DrawSearches(spec, runs, poses, figure_runs, ctx.Path("spiral_runs.png"));
  r.figures.push_back({ctx.Path("spiral_runs.png"),
                       "Spiral searches from " + std::to_string(drawn) +
                           " unknown starts (squares) until a room is recognised, coloured by "
                           "the classifier's confidence (red 0 to green 1). Thesis Fig 4.20.",
                       true});
  io::ReportTable tab = MakeTable(
      "Spiral search with landmark recognition (" + std::to_string(runs.size()) +
          " unknown starts, " + std::to_string(consecutive) + " scans in a row at confidence >= " +
          io::FormatNumber(cl.options().unknown_threshold) + ")",
      {"classifier input", "success rate", "wrong", "not recognised", "collisions",
       "median distance (m)", "p95 distance (m)", "median time (s)"});
  auto row = [&](const std::string& name, const SearchScores& x) {
    tab.rows.push_back({name, io::FormatNumber(x.success / static_cast<double>(runs.size())),
                        std::to_string(x.wrong), std::to_string(runs.size() - x.recognised),
                        std::to_string(x.collisions), io::FormatNumber(Summarize(x.dist).median),
                        io::FormatNumber(Summarize(x.dist).p95),
                        io::FormatNumber(Summarize(x.time).median)});
  };
  row(RoomFeaturesName(cl.options().features) + " (default)", sc);
  if (compare != "none" && compare != RoomFeaturesName(cl.options().features)) {
    // A weaker classifier from the same samples: the spiral has to carry the
    // robot further before it is sure.
    RoomTrainingSettings s2 = s;
    s2.classifier.features = RoomFeaturesFromName(compare);
    const TrainedRooms tr2 = TrainRoomClassifier(spec, s2, ctx.seed);
    const std::vector<SpiralRun> runs2 =
        Search(spec, sim, tr2.classifier, so, consecutive, poses, max_time, ctx.seed, ctx.threads,
               "spiral runs (" + compare + ")");
    const SearchScores sc2 = ScoreSearches(spec, tr2.classifier, runs2);
    r.metrics[compare] = sc2.Json(runs2.size());
    row(compare, sc2);
    DrawSearches(spec, runs2, poses, figure_runs, ctx.Path("spiral_runs_" + compare + ".png"));
    r.figures.push_back({ctx.Path("spiral_runs_" + compare + ".png"),
                         "The same starts with a classifier on the " + compare +
                             " input, which is less sure of itself, so the spiral has to carry "
                             "the robot further before a room is recognised (and it is wrong "
                             "more often).",
                         true});
  }
  r.tables.push_back({tab, "runs.csv"});
  r.targets.push_back(
      {"/collisions", Comparison::kLessEqual, 0.0, "goal: the spiral never collides"});
  r.targets.push_back({"/starts", Comparison::kGreaterEqual, 50.0, "goal: >= 50 spiral starts"});
  r.notes.push_back(
      "The spiral takes its heading changes from odometry; neither the spiral nor the "
      "recognition uses the map or the true pose. Success: the recognised room is the room "
      "the robot is in when it stops (in a door zone: one the doorway joins).");
  return r;
}

}  // namespace annloc
