#include "annloc/experiments/rotation_experiment.h"

#include <algorithm>
#include <cmath>
#include <iostream>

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
#include "annloc/sim/collection.h"
#include "annloc/sim/free_space.h"
#include "annloc/sim/paths.h"

namespace annloc {

namespace {

struct RotationSettings {
  std::vector<std::string> worlds;
  std::string primary;
  std::vector<double> points;  // flat x0, y0, x1, y1, ...; empty = auto
  int headings = 360;
  int repeats = 2;
  double train_jitter_m = 0.02;
  int test_headings = 360;
  double test_jitter_m = 0.05;
  HeadingEncoding encoding = HeadingEncoding::kSinCos;
  ScanScale scan_scale = ScanScale::kSymmetric;
  ScanNetOptions net;
  double live_duration_s = 30.0;
  int live_turns = 2;
  double live_odometry_noise_scale = 1.0;
};

// Errors by class: the symmetry of a square arena makes a network confuse
// headings 90 and 180 degrees apart.
nlohmann::json SymmetryJson(const std::vector<double>& err) {
  double near0 = 0, near90 = 0, near180 = 0, other = 0;
  for (double e : err) {
    if (e < 10) {
      ++near0;
    } else if (std::abs(e - 90) <= 10) {
      ++near90;
    } else if (e >= 170) {
      ++near180;
    } else {
      ++other;
    }
  }
  const double n = std::max<double>(1.0, static_cast<double>(err.size()));
  return {{"fraction_below_10_deg", near0 / n},
          {"fraction_near_90_deg", near90 / n},
          {"fraction_near_180_deg", near180 / n},
          {"fraction_other", other / n}};
}

struct WorldOutcome {
  std::string name;
  TrainedScanNet trained;
  ScanNetCodec codec;
  std::vector<double> test_errors;
  LiveTrace live;
  nlohmann::json metrics;
};

}  // namespace

ExperimentResult RunRotationExperiment(const ExperimentContext& ctx) {
  ConfigReader cfg = ctx.Config();
  RotationSettings s;
  s.worlds = cfg.Get("worlds", std::vector<std::string>{"arena", "arena-items"});
  if (!ctx.world.empty()) s.worlds = {ctx.world};  // --world replaces the list
  Require(!s.worlds.empty(), cfg.Where("worlds") + "key 'worlds' must list at least one world");
  const std::string default_primary =
      std::find(s.worlds.begin(), s.worlds.end(), "arena-items") != s.worlds.end()
          ? "arena-items"
          : s.worlds.back();
  s.primary = cfg.Get("primary_world", default_primary);
  if (std::find(s.worlds.begin(), s.worlds.end(), s.primary) == s.worlds.end()) {
    throw InputError(cfg.Where("primary_world") + "key 'primary_world' must be one of 'worlds'");
  }
  s.points = cfg.Get("points", std::vector<double>{});
  if (s.points.size() % 2 != 0) {
    throw InputError(cfg.Where("points") +
                     "key 'points' must be a flat list of x, y pairs (m), e.g. [5, 5, 3, 4]");
  }
  s.headings = cfg.Get("headings", ctx.quick ? 180 : 360, 1, 100000);
  s.repeats = cfg.Get("repeats", ctx.quick ? 4 : 24, 1, 1000);
  s.train_jitter_m = cfg.Get("train_jitter_m", 0.08, 0.0, 1.0);
  s.test_headings = cfg.Get("test_headings", ctx.quick ? 180 : 360, 1, 100000);
  s.test_jitter_m = cfg.Get("test_jitter_m", 0.05, 0.0, 1.0);
  s.encoding = HeadingEncodingFromName(cfg.GetChoice("encoding", "sincos", {"sincos", "single"}),
                                       cfg.Where("encoding"));
  s.scan_scale = cfg.GetChoice("scan_scale", "symmetric", {"symmetric", "unit"}) == "unit"
                     ? ScanScale::kUnit
                     : ScanScale::kSymmetric;
  ScanNetOptions net_defaults;
  net_defaults.hidden = {ctx.quick ? 16 : 32};
  net_defaults.trainer.max_epochs = ctx.quick ? 200 : 800;
  s.net = ReadScanNetOptions(cfg.Section("network"), net_defaults, DeriveSeed(ctx.seed, 10),
                             ctx.threads);
  ConfigReader& live_cfg = cfg.Section("live");
  s.live_duration_s = live_cfg.Get("duration_s", ctx.quick ? 16.0 : 30.0, 0.1, 100000.0);
  s.live_turns = live_cfg.Get("turns", ctx.quick ? 1 : 2, 1, 1000);
  s.live_odometry_noise_scale = live_cfg.Get("odometry_noise_scale", 1.0, 0.0, 1000.0);
  cfg.Finish();

  ExperimentResult r;
  r.config_used = cfg.Effective();
  std::cout << "rotation: seed " << ctx.seed << (ctx.quick ? " (quick)" : "") << "\n";

  std::vector<WorldOutcome> outcomes;
  for (size_t wi = 0; wi < s.worlds.size(); ++wi) {
    const std::string& wname = s.worlds[wi];
    const WorldSpec spec = io::LoadWorld(wname);
    const FreeSpace fs(spec.world.grid);
    const uint64_t wseed = DeriveSeed(ctx.seed, 100 + wi);
    Rng rng(DeriveSeed(wseed, 7));

    // Points: given, or the most open point of the largest free component
    // (where the live rotate path turns).
    std::vector<Eigen::Vector2d> points;
    for (size_t i = 0; i + 1 < s.points.size(); i += 2) {
      points.emplace_back(s.points[i], s.points[i + 1]);
    }
    if (points.empty()) points.push_back(OpenStartPose(fs, spec.robot.radius).translation());

    // Training: the collection pattern (repeats = new laser noise) plus, with
    // train_jitter_m, repeats at positions jittered within +-jitter.
    CollectionSpec cs;
    cs.pattern = "rotation";
    cs.rotation.points = points;
    cs.rotation.headings = s.headings;
    cs.rotation.repeats = 1;
    Dataset train_set = Collect(spec, cs, DeriveSeed(wseed, 1));
    if (s.repeats > 1) {
      std::vector<Pose2D> extra;
      const double step = 2 * kPi / s.headings;
      for (int rep = 1; rep < s.repeats; ++rep) {
        for (const auto& p : points) {
          for (int h = 0; h < s.headings; ++h) {
            Pose2D q{p.x(), p.y(), NormalizeAngle(h * step)};
            q.x += Uniform(rng, -s.train_jitter_m, s.train_jitter_m);
            q.y += Uniform(rng, -s.train_jitter_m, s.train_jitter_m);
            extra.push_back(q);
          }
        }
      }
      Dataset more = ScanPoses(spec, extra, true, DeriveSeed(wseed, 2));
      for (auto& smp : more.samples) train_set.samples.push_back(std::move(smp));
    }
    // Test: headings half a training step off the training ones (none of
    // them is a training heading), jittered positions, laser noise.
    std::vector<Pose2D> test_poses;
    {
      const double step = 2 * kPi / s.test_headings;
      const double offset = kPi / s.headings;  // half a training step
      for (const auto& p : points) {
        for (int h = 0; h < s.test_headings; ++h) {
          Pose2D q{p.x(), p.y(), NormalizeAngle(offset + h * step)};
          q.x += Uniform(rng, -s.test_jitter_m, s.test_jitter_m);
          q.y += Uniform(rng, -s.test_jitter_m, s.test_jitter_m);
          test_poses.push_back(q);
        }
      }
    }
    const Dataset test_set = ScanPoses(spec, test_poses, true, DeriveSeed(wseed, 3));

    TargetSpec ts;
    ts.heading = s.encoding;
    WorldOutcome o;
    o.name = wname;
    o.codec = ScanNetCodec::ForDataset(train_set.meta, ts, s.scan_scale);
    const nn::TrainData train = BuildTrainData(train_set, o.codec);
    const nn::TrainData test = BuildTrainData(test_set, o.codec);
    ScanNetOptions net = s.net;
    net.seed = DeriveSeed(s.net.seed, wi);
    o.trained = TrainScanNetwork(net, train, &test, "rotation " + wname);

    for (const Sample& smp : test_set.samples) {
      const ScanNetOutput out = o.codec.Predict(o.trained.network, smp.ranges);
      o.test_errors.push_back(HeadingErrorDeg(*out.theta, smp.pose.theta));
    }

    // Live: the robot turns in place at the most open point.
    LiveRunOptions lo;
    lo.path = "rotate";
    lo.path_options.turns = s.live_turns;
    lo.duration_s = s.live_duration_s;
    lo.seed = DeriveSeed(wseed, 4);
    lo.odometry_noise_scale = s.live_odometry_noise_scale;
    const nn::Network& netref = o.trained.network;
    const ScanNetCodec codec = o.codec;
    std::vector<float> in(codec.num_inputs()), outbuf(codec.num_outputs());
    o.live =
        RunLive(spec, lo, {{"network", [&](const LiveInput& li) -> std::optional<LiveEstimate> {
                              codec.EncodeInput(li.scan.ranges, in);
                              netref.Run(in, outbuf);
                              const ScanNetOutput d = codec.Decode(outbuf);
                              LiveEstimate e;
                              e.theta = d.theta;
                              e.confidence = d.heading_norm ? std::min(1.0, *d.heading_norm) : 1.0;
                              return e;
                            }}});

    std::vector<std::vector<float>> scans;
    for (size_t i = 0; i < std::min<size_t>(test_set.size(), 200); ++i) {
      scans.push_back(test_set.samples[i].ranges);
    }
    const double us = InferenceMicrosPerScan(o.trained.network, o.codec, scans, 2000);

    // Files: the network, the test errors, the live trace.
    const std::string tag = wname;
    io::WriteFannNet(ctx.Path("rotation_" + tag + ".net"), o.trained.network);
    {
      io::CsvWriter w(ctx.Path("test_errors_" + tag + ".csv"),
                      {"x", "y", "true_heading_deg", "network_heading_deg", "error_deg"});
      for (size_t i = 0; i < test_set.size(); ++i) {
        const Sample& smp = test_set.samples[i];
        const ScanNetOutput out = o.codec.Predict(o.trained.network, smp.ranges);
        w.AddRow(std::vector<double>{smp.pose.x, smp.pose.y, RadToDeg(smp.pose.theta),
                                     RadToDeg(*out.theta), o.test_errors[i]});
      }
      w.Commit();
    }
    WriteLiveCsv(o.live, ctx.Path("live_" + tag + ".csv"));

    const nlohmann::json live = LiveErrorsJson(o.live);
    nlohmann::json m;
    m["points"] = nlohmann::json::array();
    for (const auto& p : points) m["points"].push_back({p.x(), p.y()});
    m["training_samples"] = train.size();
    m["test_samples"] = test.size();
    m["network"] = {{"heading_error_deg", ToJson(Summarize(o.test_errors))}};
    m["odometry"] = {{"heading_error_deg", live["odometry"]["heading_error_deg"]}};
    m["live"] = live;
    m["symmetry"] = SymmetryJson(o.test_errors);
    m["training_time_s"] = o.trained.training_time_s;
    m["inference_us_per_scan"] = us;
    m["network_bytes"] = o.trained.network.ByteSize();
    m["final_train_mse_fann"] = o.trained.curve.empty() ? 0.0 : o.trained.curve.back().mse_fann;
    m["final_test_mse_fann"] = o.trained.curve.empty() ? 0.0 : o.trained.curve.back().test_mse_fann;
    o.metrics = m;
    r.metrics["worlds"][wname] = m;

    // Figures per world: training curve (Figs 4.3 / 4.5's halves) and the
    // live run (Fig 4.7).
    r.figures.push_back(FigureRef::From(
        WriteTrainingCurves({{wname, &o.trained.curve}},
                            "Rotation network MSE during training (" + wname + ")",
                            ctx.Path("mse_" + tag + ".png")),
        "FANN MSE of the heading network per epoch in " + wname + " (" +
            std::string(HeadingEncodingName(s.encoding)) +
            " encoding): training set and held-out test headings (thesis Fig 4.3/4.5)."));
    LiveFigureOptions fo;
    fo.title = "rotation in " + wname;
    fo.x = false;
    fo.map = false;
    auto live_figs = WriteLiveFigures(o.live, spec.world, ctx.out_dir, "live_" + tag, fo);
    for (auto& f : live_figs) {
      // Only the heading figures mean something when turning in place.
      if (f.path.filename().string().find("position_error") != std::string::npos) continue;
      r.figures.push_back(f);
    }
    outcomes.push_back(std::move(o));
  }

  // Both training curves on one plot (Fig 4.5).
  if (outcomes.size() > 1) {
    std::vector<NamedCurve> curves;
    for (const auto& o : outcomes) curves.push_back({o.name, &o.trained.curve});
    r.figures.insert(r.figures.begin(),
                     FigureRef::From(WriteTrainingCurves(curves,
                                                         "Rotation network MSE with and "
                                                         "without items",
                                                         ctx.Path("mse_all.png")),
                                     "FANN MSE per epoch of the heading networks of every "
                                     "world on one plot, training and test (thesis Fig 4.5)."));
  }
  // Error distribution (shows the arena's 90/180 degree confusions).
  {
    std::vector<double> centers;
    for (int b = 0; b < 36; ++b) centers.push_back(2.5 + 5.0 * b);
    std::vector<std::pair<std::string, std::vector<double>>> ys;
    for (const auto& o : outcomes) {
      std::vector<double> frac(36, 0.0);
      for (double e : o.test_errors) frac[std::min(35, static_cast<int>(e / 5.0))] += 1.0;
      for (double& f : frac) f /= std::max<double>(1.0, static_cast<double>(o.test_errors.size()));
      ys.push_back({o.name, frac});
    }
    io::Figure f = io::LinePlot("Heading error distribution on held-out poses",
                                "heading error (deg, 5 deg bins)", "fraction of test scans",
                                centers, ys, io::SeriesStyle::kLinesPoints);
    f.log_y = false;
    f.extra_commands.push_back("set grid");
    f.extra_commands.push_back("set xtics 0,30,180");
    r.figures.push_back(FigureRef::From(
        io::WriteFigure(f, ctx.Path("error_distribution.png")),
        "Distribution of the heading error on held-out test poses (half-step heading offset, "
        "position jitter, laser noise), per world. A vacant square arena looks the same every "
        "90 deg, so its errors pile up near 90 and 180 deg; the items remove the ambiguity."));
  }

  // Table 4.1 / 4.2.
  {
    std::vector<NetworkInfo> infos;
    for (const auto& o : outcomes) {
      infos.push_back({o.name, &o.trained.network, &o.trained, o.codec.targets.Describe(),
                       std::to_string(o.codec.beams) + " ranges / " +
                           io::FormatNumber(o.codec.max_range) + " m -> " +
                           (s.scan_scale == ScanScale::kUnit ? "[0, 1]" : "[-1, 1]")});
    }
    TableRef t{NetworkInfoTable("ANN configuration and training values of the rotation "
                                "networks (thesis Tables 4.1, 4.2)",
                                infos),
               "network_table.csv"};
    io::CsvWriter w(ctx.Path("network_table.csv"), t.table.header);
    for (const auto& row : t.table.rows) {
      std::vector<io::CsvCell> cells(row.begin(), row.end());
      w.AddRow(cells);
    }
    w.Commit();
    r.tables.push_back(t);
  }
  // Results table.
  {
    io::ReportTable t;
    t.caption = "Heading error (deg) on held-out poses and in the live run";
    t.header = {"world",           "test median",      "test p95",    "test max",
                "live net median", "live odom median", "near 90 deg", "near 180 deg"};
    for (const auto& o : outcomes) {
      const auto& m = o.metrics;
      auto num = [](const nlohmann::json& v) {
        return v.is_number() ? io::FormatNumber(std::round(v.get<double>() * 1000) / 1000)
                             : std::string("n/a");
      };
      t.rows.push_back({o.name, num(m["network"]["heading_error_deg"]["median"]),
                        num(m["network"]["heading_error_deg"]["p95"]),
                        num(m["network"]["heading_error_deg"]["max"]),
                        num(m["live"]["network"]["heading_error_deg"]["median"]),
                        num(m["live"]["odometry"]["heading_error_deg"]["median"]),
                        num(m["symmetry"]["fraction_near_90_deg"]),
                        num(m["symmetry"]["fraction_near_180_deg"])});
    }
    r.tables.push_back({t, {}});
  }

  // Top level: the primary world.
  for (const auto& o : outcomes) {
    if (o.name != s.primary) continue;
    r.metrics["primary_world"] = o.name;
    for (const char* k : {"network", "odometry", "live", "symmetry", "training_time_s",
                          "inference_us_per_scan", "network_bytes"}) {
      r.metrics[k] = o.metrics[k];
    }
  }
  r.targets.push_back({"/network/heading_error_deg/median", Comparison::kLessEqual, 1.0,
                       "goal: rotation in " + s.primary + " (thesis 4.1.1)"});
  r.targets.push_back({"/network/heading_error_deg/p95", Comparison::kLessEqual, 3.0,
                       "goal: rotation in " + s.primary});
  r.targets.push_back(
      {"/inference_us_per_scan", Comparison::kLessEqual, 20.0, "goal: inference per scan"});

  r.notes.push_back(
      "Test poses are not in the training set: headings half a training step off the "
      "training headings, positions jittered by up to " +
      io::FormatNumber(s.test_jitter_m) +
      " m, fresh laser noise. Odometry is dead reckoning "
      "during the live turn in place (odometry noise on).");
  r.notes.push_back(
      "Heading encoding '" + std::string(HeadingEncodingName(s.encoding)) +
      "' (sincos: two outputs, decoded with atan2; single: the thesis' one output, theta/pi). "
      "With a single output 359 deg and 1 deg are at opposite ends of the output range, so "
      "errors near the wrap are large.");
  for (const auto& o : outcomes) {
    const auto& sym = o.metrics["symmetry"];
    r.notes.push_back(
        o.name + ": " +
        io::FormatNumber(std::round(sym["fraction_below_10_deg"].get<double>() * 1000) / 10) +
        " % of test errors below 10 deg, " +
        io::FormatNumber(std::round(sym["fraction_near_90_deg"].get<double>() * 1000) / 10) +
        " % within 10 deg of 90 deg, " +
        io::FormatNumber(std::round(sym["fraction_near_180_deg"].get<double>() * 1000) / 10) +
        " % above 170 deg.");
  }
  return r;
}

void RegisterRotationExperiment() {
  RegisterExperiment("rotation",
                     "heading from one laser scan at a fixed point, vacant arena vs items "
                     "(thesis 4.1.1, Figs 4.3-4.7, Tables 4.1-4.2)",
                     RunRotationExperiment);
}

}  // namespace annloc
