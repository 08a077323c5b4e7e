#ifndef ANNLOC_LEARNED_ROOM_SEARCH_H_
#define ANNLOC_LEARNED_ROOM_SEARCH_H_

// Room recognition for navigation (Swords 2012, sections 3.5 and 4.2, Figs
// 3.11 and 4.18-4.21): training the room classifier on a world's labelled
// rooms, the rooms' most open points and a tour through them, and the
// landmark search - a robot that does not know where it is drives an
// expanding spiral that turns away from obstacles (SpiralController) and
// stops once the room classifier has named the same room with confidence
// at or above its threshold for K consecutive scans.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "Eigen/Core"
#include "annloc/learned/room_classifier.h"
#include "annloc/learned/scan_net.h"
#include "annloc/planning/astar.h"
#include "annloc/sim/controller.h"
#include "annloc/sim/dataset.h"
#include "annloc/sim/simulator.h"
#include "annloc/sim/world_spec.h"

namespace annloc {

// How the room classifier is trained: the rooms pattern of sim/collection.h
// (points drawn in each labelled room, 5 cm from walls).
struct RoomTrainingSettings {
  int per_room = 1000;      // training points per room, [1, 1000000]
  int headings = 1;         // headings per training point, [1, 3600] (1: random)
  int test_per_room = 200;  // held-out points per room (fresh poses), [1, 1000000]
  int test_headings = 2;    // headings per held-out point, [1, 3600]
  RoomClassifierOptions classifier;
};

// Throws InputError "<who>: world '<source>' has N labelled rooms ..." unless
// the world labels at least two non-door rooms.
void RequireRooms(const WorldSpec& spec, const std::string& who);

struct TrainedRooms {
  RoomClassifier classifier;
  TrainedScanNet info;
  Dataset train, test;
};

// Collects the rooms pattern (seed DeriveSeed(seed, 0)) and a held-out set
// (DeriveSeed(seed, 1)) and trains the classifier. Deterministic for a seed.
TrainedRooms TrainRoomClassifier(const WorldSpec& spec, const RoomTrainingSettings& s,
                                 uint64_t seed);

// The most open point of room 'room' (a non-door index into world.rooms):
// the centre of the cell inside its polygon with the largest clearance
// (ties: the first in CellsInPolygon order); the polygon's centroid when it
// holds no cell.
Eigen::Vector2d RoomAnchor(const World& world, int room);

// A tour through every non-door room: *start at the first room's anchor
// (heading 0), then waypoints along collision-free grid paths (clearance:
// robot radius + 0.15 m) to each next room's anchor, in world order; a room
// that cannot be reached is skipped. The world must have a non-door room.
std::vector<Waypoint> RoomTour(const WorldSpec& spec, Pose2D* start);

// A drive towards a goal room, scored.
struct RoomRunOutcome {
  bool success = false;                // entered the goal room within the time limit
  double length_m = 0.0;               // m driven to the first entry into the goal room (or all)
  double time_s = 0.0;                 // s, at that entry (or at the end)
  int collisions = 0;                  // summed over the scored runs
  std::vector<Eigen::Vector2d> trace;  // the true positions (m), appended per run
};

// Adds 'run' (which started 'time_offset' s into the drive) to *o: its
// collisions, its path up to and including the first step inside
// 'goal_room' (a world.rooms index) no later than 'time_limit' s into the
// drive (then success, and time_s that step's time), else all of it.
void ScoreRoomRun(const WorldSpec& spec, int goal_room, const SimRun& run, double time_offset,
                  double time_limit, RoomRunOutcome* o);

// Every 4th point of the plan's path (from the 5th) and its last point, as
// waypoints (tolerance 0: the follower's own); none for an empty path.
std::vector<Waypoint> PathWaypoints(const Plan& plan);

// A* to the nearest cell of the goal room ('goal_cells'), continued to the
// room's most open point 'anchor' (RoomAnchor), so that the robot drives
// into the room rather than stopping on its edge (runs are scored at the
// first entry). Not ok() when no goal cell can be reached; the continuation
// is dropped when the anchor cannot be reached from the entry.
Plan PlanIntoRoom(const GridPlanner& planner, const Eigen::Vector2d& from,
                  const std::vector<CellIndex>& goal_cells, const Eigen::Vector2d& anchor);

// One classifier answer during the search.
struct SearchObservation {
  double time = 0.0;  // s, the scan's time
  RoomClassification result;
};

// SpiralController + the room classifier. Uses only the scan (the pose in
// ControllerInput is ignored). done() once recognised: 'consecutive' scans
// in a row (>= 1, else InputError) named the same room, not unknown (or
// after the spiral's duration). Keeps a reference to the classifier.
class LandmarkSearchController : public Controller {
 public:
  LandmarkSearchController(const RoomClassifier& classifier, SpiralOptions spiral, int consecutive);
  VelocityCommand Update(const ControllerInput& input) override;
  bool done() const override { return recognised_.has_value() || spiral_.done(); }
  std::string name() const override { return "landmark-search"; }
  // The recognised room (classifier index), once done by recognition.
  std::optional<int> recognised() const { return recognised_; }
  // Time (s) of the scan that completed the recognition.
  double recognition_time() const { return recognition_time_; }
  // Every classifier answer, one per scan.
  const std::vector<SearchObservation>& observations() const { return observations_; }

 private:
  const RoomClassifier& classifier_;
  SpiralController spiral_;
  int consecutive_;
  int streak_ = 0;
  int streak_room_ = -1;
  std::optional<int> recognised_;
  double recognition_time_ = 0.0;
  std::vector<SearchObservation> observations_;
};

}  // namespace annloc

#endif  // ANNLOC_LEARNED_ROOM_SEARCH_H_
