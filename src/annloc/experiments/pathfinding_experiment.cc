// The `pathfinding` experiment (Swords 2012, section 4.3, Figs 4.22-4.23,
// Table 4.5): a network steers the robot to a goal room from the scan and
// the goal alone, compared with two baselines that use the map:
//   oracle        A* with perfect localization, followed by waypoints;
//   spiral+A*     spiral search until the room classifier recognises a room
//                 (spiral_experiment.h), then - if the room is right - A*
//                 from there with the pose known (an optimistic baseline:
//                 it assumes localization inside the recognised room).
//
// The network (steering_net.h) is trained in two stages: on scans at random
// free poses plus poses in the door zones, labelled from the map, then by
// DAgger (Ross et al. 2011): it drives from random starts, the states it
// visits are labelled by the same teacher and added, and training goes on
// from the current weights. The evaluation pairs are drawn from their own
// seed, apart from the training and DAgger poses.
//
// Config keys (defaults; quick in brackets):
//   train_poses: 3000 [1000]  random free poses scanned for training, >= 1
//   door_fraction: 0.5        + this many times train_poses in door zones
//   dagger_rounds: 5 [2]      DAgger rounds (0: map poses only)
//   dagger_runs: 100 [30]     runs driven per round, >= 1
//   dagger_time_s: 60 [40]    time limit of a DAgger run (s)
//   dagger_epochs: 100 [40]   training epochs after each round
//   dagger_every: 4           label every k-th step of a run
//   dagger_rprop_delta_zero: 0.005  RPROP's initial step when training goes
//                             on after a round (> 0)
//   pairs: 60 [20]            random (start, goal room) pairs, >= 1
//   max_time_s: 120 [60]      time limit per run (s, > 0)
//   consecutive: 10           scans in a row naming the goal room to stop
//                             (0.1 s apart: the robot is well inside)
//   figure_runs: 6            network runs drawn on the map
//   network: {hidden: [96] [[64]], epochs: 200 [80], algorithm: rprop, ...}
//            (ReadScanNetOptions; output layer softmax over the bearing bins)
//   steering: {...}           SteeringOptions (steering_net.h)
//   spiral: {...}             SpiralOptions of the spiral baseline
//   + the room classifier keys of `landmarks` (arrival and spiral baseline).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <thread>

#include "annloc/common/error.h"
#include "annloc/common/log.h"
#include "annloc/common/progress.h"
#include "annloc/experiments/experiment.h"
#include "annloc/experiments/landmarks_experiment.h"
#include "annloc/experiments/learned_config.h"
#include "annloc/experiments/network_report.h"
#include "annloc/experiments/spiral_experiment.h"
#include "annloc/io/fann_net_io.h"
#include "annloc/io/image.h"
#include "annloc/io/learned_io.h"
#include "annloc/io/report.h"
#include "annloc/io/world_file.h"
#include "annloc/learned/metrics.h"
#include "annloc/learned/steering_net.h"
#include "annloc/nn/trainer.h"
#include "annloc/sim/collection.h"
#include "annloc/sim/simulator.h"

namespace annloc {

namespace {

using Outcome = RoomRunOutcome;

// The oracle's follower: cruise through the closely spaced waypoints (no
// slow-down before each one).
WaypointFollowerOptions OracleFollower() {
  WaypointFollowerOptions o;
  o.slowdown_distance = 0.0;
  o.goal_tolerance = 0.1;
  return o;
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
  const int train_poses = cfg.Get("train_poses", ctx.quick ? 1000 : 3000, 1, 10000000);
  const double door_fraction = cfg.Get("door_fraction", 0.5, 0.0, 100.0);
  const int dagger_rounds = cfg.Get("dagger_rounds", ctx.quick ? 2 : 5, 0, 1000);
  const int dagger_runs = cfg.Get("dagger_runs", ctx.quick ? 30 : 100, 1, 1000000);
  const int dagger_epochs = cfg.Get("dagger_epochs", ctx.quick ? 40 : 100, 1, 1000000);
  const double dagger_time = cfg.Get("dagger_time_s", ctx.quick ? 40.0 : 60.0, 1.0, 1e6);
  const int dagger_every = cfg.Get("dagger_every", 4, 1, 100000);
  const double dagger_step = cfg.Get("dagger_rprop_delta_zero", 0.005, 1e-6, 10.0);
  const int pairs = cfg.Get("pairs", ctx.quick ? 20 : 60, 1, 100000);
  const double max_time = cfg.Get("max_time_s", ctx.quick ? 60.0 : 120.0, 1.0, 1e6);
  const int consecutive = cfg.Get("consecutive", 10, 1, 10000);
  const int figure_runs = cfg.Get("figure_runs", 6, 0, 100);
  ScanNetOptions nd;
  nd.hidden = {ctx.quick ? 64 : 96};
  nd.output_activation = nn::Activation::kSoftmax;
  nd.trainer.max_epochs = ctx.quick ? 80 : 200;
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
  if (so.frame != SteeringFrame::kRobot && spec.laser.fov < 2 * kPi - 1e-9) {
    throw InputError("pathfinding: key 'steering.frame' " + SteeringFrameName(so.frame) +
                     " needs a 360-degree laser; use frame: robot");
  }
  if (spec.laser.beams % so.sectors != 0) {
    throw InputError("pathfinding: key 'steering.sectors' (" + std::to_string(so.sectors) +
                     ") must divide the laser's " + std::to_string(spec.laser.beams) + " beams");
  }
  log::Info("pathfinding: world " + world_name + ", seed " + std::to_string(ctx.seed));

  // Room classifier: arrival test of the network and the spiral baseline.
  const TrainedRooms tr = TrainRoomClassifier(spec, rs, ctx.seed);
  const RoomClassifier& cl = tr.classifier;
  io::WriteRoomClassifier(ctx.Path("rooms_classifier.net"), cl);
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
  std::vector<Pose2D> train_poses_v =
      CollectionPoses(spec.world, fs, spec.robot.radius, cs, pose_rng);
  {
    // Doorways are where the scan changes fastest and mistakes cost most.
    const int doors = static_cast<int>(std::lround(door_fraction * train_poses));
    if (doors > 0) {
      const std::vector<Pose2D> d =
          DoorPoses(spec.world, spec.robot.radius + 0.02, doors, pose_rng);
      train_poses_v.insert(train_poses_v.end(), d.begin(), d.end());
    }
  }
  const Dataset train_scans = ScanPoses(spec, train_poses_v, true, DeriveSeed(ctx.seed, 22));
  cs.random.count = std::max(1, train_poses / 5);
  const Dataset test_scans =
      ScanPoses(spec, CollectionPoses(spec.world, fs, spec.robot.radius, cs, pose_rng), true,
                DeriveSeed(ctx.seed, 23));
  nn::TrainData train = BuildSteeringData(train_scans, teacher, spec.laser.max_range, so);
  const nn::TrainData test = BuildSteeringData(test_scans, teacher, spec.laser.max_range, so);
  const size_t map_rows = train.size();
  TrainedScanNet tn = TrainScanNetwork(net_opt, train, &test, "steering");
  SimulatorOptions truth_opt;
  const Simulator sim(spec, truth_opt);
  // DAgger: drive the network, label the states it visits, train on.
  std::vector<double> dagger_rows;
  {
    CollectionSpec ds;
    ds.pattern = "random";
    ds.random.count = dagger_runs;
    ds.margin = 0.1;
    Rng dagger_rng(DeriveSeed(ctx.seed, 25));
    for (int round = 0; round < dagger_rounds; ++round) {
      const std::vector<Pose2D> starts =
          CollectionPoses(spec.world, fs, spec.robot.radius, ds, dagger_rng);
      std::vector<int> goals;
      for (const Pose2D& p : starts) {
        const auto here = spec.world.RoomAt(p.translation());
        int g = static_cast<int>(UniformIndex(dagger_rng, num_rooms));
        if (here && *here == rooms[g]) g = (g + 1) % num_rooms;
        goals.push_back(g);
      }
      const nn::TrainData rows =
          CollectOnPolicyRows(tn.network, teacher, sim, so, starts, goals, dagger_time,
                              dagger_every, DeriveSeed(ctx.seed, 100 + round), ctx.threads);
      train.inputs.insert(train.inputs.end(), rows.inputs.begin(), rows.inputs.end());
      train.outputs.insert(train.outputs.end(), rows.outputs.begin(), rows.outputs.end());
      nn::TrainerOptions to = net_opt.trainer;
      to.max_epochs = dagger_epochs;
      // Go on from the current weights: RPROP's first steps (delta_zero)
      // small, or the first epochs undo much of what was learnt.
      to.rprop_delta_zero = static_cast<float>(dagger_step);
      nn::Trainer trainer(std::move(tn.network), to);
      Progress progress("steering dagger " + std::to_string(round + 1), dagger_epochs);
      const auto t0 = std::chrono::steady_clock::now();
      nn::TrainResult res = trainer.Train(train, &test, [&](const nn::EpochStats& st) {
        progress.Update(st.epoch);
        return true;
      });
      progress.Finish();
      tn.training_time_s +=
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const int offset = tn.curve.empty() ? 0 : tn.curve.back().epoch;
      for (nn::EpochStats st : res.curve) {
        st.epoch += offset;
        tn.curve.push_back(st);
      }
      tn.epochs = static_cast<int>(tn.curve.size());
      tn.network = trainer.TakeNetwork();
      dagger_rows.push_back(static_cast<double>(rows.size()));
    }
  }
  tn.train_size = train.size();
  const nn::Network& net = tn.network;
  {
    nn::Network copy = net;
    copy.SetActivation(copy.num_layers() - 1, nn::Activation::kLinear);
    io::WriteFannNet(ctx.Path("steering.net"), copy);  // logits; softmax at run time
  }
  // Bearing accuracy on held-out poses (within one bin).
  const double bearing_accuracy = BearingAccuracy(net, test);
  std::vector<Eigen::Vector2d> anchors;  // classifier index -> most open point
  for (int w : rooms) anchors.push_back(RoomAnchor(spec.world, w));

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
  std::vector<int> overrides(n, 0), net_steps(n, 0);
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
          ScoreRoomRun(spec, goal_room, sim.Drive(c, starts[i], max_time, seed), 0.0, max_time,
                       &net_o[i]);
          overrides[i] = c.safety_overrides();
          net_steps[i] = c.steps();
          // Oracle A*.
          const Plan plan = PlanIntoRoom(teacher.planner(), starts[i].translation(),
                                         teacher.goal_cells(g), anchors[g]);
          WaypointFollower f(PathWaypoints(plan), OracleFollower());
          ScoreRoomRun(spec, goal_room, sim.Drive(f, starts[i], max_time, seed), 0.0, max_time,
                       &oracle_o[i]);
          // Spiral search, then A* from the recognised room.
          LandmarkSearchController sc(cl, spo, consecutive);
          const SimRun sr = sim_odo.Drive(sc, starts[i], max_time, seed);
          Outcome& o = spiral_o[i];
          o.collisions += sr.collisions;
          for (size_t k = 1; k < sr.steps.size(); ++k) {
            o.length_m +=
                (sr.steps[k].true_pose.translation() - sr.steps[k - 1].true_pose.translation())
                    .norm();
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
              const Plan p2 = PlanIntoRoom(teacher.planner(), here.translation(),
                                           teacher.goal_cells(g), anchors[g]);
              if (p2.ok()) {
                WaypointFollower f2(PathWaypoints(p2), OracleFollower());
                ScoreRoomRun(spec, goal_room, sim.Drive(f2, here, max_time - t0, seed + 1), t0,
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
  r.metrics["bearing_accuracy_test"] = bearing_accuracy;
  r.metrics["train_rows"] = train.size();
  r.metrics["train_rows_map"] = map_rows;
  r.metrics["dagger_rows"] = dagger_rows;
  r.metrics["epochs"] = tn.epochs;
  r.metrics["training_time_s"] = tn.training_time_s;
  long ov = 0;
  for (int v : overrides) ov += v;
  long steps = 0;
  for (int v : net_steps) steps += v;
  r.metrics["safety_overrides"] = ov;
  r.metrics["safety_override_rate"] = steps ? double(ov) / steps : 0.0;
  r.metrics["oracle"] = MethodJson(oracle_o, optimal);
  r.metrics["spiral_astar"] = MethodJson(spiral_o, optimal);

  io::ReportTable tab =
      MakeTable("Path-finding to a goal room (thesis Table 4.5): " + std::to_string(n) +
                    " random (start, goal room) pairs, limit " + io::FormatNumber(max_time) + " s",
                {"method", "success rate", "path length / A*", "collisions", "median time (s)"});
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
      const double v[] = {starts[i].x,          starts[i].y,
                          starts[i].theta,      double(goals[i]),
                          optimal[i],           double(net_o[i].success),
                          net_o[i].length_m,    double(oracle_o[i].success),
                          oracle_o[i].length_m, double(spiral_o[i].success),
                          spiral_o[i].length_m};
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
    ro.trajectories.push_back(
        {net_o[k].trace, net_o[k].success ? io::Rgb{0, 150, 0} : io::Rgb{220, 0, 0}, ""});
    ro.points.push_back(starts[k].translation());
  }
  const auto png = ctx.Path("network_runs.png");
  io::WritePng(png.string(), io::RenderWorld(spec.world, ro));
  r.figures.push_back({png,
                       "Runs of the steering network from random starts (squares) to goal "
                       "rooms: green reached, red not (thesis Figs 4.22-4.23).",
                       true});
  r.targets.push_back({"/success_rate", Comparison::kGreaterEqual, 0.95,
                       "goal: >= 95% of the paths reach their goal"});
  r.targets.push_back(
      {"/path_length_ratio", Comparison::kLessEqual, 1.3, "goal: paths within 1.3x the shortest"});
  r.targets.push_back({"/collisions", Comparison::kLessEqual, 0.0, "goal: no collisions"});
  r.targets.push_back({"/pairs", Comparison::kGreaterEqual, 50.0, "goal: >= 50 start/goal pairs"});
  r.notes.push_back(
      "The network sees only the scan (min-pooled into " + std::to_string(so.sectors) +
      " sectors, plus the largest depth jump per sector) and the goal one-hot, in a frame "
      "turned by an angle taken from the scan itself (frame: " +
      SteeringFrameName(so.frame) +
      "; the wall direction, so the input does not change with the heading), and outputs the "
      "bearing to drive (" +
      std::to_string(so.bins) +
      " classes), which is turned back into "
      "the robot frame and smoothed over time (the belief is turned by the robot's own "
      "commanded turns; no odometry pose, no map). It stops when the room classifier names "
      "the goal room for " +
      std::to_string(consecutive) + " scans in a row.");
  r.notes.push_back("Training: " + std::to_string(map_rows) +
                    " rows from the map (random and door-zone "
                    "poses, labels along clearance-weighted cost-to-go paths), then " +
                    std::to_string(dagger_rounds) + " DAgger rounds of " +
                    std::to_string(dagger_runs) +
                    " runs each (states the network visits, labelled by the same teacher).");
  r.notes.push_back("Safety guard (scan only): a command whose next " +
                    io::FormatNumber(so.safety_horizon_s) +
                    " s would bring a laser return within robot radius + " +
                    io::FormatNumber(so.safety_margin_m) +
                    " m is replaced by the nearest safe one (slower, "
                    "sharper or a turn in place): " +
                    std::to_string(ov) + " of " + std::to_string(steps) + " steps overridden.");
  r.notes.push_back(
      "Path length ratio: driven distance until the goal room is entered over the A* "
      "(8-connected, inflated by radius + planner margin) shortest path from the start.");
  return r;
}

}  // namespace annloc
