#include "annloc/experiments/line_experiment.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>

#include "annloc/common/error.h"
#include "annloc/experiments/learned_config.h"
#include "annloc/experiments/live_run.h"
#include "annloc/experiments/network_report.h"
#include "annloc/io/fann_net_io.h"
#include "annloc/io/plot.h"
#include "annloc/io/report.h"
#include "annloc/io/world_file.h"
#include "annloc/learned/metrics.h"
#include "annloc/learned/scan_net.h"
#include "annloc/localization/ekf.h"
#include "annloc/sim/collection.h"
#include "annloc/sim/free_space.h"
#include "annloc/sim/paths.h"

namespace annloc {

namespace {

std::string Num3(const nlohmann::json& v) {
  return v.is_number() ? io::FormatNumber(std::round(v.get<double>() * 1000) / 1000)
                       : std::string("n/a");
}

}  // namespace

ExperimentResult RunLineExperiment(const ExperimentContext& ctx) {
  ConfigReader cfg = ctx.Config();
  const std::string world_name = ctx.world.empty() ? "arena-items" : ctx.world;
  const int points = cfg.Get("points", ctx.quick ? 24 : 46, 1, 100000);
  const int headings = cfg.Get("headings", ctx.quick ? 24 : 72, 1, 100000);
  const int extra_random = cfg.Get("extra_random", ctx.quick ? 600 : 40000, 0, 10000000);
  const double y_jitter = cfg.Get("y_jitter_m", 0.03, 0.0, 1.0);
  const int test_poses = cfg.Get("test_poses", ctx.quick ? 300 : 1000, 1, 10000000);
  const bool combined = cfg.Get("combined", false);
  const HeadingEncoding encoding = HeadingEncodingFromName(
      cfg.GetChoice("encoding", "sincos", {"sincos", "single"}), cfg.Where("encoding"));
  const ScanScale scan_scale =
      cfg.GetChoice("scan_scale", "symmetric", {"symmetric", "unit"}) == "unit"
          ? ScanScale::kUnit
          : ScanScale::kSymmetric;
  const WorldSpec spec = io::LoadWorld(world_name);
  // x features: for a 360-degree laser the scan's DFT aligned to its first
  // harmonic's phase (as in grid; standardised), which keeps the position
  // information the magnitudes drop. Other lasers: magnitudes.
  const bool full_circle = std::abs(spec.laser.fov - 2 * kPi) < 1e-9;
  const ScanFeatures x_features =
      ScanFeaturesFromName(cfg.GetChoice("x_features", full_circle ? "aligned" : "fourier",
                                         {"ranges", "fourier", "aligned"}),
                           cfg.Where("x_features"));
  const bool aligned = x_features == ScanFeatures::kAlignedFourier;
  const int fourier_terms =
      cfg.Get("fourier_terms", aligned ? 16 : (ctx.quick ? 32 : 48), 1, 100000);
  ScanNetOptions h_defaults;
  h_defaults.hidden = {ctx.quick ? 16 : 32};
  h_defaults.trainer.max_epochs = ctx.quick ? 150 : 500;
  ScanNetOptions x_defaults = h_defaults;
  x_defaults.trainer.max_epochs = ctx.quick ? 400 : 3000;  // few inputs: cheap epochs
  ScanNetOptions x_net = ReadScanNetOptions(cfg.Section("x_network"), x_defaults,
                                            DeriveSeed(ctx.seed, 11), ctx.threads);
  ScanNetOptions h_net = ReadScanNetOptions(cfg.Section("heading_network"), h_defaults,
                                            DeriveSeed(ctx.seed, 12), ctx.threads);
  ConfigReader& live_cfg = cfg.Section("live");
  const double live_duration = live_cfg.Get("duration_s", ctx.quick ? 45.0 : 150.0, 0.1, 1e6);
  const int line_stops = live_cfg.Get("line_stops", ctx.quick ? 2 : 5, 2, 1000);
  const int line_passes = live_cfg.Get("line_passes", 1, 1, 1000);
  const double odom_scale = live_cfg.Get("odometry_noise_scale", 1.0, 0.0, 1000.0);
  const bool use_ekf = live_cfg.Get("ekf", true);
  cfg.Finish();

  ExperimentResult r;
  r.config_used = cfg.Effective();
  std::cout << "line: seed " << ctx.seed << (ctx.quick ? " (quick)" : "") << ", world "
            << world_name << "\n";

  const FreeSpace fs(spec.world.grid);
  Rng rng(DeriveSeed(ctx.seed, 7));

  // The line: the row of the `line` path (most open point's row, its free
  // run eroded by radius + margin).
  PathOptions po;
  po.line_stops = line_stops;
  po.line_passes = line_passes;
  const PathPlan plan = PlanPath("line", fs, spec.robot.radius, po);
  const double line_y = plan.start.y;
  double x_min = plan.start.x, x_max = plan.start.x;
  for (const Waypoint& w : plan.waypoints) {
    if (std::abs(w.position.y() - line_y) < 1e-6) {
      x_min = std::min(x_min, w.position.x());
      x_max = std::max(x_max, w.position.x());
    }
  }
  Require(x_max > x_min, "line: the world has no free run along x for the line");

  // Training: the thesis pattern (points x headings) plus random poses along
  // the line (x uniform, heading uniform, y jittered) between the points.
  CollectionSpec cs;
  cs.pattern = "line";
  cs.line.points = points;
  cs.line.headings = headings;
  cs.line.y = line_y;
  cs.line.x_min = x_min;
  cs.line.x_max = x_max;
  Dataset train_set = Collect(spec, cs, DeriveSeed(ctx.seed, 1));
  const size_t pattern_size = train_set.size();
  {
    std::vector<Pose2D> extra;
    for (int i = 0; i < extra_random; ++i) {
      extra.push_back({Uniform(rng, x_min, x_max), line_y + Uniform(rng, -y_jitter, y_jitter),
                       Uniform(rng, -kPi, kPi)});
    }
    Dataset more = ScanPoses(spec, extra, true, DeriveSeed(ctx.seed, 2));
    for (auto& smp : more.samples) train_set.samples.push_back(std::move(smp));
  }
  // Test: new random poses along the line (continuous x and heading, so none
  // is a training pose), fresh laser noise.
  std::vector<Pose2D> tposes;
  for (int i = 0; i < test_poses; ++i) {
    tposes.push_back({Uniform(rng, x_min, x_max), line_y + Uniform(rng, -y_jitter, y_jitter),
                      Uniform(rng, -kPi, kPi)});
  }
  const Dataset test_set = ScanPoses(spec, tposes, true, DeriveSeed(ctx.seed, 3));

  // Networks.
  struct Net {
    std::string name;
    ScanNetCodec codec;
    TrainedScanNet trained;
  };
  std::vector<Net> nets;
  if (combined) {
    TargetSpec t;
    t.x = true;
    t.heading = encoding;
    nets.push_back({"x+heading", ScanNetCodec::ForDataset(train_set.meta, t, scan_scale), {}});
  } else {
    TargetSpec tx;
    tx.x = true;
    TargetSpec th;
    th.heading = encoding;
    nets.push_back({"x",
                    ScanNetCodec::ForDataset(train_set.meta, tx, scan_scale, x_features,
                                             std::min(fourier_terms, spec.laser.beams / 2 + 1)),
                    {}});
    nets.push_back({"heading", ScanNetCodec::ForDataset(train_set.meta, th, scan_scale), {}});
    if (aligned) nets[0].codec.FitStandardization(train_set);
  }
  double training_time = 0;
  size_t bytes = 0;
  for (Net& n : nets) {
    const nn::TrainData train = BuildTrainData(train_set, n.codec);
    const nn::TrainData test = BuildTrainData(test_set, n.codec);
    const ScanNetOptions& o = (n.name == "heading") ? h_net : x_net;
    n.trained = TrainScanNetwork(o, train, &test, "line " + n.name);
    training_time += n.trained.training_time_s;
    bytes += n.trained.network.ByteSize();
    io::WriteFannNet(
        ctx.Path("line_" + std::string(n.name == "x+heading" ? "combined" : n.name) + ".net"),
        n.trained.network);
  }
  std::vector<NetworkPart> parts;
  for (const Net& n : nets) parts.push_back({&n.trained.network, n.codec});

  // Held-out evaluation.
  NetworkPoseSource source(parts);
  std::vector<double> x_err, h_err;
  {
    io::CsvWriter w(ctx.Path("test_errors.csv"),
                    {"true_x", "true_y", "true_heading_deg", "network_x", "network_heading_deg",
                     "x_error_m", "heading_error_deg"});
    for (const Sample& smp : test_set.samples) {
      const ScanNetOutput o = source.Predict(smp.ranges);
      x_err.push_back(std::abs(*o.x - smp.pose.x));
      h_err.push_back(HeadingErrorDeg(*o.theta, smp.pose.theta));
      w.AddRow(std::vector<double>{smp.pose.x, smp.pose.y, RadToDeg(smp.pose.theta), *o.x,
                                   RadToDeg(*o.theta), x_err.back(), h_err.back()});
    }
    w.Commit();
  }
  const ErrorStats x_stats = Summarize(x_err);
  const ErrorStats h_stats = Summarize(h_err);
  // Measurement noise for the EKF from the held-out errors (robust: 1.4826
  // MAD-like scale from the median absolute error, floored).
  NetworkPoseSourceOptions so;
  so.stddev_x = std::max(0.02, 1.4826 * x_stats.median);
  so.stddev_theta = std::max(DegToRad(1.0), DegToRad(1.4826 * h_stats.median));
  NetworkPoseSource ekf_source(parts, so);

  // Inference: all networks on one scan.
  std::vector<std::vector<float>> scans;
  for (size_t i = 0; i < std::min<size_t>(test_set.size(), 200); ++i) {
    scans.push_back(test_set.samples[i].ranges);
  }
  std::vector<std::vector<float>> ins(nets.size()), outs(nets.size());
  for (size_t k = 0; k < nets.size(); ++k) {
    ins[k].resize(nets[k].codec.num_inputs());
    outs[k].resize(nets[k].codec.num_outputs());
  }
  volatile double sink = 0;
  const double us = MedianMicros(
      [&](size_t i) {
        for (size_t k = 0; k < nets.size(); ++k) {
          nets[k].codec.EncodeInput(scans[i % scans.size()], ins[k]);
          nets[k].trained.network.Run(ins[k], outs[k]);
          const ScanNetOutput d = nets[k].codec.Decode(outs[k]);
          sink = sink + d.x.value_or(0.0) + d.theta.value_or(0.0);
        }
      },
      2000);

  // Live: back and forth along the line, turning at the stops.
  LiveRunOptions lo;
  lo.path = "line";
  lo.path_options = po;
  lo.duration_s = live_duration;
  lo.seed = DeriveSeed(ctx.seed, 4);
  lo.odometry_noise_scale = odom_scale;
  EkfLocalizer ekf(spec.laser, EkfOptions{}, &ekf_source);
  std::vector<NamedEstimator> est;
  est.push_back({"network", [&](const LiveInput& li) -> std::optional<LiveEstimate> {
                   const ScanNetOutput o = source.Predict(li.scan.ranges);
                   LiveEstimate e;
                   e.x = o.x;
                   e.theta = o.theta;
                   e.confidence = o.heading_norm ? std::min(1.0, *o.heading_norm) : 1.0;
                   return e;
                 }});
  if (use_ekf) {
    est.push_back({"ekf", [&](const LiveInput& li) -> std::optional<LiveEstimate> {
                     if (li.first) {
                       // Known start, as the odometry's.
                       ekf.Reset(li.dead_reckoning,
                                 Eigen::Vector3d(0.01, 0.01, 0.001).asDiagonal());
                     }
                     const PoseEstimate p = ekf.Update(li.odometry, li.scan);
                     if (!p.valid) return std::nullopt;
                     return LiveEstimate{p.pose.x, p.pose.y, p.pose.theta, p.confidence};
                   }});
  }
  const LiveTrace live = RunLive(spec, lo, est);
  WriteLiveCsv(live, ctx.Path("live.csv"));
  const nlohmann::json lj = LiveErrorsJson(live);

  // Metrics.
  r.metrics["world"] = world_name;
  r.metrics["line"] = {{"y", line_y}, {"x_min", x_min}, {"x_max", x_max}};
  r.metrics["training_samples"] = train_set.size();
  r.metrics["training_pattern_samples"] = pattern_size;
  r.metrics["test_samples"] = test_set.size();
  r.metrics["network"] = {{"position_error_m", ToJson(x_stats)},
                          {"heading_error_deg", ToJson(h_stats)}};
  r.metrics["odometry"] = {{"position_error_m", lj["odometry"]["x_error_m"]},
                           {"heading_error_deg", lj["odometry"]["heading_error_deg"]}};
  r.metrics["live"] = lj;
  r.metrics["training_time_s"] = training_time;
  r.metrics["inference_us_per_scan"] = us;
  r.metrics["network_bytes"] = bytes;

  r.targets.push_back({"/network/position_error_m/median", Comparison::kLessEqual, 0.05,
                       "goal: x from one scan along the line (thesis 4.1.2)"});
  r.targets.push_back(
      {"/inference_us_per_scan", Comparison::kLessEqual, 20.0, "goal: inference per scan"});

  // Figures: training curves (Fig 4.9), live x / heading (Figs 4.11, 4.12),
  // errors, the path on the map.
  {
    std::vector<NamedCurve> curves;
    for (const Net& n : nets) curves.push_back({n.name, &n.trained.curve});
    r.figures.push_back(FigureRef::From(
        WriteTrainingCurves(curves, "Line networks: MSE during training (" + world_name + ")",
                            ctx.Path("mse.png")),
        "FANN MSE per epoch of the line networks in " + world_name +
            ", training set and held-out test poses (thesis Fig 4.9)."));
  }
  LiveFigureOptions fo;
  fo.title = "line in " + world_name;
  fo.x = true;
  fo.heading = true;
  for (auto& f : WriteLiveFigures(live, spec.world, ctx.out_dir, "live", fo)) {
    r.figures.push_back(f);
  }
  // Held-out x error against x (where along the line it is hard).
  {
    std::vector<double> tx, ex;
    for (size_t i = 0; i < test_set.size(); ++i) {
      tx.push_back(test_set.samples[i].pose.x);
      ex.push_back(x_err[i]);
    }
    io::Figure f = io::LinePlot("Held-out x error along the line", "true x (m)", "|x error| (m)",
                                tx, {{"network", ex}}, io::SeriesStyle::kPoints);
    f.extra_commands.push_back("set grid");
    r.figures.push_back(FigureRef::From(io::WriteFigure(f, ctx.Path("test_x_error.png")),
                                        "Absolute x error (m) of the x network on held-out "
                                        "random poses along the line "
                                        "(continuous x and heading, y jitter, laser noise), "
                                        "against the true x."));
  }

  // Tables.
  {
    std::vector<NetworkInfo> infos;
    for (const Net& n : nets) {
      const std::string input = DescribeInput(n.codec);
      infos.push_back({n.name, &n.trained.network, &n.trained, n.codec.targets.Describe(), input});
    }
    TableRef t{NetworkInfoTable("ANN configuration and training values of the x-axis "
                                "networks (thesis Table 4.3)",
                                infos),
               "network_table.csv"};
    io::CsvWriter w(ctx.Path("network_table.csv"), t.table.header);
    for (const auto& row : t.table.rows) w.AddRow(std::vector<io::CsvCell>(row.begin(), row.end()));
    w.Commit();
    r.tables.push_back(t);
  }
  {
    io::ReportTable t;
    t.caption = "Errors along the line: held-out poses and the live run";
    t.header = {"source",    "x median (m)",         "x p95 (m)",
                "x max (m)", "heading median (deg)", "heading p95 (deg)"};
    t.rows.push_back({"network (held-out)",
                      Num3(r.metrics["network"]["position_error_m"]["median"]),
                      Num3(r.metrics["network"]["position_error_m"]["p95"]),
                      Num3(r.metrics["network"]["position_error_m"]["max"]),
                      Num3(r.metrics["network"]["heading_error_deg"]["median"]),
                      Num3(r.metrics["network"]["heading_error_deg"]["p95"])});
    for (const std::string n : {"network", "ekf", "odometry"}) {
      if (!lj.contains(n)) continue;
      t.rows.push_back({n + " (live)", Num3(lj[n]["x_error_m"]["median"]),
                        Num3(lj[n]["x_error_m"]["p95"]), Num3(lj[n]["x_error_m"]["max"]),
                        Num3(lj[n]["heading_error_deg"]["median"]),
                        Num3(lj[n]["heading_error_deg"]["p95"])});
    }
    r.tables.push_back({t, {}});
  }
  r.notes.push_back("The line is y = " + io::FormatNumber(std::round(line_y * 1000) / 1000) +
                    " m from x = " + io::FormatNumber(std::round(x_min * 1000) / 1000) + " to " +
                    io::FormatNumber(std::round(x_max * 1000) / 1000) +
                    " m (the `line` path's row). Training: " + std::to_string(points) +
                    " points x " + std::to_string(headings) + " headings plus " +
                    std::to_string(extra_random) +
                    " random poses along the line; held-out test poses are new random poses "
                    "(continuous x and heading, y within +-" +
                    io::FormatNumber(y_jitter) + " m), with laser noise.");
  if (!combined && x_features == ScanFeatures::kFourierMagnitude) {
    r.notes.push_back(
        "Beyond the thesis: the x network reads the magnitudes of the scan's "
        "discrete Fourier "
        "transform (" +
        std::to_string(nets[0].codec.fourier_terms) +
        " terms) instead of the raw ranges. For a 360-degree laser turning the "
        "robot shifts "
        "the scan circularly, which leaves these magnitudes unchanged, so the "
        "x network need "
        "not learn to ignore the heading (x_features: ranges gives the thesis' "
        "input).");
  }
  if (!combined && aligned) {
    r.notes.push_back(
        "Beyond the thesis: the x network reads the scan's discrete Fourier transform (" +
        std::to_string(nets[0].codec.fourier_terms) +
        " terms) rotated to the phase of its first harmonic, standardised (as grid's "
        "networks). Turning the robot only shifts that phase, so the inputs depend on the "
        "position alone, and unlike the magnitudes they keep the harmonics' relative phases "
        "(x_features: fourier gives the magnitudes, ranges the thesis' input).");
  }
  r.notes.push_back(
      "position_error_m is the |x error| (the networks estimate x only); "
      "odometry's is its "
      "|x error| during the live run. The ekf estimator fuses odometry with "
      "the networks "
      "(NetworkPoseSource; y is left to odometry through a huge measurement "
      "variance).");
  if (!live.completed) {
    r.notes.push_back("The live run ended at its duration before the path was complete.");
  }
  return r;
}

void RegisterLineExperiment() {
  RegisterExperiment("line",
                     "x position and heading from one scan along a line, live back and forth "
                     "(thesis 4.1.2, Figs 4.8-4.12, Table 4.3)",
                     RunLineExperiment);
}

}  // namespace annloc
