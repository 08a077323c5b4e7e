// annloc localize | replay: run one localizer (dr, markov, mcl, ekf, ann,
// hybrid) on a simulated run in a world or on a recorded CARMEN log, and
// write the estimated trajectory, its scores and the map with truth,
// odometry and estimate drawn. (`annloc map` belongs to the real-data
// commands.)
//
//   annloc localize rooms --method hybrid --scenario global -o out/
//   annloc localize run.log --world rooms --method mcl -o out/
//   annloc replay run.log --method ekf --net out/net --map maps/willow/map.yaml -o out/
//
// Outputs in OUTDIR: trajectory.csv (localize_run.h's WriteTrajectoryCsv),
// metrics.json (ScoreJson plus the run's settings; scores need a truth:
// TRUEPOS lines in a log), map.png (truth green, odometry red, estimate blue).
// On a log, the laser (beams, field of view, beam angles, max range) is the
// one of the log's first front laser message unless --beams is given (then
// the world's laser with that many beams, and every scan must match it).
// The networks of ekf/ann/hybrid come from --net (a ResponsibleNets
// directory, as saved by the compare and grid experiments); without it a
// small one is trained for the world and saved in OUTDIR/net.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/common/random.h"
#include "annloc/experiments/grid_experiment.h"
#include "annloc/experiments/localize_run.h"
#include "annloc/experiments/metrics.h"
#include "annloc/experiments/responsible_nets.h"
#include "annloc/io/carmen.h"
#include "annloc/io/image.h"
#include "annloc/io/limits.h"
#include "annloc/io/output_guard.h"
#include "annloc/io/report.h"
#include "annloc/io/world_file.h"
#include "annloc/localization/factory.h"
#include "apps/annloc/commands.h"

namespace annloc::cli {
namespace {

namespace fs = std::filesystem;

struct LocalizeArgs {
  std::string input;  // world or log
  std::string world;  // --world / --map for logs
  std::string method = "mcl";
  std::string net;
  std::optional<int> particles;
  std::optional<int> beams;
  std::string scenario = "tracking";
  std::string path = "loop";
  double duration = 60.0;
  int scan_every = 4;
  uint64_t seed = 1;
  std::string output;
};

bool LooksLikeLog(const std::string& s) {
  const auto ends = [&](const std::string& suffix) {
    return s.size() >= suffix.size() &&
           s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  return ends(".log") || ends(".log.gz") || ends(".clf") || ends(".txt") || ends(".gz");
}

// The world's network: --net, or a quick one trained and saved in OUTDIR/net.
ResponsibleNets LoadOrTrainNet(const LocalizeArgs& a, const WorldSpec& spec, const fs::path& out,
                               double* stddev_xy, double* stddev_theta) {
  ResponsibleNets nets;
  if (!a.net.empty()) {
    nets = ResponsibleNets::Load(a.net);
  } else {
    std::fprintf(stderr, "annloc: training a network for '%s' (use --net to reuse one)\n",
                 spec.source.c_str());
    LatticeOptions lo;
    lo.spacing_m = 0.5;
    lo.headings = 8;
    lo.max_points = 400;
    ResponsibleNetsOptions o;
    o.split.regions = 4;
    o.region_net.hidden = {32};
    o.region_net.trainer.max_epochs = 150;
    o.classifier.trainer.max_epochs = 100;
    o.seed = DeriveSeed(a.seed, 2);
    nets = ResponsibleNets::Train(CollectLattice(spec, lo, DeriveSeed(a.seed, 1)), o);
    nets.Save(out / "net");
  }
  Require(nets.beams() == spec.laser.beams,
          "--net: the network reads " + std::to_string(nets.beams()) + " beams, the laser has " +
              std::to_string(spec.laser.beams));
  // Measurement noise from held-out poses (median error, floored).
  const Dataset test = CollectTestPoses(spec, 100, 0.1, DeriveSeed(a.seed, 3));
  const PoseErrors e = EvaluateNets(nets, test);
  const ErrorStats pe = Summarize(e.position_m), he = Summarize(e.heading_deg);
  *stddev_xy = std::max(0.05, std::isfinite(pe.median) ? pe.median : 1.0);
  *stddev_theta = DegToRad(std::max(2.0, std::isfinite(he.median) ? he.median : 30.0));
  return nets;
}

void RunLocalize(const LocalizeArgs& a, bool replay) {
  CheckMethod(a.method, "--method: ");
  const fs::path out(a.output);
  io::CheckOutputDirectories({{"-o", out}}, {{"input", a.input}});
  io::EnsureDirectory(out);
  const bool is_log = replay || (LooksLikeLog(a.input) && fs::is_regular_file(a.input));
  std::string world_name = is_log ? a.world : a.input;
  Require(!world_name.empty(), (replay ? std::string("replay") : std::string("localize")) +
                                   ": a log needs --world WORLD or --map MAP.yaml");
  WorldSpec spec = io::LoadWorld(world_name);
  std::optional<io::CarmenLog> log;
  if (is_log) log = io::ReadCarmenLog(a.input);
  // A log without laser options: the laser is the one that took its scans.
  const bool laser_from_log = is_log && !a.beams;
  if (laser_from_log) {
    spec.laser = LaserFromCarmen(*log, spec.laser, a.input);
  } else if (a.beams) {
    io::LaserOverrides ov;
    ov.beams = a.beams;
    spec.laser = io::ApplyLaserOverrides(spec.laser, ov);
  }

  // The records.
  std::vector<LocalizeRecord> records;
  size_t score_from = 0;
  if (is_log) {
    records = RecordsFromCarmen(*log, spec.laser, a.input);
    if (a.scenario == "kidnapped") {
      throw InputError("--scenario kidnapped needs a simulated run (a log cannot be teleported)");
    }
  } else {
    PathOptions po;
    po.loop_laps = 20;
    io::CheckMemoryCost("--duration " + std::to_string(a.duration),
                        a.duration / spec.robot.dt * 13e3);
    const std::vector<ScanStep> steps = DriveScans(spec, a.path, a.duration, a.seed, po);
    std::vector<double> t;
    std::vector<Pose2D> odo, truth;
    std::vector<std::vector<float>> r;
    for (size_t i = 0; i < steps.size(); i += a.scan_every) {
      t.push_back(steps[i].time);
      odo.push_back(steps[i].odometry);
      truth.push_back(steps[i].truth);
      r.push_back(steps[i].ranges);
    }
    records = MakeRecords(t, odo, r, truth, spec.laser, "localize");
    if (a.scenario == "kidnapped") {
      records = KidnapRecords(records, 0, records.size() * 2 / 3, &score_from);
    }
  }
  Require(!records.empty(), "localize: no scans");
  records.front().odometry.previous = records.front().odometry.current;

  // The localizer.
  LocalizerOptions opts;
  if (a.particles) {
    Require(*a.particles >= 1, "--particles must be >= 1");
    opts.mcl.max_particles = *a.particles;
    opts.mcl.min_particles = std::min(opts.mcl.min_particles, *a.particles);
    opts.hybrid.mcl.max_particles = *a.particles;
    opts.hybrid.mcl.min_particles = std::min(opts.hybrid.mcl.min_particles, *a.particles);
  }
  std::optional<ResponsibleNets> nets;
  std::unique_ptr<ResponsibleNetsSource> source;
  if (a.method == "ekf" || a.method == "ann" || a.method == "hybrid") {
    double sxy = 0.1, sth = 0.05;
    nets = LoadOrTrainNet(a, spec, out, &sxy, &sth);
    source = std::make_unique<ResponsibleNetsSource>(*nets, sxy, sth);
  }
  std::unique_ptr<Localizer> loc = MakeMethod(a.method, spec.world.grid, spec.laser, opts, a.seed,
                                              source.get(), nullptr, nets ? nets->ByteSize() : 0);
  const std::optional<Pose2D> start = records.front().truth;
  if (a.scenario == "global") {
    loc->ResetGlobal();
  } else {
    // Tracking from the true start when known, else from the first odometry
    // pose (a log whose odometry frame is the map frame).
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    cov(0, 0) = cov(1, 1) = 0.01;
    cov(2, 2) = DegToRad(5.0) * DegToRad(5.0);
    loc->Reset(start.value_or(records.front().odometry_pose), cov);
  }
  const LocalizeTrace trace = RunLocalizer(*loc, records);
  const LocalizeScore score = ScoreTrace(trace, records, {}, score_from);

  WriteTrajectoryCsv(out / "trajectory.csv", records, trace);
  nlohmann::json m = ScoreJson(score, trace);
  m["method"] = a.method;
  m["scenario"] = a.scenario;
  m["input"] = a.input;
  m["world"] = spec.source;
  m["seed"] = a.seed;
  m["has_truth"] = std::any_of(records.begin(), records.end(),
                               [](const LocalizeRecord& r) { return r.truth.has_value(); });
  m["scored_from_scan"] = score_from;
  m["laser"] = {{"source", laser_from_log ? "log" : "world"},
                {"beams", spec.laser.beams},
                {"fov_deg", RadToDeg(spec.laser.fov)},
                {"first_beam_deg", RadToDeg(spec.laser.mount.theta + spec.laser.angle_min())},
                {"max_range_m", spec.laser.max_range}};
  io::WriteJsonFile(out / "metrics.json", m);

  io::RenderOptions ro;
  ro.scale = std::clamp(
      800 / std::max(1, std::max(spec.world.grid.width(), spec.world.grid.height())), 1, 8);
  ro.line_width = 2;
  io::Polyline truth_line{{}, io::kTruthColor, "truth"};
  io::Polyline odo_line{{}, io::kOdometryColor, "odometry"};
  io::Polyline est_line{{}, io::kEstimateColor, "estimate"};
  // Odometry drawn in the map frame: anchored at the first truth (or the
  // first estimate) like dead reckoning.
  std::optional<Pose2D> anchor = start;
  for (size_t i = 0; i < records.size(); ++i) {
    if (records[i].truth) truth_line.points.push_back(records[i].truth->translation());
    if (!anchor && trace.estimates[i].valid) anchor = trace.estimates[i].pose;
    if (trace.estimates[i].valid) est_line.points.push_back(trace.estimates[i].pose.translation());
  }
  if (anchor) {
    const Pose2D a0 = records.front().odometry_pose;
    for (const LocalizeRecord& r : records) {
      odo_line.points.push_back((*anchor * Between(a0, r.odometry_pose)).translation());
    }
  }
  ro.trajectories = {truth_line, odo_line, est_line};
  io::WritePng((out / "map.png").string(), io::RenderWorld(spec.world, ro));

  std::printf(
      "%s %s on %s: %zu scans, position error median %.3f m p95 %.3f m, heading "
      "median %.2f deg, localized at scan %s, %.1f us per update\n",
      a.method.c_str(), a.scenario.c_str(), a.input.c_str(), records.size(), score.position.median,
      score.position.p95, score.heading.median,
      score.time_to_localize ? std::to_string(*score.time_to_localize).c_str() : "never",
      score.update_us_median);
  std::printf("wrote %s, %s, %s\n", (out / "trajectory.csv").c_str(),
              (out / "metrics.json").c_str(), (out / "map.png").c_str());
}

void AddCommon(CLI::App* c, LocalizeArgs* a) {
  c->add_option("--method", a->method, "dr|markov|mcl|ekf|ann|hybrid")->capture_default_str();
  c->add_option("--net", a->net, "network directory (ResponsibleNets; default: train one)");
  c->add_option("--particles", a->particles, "max particles of mcl/hybrid");
  c->add_option("--beams", a->beams,
                "laser beams (override the world's laser; without it, a log's laser geometry "
                "comes from its scans)");
  c->add_option("--scenario", a->scenario, "tracking|global|kidnapped")
      ->check(CLI::IsMember({"tracking", "global", "kidnapped"}))
      ->capture_default_str();
  c->add_option("--seed", a->seed, "seed of the run and the localizer")->capture_default_str();
  c->add_option("-o,--output", a->output, "output directory")->required();
}

}  // namespace

void RegisterLocalizeCommands(CLI::App& app) {
  auto args = std::make_shared<LocalizeArgs>();
  CLI::App* loc = app.add_subcommand(
      "localize", "run a localizer on a simulated run in WORLD or on a CARMEN log");
  loc->add_option("input", args->input, "world (name or file) or CARMEN log")->required();
  loc->add_option("--world,--map", args->world,
                  "the world of a log (name, world file or map YAML)");
  loc->add_option("--path", args->path, "simulated path: loop|lawnmower|spiral|line|rotate")
      ->capture_default_str();
  loc->add_option("--duration", args->duration, "simulated run length (s)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  loc->add_option("--scan-every", args->scan_every, "simulation steps per scan used")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  AddCommon(loc, args.get());
  loc->callback([args] { RunLocalize(*args, false); });

  auto rargs = std::make_shared<LocalizeArgs>();
  CLI::App* rep = app.add_subcommand("replay", "run a localizer on a CARMEN log");
  rep->add_option("log", rargs->input, "CARMEN log (plain or gzip)")
      ->required()
      ->check(CLI::ExistingFile);
  rep->add_option("--world,--map", rargs->world, "the log's world (name, world file or map YAML)")
      ->required();
  AddCommon(rep, rargs.get());
  rep->callback([rargs] { RunLocalize(*rargs, true); });
}

}  // namespace annloc::cli
