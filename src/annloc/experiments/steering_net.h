#ifndef ANNLOC_EXPERIMENTS_STEERING_NET_H_
#define ANNLOC_EXPERIMENTS_STEERING_NET_H_
// A network that steers the robot to a goal room from what it sees (Swords
// 2012, section 4.3, Figs 4.22-4.23, Table 4.5): input the scan (min-pooled
// to a few sectors) and the goal room one-hot, output one of five discrete
// moves in the robot's own frame. No coordinates and no map at run time.
//
// Training labels come from the map: for a sampled free pose and a goal
// room, the Dijkstra cost-to-go field toward the room's cells (GridPlanner
// on the grid inflated by the robot radius + a margin) is followed from the
// pose's cell for 'lookahead_m'; the bearing of that point in the robot
// frame picks the action:
//   |bearing| <= forward_deg            forward
//   forward_deg < |bearing| <= turn_deg forward-left / forward-right
//   |bearing| > turn_deg                turn-left / turn-right (in place)
//
// Safety layer (scan only, documented deviation from a pure network): when a
// beam within +-safety_sector_deg of the front reads closer than
// robot_radius + safety_margin_m, a forward move is replaced by a turn in place
// toward the side whose beams read farther.
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>
#include "annloc/common/random.h"
#include "annloc/experiments/config.h"
#include "annloc/experiments/scan_net.h"
#include "annloc/nn/network.h"
#include "annloc/nn/train_data.h"
#include "annloc/planning/astar.h"
#include "annloc/sim/controller.h"
#include "annloc/sim/world_spec.h"
namespace annloc {
enum class SteeringAction : int {
  kForward = 0,
  kForwardLeft = 1,
  kForwardRight = 2,
  kTurnLeft = 3,
  kTurnRight = 4,
};
inline constexpr int kNumSteeringActions = 5;
// "forward", "forward-left", ...
std::string SteeringActionName(SteeringAction a);
struct SteeringOptions {
  // Sectors the scan is min-pooled into (>= 1, divides the beam count).
  int sectors = 60;
  // Label geometry (see above): m (> 0), deg (0 < forward_deg < turn_deg < 180).
  double lookahead_m = 0.7;
  double forward_deg = 12.0;
  double turn_deg = 50.0;
  // Extra clearance of the planner beyond the robot radius (m, >= 0).
  double planner_margin_m = 0.1;
  // Velocities of the moves (m/s, rad/s; > 0).
  double forward_speed = 0.4;
  double curve_speed = 0.3;
  double curve_omega = 0.7;
  double turn_omega = 1.0;
  // Safety layer (see above): deg in (0, 90], m >= 0; false disables it.
  bool safety = true;
  double robot_radius = 0.2;  // m, > 0 (the world's robot)
  double safety_sector_deg = 35.0;
  double safety_margin_m = 0.12;
  void Validate() const;  // InputError "steering: ..."
};
// Reads a 'steering' config section with the keys above.
SteeringOptions ReadSteeringOptions(ConfigReader& c, const SteeringOptions& d);
// The velocity of an action.
VelocityCommand ActionCommand(SteeringAction a, const SteeringOptions& o);
// Network input: pooled, normalised scan ([-1, 1]) then the goal one-hot
// (+1 for the goal, -1 otherwise). 'out' has sectors + num_rooms values.
void EncodeSteeringInput(std::span<const float> ranges, double max_range, int goal,
                         int num_rooms, const SteeringOptions& o, std::span<float> out);
// The map-side label maker: one Dijkstra field per goal room.
class SteeringTeacher {
 public:
  // 'rooms': non-door indices into spec.world.rooms, the goals in order.
  SteeringTeacher(const WorldSpec& spec, std::vector<int> rooms, const SteeringOptions& o);
  // The expert action at 'pose' toward goal 'goal' (index into rooms), or
  // nullopt when the pose's cell cannot reach it or is already in the goal.
  std::optional<SteeringAction> Action(const Pose2D& pose, int goal) const;
  // The length (m) of the shortest path from 'p' to the goal (infinity when
  // unreachable).
  double PathCost(const Eigen::Vector2d& p, int goal) const;
  const GridPlanner& planner() const { return planner_; }
  const std::vector<CellIndex>& goal_cells(int goal) const { return cells_[goal]; }
  int num_goals() const { return static_cast<int>(rooms_.size()); }
 private:
  SteeringOptions options_;
  std::vector<int> rooms_;
  GridPlanner planner_;
  std::vector<std::vector<CellIndex>> cells_;
  std::vector<::annloc::CostToGo> fields_;
};
// Labels scans: each sample of 'data' gives one row per goal the teacher
// labels (softmax one-hot targets over the five actions).
nn::TrainData BuildSteeringData(const Dataset& data, const SteeringTeacher& teacher,
                                double max_range, const SteeringOptions& o);
// The live controller: encodes the scan and the goal, runs the network,
// takes the most probable action, applies the safety layer. 'arrived' (may
// be empty) is asked with every scan and ends the run when it returns true
// (e.g. the room classifier naming the goal room). Uses only the scan.
class SteeringController : public Controller {
 public:
  SteeringController(const nn::Network& net, int goal, int num_rooms, double max_range,
                     SteeringOptions options,
                     std::function<bool(const LaserScan&)> arrived = {});
  VelocityCommand Update(const ControllerInput& input) override;
  bool done() const override { return done_; }
  std::string name() const override { return "steering-net"; }
  // Times the safety layer overrode the network.
  int safety_overrides() const { return overrides_; }
  const std::vector<int>& action_counts() const { return counts_; }
 private:
  const nn::Network& net_;
  int goal_, num_rooms_;
  double max_range_;
  SteeringOptions options_;
  std::function<bool(const LaserScan&)> arrived_;
  bool done_ = false;
  int overrides_ = 0;
  std::vector<int> counts_ = std::vector<int>(kNumSteeringActions, 0);
  std::vector<float> in_, out_;
};
}  // namespace annloc
#endif  // ANNLOC_EXPERIMENTS_STEERING_NET_H_
