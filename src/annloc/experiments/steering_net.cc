#include "annloc/experiments/steering_net.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "annloc/common/error.h"
#include "annloc/geometry/pose2d.h"

namespace annloc {

std::string SteeringActionName(SteeringAction a) {
  switch (a) {
    case SteeringAction::kForward: return "forward";
    case SteeringAction::kForwardLeft: return "forward-left";
    case SteeringAction::kForwardRight: return "forward-right";
    case SteeringAction::kTurnLeft: return "turn-left";
    case SteeringAction::kTurnRight: return "turn-right";
  }
  return "?";
}

void SteeringOptions::Validate() const {
  auto bad = [](const std::string& k, const std::string& what) {
    throw InputError("steering: '" + k + "' " + what);
  };
  if (sectors < 1) bad("sectors", "must be >= 1");
  if (!(lookahead_m > 0)) bad("lookahead_m", "must be > 0");
  if (!(forward_deg > 0 && forward_deg < turn_deg)) bad("forward_deg", "must be in (0, turn_deg)");
  if (!(turn_deg < 180)) bad("turn_deg", "must be < 180");
  if (!(planner_margin_m >= 0)) bad("planner_margin_m", "must be >= 0");
  if (!(forward_speed > 0)) bad("forward_speed", "must be > 0");
  if (!(curve_speed > 0)) bad("curve_speed", "must be > 0");
  if (!(curve_omega > 0)) bad("curve_omega", "must be > 0");
  if (!(turn_omega > 0)) bad("turn_omega", "must be > 0");
  if (!(safety_sector_deg > 0 && safety_sector_deg <= 90)) {
    bad("safety_sector_deg", "must be in (0, 90]");
  }
  if (!(safety_margin_m >= 0)) bad("safety_margin_m", "must be >= 0");
  if (!(robot_radius > 0)) bad("robot_radius", "must be > 0");
}

SteeringOptions ReadSteeringOptions(ConfigReader& c, const SteeringOptions& d) {
  SteeringOptions o = d;
  o.sectors = c.Get("sectors", d.sectors, 1, 100000);
  o.lookahead_m = c.Get("lookahead_m", d.lookahead_m, 1e-3, 100.0);
  o.forward_deg = c.Get("forward_deg", d.forward_deg, 1e-3, 179.0);
  o.turn_deg = c.Get("turn_deg", d.turn_deg, 1e-3, 179.0);
  o.planner_margin_m = c.Get("planner_margin_m", d.planner_margin_m, 0.0, 10.0);
  o.forward_speed = c.Get("forward_speed", d.forward_speed, 1e-3, 10.0);
  o.curve_speed = c.Get("curve_speed", d.curve_speed, 1e-3, 10.0);
  o.curve_omega = c.Get("curve_omega", d.curve_omega, 1e-3, 10.0);
  o.turn_omega = c.Get("turn_omega", d.turn_omega, 1e-3, 10.0);
  o.safety = c.Get("safety", d.safety);
  o.safety_sector_deg = c.Get("safety_sector_deg", d.safety_sector_deg, 1e-3, 90.0);
  o.safety_margin_m = c.Get("safety_margin_m", d.safety_margin_m, 0.0, 10.0);
  if (!(o.forward_deg < o.turn_deg)) {
    throw InputError(c.Where("forward_deg") + "key '" + c.KeyName("forward_deg") +
                     "' must be below turn_deg");
  }
  o.Validate();
  return o;
}

VelocityCommand ActionCommand(SteeringAction a, const SteeringOptions& o) {
  switch (a) {
    case SteeringAction::kForward: return {o.forward_speed, 0.0};
    case SteeringAction::kForwardLeft: return {o.curve_speed, o.curve_omega};
    case SteeringAction::kForwardRight: return {o.curve_speed, -o.curve_omega};
    case SteeringAction::kTurnLeft: return {0.0, o.turn_omega};
    case SteeringAction::kTurnRight: return {0.0, -o.turn_omega};
  }
  return {};
}

void EncodeSteeringInput(std::span<const float> ranges, double max_range, int goal,
                         int num_rooms, const SteeringOptions& o, std::span<float> out) {
  const int n = static_cast<int>(ranges.size());
  Require(n % o.sectors == 0, "steering: 'sectors' must divide the beam count");
  Require(static_cast<int>(out.size()) == o.sectors + num_rooms, "steering: input size");
  const int per = n / o.sectors;
  for (int s = 0; s < o.sectors; ++s) {
    double m = max_range;
    for (int k = 0; k < per; ++k) {
      const float r = ranges[s * per + k];
      if (std::isfinite(r) && r > 0) m = std::min<double>(m, r);
    }
    out[s] = static_cast<float>(2.0 * std::clamp(m / max_range, 0.0, 1.0) - 1.0);
  }
  for (int g = 0; g < num_rooms; ++g) out[o.sectors + g] = g == goal ? 1.0f : -1.0f;
}

SteeringTeacher::SteeringTeacher(const WorldSpec& spec, std::vector<int> rooms,
                                 const SteeringOptions& o)
    : options_(o),
      rooms_(std::move(rooms)),
      planner_(spec.world.grid,
               {.robot_radius = spec.robot.radius, .clearance_margin = o.planner_margin_m}) {
  for (int room : rooms_) {
    cells_.push_back(planner_.CellsInPolygon(spec.world.rooms.at(room).area));
    fields_.push_back(planner_.CostToGoal(cells_.back()));
  }
}

double SteeringTeacher::PathCost(const Eigen::Vector2d& p, int goal) const {
  const CostToGo& f = fields_.at(goal);
  const CellIndex c = planner_.WorldToCell(p);
  if (c.x < 0 || c.y < 0 || c.x >= f.width || c.y >= f.height) {
    return std::numeric_limits<double>::infinity();
  }
  return f.At(c);
}

std::optional<SteeringAction> SteeringTeacher::Action(const Pose2D& pose, int goal) const {
  const CostToGo& f = fields_.at(goal);
  CellIndex c = planner_.WorldToCell(pose.translation());
  auto inside = [&](const CellIndex& q) {
    return q.x >= 0 && q.y >= 0 && q.x < f.width && q.y < f.height;
  };
  if (!inside(c)) return std::nullopt;
  if (!f.Reachable(c)) {
    // Near a wall (inside the inflation): join the field at the best nearby
    // reachable cell.
    const int k = static_cast<int>(std::ceil((options_.planner_margin_m + 0.15) /
                                             planner_.resolution()));
    double best = std::numeric_limits<double>::infinity();
    CellIndex bc = c;
    for (int dy = -k; dy <= k; ++dy) {
      for (int dx = -k; dx <= k; ++dx) {
        const CellIndex q{c.x + dx, c.y + dy};
        if (!inside(q) || !f.Reachable(q)) continue;
        const double v = f.At(q) + planner_.resolution() * std::hypot(dx, dy);
        if (v < best) {
          best = v;
          bc = q;
        }
      }
    }
    if (!std::isfinite(best)) return std::nullopt;
    c = bc;
  } else if (f.At(c) <= 0.0) {
    return std::nullopt;
  }
  // Follow the optimal moves for lookahead_m.
  double len = 0.0;
  while (len < options_.lookahead_m) {
    const int m = f.NextMove(c);
    if (m < 0) break;
    c = {c.x + kMoveDx[m], c.y + kMoveDy[m]};
    len += planner_.resolution() * ((kMoveDx[m] != 0 && kMoveDy[m] != 0) ? std::sqrt(2.0) : 1.0);
  }
  const Eigen::Vector2d d = planner_.CellCenter(c) - pose.translation();
  if (d.norm() < 1e-9) return SteeringAction::kForward;
  const double bearing = RadToDeg(AngleDiff(std::atan2(d.y(), d.x()), pose.theta));
  const double a = std::abs(bearing);
  if (a <= options_.forward_deg) return SteeringAction::kForward;
  if (a <= options_.turn_deg) {
    return bearing > 0 ? SteeringAction::kForwardLeft : SteeringAction::kForwardRight;
  }
  return bearing > 0 ? SteeringAction::kTurnLeft : SteeringAction::kTurnRight;
}

nn::TrainData BuildSteeringData(const Dataset& data, const SteeringTeacher& teacher,
                                double max_range, const SteeringOptions& o) {
  const int goals = teacher.num_goals();
  nn::TrainData td;
  td.num_inputs = o.sectors + goals;
  td.num_outputs = kNumSteeringActions;
  std::vector<float> in(td.num_inputs), out(kNumSteeringActions);
  for (const Sample& s : data.samples) {
    for (int g = 0; g < goals; ++g) {
      const auto a = teacher.Action(s.pose, g);
      if (!a) continue;
      EncodeSteeringInput(s.ranges, max_range, g, goals, o, in);
      std::fill(out.begin(), out.end(), 0.0f);
      out[static_cast<int>(*a)] = 1.0f;
      td.Add(in, out);
    }
  }
  return td;
}

SteeringController::SteeringController(const nn::Network& net, int goal, int num_rooms,
                                       double max_range, SteeringOptions options,
                                       std::function<bool(const LaserScan&)> arrived)
    : net_(net),
      goal_(goal),
      num_rooms_(num_rooms),
      max_range_(max_range),
      options_(options),
      arrived_(std::move(arrived)),
      in_(options.sectors + num_rooms),
      out_(kNumSteeringActions) {
  options_.Validate();
  if (net.num_inputs() != options.sectors + num_rooms ||
      net.num_outputs() != kNumSteeringActions) {
    throw InputError("steering: the network does not fit " + std::to_string(options.sectors) +
                     " sectors + " + std::to_string(num_rooms) + " rooms -> 5 actions");
  }
  if (goal < 0 || goal >= num_rooms) throw InputError("steering: goal out of range");
}

VelocityCommand SteeringController::Update(const ControllerInput& in) {
  if (done_ || !in.scan) return {};
  const LaserScan& scan = *in.scan;
  if (arrived_ && arrived_(scan)) {
    done_ = true;
    return {};
  }
  EncodeSteeringInput(scan.ranges, max_range_, goal_, num_rooms_, options_, in_);
  net_.Run(in_, out_);
  auto action = static_cast<SteeringAction>(
      std::max_element(out_.begin(), out_.end()) - out_.begin());
  if (options_.safety &&
      (action == SteeringAction::kForward || action == SteeringAction::kForwardLeft ||
       action == SteeringAction::kForwardRight)) {
    const double sector = DegToRad(options_.safety_sector_deg);
    double front = std::numeric_limits<double>::infinity(), left = 0.0, right = 0.0;
    for (size_t i = 0; i < scan.ranges.size(); ++i) {
      const double a = AngleDiff(scan.BeamAngle(i) + in.laser_mount.theta, 0.0);
      const double r = std::isfinite(scan.ranges[i]) ? std::min<double>(scan.ranges[i], scan.max_range)
                                                     : scan.max_range;
      if (std::abs(a) <= sector) front = std::min(front, r);
      if (a > 0 && a < kPi / 2) left += r;
      if (a < 0 && a > -kPi / 2) right += r;
    }
    if (front < options_.robot_radius + options_.safety_margin_m) {
      ++overrides_;
      action = left >= right ? SteeringAction::kTurnLeft : SteeringAction::kTurnRight;
    }
  }
  ++counts_[static_cast<int>(action)];
  return ActionCommand(action, options_);
}

}  // namespace annloc
