#include "annloc/experiments/live_run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <set>

#include "annloc/common/error.h"
#include "annloc/io/image.h"
#include "annloc/io/plot.h"
#include "annloc/io/report.h"
#include "annloc/io/run_view.h"
#include "annloc/sim/simulator.h"

namespace annloc {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool ValidName(const std::string& n) {
  if (n.empty() || n == "truth" || n == "odometry" || n == "time") return false;
  for (char c : n) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  }
  return true;
}

// Heading in degrees [0, 360).
double Deg360(double rad) {
  double d = RadToDeg(NormalizeAngle(rad));
  if (d < 0) d += 360.0;
  return d;
}

// Inserts NaN where consecutive values jump by more than 180 (a wrap), so
// lines do not cross the plot. Drops the sample at the jump.
std::vector<double> BreakWraps(std::vector<double> v) {
  double prev = kNaN;
  for (double& d : v) {
    const double cur = d;
    if (std::isfinite(prev) && std::isfinite(cur) && std::abs(cur - prev) > 180.0) d = kNaN;
    prev = cur;
  }
  return v;
}
}  // namespace

void LiveRunOptions::Validate() const {
  const auto names = PathNames();
  Require(std::find(names.begin(), names.end(), path) != names.end(),
          "live: unknown path '" + path + "'");
  path_options.Validate();
  Require(std::isfinite(duration_s) && duration_s > 0, "live: 'duration_s' must be > 0");
  Require(std::isfinite(odometry_noise_scale) && odometry_noise_scale >= 0,
          "live: 'odometry_noise_scale' must be >= 0");
  Require(scan_every >= 1, "live: 'scan_every' must be >= 1");
}

LiveTrace RunLive(const WorldSpec& spec, const LiveRunOptions& options,
                  const std::vector<NamedEstimator>& estimators) {
  options.Validate();
  std::set<std::string> seen;
  for (const NamedEstimator& e : estimators) {
    Require(ValidName(e.name), "live: bad estimator name '" + e.name + "'");
    Require(seen.insert(e.name).second, "live: duplicate estimator name '" + e.name + "'");
    Require(static_cast<bool>(e.fn), "live: estimator '" + e.name + "' has no function");
  }
  WorldSpec s = spec;
  if (!options.odometry_noise) {
    s.robot.odometry_noise = OdometryNoise::None();
  } else {
    OdometryNoise& n = s.robot.odometry_noise;
    n.alpha1 *= options.odometry_noise_scale;
    n.alpha2 *= options.odometry_noise_scale;
    n.alpha3 *= options.odometry_noise_scale;
    n.alpha4 *= options.odometry_noise_scale;
  }
  SimulatorOptions so;
  so.laser_noise = options.laser_noise;
  so.scan_every = options.scan_every;
  const SimRun run =
      Drive(s, options.path, options.duration_s, options.seed, options.path_options, so);

  LiveTrace trace;
  trace.world = spec.source;
  trace.path = options.path;
  trace.seed = options.seed;
  trace.laser = s.laser;
  trace.completed = run.completed;
  trace.collisions = run.collisions;
  for (const NamedEstimator& e : estimators) trace.names.push_back(e.name);
  std::vector<std::vector<double>> times(estimators.size());

  LaserScan scan = Laser(s.laser).MakeScan();
  Pose2D prev_odom;
  bool first = true;
  for (const RunStep& st : run.steps) {
    if (st.ranges.empty()) continue;
    scan.ranges = st.ranges;
    LiveInput in{
        st.time, scan, {first ? st.odom_pose : prev_odom, st.odom_pose}, st.odom_pose, first};
    LiveRecord rec;
    rec.time = st.time;
    rec.truth = st.true_pose;
    rec.odometry = st.odom_pose;
    if (options.keep_scans) rec.ranges = st.ranges;
    rec.estimates.resize(estimators.size());
    for (size_t i = 0; i < estimators.size(); ++i) {
      const auto a = std::chrono::steady_clock::now();
      rec.estimates[i] = estimators[i].fn(in);
      const auto b = std::chrono::steady_clock::now();
      times[i].push_back(std::chrono::duration<double, std::micro>(b - a).count());
    }
    trace.records.push_back(std::move(rec));
    prev_odom = st.odom_pose;
    first = false;
  }
  for (auto& t : times) trace.estimator_us.push_back(Percentile(t, 50.0));
  return trace;
}

std::vector<LiveErrors> SummarizeLive(const LiveTrace& trace) {
  std::vector<LiveErrors> out;
  const size_t n = trace.names.size();
  for (size_t k = 0; k <= n; ++k) {
    LiveErrors e;
    e.name = k == 0 ? "odometry" : trace.names[k - 1];
    std::vector<double> pos, ex, ey, eh;
    for (const LiveRecord& r : trace.records) {
      std::optional<LiveEstimate> est;
      if (k == 0) {
        est = LiveEstimate{r.odometry.x, r.odometry.y, r.odometry.theta, 1.0};
      } else {
        est = r.estimates[k - 1];
      }
      if (!est) continue;
      ++e.estimates;
      if (est->x) ex.push_back(std::abs(*est->x - r.truth.x));
      if (est->y) ey.push_back(std::abs(*est->y - r.truth.y));
      if (est->x && est->y) pos.push_back(std::hypot(*est->x - r.truth.x, *est->y - r.truth.y));
      if (est->theta) eh.push_back(HeadingErrorDeg(*est->theta, r.truth.theta));
    }
    e.scans = trace.records.size();
    e.position_m = Summarize(pos);
    e.x_m = Summarize(ex);
    e.y_m = Summarize(ey);
    e.heading_deg = Summarize(eh);
    out.push_back(e);
  }
  return out;
}

nlohmann::json LiveErrorsJson(const LiveTrace& trace) {
  nlohmann::json j;
  j["scans"] = trace.records.size();
  j["duration_s"] = trace.records.empty() ? 0.0 : trace.records.back().time;
  j["path"] = trace.path;
  j["completed"] = trace.completed;
  j["collisions"] = trace.collisions;
  const auto errs = SummarizeLive(trace);
  for (size_t k = 0; k < errs.size(); ++k) {
    const LiveErrors& e = errs[k];
    nlohmann::json m;
    if (e.position_m.count) m["position_error_m"] = ToJson(e.position_m);
    if (e.x_m.count) m["x_error_m"] = ToJson(e.x_m);
    if (e.y_m.count) m["y_error_m"] = ToJson(e.y_m);
    if (e.heading_deg.count) m["heading_error_deg"] = ToJson(e.heading_deg);
    m["estimates"] = e.estimates;
    if (k > 0) m["us_per_call"] = trace.estimator_us[k - 1];
    j[e.name] = m;
  }
  return j;
}

void WriteLiveCsv(const LiveTrace& trace, const std::filesystem::path& path) {
  std::vector<std::string> header = {
      "time",       "truth_x",    "truth_y",           "truth_theta_deg",
      "odometry_x", "odometry_y", "odometry_theta_deg"};
  for (const std::string& n : trace.names) {
    for (const char* c : {"_x", "_y", "_theta_deg", "_confidence"}) header.push_back(n + c);
  }
  io::CsvWriter w(path, header);
  for (const LiveRecord& r : trace.records) {
    std::vector<double> row = {r.time,
                               r.truth.x,
                               r.truth.y,
                               RadToDeg(r.truth.theta),
                               r.odometry.x,
                               r.odometry.y,
                               RadToDeg(r.odometry.theta)};
    for (const auto& e : r.estimates) {
      row.push_back(e && e->x ? *e->x : kNaN);
      row.push_back(e && e->y ? *e->y : kNaN);
      row.push_back(e && e->theta ? RadToDeg(NormalizeAngle(*e->theta)) : kNaN);
      row.push_back(e ? e->confidence : kNaN);
    }
    w.AddRow(row);
  }
  w.Commit();
}

std::vector<FigureRef> WriteLiveFigures(const LiveTrace& trace, const World& world,
                                        const std::filesystem::path& out_dir,
                                        const std::string& stem, const LiveFigureOptions& options) {
  std::vector<FigureRef> figs;
  std::vector<double> t;
  for (const LiveRecord& r : trace.records) t.push_back(r.time);
  const std::string what = trace.path + " path in " + trace.world;

  // Quantity over time: 0 = x, 1 = y, 2 = heading.
  auto quantity = [&](int q) {
    auto get = [&](const Pose2D& p) { return q == 0 ? p.x : q == 1 ? p.y : Deg360(p.theta); };
    std::vector<double> truth, odom;
    for (const LiveRecord& r : trace.records) {
      truth.push_back(get(r.truth));
      odom.push_back(get(r.odometry));
    }
    std::vector<std::pair<std::string, std::vector<double>>> ys;
    ys.push_back({"truth", q == 2 ? BreakWraps(truth) : truth});
    ys.push_back({"odometry", q == 2 ? BreakWraps(odom) : odom});
    for (size_t k = 0; k < trace.names.size(); ++k) {
      std::vector<double> v;
      for (const LiveRecord& r : trace.records) {
        const auto& e = r.estimates[k];
        std::optional<double> c;
        if (e) c = q == 0 ? e->x : q == 1 ? e->y : e->theta;
        v.push_back(c ? (q == 2 ? Deg360(*c) : *c) : kNaN);
      }
      ys.push_back({trace.names[k], q == 2 ? BreakWraps(v) : v});
    }
    const char* names[] = {"x", "y", "heading"};
    const char* labels[] = {"x (m)", "y (m)", "heading (deg)"};
    io::Figure f =
        io::LinePlot(options.title + ": " + names[q] + " over time", "time (s)", labels[q], t, ys);
    if (!f.series.empty()) {
      f.series[0].color = "#00a000";
      if (f.series.size() > 1) f.series[1].color = "#dc1e1e";
      if (f.series.size() > 2) f.series[2].color = "#1e3ce6";
    }
    if (q == 2) f.y_range = io::AxisRange{0.0, 360.0};
    f.key = "outside right";
    f.extra_commands.push_back("set grid");
    const auto files = io::WriteFigure(f, out_dir / (stem + "_" + names[q] + ".png"));
    figs.push_back(FigureRef::From(
        files, std::string(names[q]) + " of the robot over time on the " + what +
                   ": truth (green), odometry / dead reckoning (red) and the estimators" +
                   (q == 2 ? " (deg, [0, 360))." : " (m).")));
  };
  if (options.x) quantity(0);
  if (options.y) quantity(1);
  if (options.heading) quantity(2);

  if (options.errors) {
    const auto errs = SummarizeLive(trace);
    (void)errs;
    for (int kind = 0; kind < 2; ++kind) {  // 0 position, 1 heading
      std::vector<std::pair<std::string, std::vector<double>>> ys;
      for (size_t k = 0; k <= trace.names.size(); ++k) {
        std::vector<double> v;
        bool any = false;
        for (const LiveRecord& r : trace.records) {
          std::optional<LiveEstimate> e;
          if (k == 0) {
            e = LiveEstimate{r.odometry.x, r.odometry.y, r.odometry.theta, 1.0};
          } else {
            e = r.estimates[k - 1];
          }
          double val = kNaN;
          if (e && kind == 0) {
            if (e->x && e->y) {
              val = std::hypot(*e->x - r.truth.x, *e->y - r.truth.y);
            } else if (e->x) {
              val = std::abs(*e->x - r.truth.x);
            } else if (e->y) {
              val = std::abs(*e->y - r.truth.y);
            }
          } else if (e && kind == 1 && e->theta) {
            val = HeadingErrorDeg(*e->theta, r.truth.theta);
          }
          any |= std::isfinite(val);
          v.push_back(val);
        }
        if (any) ys.push_back({k == 0 ? "odometry" : trace.names[k - 1], v});
      }
      if (ys.size() <= 1 && kind == 0 && trace.names.empty()) continue;
      const std::string name = kind == 0 ? "position_error" : "heading_error";
      io::Figure f =
          io::LinePlot(options.title + (kind == 0 ? ": position error" : ": heading error"),
                       "time (s)", kind == 0 ? "position error (m)" : "heading error (deg)", t, ys);
      if (!f.series.empty()) f.series[0].color = "#dc1e1e";
      if (f.series.size() > 1) f.series[1].color = "#1e3ce6";
      f.key = "outside right";
      f.extra_commands.push_back("set grid");
      const auto files = io::WriteFigure(f, out_dir / (stem + "_" + name + ".png"));
      figs.push_back(FigureRef::From(
          files, std::string(kind == 0 ? "Position error (m; |x error| for x-only estimators)"
                                       : "Heading error (deg, wrapped to [0, 180])") +
                     " over time on the " + what + ", odometry (red) and the estimators."));
    }
  }

  if (options.map) {
    io::RenderOptions ro;
    ro.scale = options.map_scale;
    ro.line_width = 2;
    ro.label_rooms = false;
    io::Polyline truth{{}, io::kTruthColor, "truth"};
    io::Polyline odom{{}, io::kOdometryColor, "odometry"};
    for (const LiveRecord& r : trace.records) {
      truth.points.push_back(r.truth.translation());
      odom.points.push_back(r.odometry.translation());
    }
    ro.trajectories.push_back(odom);
    ro.trajectories.push_back(truth);
    for (size_t k = 0; k < trace.names.size(); ++k) {
      for (const LiveRecord& r : trace.records) {
        const auto& e = r.estimates[k];
        if (e && e->x && e->y) ro.points.emplace_back(*e->x, *e->y);
      }
    }
    ro.point_color = io::kEstimateColor;
    const std::filesystem::path png = out_dir / (stem + "_map.png");
    io::WritePng(png.string(), io::RenderWorld(world, ro));
    figs.push_back(
        {png,
         "The " + what + " on the map: truth (green), odometry (red)" +
             std::string(trace.names.empty() ? "" : ", full-pose estimates (blue dots)") + ".",
         true});
  }
  if (options.view) WriteLiveView(trace, world, out_dir, stem);
  return figs;
}

std::filesystem::path WriteLiveView(const LiveTrace& trace, const World& world,
                                    const std::filesystem::path& out_dir, const std::string& stem) {
  io::ViewHeader h;
  h.title = trace.path + " path in " + trace.world;
  h.info = {{"seed", std::to_string(trace.seed)}};
  io::ViewAgent robot;
  robot.methods = trace.names;
  const bool scans = std::any_of(trace.records.begin(), trace.records.end(),
                                 [](const LiveRecord& r) { return !r.ranges.empty(); });
  if (scans) robot.laser = trace.laser;
  h.agents = {robot};
  io::ViewRecorder rec(out_dir, stem + "_view", h, world, trace.records.size());
  for (size_t i = 0; i < trace.records.size(); ++i) {
    if (!rec.Wants(i)) continue;
    const LiveRecord& r = trace.records[i];
    io::ViewFrame f;
    f.time = r.time;
    f.index = i;
    io::ViewAgentFrame a;
    a.truth = r.truth;
    a.odometry = r.odometry;
    if (scans) a.ranges = r.ranges;
    for (const std::optional<LiveEstimate>& e : r.estimates) {
      io::ViewEstimate v;
      v.valid = e && e->x && e->y;
      if (v.valid) v.pose = {*e->x, *e->y, e->theta.value_or(r.truth.theta)};
      v.confidence = e ? e->confidence : 0.0;
      if (e) {
        v.candidates = e->candidates;
        v.particles = e->particles;
      }
      a.estimates.push_back(std::move(v));
    }
    f.agents = {std::move(a)};
    rec.Add(f);
  }
  return rec.Finish();
}

}  // namespace annloc
