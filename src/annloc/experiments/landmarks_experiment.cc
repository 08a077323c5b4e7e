#include "annloc/experiments/landmarks_experiment.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>

#include "annloc/common/error.h"
#include "annloc/common/log.h"
#include "annloc/experiments/experiment.h"
#include "annloc/experiments/learned_config.h"
#include "annloc/experiments/network_report.h"
#include "annloc/io/image.h"
#include "annloc/io/learned_io.h"
#include "annloc/io/plot.h"
#include "annloc/io/report.h"
#include "annloc/io/world_file.h"
#include "annloc/learned/metrics.h"
#include "annloc/planning/astar.h"
#include "annloc/sim/collection.h"
#include "annloc/sim/free_space.h"
#include "annloc/sim/simulator.h"

namespace annloc {

ExperimentResult RunSpiralExperiment(const ExperimentContext& ctx);  // spiral_experiment.cc
ExperimentResult RunPathfindingExperiment(
    const ExperimentContext& ctx);  // pathfinding_experiment.cc

RoomTrainingSettings ReadRoomTrainingSettings(ConfigReader& cfg, bool quick, uint64_t seed,
                                              int threads) {
  RoomTrainingSettings s;
  s.per_room = cfg.Get("per_room", quick ? 300 : 1000, 1, 1000000);
  s.headings = cfg.Get("headings", 1, 1, 3600);
  s.test_per_room = cfg.Get("test_per_room", quick ? 60 : 200, 1, 1000000);
  s.test_headings = cfg.Get("test_headings", 2, 1, 3600);
  RoomClassifierOptions def;
  def.network.trainer.max_epochs = quick ? 150 : 300;
  s.classifier = ReadRoomClassifierOptions(cfg.Section("classifier"), def, seed, threads);
  return s;
}

namespace {

constexpr const char* kPalette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                    "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};

nlohmann::json ScoresJson(const RoomEvaluation& e) {
  return {{"accuracy_in_rooms", e.rooms.accuracy()},
          {"accuracy_in_doors", e.doors.accuracy()},
          {"unknown_rate", e.rooms.unknown_rate()},
          {"unknown_rate_in_doors", e.doors.unknown_rate()},
          {"wrong_rate_in_rooms", e.rooms.total ? double(e.rooms.wrong) / e.rooms.total : 0.0},
          {"samples_in_rooms", e.rooms.total},
          {"samples_in_doors", e.doors.total}};
}

ExperimentResult RunLandmarks(const ExperimentContext& ctx) {
  ConfigReader cfg = ctx.Config();
  const std::string world_name = ctx.world.empty() ? "rooms" : ctx.world;
  RoomTrainingSettings s = ReadRoomTrainingSettings(cfg, ctx.quick, ctx.seed, ctx.threads);
  const int door_samples = cfg.Get("door_samples", ctx.quick ? 100 : 400, 1, 1000000);
  const bool compare_sigmoid = cfg.Get("compare_sigmoid", true);
  const bool compare_inputs = cfg.Get("compare_inputs", true);
  const double live_s = cfg.Get("live_duration_s", ctx.quick ? 90.0 : 150.0, 1.0, 1e6);
  cfg.Finish();
  ExperimentResult r;
  r.config_used = cfg.Effective();

  const WorldSpec spec = io::LoadWorld(world_name);
  RequireRooms(spec, "landmarks");
  log::Info("landmarks: world " + world_name + ", seed " + std::to_string(ctx.seed));

  TrainedRooms soft = TrainRoomClassifier(spec, s, ctx.seed);
  io::WriteRoomClassifier(ctx.Path("rooms_" + RoomOutputName(s.classifier.output) + ".net"),
                          soft.classifier);

  Rng door_rng(DeriveSeed(ctx.seed, 2));
  const Dataset doors =
      ScanPoses(spec, DoorPoses(spec.world, spec.robot.radius + 0.05, door_samples, door_rng), true,
                DeriveSeed(ctx.seed, 3));
  Dataset eval = soft.test;
  eval.samples.insert(eval.samples.end(), doors.samples.begin(), doors.samples.end());
  const RoomEvaluation e = EvaluateRooms(soft.classifier, spec.world, eval, ctx.threads);
  r.metrics = ScoresJson(e);
  r.metrics["output"] = RoomOutputName(s.classifier.output);
  r.metrics["unknown_threshold"] = s.classifier.unknown_threshold;
  r.metrics["train_samples"] = soft.info.train_size;
  r.metrics["epochs"] = soft.info.epochs;
  r.metrics["training_time_s"] = soft.info.training_time_s;

  std::vector<NamedCurve> curves = {{RoomOutputName(s.classifier.output), &soft.info.curve}};
  std::optional<TrainedRooms> sig;
  io::ReportTable cmp = MakeTable("Room classifiers on held-out poses (unknown: confidence below " +
                                      io::FormatNumber(s.classifier.unknown_threshold) + ")",
                                  {"classifier", "accuracy in rooms", "accuracy in doors",
                                   "unknown in rooms", "wrong in rooms", "epochs", "train s"});
  auto add_row = [&](const std::string& name, const RoomEvaluation& ev, const TrainedScanNet& t) {
    cmp.rows.push_back({name, io::FormatNumber(ev.rooms.accuracy()),
                        io::FormatNumber(ev.doors.accuracy()),
                        io::FormatNumber(ev.rooms.unknown_rate()), std::to_string(ev.rooms.wrong),
                        std::to_string(t.epochs), io::FormatNumber(t.training_time_s)});
  };
  const std::string input = RoomFeaturesName(s.classifier.features);
  add_row(RoomOutputName(s.classifier.output) + ", " + input, e, soft.info);
  if (compare_sigmoid) {
    RoomTrainingSettings s2 = s;
    s2.classifier.output =
        s.classifier.output == RoomOutput::kSoftmax ? RoomOutput::kSigmoid : RoomOutput::kSoftmax;
    sig = TrainRoomClassifier(spec, s2, ctx.seed);
    io::WriteRoomClassifier(ctx.Path("rooms_" + RoomOutputName(s2.classifier.output) + ".net"),
                            sig->classifier);
    const RoomEvaluation e2 = EvaluateRooms(sig->classifier, spec.world, eval, ctx.threads);
    r.metrics[RoomOutputName(s2.classifier.output)] = ScoresJson(e2);
    curves.push_back({RoomOutputName(s2.classifier.output), &sig->info.curve});
    add_row(RoomOutputName(s2.classifier.output) + ", " + input, e2, sig->info);
  }
  if (compare_inputs) {
    // The same classifier on the other inputs (the thesis' raw ranges, the
    // DFT magnitudes), same samples.
    for (RoomFeatures f : {RoomFeatures::kShape, RoomFeatures::kFourier, RoomFeatures::kRanges}) {
      if (f == s.classifier.features) continue;
      RoomTrainingSettings s3 = s;
      s3.classifier.features = f;
      const TrainedRooms other = TrainRoomClassifier(spec, s3, ctx.seed);
      const RoomEvaluation e3 = EvaluateRooms(other.classifier, spec.world, eval, ctx.threads);
      r.metrics["inputs"][RoomFeaturesName(f)] = ScoresJson(e3);
      add_row(RoomOutputName(s3.classifier.output) + ", " + RoomFeaturesName(f), e3, other.info);
    }
  }
  r.tables.push_back({cmp, {}});
  r.figures.push_back(FigureRef::From(
      WriteTrainingCurves(curves, "room classifier training", ctx.Path("training_mse.png")),
      "FANN MSE of the room classifiers over the training epochs, training and held-out "
      "poses (thesis Fig 4.19)."));

  // Confusion matrix (rooms only), last column = unknown.
  const std::vector<std::string>& names = soft.classifier.room_names();
  std::vector<std::string> cols = names;
  cols.push_back("unknown");
  io::HeatmapSpec cm =
      io::ConfusionMatrix("room confusion (held-out poses in rooms)", names, e.confusion);
  cm.column_labels = cols;
  r.figures.push_back(FigureRef::From(
      io::WriteHeatmap(cm, ctx.Path("confusion.png")),
      "Confusion matrix of the room classifier on held-out poses inside rooms: rows the true "
      "room, columns the answer (last column: unknown)."));

  // Live drive through all rooms (Fig 4.21).
  Pose2D start;
  const std::vector<Waypoint> tour = RoomTour(spec, &start);
  WaypointFollower follower(tour);
  const Simulator sim(spec);
  const SimRun run = sim.Drive(follower, start, live_s, DeriveSeed(ctx.seed, 4));
  std::vector<double> t, truth_idx, pred_idx;
  std::vector<std::vector<double>> probs(names.size());
  size_t live_ok = 0, live_total = 0;
  for (const RunStep& st : run.steps) {
    if (st.ranges.empty()) continue;
    const RoomClassification c = soft.classifier.Classify(st.ranges);
    const auto room = spec.world.RoomAt(st.true_pose.translation());
    const bool door = spec.world.DoorAt(st.true_pose.translation()).has_value();
    int truth = -1;
    if (room) {
      const auto it = std::find(names.begin(), names.end(), spec.world.rooms[*room].name);
      truth = static_cast<int>(it - names.begin());
    }
    t.push_back(st.time);
    truth_idx.push_back(truth >= 0 && !door ? truth : std::numeric_limits<double>::quiet_NaN());
    pred_idx.push_back(c.unknown ? std::numeric_limits<double>::quiet_NaN() : c.room);
    for (size_t k = 0; k < names.size(); ++k) probs[k].push_back(c.probabilities[k]);
    if (truth >= 0 && !door) {
      ++live_total;
      if (!c.unknown && c.room == truth) ++live_ok;
    }
  }
  r.metrics["live"] = {{"scans", t.size()},
                       {"accuracy_in_rooms", live_total ? double(live_ok) / live_total : 0.0},
                       {"duration_s", t.empty() ? 0.0 : t.back()},
                       {"collisions", run.collisions},
                       {"completed", run.completed}};
  io::Figure f;
  f.title = "room classifier during a drive through all rooms";
  f.x_label = "time (s)";
  f.y_label = "probability";
  f.key = "outside right";
  f.width = 1100;
  f.y_range = io::AxisRange{0.0, 1.25};
  f.AddColumn("time_s", t);
  for (size_t k = 0; k < names.size(); ++k) {
    f.AddColumn("p_" + names[k], probs[k]);
    std::vector<double> mark(t.size(), std::numeric_limits<double>::quiet_NaN());
    for (size_t i = 0; i < t.size(); ++i) {
      if (truth_idx[i] == static_cast<double>(k)) mark[i] = 1.1;
    }
    f.AddColumn("true_" + names[k], mark);
    const std::string color = kPalette[k % 10];
    f.series.push_back({"time_s", "p_" + names[k], names[k], io::SeriesStyle::kLines, color, {}});
    f.series.push_back({"time_s", "true_" + names[k], "", io::SeriesStyle::kPoints, color, {}});
  }
  f.AddColumn("true_room", truth_idx);
  f.AddColumn("predicted_room", pred_idx);
  r.figures.push_back(FigureRef::From(
      io::WriteFigure(f, ctx.Path("live_probabilities.png")),
      "Probability of each room (lines) during a drive through all rooms; the dots at 1.1 "
      "mark the room the robot is truly in (none in door zones). Thesis Fig 4.21."));

  r.targets.push_back({"/accuracy_in_rooms", Comparison::kGreaterEqual, 0.99,
                       "goal: room accuracy on held-out poses inside rooms"});
  r.notes.push_back(
      "Door-zone poses count as right when the answer is any room within 0.6 m of the pose "
      "(the rooms the doorway joins); 'unknown' answers are never right.");
  r.notes.push_back(
      "The default input is a set of heading-invariant shape features of the scan (area and "
      "perimeter of the scan polygon, range quantiles, spectrum of the inverse ranges), "
      "standardised; set classifier.features: ranges for the thesis' raw-range input or "
      "fourier for the DFT magnitudes of the scan.");
  return r;
}

}  // namespace

void RegisterLandmarks() {
  RegisterExperiment("landmarks", "room recognition from one scan (thesis 3.5, 4.2)", RunLandmarks);
  RegisterExperiment("spiral", "spiral search until a room is recognised (thesis 3.5, 4.2)",
                     RunSpiralExperiment);
  RegisterExperiment("pathfinding", "a network steers to a goal room from the scan (thesis 4.3)",
                     RunPathfindingExperiment);
}

}  // namespace annloc
