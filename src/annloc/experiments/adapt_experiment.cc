// adapt: network update at run time (Swords 2012, abstract and section 1.2,
// "adaptivity"). The responsible networks are trained on a world; then an
// item is moved (the WorldSpec is copied, the item's old cells cleared and
// the item drawn at its new pose) and the robot drives a 2-D path twice:
// once with the networks frozen, once with an OnlineLearner updating them
// from every scan labelled by an independent reference (the simulator's
// truth stands in for a calibration run: a surveyed path, a total station).
// Scored: the live error before the move (original world), after the move
// without adapting and after the move with adapting (on the run's second
// half, once the learner has seen the path), plus single-scan errors on
// random test poses of the changed world before and after the run.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/experiments/grid_experiment.h"
#include "annloc/experiments/live_run.h"
#include "annloc/io/report.h"
#include "annloc/io/world_file.h"
#include "annloc/learned/metrics.h"
#include "annloc/sim/item_moves.h"
#include "annloc/world/world.h"

namespace annloc {
namespace {

std::string Fmt(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}
}  // namespace

ExperimentResult RunAdapt(const ExperimentContext& ctx) {
  ConfigReader cfg = ctx.Config();
  const std::string world_name = ctx.world.empty() ? "arena-items" : ctx.world;
  LatticeOptions lattice = ReadLatticeOptions(cfg.Section("lattice"), ctx.quick);
  const WorldSpec spec = io::LoadWorld(world_name);
  const ResponsibleNetsOptions def = DefaultGridNets(spec.laser, ctx.quick, 9);
  ResponsibleNetsOptions nets_opt = ReadNetsOptions(cfg.Section("networks"), def);
  const std::string item_name = cfg.Get("item", "");
  const std::vector<double> shift_v = cfg.Get("shift_m", std::vector<double>{});
  ConfigReader& live_cfg = cfg.Section("live");
  const std::string path = live_cfg.GetChoice("path", "loop", {"loop", "lawnmower"});
  const int laps = live_cfg.Get("laps", 2, 1, 100);
  const double duration = live_cfg.Get("duration_s", ctx.quick ? 60.0 : 240.0, 1.0, 1e6);
  ConfigReader& ad = cfg.Section("adapt");
  OnlineLearningOptions learn;
  learn.recent = ad.Get("recent", learn.recent, 1, 100000);
  learn.reservoir = ad.Get("reservoir", learn.reservoir, 0, 100000);
  learn.steps_per_scan = ad.Get("steps_per_scan", learn.steps_per_scan, 1, 1000);
  learn.classifier = ad.Get("classifier", learn.classifier);
  const std::string algo = ad.GetChoice("algorithm", "rprop", {"rprop", "incremental"});
  learn.trainer.algorithm = algo == "rprop" ? nn::Algorithm::kRprop : nn::Algorithm::kIncremental;
  learn.trainer.learning_rate = static_cast<float>(ad.Get("learning_rate", 0.05, 1e-6, 10.0));
  learn.trainer.rprop_delta_zero = static_cast<float>(ad.Get("rprop_delta_zero", 0.01, 1e-6, 10.0));
  learn.trainer.rprop_delta_max = static_cast<float>(ad.Get("rprop_delta_max", 0.5, 1e-6, 50.0));
  const int learn_every = ad.Get("learn_every", 1, 1, 1000);
  const int test_count = cfg.Get("test_samples", ctx.quick ? 100 : 300, 1, 1000000);
  cfg.Finish();
  Require(shift_v.empty() || shift_v.size() == 2,
          cfg.Where("shift_m") + "key 'shift_m' must be [dx, dy] (m)");

  ExperimentResult r;
  r.config_used = cfg.Effective();

  // The change: the named item (default: the largest one) moved by
  // shift_m, or by the first of 16 candidate shifts (1-2.5 m) that fits.
  WorldSpec base = spec;
  if (base.world.items.empty()) {
    // A bare map: the "moved" item is a new box at the most open point.
    const FreeSpace fs(base.world.grid);
    const Pose2D open = OpenStartPose(fs, base.robot.radius + 0.6);
    Item box;
    box.name = "box";
    box.pose = {open.x + 1.0, open.y, 0.0};
    box.size = {1.0, 0.6};
    base.world.items.push_back(box);
    r.notes.push_back(
        "the world has no items: a 1 x 0.6 m box is placed near its most open "
        "point and moved");
  }
  size_t index = 0;
  if (!item_name.empty()) {
    auto itr = std::find_if(base.world.items.begin(), base.world.items.end(),
                            [&](const Item& i) { return i.name == item_name; });
    Require(itr != base.world.items.end(),
            cfg.Where("item") + "key 'item': no item '" + item_name + "' in " + world_name);
    index = static_cast<size_t>(itr - base.world.items.begin());
  } else {
    double best = -1;
    for (size_t k = 0; k < base.world.items.size(); ++k) {
      const Item& i = base.world.items[k];
      const double area =
          i.shape == Item::Shape::kCircle ? kPi * i.radius * i.radius : i.size.x() * i.size.y();
      if (area > best) {
        best = area;
        index = k;
      }
    }
  }
  if (base.world.items.size() != spec.world.items.size()) {
    // Draw the added box into the "before" world too.
    base.world.grid = DrawItems(spec.world.grid, base.world.items);
  }
  Eigen::Vector2d shift(0, 0);
  WorldSpec moved;
  if (shift_v.size() == 2) {
    shift = {shift_v[0], shift_v[1]};
    moved = MoveItem(base, index, shift);
  } else {
    // The grid without the item, to check its new footprint against.
    OccupancyGrid without = base.world.grid;
    for (int y = 0; y < without.height(); ++y) {
      for (int x = 0; x < without.width(); ++x) {
        if (base.world.items[index].Contains(without.CellCenter({x, y}))) {
          without.Set({x, y}, CellState::kFree);
        }
      }
    }
    bool found = false;
    for (double dist : {2.0, 1.5, 2.5, 1.0}) {
      for (int a = 0; a < 4 && !found; ++a) {
        const Eigen::Vector2d s =
            dist * Eigen::Vector2d(std::cos(a * kPi / 2), std::sin(a * kPi / 2));
        Item probe = base.world.items[index];
        probe.pose.x += s.x();
        probe.pose.y += s.y();
        if (ItemFits(probe, without, base.robot.radius + 0.3)) {
          shift = s;
          moved = MoveItem(base, index, s);
          found = true;
        }
      }
      if (found) break;
    }
    Require(found, "adapt: no free spot to move item '" + base.world.items[index].name +
                       "' to; give 'shift_m'");
  }
  const Item& item = base.world.items[index];
  r.notes.push_back("item '" + item.name + "' moved by (" + Fmt(shift.x()) + ", " + Fmt(shift.y()) +
                    ") m from (" + Fmt(item.pose.x) + ", " + Fmt(item.pose.y) + ")");

  // Train on the original world.
  nets_opt.seed = DeriveSeed(ctx.seed, 4);
  nets_opt.threads = ctx.threads;
  const Dataset train = CollectLattice(base, lattice, DeriveSeed(ctx.seed, 1));
  ResponsibleNetsTraining info;
  const ResponsibleNets trained = ResponsibleNets::Train(train, nets_opt, nullptr, &info);

  // Test poses in the changed world, before and after the adapting run.
  const Dataset test_moved =
      CollectTestPoses(moved, test_count, lattice.margin_m, DeriveSeed(ctx.seed, 2));
  const Dataset test_base =
      CollectTestPoses(base, test_count, lattice.margin_m, DeriveSeed(ctx.seed, 2));

  PathOptions po;
  po.loop_laps = laps;
  const uint64_t drive_seed = DeriveSeed(ctx.seed, 5);
  const std::vector<ScanStep> before_steps = DriveScans(base, path, duration, drive_seed, po);
  const std::vector<ScanStep> after_steps = DriveScans(moved, path, duration, drive_seed, po);
  Require(!before_steps.empty() && !after_steps.empty(), "adapt: the drive produced no scans");

  const std::vector<ResponsibleEstimate> est_before = TrackScans(trained, before_steps);
  const std::vector<ResponsibleEstimate> est_static = TrackScans(trained, after_steps);
  ResponsibleNets adapted = trained;
  learn.seed = DeriveSeed(ctx.seed, 6);
  OnlineLearner learner(adapted, learn);
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<ResponsibleEstimate> est_adapt =
      TrackScans(adapted, after_steps, &learner, learn_every);
  const double adapt_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // Scores on the second half of each run (the learner has seen the path).
  auto errors = [](const std::vector<ScanStep>& st, const std::vector<ResponsibleEstimate>& e,
                   size_t from, std::vector<double>* pos, std::vector<double>* head) {
    for (size_t i = from; i < st.size(); ++i) {
      pos->push_back(Distance(e[i].pose, st[i].truth));
      head->push_back(HeadingErrorDeg(e[i].pose.theta, st[i].truth.theta));
    }
  };
  auto score = [&](const std::vector<ScanStep>& st, const std::vector<ResponsibleEstimate>& e) {
    std::vector<double> pos, head, pos_all, head_all;
    errors(st, e, st.size() / 2, &pos, &head);
    errors(st, e, 0, &pos_all, &head_all);
    return nlohmann::json{{"position_error_m", ToJson(Summarize(pos))},
                          {"heading_error_deg", ToJson(Summarize(head))},
                          {"whole_run",
                           {{"position_error_m", ToJson(Summarize(pos_all))},
                            {"heading_error_deg", ToJson(Summarize(head_all))}}}};
  };
  r.metrics["before_move"] = score(before_steps, est_before);
  r.metrics["after_move_static"] = score(after_steps, est_static);
  r.metrics["after_move_adapting"] = score(after_steps, est_adapt);
  const PoseErrors tb = EvaluateNets(trained, test_base);
  const PoseErrors ts = EvaluateNets(trained, test_moved);
  const PoseErrors ta = EvaluateNets(adapted, test_moved);
  r.metrics["test_poses"] = {{"before_move",
                              {{"position_error_m", ToJson(Summarize(tb.position_m))},
                               {"heading_error_deg", ToJson(Summarize(tb.heading_deg))}}},
                             {"after_move_static",
                              {{"position_error_m", ToJson(Summarize(ts.position_m))},
                               {"heading_error_deg", ToJson(Summarize(ts.heading_deg))}}},
                             {"after_move_adapted",
                              {{"position_error_m", ToJson(Summarize(ta.position_m))},
                               {"heading_error_deg", ToJson(Summarize(ta.heading_deg))}}}};
  r.metrics["updates"] = learner.updates();
  r.metrics["adapting_run_s"] = adapt_s;
  r.metrics["scans"] = after_steps.size();
  r.metrics["training_time_s"] = info.wall_time_s;
  const double s_med = r.metrics["after_move_static"]["position_error_m"]["median"].get<double>();
  const double a_med = r.metrics["after_move_adapting"]["position_error_m"]["median"].get<double>();
  r.metrics["adapting_over_static_position_median"] = s_med > 0 ? a_med / s_med : 1.0;

  // Figures: error over time for the three runs, and the changed map.
  {
    std::vector<double> t, eb, es, ea;
    for (size_t i = 0; i < after_steps.size(); ++i) {
      t.push_back(after_steps[i].time);
      es.push_back(Distance(est_static[i].pose, after_steps[i].truth));
      ea.push_back(Distance(est_adapt[i].pose, after_steps[i].truth));
      eb.push_back(i < before_steps.size() ? Distance(est_before[i].pose, before_steps[i].truth)
                                           : std::numeric_limits<double>::quiet_NaN());
    }
    io::Figure f = io::LinePlot("Run-time network update after '" + item.name + "' moved",
                                "time (s)", "position error (m)", t,
                                {{"before the move", eb},
                                 {"after the move, frozen", es},
                                 {"after the move, adapting", ea}});
    f.log_y = true;
    r.figures.push_back(FigureRef::From(
        io::WriteFigure(f, ctx.Path("adapt_error.png")),
        "Position error (m, log scale) over the live " + path + " run (" + std::to_string(laps) +
            " laps): original world, changed world with frozen networks, "
            "changed world with on-line learning from reference-labelled "
            "scans."));
  }
  {
    const LiveTrace trace = MakeTrace(moved.source, path, after_steps,
                                      {{"frozen", &est_static}, {"adapting", &est_adapt}});
    WriteLiveCsv(trace, ctx.Path("adapt_live.csv"));
    LiveFigureOptions lf;
    lf.title = "changed world";
    lf.x = lf.y = lf.heading = false;
    lf.errors = false;
    lf.map = true;
    for (FigureRef& fr : WriteLiveFigures(trace, moved.world, ctx.out_dir, "adapt", lf)) {
      r.figures.push_back(std::move(fr));
    }
  }
  r.notes.push_back(
      "labels for the on-line updates come from the simulator's truth, "
      "standing "
      "in for an independent reference (calibration run)");
  r.notes.push_back(
      "run-time scores are over the second half of each run; 'test_poses' are "
      "single-scan errors on random free poses of the changed world");
  r.targets.push_back({"/adapting_over_static_position_median", Comparison::kLess, 1.0,
                       "goal: adapting beats the frozen networks after the move"});
  return r;
}

}  // namespace annloc
