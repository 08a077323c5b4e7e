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
  std::vector<ScanStep> steps;
  std::vector<size_t> kidnap_at;  // index in 'steps' of the first scan after a jump
  std::vector<double> jump_m;
  size_t cur = 0;
  for (int k = 0; k <= kidnaps; ++k) {
    const size_t end = std::min(drive.size(), cur + seg);
    for (size_t i = cur; i < end; ++i) {
      ScanStep s = drive[i];
      if (i != cur && !steps.empty()) {
        s.odometry = steps.back().odometry * Between(drive[i - 1].odometry, drive[i].odometry);
      } else if (!steps.empty()) {
        s.odometry = steps.back().odometry;  // carried: no odometry motion
      }
      s.time = steps.empty() ? 0.0 : steps.back().time + dt;
      steps.push_back(std::move(s));
    }
    if (k == kidnaps) break;
    // Teleport to the farthest scan that leaves a whole segment.
    const Pose2D here = steps.back().truth;
    size_t best = 0;
    double bd = -1;
    for (size_t i = 0; i + seg <= drive.size(); ++i) {
      const double d = Distance(drive[i].truth, here);
      if (d > bd) {
        bd = d;
        best = i;
      }
    }
    Require(bd >= min_jump_m, "kidnap: no scan farther than min_jump_m from the robot");
    kidnap_at.push_back(steps.size());
    jump_m.push_back(bd);
    cur = best;
  }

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
  nlohmann::json per = nlohmann::json::array();
  std::vector<double> before_v, after_v, min_v, recover_v, recovered_conf_v;
  for (size_t k = 0; k < kidnap_at.size(); ++k) {
    const size_t j = kidnap_at[k];
    const size_t seg_start = j >= seg ? j - seg : 0;
    double before = 0;
    size_t nb = 0;
    for (size_t i = seg_start + (j - seg_start) / 2; i < j; ++i, ++nb) before += conf[i];
    before = nb ? before / nb : std::numeric_limits<double>::quiet_NaN();
    const size_t next_end = k + 1 < kidnap_at.size() ? kidnap_at[k + 1] : steps.size();
    double mn = 1.0;
    for (size_t i = j; i < std::min(next_end, j + 3); ++i) mn = std::min(mn, conf[i]);
    double recover = std::numeric_limits<double>::quiet_NaN();
    for (size_t i = j; i + recover_hold <= next_end; ++i) {
      bool ok = true;
      for (size_t q = i; q < i + recover_hold; ++q) ok = ok && err[q] < recover_m;
      if (ok) {
        recover = static_cast<double>(i - j);
        break;
      }
    }
    double rec_conf = 0;
    size_t nr = 0;
    for (size_t i = std::min(next_end, j + 10); i < next_end; ++i, ++nr) rec_conf += conf[i];
    rec_conf = nr ? rec_conf / nr : std::numeric_limits<double>::quiet_NaN();
    per.push_back({{"scan", j},
                   {"jump_m", jump_m[k]},
                   {"confidence_before", before},
                   {"confidence_first_after", conf[j]},
                   {"confidence_min_after", mn},
                   {"confidence_recovered", rec_conf},
                   {"scans_to_recover", recover}});
    before_v.push_back(before);
    after_v.push_back(conf[j]);
    min_v.push_back(mn);
    recover_v.push_back(std::isfinite(recover) ? recover : 1e9);
    recovered_conf_v.push_back(rec_conf);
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
