// kidnap: the evidential response of the responsible networks (Swords 2012,
// section 1.2: "being able to get a measure of their certainty"). During a
// live run the robot is kidnapped - teleported - several times: the run is
// cut into segments of 'segment_s' seconds and after each one the robot
// continues at the scan of the drive farthest from where it was (the
// odometry reports no motion across the jump, as for a robot carried away).
// Every estimate carries ResponsibleEstimate::confidence (classifier
// probability x heading-output norm x consistency with the previous
// estimate moved by the odometry); at a kidnap the consistency collapses,
// and the estimates recover on the next scans since each one comes from a
// single scan. Dead reckoning never recovers.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/experiments/grid_experiment.h"
#include "annloc/experiments/live_run.h"
#include "annloc/io/plot.h"
#include "annloc/io/world_file.h"
#include "annloc/learned/kidnap_response.h"
#include "annloc/learned/metrics.h"

namespace annloc {

ExperimentResult RunKidnap(const ExperimentContext& ctx) {
  ConfigReader cfg = ctx.Config();
  const std::string world_name = ctx.world.empty() ? "arena-items" : ctx.world;
  LatticeOptions lattice = ReadLatticeOptions(cfg.Section("lattice"), ctx.quick);
  const WorldSpec spec = io::LoadWorld(world_name);
  const ResponsibleNetsOptions def = DefaultGridNets(spec.laser, ctx.quick, 9);
  ResponsibleNetsOptions nets_opt = ReadNetsOptions(cfg.Section("networks"), def);
  const std::string path = cfg.GetChoice("path", "loop", {"loop", "lawnmower"});
  const int kidnaps = cfg.Get("kidnaps", 3, 1, 100);
  const double segment_s = cfg.Get("segment_s", ctx.quick ? 8.0 : 15.0, 1.0, 1e5);
  const double recover_m = cfg.Get("recover_m", 0.5, 1e-3, 100.0);
  const int recover_hold = cfg.Get("recover_hold", 5, 1, 1000);
  const double min_jump_m = cfg.Get("min_jump_m", 2.0, 0.0, 1e4);
  cfg.Finish();

  ExperimentResult r;
  r.config_used = cfg.Effective();
  nets_opt.seed = DeriveSeed(ctx.seed, 4);
  nets_opt.threads = ctx.threads;
  const Dataset train = CollectLattice(spec, lattice, DeriveSeed(ctx.seed, 1));
  ResponsibleNetsTraining info;
  const ResponsibleNets nets = ResponsibleNets::Train(train, nets_opt, nullptr, &info);

  // The source drive: long enough for every segment.
  PathOptions po;
  po.loop_laps = 3;
  const double drive_s = std::max(120.0, segment_s * (kidnaps + 1) * 2);
  const std::vector<ScanStep> drive = DriveScans(spec, path, drive_s, DeriveSeed(ctx.seed, 5), po);
  Require(drive.size() >= 2, "kidnap: the drive produced no scans");
  const double dt = drive.size() > 1 ? drive[1].time - drive[0].time : 0.1;
  const size_t seg = std::max<size_t>(2, static_cast<size_t>(std::lround(segment_s / dt)));
  Require(drive.size() > 2 * seg, "kidnap: the drive is too short for segment_s");

  // Splice the segments; odometry re-expressed so the jump shows no motion.
  const KidnappedDrive kd = SpliceKidnaps(drive, seg, kidnaps, dt, min_jump_m);
  const std::vector<ScanStep>& steps = kd.steps;
  const std::vector<size_t>& kidnap_at = kd.kidnap_at;
  const std::vector<double>& jump_m = kd.jump_m;

  const std::vector<ResponsibleEstimate> est = TrackScans(nets, steps);
  std::vector<double> err(steps.size()), conf(steps.size()), odo_err(steps.size()),
      time(steps.size());
  for (size_t i = 0; i < steps.size(); ++i) {
    err[i] = Distance(est[i].pose, steps[i].truth);
    conf[i] = est[i].confidence;
    odo_err[i] = Distance(steps[i].odometry, steps[i].truth);
    time[i] = steps[i].time;
  }

  // Per kidnap: confidence over the segment before (its second half),
  // at the first scan after, the lowest over the next three; scans until the
  // error stays below recover_m for recover_hold scans.
  KidnapResponseOptions ro;
  ro.recover_m = recover_m;
  ro.recover_hold = recover_hold;
  nlohmann::json per = nlohmann::json::array();
  std::vector<double> before_v, after_v, min_v, recover_v, recovered_conf_v;
  for (const KidnapResponse& k : MeasureKidnapResponses(kd, err, conf, seg, ro)) {
    per.push_back({{"scan", k.scan},
                   {"jump_m", k.jump_m},
                   {"confidence_before", k.confidence_before},
                   {"confidence_first_after", k.confidence_first_after},
                   {"confidence_min_after", k.confidence_min_after},
                   {"confidence_recovered", k.confidence_recovered},
                   {"scans_to_recover", k.scans_to_recover}});
    before_v.push_back(k.confidence_before);
    after_v.push_back(k.confidence_first_after);
    min_v.push_back(k.confidence_min_after);
    recover_v.push_back(std::isfinite(k.scans_to_recover) ? k.scans_to_recover : 1e9);
    recovered_conf_v.push_back(k.confidence_recovered);
  }
  auto median = [](const std::vector<double>& v) { return Percentile(v, 50.0); };
  r.metrics["kidnaps"] = per;
  r.metrics["confidence_before"] = median(before_v);
  r.metrics["confidence_min_after"] = median(min_v);
  r.metrics["confidence_recovered"] = median(recovered_conf_v);
  r.metrics["confidence_drop_ratio"] =
      median(before_v) > 0 ? median(min_v) / median(before_v) : 1.0;
  const double worst_recover = *std::max_element(recover_v.begin(), recover_v.end());
  r.metrics["scans_to_recover_max"] =
      worst_recover >= 1e9 ? std::numeric_limits<double>::quiet_NaN() : worst_recover;
  r.metrics["scans_to_recover_median"] =
      median(recover_v) >= 1e9 ? std::numeric_limits<double>::quiet_NaN() : median(recover_v);
  r.metrics["position_error_m"] = ToJson(Summarize(err));
  r.metrics["odometry_position_error_m"] = ToJson(Summarize(odo_err));
  r.metrics["training_time_s"] = info.wall_time_s;

  // Figures: error and confidence over time, kidnaps marked.
  std::vector<std::string> marks;
  for (size_t j : kidnap_at) {
    marks.push_back("set arrow from " + std::to_string(time[j]) + ", graph 0 to " +
                    std::to_string(time[j]) + ", graph 1 nohead dt 2 lc rgb 'black'");
  }
  {
    io::Figure f = io::LinePlot("Kidnapped robot: position error", "time (s)", "position error (m)",
                                time, {{"responsible networks", err}, {"odometry", odo_err}});
    f.extra_commands = marks;
    r.figures.push_back(
        FigureRef::From(io::WriteFigure(f, ctx.Path("kidnap_error.png")),
                        "Position error (m) over the spliced live run; dashed lines: kidnaps "
                        "(teleports of " +
                            std::to_string(static_cast<int>(std::lround(median(jump_m)))) +
                            " m median). Odometry never recovers."));
  }
  {
    io::Figure f = io::LinePlot("Kidnapped robot: confidence", "time (s)", "confidence", time,
                                {{"confidence", conf}});
    f.extra_commands = marks;
    f.y_range = io::AxisRange{0.0, 1.05};
    r.figures.push_back(
        FigureRef::From(io::WriteFigure(f, ctx.Path("kidnap_confidence.png")),
                        "Confidence of the responsible networks' estimates (classifier "
                        "probability x heading "
                        "norm x consistency with the prediction); dashed lines: kidnaps."));
  }
  {
    const LiveTrace trace = MakeTrace(spec.source, path, steps, {{"responsible", &est}});
    WriteLiveCsv(trace, ctx.Path("kidnap_live.csv"));
  }
  r.targets.push_back({"/confidence_drop_ratio", Comparison::kLessEqual, 0.5,
                       "goal: the confidence drops at a kidnap"});
  r.targets.push_back({"/scans_to_recover_max", Comparison::kLessEqual, 5.0,
                       "goal: the estimate recovers on the next scans"});
  r.notes.push_back(
      "kidnap = the run continues at the drive's scan farthest from the robot; "
      "recovered = error below " +
      std::to_string(recover_m) + " m for " + std::to_string(recover_hold) + " consecutive scans");
  return r;
}

}  // namespace annloc
