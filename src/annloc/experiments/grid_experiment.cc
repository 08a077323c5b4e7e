#include "annloc/experiments/grid_experiment.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/common/random.h"
#include "annloc/experiments/live_run.h"
#include "annloc/experiments/network_report.h"
#include "annloc/io/image.h"
#include "annloc/io/learned_io.h"
#include "annloc/io/report.h"
#include "annloc/io/world_file.h"
#include "annloc/learned/metrics.h"
#include "annloc/learned/scan_net.h"
#include "annloc/sim/collection.h"
#include "annloc/sim/free_space.h"
#include "annloc/sim/simulator.h"

namespace annloc {
namespace {

// Region networks drawn in the training curves and listed in the
// configuration table (all of them are in the regions table).
constexpr size_t kShownRegions = 4;

std::string Fmt(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

nlohmann::json Stats3(const std::vector<double>& v) {
  const ErrorStats s = Summarize(v);
  nlohmann::json j = ToJson(s);
  return j;
}

}  // namespace

// ---------------------------------------------------------------------------
// Shared pieces

LatticeOptions ReadLatticeOptions(ConfigReader& s, bool quick, bool aligned) {
  LatticeOptions o;
  // With aligned features a second heading at the same point is nearly the
  // same sample (the inputs do not depend on the heading), so the full
  // lattice spends its samples on positions instead.
  const bool dense = aligned && !quick;
  o.spacing_m = s.Get("spacing_m", quick ? 0.3 : (dense ? 0.07 : 0.1), 1e-3, 100.0);
  o.headings = s.Get("headings", dense ? 1 : 2, 1, 360);
  o.jitter_m = s.Get("jitter_m", quick ? 0.1 : 0.05, 0.0, 10.0);
  o.random_heading_offset = s.Get("random_heading_offset", true);
  o.margin_m = s.Get("margin_m", 0.1, 0.0, 10.0);
  o.max_points = s.Get("max_points", quick ? 1000 : (dense ? 200000 : 40000), 1, 1000000);
  return o;
}

namespace {

// '<prefix>algorithm', '<prefix>batch_size' and '<prefix>adam_learning_rate'
// of one network's trainer.
void ReadTrainerKeys(ConfigReader& s, const std::string& prefix, const nn::TrainerOptions& d,
                     nn::TrainerOptions* o) {
  const std::string alg =
      s.GetChoice(prefix + "algorithm", std::string(nn::AlgorithmName(d.algorithm)),
                  {"rprop", "irprop-", "irprop+", "adam"});
  o->algorithm = *nn::AlgorithmFromName(alg);
  o->batch_size = s.Get(prefix + "batch_size", d.batch_size, 0, 1 << 30);
  o->adam_learning_rate = static_cast<float>(
      s.Get(prefix + "adam_learning_rate", static_cast<double>(d.adam_learning_rate), 1e-9, 10.0));
  Require(o->batch_size == 0 || o->algorithm == nn::Algorithm::kAdam,
          s.Where(prefix + "batch_size") + "key '" + s.KeyName(prefix + "batch_size") +
              "': mini-batches need " + prefix + "algorithm adam");
}

}  // namespace

ResponsibleNetsOptions ReadNetsOptions(ConfigReader& s, const ResponsibleNetsOptions& d,
                                       int fixed_regions) {
  ResponsibleNetsOptions o = d;
  if (fixed_regions > 0) {
    o.split.regions = fixed_regions;
  } else {
    o.split.regions = s.Get("regions", d.split.regions, 0, kMaxRegions);
    o.split.region_area_m2 = s.Get("region_area_m2", d.split.region_area_m2, 1e-3, 1e6);
    o.split.method = s.GetChoice("method", d.split.method, {"kmeans", "regular"});
    o.split.overlap_m = s.Get("overlap_m", d.split.overlap_m, 0.0, 100.0);
    o.classifier.hidden = s.Get("classifier_hidden", d.classifier.hidden);
    o.classifier.trainer.max_epochs =
        s.Get("classifier_epochs", d.classifier.trainer.max_epochs, 1, 1000000);
    ReadTrainerKeys(s, "classifier_", d.classifier.trainer, &o.classifier.trainer);
    o.tie_margin = s.Get("tie_margin", d.tie_margin, 0.0, 1.0);
    o.max_alternatives = s.Get("max_alternatives", d.max_alternatives, 0, 255);
    const std::string cf = s.GetChoice(
        "classifier_features",
        std::string(d.classifier_features ? ScanFeaturesName(*d.classifier_features) : "same"),
        {"same", "ranges", "fourier", "aligned", "wall"});
    o.classifier_features = d.classifier_features;
    if (cf == "same") {
      o.classifier_features.reset();
    } else {
      o.classifier_features = ScanFeaturesFromName(cf, s.Where("classifier_features"));
    }
    o.classifier_fourier_terms =
        s.Get("classifier_fourier_terms", d.classifier_fourier_terms, 0, 181);
    Require(o.classifier_fourier_terms != 1, s.Where("classifier_fourier_terms") + "key '" +
                                                 s.KeyName("classifier_fourier_terms") +
                                                 "' must be 0 (as fourier_terms) or in [2, 181]");
    o.min_alternative_probability =
        s.Get("min_alternative_probability", d.min_alternative_probability, 0.0, 1.0);
  }
  o.region_net.hidden = s.Get("hidden", d.region_net.hidden);
  o.region_net.trainer.max_epochs = s.Get("epochs", d.region_net.trainer.max_epochs, 1, 1000000);
  ReadTrainerKeys(s, "", d.region_net.trainer, &o.region_net.trainer);
  o.consistency_stddev_m = s.Get("consistency_stddev_m", d.consistency_stddev_m, 1e-6, 1e6);
  o.heading_augment = s.Get("heading_augment", d.heading_augment, 0, 359);
  o.features =
      ScanFeaturesFromName(s.GetChoice("features", std::string(ScanFeaturesName(d.features)),
                                       {"ranges", "fourier", "aligned", "wall"}),
                           s.Where("features"));
  o.fourier_terms = s.Get("fourier_terms", d.fourier_terms, 2, 181);
  o.standardize = s.Get("standardize", d.standardize);
  for (int h : o.region_net.hidden) {
    Require(h >= 1 && h <= 10000,
            s.Where("hidden") + "key '" + s.KeyName("hidden") + "' entries must be in [1, 10000]");
  }
  for (int h : o.classifier.hidden) {
    Require(h >= 1 && h <= 10000, s.Where("classifier_hidden") + "key '" +
                                      s.KeyName("classifier_hidden") +
                                      "' entries must be in [1, 10000]");
  }
  return o;
}

FigureRef WriteLatticeFigure(const World& world, const Dataset& lattice, const RegionSplit& split,
                             const Dataset* test, const std::filesystem::path& png,
                             const std::string& caption) {
  io::RenderOptions ro;
  ro.scale = std::clamp(800 / std::max(1, std::max(world.grid.width(), world.grid.height())), 1, 8);
  ro.line_width = 3;
  ro.label_rooms = false;
  const double d = world.grid.resolution() * 0.5;
  std::vector<Eigen::Vector2d> seen;
  for (const Sample& s : lattice.samples) {
    const Eigen::Vector2d p = s.pose.translation();
    ro.trajectories.push_back(
        {{p, p + Eigen::Vector2d(d, 0)}, io::RoomColor(split.Nearest(p)), ""});
  }
  for (const Eigen::Vector2d& c : split.centers) {
    const double a = 4 * world.grid.resolution();
    ro.trajectories.push_back(
        {{c - Eigen::Vector2d(a, a), c + Eigen::Vector2d(a, a)}, io::Rgb{0, 0, 0}, ""});
    ro.trajectories.push_back(
        {{c - Eigen::Vector2d(a, -a), c + Eigen::Vector2d(a, -a)}, io::Rgb{0, 0, 0}, ""});
  }
  if (test) {
    for (const Sample& s : test->samples) ro.points.push_back(s.pose.translation());
  }
  io::WritePng(png.string(), io::RenderWorld(world, ro));
  return {png, caption, true};
}

LiveTrace MakeTrace(
    const std::string& world, const std::string& path, const std::vector<ScanStep>& steps,
    const std::vector<std::pair<std::string, const std::vector<ResponsibleEstimate>*>>& series) {
  LiveTrace t;
  t.world = world;
  t.path = path;
  t.completed = true;
  for (const auto& s : series) t.names.push_back(s.first);
  for (size_t i = 0; i < steps.size(); ++i) {
    LiveRecord rec;
    rec.time = steps[i].time;
    rec.truth = steps[i].truth;
    rec.odometry = steps[i].odometry;
    for (const auto& s : series) {
      const ResponsibleEstimate& e = s.second->at(i);
      rec.estimates.push_back(LiveEstimate{e.pose.x, e.pose.y, e.pose.theta, e.confidence});
    }
    t.records.push_back(std::move(rec));
  }
  t.estimator_us.assign(series.size(), std::numeric_limits<double>::quiet_NaN());
  return t;
}

// ---------------------------------------------------------------------------
// grid

ExperimentResult RunGrid(const ExperimentContext& ctx) {
  ConfigReader cfg = ctx.Config();
  const std::string world_name = ctx.world.empty() ? "arena-items" : ctx.world;
  const WorldSpec spec = io::LoadWorld(world_name);
  LatticeOptions lattice = ReadLatticeOptions(cfg.Section("lattice"), ctx.quick,
                                              std::abs(spec.laser.fov - 2 * kPi) < 1e-9);
  ConfigReader& test_cfg = cfg.Section("test");
  const int test_count = test_cfg.Get("samples", ctx.quick ? 150 : 500, 1, 1000000);

  const ResponsibleNetsOptions global_def = DefaultGridNets(spec.laser, ctx.quick, 1);
  const ResponsibleNetsOptions global_opt =
      ReadNetsOptions(cfg.Section("global"), global_def, /*fixed_regions=*/1);
  const ResponsibleNetsOptions resp_def = DefaultGridNets(spec.laser, ctx.quick, 0);
  ResponsibleNetsOptions resp_opt = ReadNetsOptions(cfg.Section("responsible"), resp_def);

  ConfigReader& live_cfg = cfg.Section("live");
  LiveRunOptions live;
  live.path = live_cfg.GetChoice("path", "loop", {"loop", "lawnmower"});
  live.duration_s = live_cfg.Get("duration_s", ctx.quick ? 40.0 : 120.0, 1.0, 1e6);
  live.laser_noise = live_cfg.Get("laser_noise", true);
  live.odometry_noise = live_cfg.Get("odometry_noise", true);
  live.odometry_noise_scale = live_cfg.Get("odometry_noise_scale", 1.0, 0.0, 1000.0);
  const bool save_nets = cfg.Get("save_networks", true);
  cfg.Finish();

  ExperimentResult r;
  r.config_used = cfg.Effective();

  // Data: the lattice for training, random free poses for the test.
  double spacing = lattice.spacing_m;
  const Dataset train = CollectLattice(spec, lattice, DeriveSeed(ctx.seed, 1), &spacing);
  const Dataset test =
      CollectTestPoses(spec, test_count, lattice.margin_m, DeriveSeed(ctx.seed, 2));
  Require(train.size() > 0, "grid: the lattice is empty on world '" + world_name + "'");
  if (spacing != lattice.spacing_m) {
    r.notes.push_back("lattice spacing grown from " + Fmt(lattice.spacing_m) + " m to " +
                      Fmt(spacing) + " m to keep at most " + std::to_string(lattice.max_points) +
                      " points on this world");
  }

  // The two designs.
  ResponsibleNetsOptions g = global_opt;
  g.seed = DeriveSeed(ctx.seed, 3);
  g.threads = ctx.threads;
  resp_opt.seed = DeriveSeed(ctx.seed, 4);
  resp_opt.threads = ctx.threads;
  ResponsibleNetsTraining g_info, r_info;
  const ResponsibleNets global = ResponsibleNets::Train(train, g, &test, &g_info);
  const ResponsibleNets resp = ResponsibleNets::Train(train, resp_opt, &test, &r_info);

  const PoseErrors ge = EvaluateNets(global, test);
  const PoseErrors re = EvaluateNets(resp, test);
  const double g_us = EstimateMicros(global, test);
  const double r_us = EstimateMicros(resp, test);

  auto design_json = [&](const PoseErrors& e, const ResponsibleNetsTraining& info,
                         const ResponsibleNets& n, double us) {
    nlohmann::json j;
    j["position_error_m"] = Stats3(e.position_m);
    j["heading_error_deg"] = Stats3(e.heading_deg);
    j["training_time_s"] = info.wall_time_s;
    j["training_cpu_s"] = info.cpu_time_s;
    j["inference_us_per_scan"] = us;
    j["network_bytes"] = n.ByteSize();
    j["networks"] = n.regions() + (n.regions() > 1 ? 1 : 0);
    if (n.regions() > 1) {
      j["region_accuracy"] = e.region_accuracy;
      j["region_top4_recall"] = e.region_top4_recall;
      j["best_of_4_position_error_m"] = Stats3(e.best_of4_position_m);
    }
    return j;
  };
  r.metrics["global"] = design_json(ge, g_info, global, g_us);
  r.metrics["responsible"] = design_json(re, r_info, resp, r_us);
  r.metrics["regions"] = resp.regions();
  r.metrics["lattice"] = {{"spacing_m", spacing},
                          {"headings", lattice.headings},
                          {"points", train.size() / std::max(1, lattice.headings)},
                          {"train_samples", train.size()},
                          {"test_samples", test.size()}};
  const double gmed = Summarize(ge.position_m).median, rmed = Summarize(re.position_m).median;
  r.metrics["responsible_over_global_position_median"] = gmed > 0 ? rmed / gmed : 1.0;
  r.metrics["training_time_s"] = g_info.wall_time_s + r_info.wall_time_s;
  r.metrics["inference_us_per_scan"] = r_us;
  r.metrics["network_bytes"] = resp.ByteSize();

  // Live run: both designs on a 2-D path, with the previous estimate moved
  // by the odometry as the prediction.
  live.seed = DeriveSeed(ctx.seed, 5);
  struct Tracker {
    const ResponsibleNets* nets;
    std::optional<Pose2D> last;
    std::optional<LiveEstimate> operator()(const LiveInput& in) {
      std::optional<Pose2D> predicted;
      if (last && !in.first) predicted = *last * Between(in.odometry.previous, in.odometry.current);
      const ResponsibleEstimate e = nets->Estimate(in.scan.ranges, predicted);
      last = e.pose;
      LiveEstimate out{e.pose.x, e.pose.y, e.pose.theta, e.confidence};
      for (const ResponsibleEstimate& h : nets->Hypotheses(in.scan.ranges, 8, 0.02)) {
        out.candidates.emplace_back(h.pose, h.confidence);
      }
      return out;
    }
  };
  const LiveTrace trace = RunLive(
      spec, live,
      {{"global", Tracker{&global, std::nullopt}}, {"responsible", Tracker{&resp, std::nullopt}}});
  r.metrics["live"] = LiveErrorsJson(trace);
  WriteLiveCsv(trace, ctx.Path("live.csv"));

  // Figures.
  r.figures.push_back(WriteLatticeFigure(
      spec.world, train, resp.split(), &test, ctx.Path("lattice.png"),
      "Training lattice (thesis Fig 4.13): " + std::to_string(train.size()) + " scans at " +
          Fmt(spacing) + " m spacing x " + std::to_string(lattice.headings) +
          " headings, coloured by responsible region (crosses: region "
          "centres); magenta: the " +
          std::to_string(test.size()) + " random test poses."));
  {
    std::vector<NamedCurve> curves;
    curves.push_back({"global", &g_info.regions[0].curve});
    const size_t shown = std::min<size_t>(r_info.regions.size(), kShownRegions);
    for (size_t k = 0; k < shown; ++k) {
      curves.push_back({"region" + std::to_string(k), &r_info.regions[k].curve});
    }
    if (r_info.classifier) curves.push_back({"classifier", &r_info.classifier->curve});
    r.figures.push_back(FigureRef::From(
        WriteTrainingCurves(curves, "2-D networks: MSE during training", ctx.Path("mse.png")),
        "FANN MSE over RPROP epochs of the global network, " +
            (shown < r_info.regions.size()
                 ? "the first " + std::to_string(shown) + " of the " +
                       std::to_string(r_info.regions.size()) + " region networks"
                 : std::string("each region network")) +
            " and the region classifier (train, and test on the random poses)."));
  }
  {
    std::vector<double> gs = ge.position_m, rs = re.position_m, q;
    std::sort(gs.begin(), gs.end());
    std::sort(rs.begin(), rs.end());
    for (size_t i = 0; i < gs.size(); ++i) q.push_back((i + 1.0) / gs.size());
    io::Figure f;
    f.title = "Position error on poses not in the training set";
    f.x_label = "position error (m)";
    f.y_label = "fraction of test poses";
    f.AddColumn("global_err", gs);
    f.AddColumn("responsible_err", rs);
    f.AddColumn("fraction", q);
    io::Series a, b;
    a.x = "global_err";
    a.y = "fraction";
    a.title = "global network";
    b.x = "responsible_err";
    b.y = "fraction";
    b.title = "responsible networks";
    f.series = {a, b};
    f.log_x = true;
    f.key = "bottom right";
    r.figures.push_back(
        FigureRef::From(io::WriteFigure(f, ctx.Path("error_cdf.png")),
                        "Cumulative distribution of the position error (m, log scale) on " +
                            std::to_string(test.size()) + " random free poses with laser noise."));
  }
  LiveFigureOptions lf;
  lf.title = "2-D live run (" + live.path + ")";
  lf.x = lf.y = lf.heading = lf.errors = lf.map = true;
  for (FigureRef& f : WriteLiveFigures(trace, spec.world, ctx.out_dir, "live", lf)) {
    r.figures.push_back(std::move(f));
  }

  // Tables: the thesis-style network configuration, and the regions.
  std::vector<NetworkInfo> infos;
  const std::string input = DescribeInput(resp.region_codec(0));
  infos.push_back({"global", &global.region_network(0), &g_info.regions[0],
                   global.region_codec(0).targets.Describe(), input});
  if (r_info.classifier) {
    infos.push_back({"classifier", &r_info.classifier->network, &*r_info.classifier,
                     "region (softmax over " + std::to_string(resp.regions()) + ")",
                     DescribeInput(resp.classifier_codec())});
  }
  // The first regions only: the others have the same layout and training
  // (their sizes and errors are in the regions table).
  for (int k = 0; k < std::min(resp.regions(), static_cast<int>(kShownRegions)); ++k) {
    infos.push_back({"region " + std::to_string(k), &resp.region_network(k), &r_info.regions[k],
                     resp.region_codec(k).targets.Describe(), input});
  }
  r.tables.push_back({NetworkInfoTable("ANN configuration and training values for 2-D "
                                       "localization (cf. thesis Tables 4.1-4.3)",
                                       infos, /*print=*/true),
                      ""});
  {
    io::ReportTable t;
    t.caption = "Responsible regions: centre, training samples (overlap " +
                Fmt(resp.options().split.overlap_m) + " m included), test poses and errors";
    t.header = {"region", "centre x (m)",   "centre y (m)",        "train",
                "test",   "median pos (m)", "median heading (deg)"};
    std::vector<std::vector<double>> pe(resp.regions()), he(resp.regions());
    for (size_t i = 0; i < test.size(); ++i) {
      const int k = resp.split().Nearest(test.samples[i].pose.translation());
      pe[k].push_back(re.position_m[i]);
      he[k].push_back(re.heading_deg[i]);
    }
    for (int k = 0; k < resp.regions(); ++k) {
      t.rows.push_back({std::to_string(k), Fmt(resp.split().centers[k].x()),
                        Fmt(resp.split().centers[k].y()),
                        std::to_string(r_info.region_train_sizes[k]), std::to_string(pe[k].size()),
                        Fmt(Summarize(pe[k]).median), Fmt(Summarize(he[k]).median)});
    }
    r.tables.push_back({t, ""});
  }
  if (save_nets) {
    io::WriteResponsibleNets(ctx.Path("nets/global"), global);
    io::WriteResponsibleNets(ctx.Path("nets/responsible"), resp);
    r.notes.push_back(
        "networks saved as FANN .net files in nets/global and nets/responsible "
        "(ResponsibleNets::Load reads them back)");
  }

  r.notes.push_back("test poses: " + std::to_string(test.size()) +
                    " uniformly random free poses with random headings (never on the "
                    "training "
                    "lattice), single-scan estimates without a prediction; laser noise on");
  r.notes.push_back(
      "live: estimates use the previous estimate moved by the odometry only to "
      "break classifier ties (margin < " +
      Fmt(resp.options().tie_margin) + ") and for the confidence");
  const std::string goal = "goal: responsible location networks in 2-D (thesis 4.1.3)";
  r.targets.push_back({"/responsible/position_error_m/median", Comparison::kLessEqual, 0.10, goal});
  r.targets.push_back({"/responsible/position_error_m/p95", Comparison::kLessEqual, 0.30, goal});
  r.targets.push_back({"/responsible/heading_error_deg/median", Comparison::kLessEqual, 2.0, goal});
  r.targets.push_back({"/responsible_over_global_position_median", Comparison::kLess, 1.0,
                       "goal: responsible better than single"});
  r.targets.push_back({"/responsible/inference_us_per_scan", Comparison::kLessEqual, 20.0, goal});
  return r;
}

void RegisterGrid() {
  RegisterExperiment("grid",
                     "2-D lattice: one global network vs responsible location networks with a "
                     "region classifier (thesis 4.1.3, Figs 4.13-4.16)",
                     RunGrid);
  RegisterExperiment("adapt", "network update at run time after an item moved (thesis: adaptivity)",
                     RunAdapt);
  RegisterExperiment("kidnap",
                     "evidential response: confidence drop and recovery when the robot is "
                     "kidnapped",
                     RunKidnap);
}

}  // namespace annloc
