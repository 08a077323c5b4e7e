#include "annloc/learned/room_search.h"

#include <utility>

#include "annloc/common/error.h"
#include "annloc/common/random.h"
#include "annloc/planning/astar.h"
#include "annloc/sim/collection.h"
#include "annloc/sim/free_space.h"

namespace annloc {

void RequireRooms(const WorldSpec& spec, const std::string& who) {
  const size_t n = spec.world.RoomNames().size();
  if (n < 2) {
    throw InputError(who + ": world '" + spec.source + "' has " + std::to_string(n) +
                     " labelled rooms; room recognition needs at least 2 (a 'rooms:' list "
                     "in the world file, e.g. --world rooms)");
  }
}

TrainedRooms TrainRoomClassifier(const WorldSpec& spec, const RoomTrainingSettings& s,
                                 uint64_t seed) {
  CollectionSpec c;
  c.pattern = "rooms";
  c.rooms.per_room = s.per_room;
  c.rooms.headings = s.headings;
  c.margin = 0.05;
  Dataset train = Collect(spec, c, DeriveSeed(seed, 0));
  c.rooms.per_room = s.test_per_room;
  c.rooms.headings = s.test_headings;
  Dataset test = Collect(spec, c, DeriveSeed(seed, 1));
  TrainedScanNet info;
  RoomClassifier cl = RoomClassifier::Train(train, &test, s.classifier, &info);
  return {std::move(cl), std::move(info), std::move(train), std::move(test)};
}

Eigen::Vector2d RoomAnchor(const World& world, int room) {
  const FreeSpace fs(world.grid);
  const GridPlanner planner(world.grid, {.robot_radius = 0.0});
  double best = -1.0;
  Eigen::Vector2d out = world.rooms.at(room).area.Centroid();
  for (const CellIndex& c : planner.CellsInPolygon(world.rooms[room].area)) {
    const double cl = fs.Clearance(c);
    if (cl > best) {
      best = cl;
      out = world.grid.CellCenter(c);
    }
  }
  return out;
}

std::vector<Waypoint> RoomTour(const WorldSpec& spec, Pose2D* start) {
  const World& w = spec.world;
  const FreeSpace fs(w.grid);
  const double clearance = spec.robot.radius + 0.15;
  std::vector<Eigen::Vector2d> anchors;
  for (size_t i = 0; i < w.rooms.size(); ++i) {
    if (!w.rooms[i].is_door) anchors.push_back(RoomAnchor(w, static_cast<int>(i)));
  }
  *start = {anchors[0].x(), anchors[0].y(), 0.0};
  std::vector<Waypoint> wps;
  for (size_t i = 1; i < anchors.size(); ++i) {
    const auto path = fs.PlanPath(anchors[i - 1], anchors[i], clearance);
    if (!path) continue;
    for (size_t k = 1; k < path->size(); ++k) wps.push_back({(*path)[k], 0.0});
  }
  return wps;
}

void ScoreRoomRun(const WorldSpec& spec, int goal_room, const SimRun& run, double time_offset,
                  double time_limit, RoomRunOutcome* o) {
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

std::vector<Waypoint> PathWaypoints(const Plan& plan) {
  std::vector<Waypoint> w;
  for (size_t i = 4; i < plan.path.size(); i += 4) w.push_back({plan.path[i], 0.0});
  if (!plan.path.empty()) w.push_back({plan.path.back(), 0.0});
  return w;
}

Plan PlanIntoRoom(const GridPlanner& planner, const Eigen::Vector2d& from,
                  const std::vector<CellIndex>& goal_cells, const Eigen::Vector2d& anchor) {
  Plan p = planner.PlanToAny(planner.WorldToCell(from), goal_cells);
  if (!p.ok()) return p;
  const Plan in = planner.PlanPathCells(p.cells.back(), planner.WorldToCell(anchor));
  if (in.ok()) {
    p.cells.insert(p.cells.end(), in.cells.begin() + 1, in.cells.end());
    p.path.insert(p.path.end(), in.path.begin() + 1, in.path.end());
  }
  return p;
}

LandmarkSearchController::LandmarkSearchController(const RoomClassifier& classifier,
                                                   SpiralOptions spiral, int consecutive)
    : classifier_(classifier), spiral_(spiral), consecutive_(consecutive) {
  if (consecutive < 1) throw InputError("spiral: 'consecutive' must be >= 1");
}

VelocityCommand LandmarkSearchController::Update(const ControllerInput& in) {
  if (done()) return {};
  if (in.scan) {
    SearchObservation o{in.time, classifier_.Classify(in.scan->ranges)};
    if (!o.result.unknown && o.result.room == streak_room_) {
      ++streak_;
    } else if (!o.result.unknown) {
      streak_room_ = o.result.room;
      streak_ = 1;
    } else {
      streak_room_ = -1;
      streak_ = 0;
    }
    observations_.push_back(std::move(o));
    if (streak_ >= consecutive_) {
      recognised_ = streak_room_;
      recognition_time_ = in.time;
      return {};
    }
  }
  return spiral_.Update(in);
}

}  // namespace annloc
