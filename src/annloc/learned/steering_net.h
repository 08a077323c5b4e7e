#ifndef ANNLOC_LEARNED_STEERING_NET_H_
#define ANNLOC_LEARNED_STEERING_NET_H_
// A network that steers the robot to a goal room from what it sees (Swords
// 2012, section 4.3, Figs 4.22-4.23, Table 4.5): input the scan (min-pooled
// to a few sectors, plus the largest depth jump per sector) and the goal
// room one-hot, output the direction to drive as one of 'bins' bearing
// classes (softmax). No coordinates and no map at run time.
//
// Frame: the scan is read from an angle derived from the scan itself
// (SteeringFrame, default the wall direction), and the output is a bearing
// in that frame, turned back into the robot frame: in the wall frame the
// network need not learn the heading.
//
// Training labels come from the map: for a sampled free pose and a goal
// room, the Dijkstra cost-to-go field toward the cells goal_depth_m inside
// the room (GridPlanner on the grid inflated by the robot radius + a
// margin, steps weighted by a soft clearance preference so that paths keep
// off walls and run through the middle of doors) is followed from the
// pose's cell for 'lookahead_m'; the bearing of that point is the label,
// split linearly between the two nearest bin centres (soft one-hot targets
// for the cross-entropy). CollectOnPolicyRows adds DAgger rows: states the
// network itself visits, labelled the same way.
//
// At run time the output is turned into the robot frame and mixed into a
// belief over bearings that is turned each step by the robot's own
// commanded turn (temporal smoothing); the bearing is the mode of the
// belief nearest the previous one while that mode is strong enough
// (hysteresis), decoded as the probability-weighted circular mean of a bin
// and its two neighbours. A proportional law turns it into a velocity:
// omega = heading_gain * bearing (clamped), v = max_speed * cos(bearing),
// turning in place beyond turn_in_place_deg.
//
// Safety guard (scan only; a documented deviation from a pure network): the
// arc the command would drive over the next safety_horizon_s seconds is
// checked against the scan's end points; if one comes closer than
// robot_radius + safety_margin_m (and closer than it is now) the command is
// replaced by the nearest safe one from a small fan of slower / sharper
// commands, and by a turn in place when none is safe. A disc turning in
// place cannot hit anything, so the guard always has a safe choice.
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "annloc/common/random.h"
#include "annloc/learned/scan_net.h"
#include "annloc/nn/network.h"
#include "annloc/nn/train_data.h"
#include "annloc/planning/astar.h"
#include "annloc/sim/controller.h"
#include "annloc/sim/simulator.h"
#include "annloc/sim/world_spec.h"
namespace annloc {
// The frame the network's input and output are expressed in. For a
// 360-degree laser a change of heading turns the scan; a frame derived from
// the scan alone turns with it, so the network sees (nearly) the same input
// for every heading at a place and has to learn a function of the place
// only, not of place and heading. The decoded bearing is turned back into
// the robot frame.
enum class SteeringFrame {
  // The robot's own frame: sector 0 starts at the laser's first beam.
  kRobot,
  // Turned to the direction of the first harmonic of the ranges (the side
  // with more open space). Unique, but unstable where that harmonic is weak.
  kHarmonic,
  // Turned to the walls (default): the dominant wall direction
  // (DominantWallDirection, from the straight runs of the scan's end
  // points; stable wherever straight walls are in view), and of its four
  // axes the one nearest the first harmonic.
  kWalls,
};
// "robot" | "harmonic" | "walls"; throws InputError otherwise.
std::string SteeringFrameName(SteeringFrame f);
SteeringFrame SteeringFrameFromName(const std::string& name);
struct SteeringOptions {
  // Input/output frame (see SteeringFrame); kHarmonic and kWalls need a
  // 360-degree laser.
  SteeringFrame frame = SteeringFrame::kWalls;
  // Sectors the scan is min-pooled into (>= 1, divides the beam count).
  int sectors = 60;
  // Also give the network, per sector, the largest jump between neighbouring
  // ranges (door jambs and other depth edges).
  bool edges = true;
  // Bearing classes of the output (>= 4): bin k is centred on bearing
  // 2 pi k / bins in the robot frame (0 = straight ahead, counter-clockwise).
  int bins = 16;
  // Label: the point this far along the optimal path (m, > 0).
  double lookahead_m = 0.4;
  // Extra clearance of the planner beyond the robot radius (m, >= 0).
  double planner_margin_m = 0.1;
  // Soft clearance preference of the label paths (planning/astar.h
  // ClearancePenalty): m (> 0), weight (>= 0; 0: plain shortest paths).
  double preferred_clearance_m = 0.6;
  double clearance_weight = 2.0;
  // The labels lead to the cells of the goal room at least this far inside
  // its polygon (m, >= 0; all its cells if none is that deep), so that the
  // network drives into the room rather than stopping on its edge.
  double goal_depth_m = 0.5;
  // Control law (see above): m/s (> 0), rad/s (> 0), 1/s (> 0), deg (0, 180].
  double max_speed = 0.4;
  double max_omega = 1.2;
  double heading_gain = 2.0;
  double turn_in_place_deg = 70.0;
  // Mode hysteresis, [0, 1] (0: off): the controller keeps to the mode of
  // the output nearest the previous bearing (turned by the last command)
  // while that mode has at least this fraction of the strongest mode's
  // probability, so that it does not dither between two ways to go.
  double mode_hysteresis = 0.5;
  // Temporal smoothing, [0, 1) (0: off): the controller keeps a belief over
  // the bins in the robot frame, turned each step by the turn it commanded
  // (no odometry, no pose), and mixes in each new output with weight
  // 1 - smoothing.
  double smoothing = 0.9;
  // Safety guard (see above); false disables it. m (> 0), m (>= 0), s (> 0).
  bool safety = true;
  double robot_radius = 0.2;  // the world's robot
  double safety_margin_m = 0.04;
  double safety_horizon_s = 0.8;
  void Validate() const;  // InputError "steering: ..."
};
// The beam index (in [0, beams)) nearest the frame's x axis (SteeringFrame;
// angles from beam 0, beams assumed evenly spaced over 360 degrees); 0 for
// kRobot. Turning the robot by a multiple of the beam spacing shifts the
// result by as many beams (up to the noise).
int CanonicalShift(std::span<const float> ranges, double max_range, const SteeringOptions& o);
// The angle (rad, [-pi, pi)) of a shift of a full-circle scan of 'beams'.
double CanonicalAngle(int shift, int beams);
// Network input: the scan read from beam 'shift' on (circularly), min-pooled
// into sectors and normalised to [-1, 1]; with 'edges', per sector the
// largest jump between neighbouring ranges (x 4 / max_range, clamped, to
// [-1, 1]); then the goal one-hot (+1 for the goal, -1 otherwise). 'out' has
// SteeringInputs() values.
void EncodeSteeringInput(std::span<const float> ranges, double max_range, int goal, int num_rooms,
                         const SteeringOptions& o, std::span<float> out, int shift = 0);
// Number of network inputs.
int SteeringInputs(const SteeringOptions& o, int num_rooms);
// Soft target of a bearing (rad, any value): the two nearest bins share the
// mass linearly (sum 1). out.size() == bins.
void EncodeBearing(double bearing, std::span<float> out);
// The bearing (rad, [-pi, pi)) the bin probabilities point at: circular mean
// of the most probable bin and its neighbours, weighted by probability.
double DecodeBearing(std::span<const float> probabilities);
// As DecodeBearing, but among the local modes whose probability (bin and
// neighbours) is at least min_ratio times the strongest one's, the one
// nearest 'previous' (rad).
double DecodeBearingNear(std::span<const float> probabilities, double previous, double min_ratio);
// The proportional control law of a bearing (rad).
VelocityCommand BearingCommand(double bearing, const SteeringOptions& o);
// The safety guard: 'desired' if its arc keeps clear of the scan's end points
// (laser frame, mounted at 'mount' on the robot), otherwise the nearest safe
// command (possibly a turn in place); *overridden tells which.
VelocityCommand SafeCommand(const VelocityCommand& desired, const LaserScan& scan,
                            const Pose2D& mount, const SteeringOptions& o,
                            bool* overridden = nullptr);
// The map-side label maker: one Dijkstra field per goal room.
class SteeringTeacher {
 public:
  // 'rooms': non-door indices into spec.world.rooms, the goals in order.
  SteeringTeacher(const WorldSpec& spec, std::vector<int> rooms, const SteeringOptions& o);
  // The bearing (rad, robot frame) of the point lookahead_m along the
  // shortest path from 'pose' toward goal 'goal' (index into rooms), or
  // nullopt when the pose's cell cannot reach it or is already at a target
  // cell.
  std::optional<double> Bearing(const Pose2D& pose, int goal) const;
  // The label field's cost-to-go from 'p' to the goal (m, penalised by the
  // clearance preference; infinity when unreachable).
  double PathCost(const Eigen::Vector2d& p, int goal) const;
  const GridPlanner& planner() const { return planner_; }
  // Every cell of goal room 'goal' (for shortest paths to the room).
  const std::vector<CellIndex>& goal_cells(int goal) const { return cells_[goal]; }
  // The cells the labels lead to (goal_depth_m inside the room).
  const std::vector<CellIndex>& target_cells(int goal) const { return targets_[goal]; }
  const CostToGo& field(int goal) const { return fields_.at(goal); }
  int num_goals() const { return static_cast<int>(rooms_.size()); }

 private:
  SteeringOptions options_;
  std::vector<int> rooms_;
  GridPlanner planner_;
  std::vector<std::vector<CellIndex>> cells_, targets_;
  std::vector<::annloc::CostToGo> fields_;
};
// Labels scans: each sample of 'data' gives one row per goal the teacher
// labels (soft bearing targets over the bins).
nn::TrainData BuildSteeringData(const Dataset& data, const SteeringTeacher& teacher,
                                double max_range, const SteeringOptions& o);
// Fraction of rows of 'data' whose most probable bin under 'net' is within
// one bin of the target's most probable bin (circularly).
double BearingAccuracy(const nn::Network& net, const nn::TrainData& data);
// On-policy rows for DAgger (Ross, Gordon & Bagnell, "A Reduction of
// Imitation Learning and Structured Prediction to No-Regret Online
// Learning", AISTATS 2011): drives 'net' (with SteeringController, options
// 'o') from every start toward its goal (index into the teacher's rooms) for
// up to 'duration' s on 'sim', and labels every 'every'-th scanned step
// with the teacher's bearing for that goal, until the goal is reached. Runs
// use seeds DeriveSeed(seed, i) and 'threads' threads; the rows are in run
// order.
nn::TrainData CollectOnPolicyRows(const nn::Network& net, const SteeringTeacher& teacher,
                                  const Simulator& sim, const SteeringOptions& o,
                                  const std::vector<Pose2D>& starts, const std::vector<int>& goals,
                                  double duration, int every, uint64_t seed, int threads);
// The live controller: encodes the scan and the goal, runs the network,
// decodes the bearing, applies the control law and the safety guard.
// 'arrived' (may be empty) is asked with every scan and ends the run when it
// returns true (e.g. the room classifier naming the goal room). Uses only
// the scan.
class SteeringController : public Controller {
 public:
  SteeringController(const nn::Network& net, int goal, int num_rooms, double max_range,
                     SteeringOptions options, std::function<bool(const LaserScan&)> arrived = {});
  VelocityCommand Update(const ControllerInput& input) override;
  bool done() const override { return done_; }
  std::string name() const override { return "steering-net"; }
  // Steps on which the safety guard changed the network's command.
  int safety_overrides() const { return overrides_; }
  // Steps run.
  int steps() const { return steps_; }

 private:
  const nn::Network& net_;
  int goal_, num_rooms_;
  double max_range_;
  SteeringOptions options_;
  std::function<bool(const LaserScan&)> arrived_;
  bool done_ = false;
  int overrides_ = 0;
  int steps_ = 0;
  bool have_previous_ = false;
  double previous_bearing_ = 0.0;
  VelocityCommand last_command_;
  double last_time_ = 0.0;
  std::vector<float> in_, out_, robot_, belief_, turned_;
};
}  // namespace annloc
#endif  // ANNLOC_LEARNED_STEERING_NET_H_
