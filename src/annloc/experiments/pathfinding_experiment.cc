// The `pathfinding` experiment (Swords 2012, section 4.3, Figs 4.22-4.23,
// Table 4.5): a network steers the robot to a goal room from the scan and
// the goal alone, compared with two baselines that use the map:
//   oracle        A* with perfect localization, followed by waypoints;
//   spiral+A*     spiral search until the room classifier recognises a room
//                 (spiral_experiment.h), then - if the room is right - A*
//                 from there with the pose known (an optimistic baseline:
//                 it assumes localization inside the recognised room).
//
// Config keys (defaults; quick in brackets):
//   train_poses: 5000 [1500]  random free poses scanned for training, >= 1
//   pairs: 60 [20]            random (start, goal room) pairs, >= 1
//   max_time_s: 120 [90]      time limit per run (s, > 0)
//   consecutive: 3            scans in a row naming the goal room to stop
//   figure_runs: 6            network runs drawn on the map
//   network: {hidden: [64], epochs: 300 [100], algorithm: rprop, ...}
//            (ReadScanNetOptions; output layer softmax over 5 actions)
//   steering: {...}           SteeringOptions (steering_net.h)
//   spiral: {...}             SpiralOptions of the spiral baseline
//   + the room classifier keys of `landmarks` (arrival and spiral baseline).
#include <algorithm>
#include <atomic>
#include <cmath>
#include <iostream>
#include <limits>
#include <thread>

#include "annloc/common/error.h"
#include "annloc/common/progress.h"
#include "annloc/experiments/experiment.h"
#include "annloc/experiments/landmarks_experiment.h"
#include "annloc/experiments/metrics.h"
#include "annloc/experiments/spiral_experiment.h"
#include "annloc/experiments/steering_net.h"
#include "annloc/io/fann_net_io.h"
#include "annloc/io/image.h"
#include "annloc/io/report.h"
#include "annloc/io/world_file.h"
#include "annloc/sim/collection.h"
#include "annloc/sim/simulator.h"

namespace annloc {

namespace {

struct Outcome {
  bool success = false;
  double length_m = 0.0;  // to the first entry into the goal room (or all)
  double time_s = 0.0;
  int collisions = 0;
  std::vector<Eigen::Vector2d> trace;
};

// Scores a run: success at the first step inside the goal room.
void Score(const WorldSpec& spec, int goal_room, const SimRun& run, double time_offset,
           double time_limit, Outcome* o) {
  o->collisions += run.collisions;
  for (size_t i = 0; i < run.steps.size(); ++i) {
    const Eigen::Vector2d p = run.steps[i].true_pose.translation();
    if (i > 0) o->length_m += (p - run.steps[i - 1].true_pose.translation()).norm();
    o->trace.push_back(p);
    const auto r = spec.world.RoomAt(p);
    if (r && *r == goal_room && time_offset + run.steps[i].time <= time_limit) {
      o->success = true;
      o->time_s = time_offset + run.steps[i].time;
      return;
    }
  }
  o->time_s = time_offset + (run.steps.empty() ? 0.0 : run.steps.back().time);
}

std::vector<Waypoint> PlanWaypoints(const Plan& plan) {
  std::vector<Waypoint> w;
  for (size_t i = 4; i < plan.path.size(); i += 4) w.push_back({plan.path[i], 0.0});
  if (!plan.path.empty()) w.push_back({plan.path.back(), 0.0});
  return w;
}

nlohmann::json MethodJson(const std::vector<Outcome>& o, const std::vector<double>& optimal) {
  size_t ok = 0;
  int col = 0;
  std::vector<double> ratio, time;
  for (size_t i = 0; i < o.size(); ++i) {
    col += o[i].collisions;
    if (!o[i].success) continue;
    ++ok;
    ratio.push_back(o[i].length_m / std::max(optimal[i], 1e-6));
    time.push_back(o[i].time_s);
  }
  double mean = std::numeric_limits<double>::quiet_NaN();
  if (!ratio.empty()) {
    mean = 0;
    for (double r : ratio) mean += r;
    mean /= ratio.size();
  }
  return {{"success_rate", o.empty() ? 0.0 : double(ok) / o.size()},
          {"path_length_ratio", mean},
          {"path_length_ratio_stats", ToJson(Summarize(ratio))},
          {"time_to_goal_s", ToJson(Summarize(time))},
          {"collisions", col},
          {"runs", o.size()}};
}

}  // namespace

ExperimentResult RunPathfindingExperiment(const ExperimentContext& ctx) {
  ConfigReader cfg = ctx.Config();
  const std::string world_name = ctx.world.empty() ? "rooms" : ctx.world;
  const WorldSpec spec = io::LoadWorld(world_name);
  RoomTrainingSettings rs = ReadRoomTrainingSettings(cfg, ctx.quick, ctx.seed, ctx.threads);
  const int train_poses = cfg.Get("train_poses", ctx.quick ? 1500 : 5000, 1, 10000000);
  const int pairs = cfg.Get("pairs", ctx.quick ? 20 : 60, 1, 100000);
  const double max_time = cfg.Get("max_time_s", ctx.quick ? 90.0 : 120.0, 1.0, 1e6);
  const int consecutive = cfg.Get("consecutive", 3, 1, 10000);
  const int figure_runs = cfg.Get("figure_runs", 6, 0, 100);
  ScanNetOptions nd;
  nd.hidden = {64};
  nd.output_activation = nn::Activation::kSoftmax;
  nd.trainer.max_epochs = ctx.quick ? 100 : 300;
  ScanNetOptions net_opt =
      ReadScanNetOptions(cfg.Section("network"), nd, DeriveSeed(ctx.seed, 20), ctx.threads);
  net_opt.output_activation = nn::Activation::kSoftmax;
  SteeringOptions sd;
  sd.robot_radius = spec.robot.radius;
  const SteeringOptions so = ReadSteeringOptions(cfg.Section("steering"), sd);
  SpiralOptions spd;
  spd.robot_radius = spec.robot.radius;
  SpiralOptions spo = ReadSpiralOptions(cfg.Section("spiral"), spd);
  spo.duration = max_time;
  cfg.Finish();
  ExperimentResult r;
  r.config_used = cfg.Effective();
  RequireRooms(spec, "pathfinding");
  if (spec.laser.beams % so.sectors != 0) {
    throw InputError("pathfinding: key 'steering.sectors' (" + std::to_string(so.sectors) +
                     ") must divide the laser's " + std::to_string(spec.laser.beams) + " beams");
  }
  std::cerr << "pathfinding: world " << world_name << ", seed " << ctx.seed << "\n";

  // Room classifier: arrival test of the network and the spiral baseline.
  const TrainedRooms tr = TrainRoomClassifier(spec, rs, ctx.seed);
  const RoomClassifier& cl = tr.classifier;
  cl.Save(ctx.Path("rooms_classifier.net"));
  std::vector<int> rooms;  // classifier index -> world index
  for (const std::string& name : cl.room_names()) {
    for (size_t i = 0; i < spec.world.rooms.size(); ++i) {
      if (!spec.world.rooms[i].is_door && spec.world.rooms[i].name == name) {
        rooms.push_back(static_cast<int>(i));
        break;
      }
    }
  }
  const int num_rooms = static_cast<int>(rooms.size());

  // Training data from the map.
  const SteeringTeacher teacher(spec, rooms, so);
  const FreeSpace fs(spec.world.grid);
  CollectionSpec cs;
  cs.pattern = "random";
  cs.random.count = train_poses;
  cs.margin = 0.02;
  Rng pose_rng(DeriveSeed(ctx.seed, 21));
  const Dataset train_scans = ScanPoses(
      spec, CollectionPoses(spec.world, fs, spec.robot.radius, cs, pose_rng), true,
      DeriveSeed(ctx.seed, 22));
  cs.random.count = std::max(1, train_poses / 5);
  const Dataset test_scans = ScanPoses(
      spec, CollectionPoses(spec.world, fs, spec.robot.radius, cs, pose_rng), true,
      DeriveSeed(ctx.seed, 23));
  const nn::TrainData train = BuildSteeringData(train_scans, teacher, spec.laser.max_range, so);
  const nn::TrainData test = BuildSteeringData(test_scans, teacher, spec.laser.max_range, so);
  TrainedScanNet tn = TrainScanNetwork(net_opt, train, &test, "steering");
  const nn::Network& net = tn.network;
  {
    nn::Network copy = net;
    copy.SetActivation(copy.num_layers() - 1, nn::Activation::kLinear);
    io::WriteFannNet(ctx.Path("steering.net"), copy);  // logits; softmax at run time
  }
  // Action accuracy on held-out poses.
  size_t right = 0;
  {
    std::vector<float> out(kNumSteeringActions);
    for (size_t i = 0; i < test.size(); ++i) {
      net.Run(test.input(i), out);
      const auto a = std::max_element(out.begin(), out.end()) - out.begin();
      if (test.output(i)[a] > 0.5f) ++right;
    }
  }

  // Evaluation pairs.
  CollectionSpec ps;
  ps.pattern = "random";
  ps.random.count = pairs * 3;
  ps.margin = 0.1;
  Rng pair_rng(DeriveSeed(ctx.seed, 24));
  const std::vector<Pose2D> cand = CollectionPoses(spec.world, fs, spec.robot.radius, ps, pair_rng);
  std::vector<Pose2D> starts;
  std::vector<int> goals;  // classifier index
  std::vector<double> optimal;
  for (const Pose2D& p : cand) {
    if (static_cast<int>(starts.size()) >= pairs) break;
    const auto here = spec.world.RoomAt(p.translation());
    const int g = static_cast<int>(UniformIndex(pair_rng, num_rooms));
    if (here && *here == rooms[g]) continue;
    const Plan plan = teacher.planner().PlanToAny(teacher.planner().WorldToCell(p.translation()),
                                                  teacher.goal_cells(g));
    if (!plan.ok()) continue;
    starts.push_back(p);
    goals.push_back(g);
    optimal.push_back(plan.length_m);
  }
  const size_t n = starts.size();
  std::vector<Outcome> net_o(n), oracle_o(n), spiral_o(n);
  std::vector<int> overrides(n, 0);
  SimulatorOptions truth_opt;
  const Simulator sim(spec, truth_opt);
  SimulatorOptions odo_opt;
  odo_opt.steer_by_odometry = true;
  const Simulator sim_odo(spec, odo_opt);
  Progress progress("pathfinding runs", static_cast<long>(n));
  std::atomic<long> done{0};
  {
    const int t = std::max(1, std::min<int>(ctx.threads, static_cast<int>(n)));
    std::vector<std::thread> pool;
    for (int w = 0; w < t; ++w) {
      pool.emplace_back([&, w] {
        for (size_t i = w; i < n; i += t) {
          const int g = goals[i];
          const int goal_room = rooms[g];
          const uint64_t seed = DeriveSeed(ctx.seed, 1000 + i);
          // The network.
          int streak = 0;
          SteeringController c(net, g, num_rooms, spec.laser.max_range, so,
                               [&](const LaserScan& s) {
                                 const RoomClassification rc = cl.Classify(s.ranges);
                                 streak = (!rc.unknown && rc.room == g) ? streak + 1 : 0;
                                 return streak >= consecutive;
                               });
          Score(spec, goal_room, sim.Drive(c, starts[i], max_time, seed), 0.0, max_time, &net_o[i]);
          overrides[i] = c.safety_overrides();
          // Oracle A*.
          const Plan plan = teacher.planner().PlanToAny(
              teacher.planner().WorldToCell(starts[i].translation()), teacher.goal_cells(g));
          WaypointFollower f(PlanWaypoints(plan));
          Score(spec, goal_room, sim.Drive(f, starts[i], max_time, seed), 0.0, max_time,
                &oracle_o[i]);
          // Spiral search, then A* from the recognised room.
          LandmarkSearchController sc(cl, spo, consecutive);
          const SimRun sr = sim_odo.Drive(sc, starts[i], max_time, seed);
          Outcome& o = spiral_o[i];
          o.collisions += sr.collisions;
          for (size_t k = 1; k < sr.steps.size(); ++k) {
            o.length_m += (sr.steps[k].true_pose.translation() -
                           sr.steps[k - 1].true_pose.translation()).norm();
          }
          for (const RunStep& st : sr.steps) o.trace.push_back(st.true_pose.translation());
          const double t0 = sr.steps.empty() ? 0.0 : sr.steps.back().time;
          o.time_s = t0;
          if (sc.recognised() && !sr.steps.empty()) {
            const Pose2D here = sr.steps.back().true_pose;
            const auto room = spec.world.RoomAt(here.translation());
            bool right_room = room && *room == rooms[*sc.recognised()];
            if (!right_room && spec.world.DoorAt(here.translation())) {
              for (int a : AcceptableRooms(spec.world, here.translation())) {
                if (a == rooms[*sc.recognised()]) right_room = true;
              }
            }
            if (right_room && room && *room == goal_room) {
              o.success = true;
            } else if (right_room && t0 < max_time) {
              const Plan p2 = teacher.planner().PlanToAny(
                  teacher.planner().WorldToCell(here.translation()), teacher.goal_cells(g));
              if (p2.ok()) {
                WaypointFollower f2(PlanWaypoints(p2));
                Score(spec, goal_room, sim.Drive(f2, here, max_time - t0, seed + 1), t0,
                      max_time, &o);
              }
            }
          }
          ++done;
        }
      });
    }
    for (auto& th : pool) th.join();
  }
  progress.Update(done.load());
  progress.Finish();

  r.metrics = MethodJson(net_o, optimal);
  r.metrics["pairs"] = n;
  r.metrics["action_accuracy_test"] = test.size() ? double(right) / test.size() : 0.0;
  r.metrics["train_rows"] = train.size();
  r.metrics["epochs"] = tn.epochs;
  r.metrics["training_time_s"] = tn.training_time_s;
  long ov = 0;
  for (int v : overrides) ov += v;
  r.metrics["safety_overrides"] = ov;
  r.metrics["oracle"] = MethodJson(oracle_o, optimal);
  r.metrics["spiral_astar"] = MethodJson(spiral_o, optimal);

  io::ReportTable tab = MakeTable("Path-finding to a goal room (thesis Table 4.5): " + std::to_string(n) +
                          " random (start, goal room) pairs, limit " +
                          io::FormatNumber(max_time) + " s",
                      {"method", "success rate", "path length / A*", "collisions",
                       "median time (s)"});
  auto row = [&](const std::string& name, const nlohmann::json& m) {
    tab.rows.push_back({name, io::FormatNumber(m["success_rate"].get<double>()),
                        m["path_length_ratio"].is_number()
                            ? io::FormatNumber(m["path_length_ratio"].get<double>())
                            : "n/a",
                        std::to_string(m["collisions"].get<int>()),
                        m["time_to_goal_s"]["median"].is_number()
                            ? io::FormatNumber(m["time_to_goal_s"]["median"].get<double>())
                            : "n/a"});
  };
  row("steering network (scan + goal only)", r.metrics);
  row("oracle: A* with perfect localization", r.metrics["oracle"]);
  row("spiral search + landmark, then A*", r.metrics["spiral_astar"]);
  r.tables.push_back({tab, "pairs.csv"});
  {
    std::vector<std::vector<double>> cols(11);
    for (size_t i = 0; i < n; ++i) {
      const double v[] = {starts[i].x, starts[i].y, starts[i].theta, double(goals[i]), optimal[i],
                          double(net_o[i].success), net_o[i].length_m,
                          double(oracle_o[i].success), oracle_o[i].length_m,
                          double(spiral_o[i].success), spiral_o[i].length_m};
      for (int k = 0; k < 11; ++k) cols[k].push_back(v[k]);
    }
    io::WriteCsvColumns(ctx.Path("pairs.csv"),
                        {"start_x", "start_y", "start_theta", "goal", "astar_m", "net_success",
                         "net_m", "oracle_success", "oracle_m", "spiral_success", "spiral_m"},
                        cols);
  }
  r.figures.push_back(FigureRef::From(
      WriteTrainingCurves({{"steering", &tn.curve}}, "steering network training",
                          ctx.Path("training_mse.png")),
      "Training and held-out error of the steering network (softmax cross-entropy; FANN MSE "
      "of the one-hot actions) over the epochs."));
  io::RenderOptions ro;
  ro.scale = 2;
  ro.line_width = 2;
  for (int k = 0; k < std::min<int>(figure_runs, static_cast<int>(n)); ++k) {
    ro.trajectories.push_back({net_o[k].trace, net_o[k].success ? io::Rgb{0, 150, 0}
                                                                : io::Rgb{220, 0, 0}, ""});
    ro.points.push_back(starts[k].translation());
  }
  const auto png = ctx.Path("network_runs.png");
  io::WritePng(png.string(), io::RenderWorld(spec.world, ro));
  r.figures.push_back({png,
                       "Runs of the steering network from random starts (squares) to goal "
                       "rooms: green reached, red not (thesis Figs 4.22-4.23).",
                       true});
  r.targets.push_back({"/success_rate", Comparison::kGreaterEqual, 0.95, "issue 5"});
  r.targets.push_back({"/path_length_ratio", Comparison::kLessEqual, 1.3, "issue 5"});
  r.targets.push_back({"/collisions", Comparison::kLessEqual, 0.0, "issue 5"});
  r.targets.push_back({"/pairs", Comparison::kGreaterEqual, 50.0, "issue 5 (>= 50 pairs)"});
  r.notes.push_back(
      "The network sees only the scan (min-pooled into " + std::to_string(so.sectors) +
      " sectors) and the goal one-hot; it stops when the room classifier names the goal room "
      "for " + std::to_string(consecutive) + " scans in a row. A scan-only safety layer turns "
      "in place when a front beam is closer than robot radius + " +
      io::FormatNumber(so.safety_margin_m) + " m (" + std::to_string(ov) + " overrides).");
  r.notes.push_back(
      "Path length ratio: driven distance until the goal room is entered over the A* "
      "(8-connected, inflated by radius + planner margin) shortest path from the start.");
  return r;
}

}  // namespace annloc
