#include "annloc/learned/steering_net.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <thread>
#include <utility>

#include "annloc/common/error.h"
#include "annloc/geometry/pose2d.h"

namespace annloc {

std::string SteeringFrameName(SteeringFrame f) {
  switch (f) {
    case SteeringFrame::kRobot:
      return "robot";
    case SteeringFrame::kHarmonic:
      return "harmonic";
    case SteeringFrame::kWalls:
      return "walls";
  }
  return "?";
}

SteeringFrame SteeringFrameFromName(const std::string& name) {
  if (name == "robot") return SteeringFrame::kRobot;
  if (name == "harmonic") return SteeringFrame::kHarmonic;
  if (name == "walls") return SteeringFrame::kWalls;
  throw InputError("steering: '" + name + "' is not a frame (valid: robot, harmonic, walls)");
}

void SteeringOptions::Validate() const {
  auto bad = [](const std::string& k, const std::string& what) {
    throw InputError("steering: '" + k + "' " + what);
  };
  if (sectors < 1) bad("sectors", "must be >= 1");
  if (bins < 4) bad("bins", "must be >= 4");
  if (!(lookahead_m > 0)) bad("lookahead_m", "must be > 0");
  if (!(planner_margin_m >= 0)) bad("planner_margin_m", "must be >= 0");
  if (!(preferred_clearance_m > 0)) bad("preferred_clearance_m", "must be > 0");
  if (!(clearance_weight >= 0)) bad("clearance_weight", "must be >= 0");
  if (!(goal_depth_m >= 0)) bad("goal_depth_m", "must be >= 0");
  if (!(max_speed > 0)) bad("max_speed", "must be > 0");
  if (!(max_omega > 0)) bad("max_omega", "must be > 0");
  if (!(heading_gain > 0)) bad("heading_gain", "must be > 0");
  if (!(turn_in_place_deg > 0 && turn_in_place_deg <= 180)) {
    bad("turn_in_place_deg", "must be in (0, 180]");
  }
  if (!(mode_hysteresis >= 0 && mode_hysteresis <= 1)) bad("mode_hysteresis", "must be in [0, 1]");
  if (!(smoothing >= 0 && smoothing < 1)) bad("smoothing", "must be in [0, 1)");
  if (!(robot_radius > 0)) bad("robot_radius", "must be > 0");
  if (!(safety_margin_m >= 0)) bad("safety_margin_m", "must be >= 0");
  if (!(safety_horizon_s > 0)) bad("safety_horizon_s", "must be > 0");
}

int CanonicalShift(std::span<const float> ranges, double max_range, const SteeringOptions& o) {
  const int n = static_cast<int>(ranges.size());
  if (o.frame == SteeringFrame::kRobot || n == 0) return 0;
  // cos / sin of 2 pi i / n, cached per thread for the last n.
  thread_local std::vector<double> cs;
  thread_local int cs_n = 0;
  if (cs_n != n) {
    cs.resize(2 * static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
      cs[2 * i] = std::cos(2 * kPi * i / n);
      cs[2 * i + 1] = std::sin(2 * kPi * i / n);
    }
    cs_n = n;
  }
  auto range = [&](int i) {
    const float r = ranges[((i % n) + n) % n];
    return std::isnan(r) ? max_range : std::clamp<double>(r, 0.0, max_range);
  };
  // First harmonic of the clamped ranges.
  double x = 0.0, y = 0.0;
  for (int i = 0; i < n; ++i) {
    x += range(i) * cs[2 * i];
    y += range(i) * cs[2 * i + 1];
  }
  double a = (x == 0.0 && y == 0.0) ? 0.0 : std::atan2(y, x);
  if (o.frame == SteeringFrame::kWalls) {
    // Wall orientation modulo 90 degrees in the beam-index frame (beam i at
    // 2 pi i / n), from the straight runs of the scan's end points.
    const double psi = DominantWallDirection(ranges, 0.0, 2 * kPi / n, max_range);
    // Of the four wall axes, the one nearest the first harmonic.
    double best = -2.0, pick = psi;
    for (int q = 0; q < 4; ++q) {
      const double c = psi + q * kPi / 2;
      const double v = std::cos(c - a);
      if (v > best) {
        best = v;
        pick = c;
      }
    }
    a = pick;
  }
  const int k = static_cast<int>(std::lround(NormalizeAngle(a) / (2 * kPi) * n));
  return ((k % n) + n) % n;
}

double CanonicalAngle(int shift, int beams) {
  return beams > 0 ? NormalizeAngle(2 * kPi * shift / beams) : 0.0;
}

void EncodeSteeringInput(std::span<const float> ranges, double max_range, int goal, int num_rooms,
                         const SteeringOptions& o, std::span<float> out, int shift) {
  const int n = static_cast<int>(ranges.size());
  Require(n % o.sectors == 0, "steering: 'sectors' must divide the beam count");
  Require(static_cast<int>(out.size()) == SteeringInputs(o, num_rooms), "steering: input size");
  const int per = n / o.sectors;
  for (int s = 0; s < o.sectors; ++s) {
    double m = max_range;
    for (int k = 0; k < per; ++k) {
      const float r = ranges[(s * per + k + shift) % n];
      if (std::isfinite(r) && r > 0) m = std::min<double>(m, r);
    }
    out[s] = static_cast<float>(2.0 * std::clamp(m / max_range, 0.0, 1.0) - 1.0);
  }
  int at = o.sectors;
  if (o.edges) {
    // Largest jump between neighbouring beams in each sector, / max_range.
    for (int s = 0; s < o.sectors; ++s) {
      double m = 0.0;
      for (int k = 0; k < per; ++k) {
        const int i = (s * per + k + shift) % n;
        auto rd = [&](int j) {
          const float r = ranges[((j % n) + n) % n];
          return std::isfinite(r) && r > 0 ? std::min<double>(r, max_range) : max_range;
        };
        m = std::max(m, std::abs(rd(i + 1) - rd(i)));
      }
      out[at++] = static_cast<float>(2.0 * std::min(1.0, m / max_range * 4.0) - 1.0);
    }
  }
  for (int g = 0; g < num_rooms; ++g) out[at + g] = g == goal ? 1.0f : -1.0f;
}

int SteeringInputs(const SteeringOptions& o, int num_rooms) {
  return o.sectors * (o.edges ? 2 : 1) + num_rooms;
}

void EncodeBearing(double bearing, std::span<float> out) {
  const int bins = static_cast<int>(out.size());
  Require(bins >= 1, "steering: EncodeBearing needs at least one bin");
  std::fill(out.begin(), out.end(), 0.0f);
  double u = NormalizeAngle(bearing) / (2 * kPi) * bins;  // bin units, (-bins/2, bins/2]
  if (u < 0) u += bins;
  const int lo = static_cast<int>(std::floor(u)) % bins;
  const double f = u - std::floor(u);
  out[lo] += static_cast<float>(1.0 - f);
  out[(lo + 1) % bins] += static_cast<float>(f);
}

namespace {

// Circular mean of bin k and its neighbours, weighted by probability, and
// their summed probability.
double ModeBearing(std::span<const float> p, int k, double* mass) {
  const int bins = static_cast<int>(p.size());
  double x = 0.0, y = 0.0, m = 0.0;
  for (int d = -1; d <= 1; ++d) {
    const int j = ((k + d) % bins + bins) % bins;
    const double a = 2 * kPi * j / bins;
    x += p[j] * std::cos(a);
    y += p[j] * std::sin(a);
    m += p[j];
  }
  if (mass) *mass = m;
  if (x == 0.0 && y == 0.0) return NormalizeAngle(2 * kPi * k / bins);
  return NormalizeAngle(std::atan2(y, x));
}

}  // namespace

double DecodeBearing(std::span<const float> p) {
  const int bins = static_cast<int>(p.size());
  if (bins == 0) return 0.0;
  const int k = static_cast<int>(std::max_element(p.begin(), p.end()) - p.begin());
  return ModeBearing(p, k, nullptr);
}

double DecodeBearingNear(std::span<const float> p, double previous, double min_ratio) {
  const int bins = static_cast<int>(p.size());
  if (bins < 3) return DecodeBearing(p);
  struct Mode {
    double bearing, mass;
  };
  std::vector<Mode> modes;
  double best = 0.0;
  for (int k = 0; k < bins; ++k) {
    const float l = p[(k + bins - 1) % bins], r = p[(k + 1) % bins];
    if (!(p[k] >= l && p[k] > r)) continue;  // local maxima (plateaus once)
    Mode m{};
    m.bearing = ModeBearing(p, k, &m.mass);
    best = std::max(best, m.mass);
    modes.push_back(m);
  }
  if (modes.empty()) return DecodeBearing(p);
  double pick = DecodeBearing(p), dist = std::numeric_limits<double>::infinity();
  for (const Mode& m : modes) {
    if (m.mass < min_ratio * best) continue;
    const double d = std::abs(AngleDiff(m.bearing, previous));
    if (d < dist) {
      dist = d;
      pick = m.bearing;
    }
  }
  return pick;
}

VelocityCommand BearingCommand(double bearing, const SteeringOptions& o) {
  const double b = NormalizeAngle(bearing);
  if (std::abs(b) > DegToRad(o.turn_in_place_deg)) {
    return {0.0, b >= 0 ? o.max_omega : -o.max_omega};
  }
  return {o.max_speed * std::max(0.0, std::cos(b)),
          std::clamp(o.heading_gain * b, -o.max_omega, o.max_omega)};
}

namespace {

// End points of the scan's returns in the robot frame, within 'reach' m.
void ScanPoints(const LaserScan& scan, const Pose2D& mount, double reach,
                std::vector<Eigen::Vector2d>* pts) {
  pts->clear();
  for (size_t i = 0; i < scan.size(); ++i) {
    const double r = scan.ranges[i];
    if (!(r < scan.max_range) || r <= 0.0) continue;  // no return
    const double b = scan.BeamAngle(i);
    const Eigen::Vector2d q = mount * Eigen::Vector2d(r * std::cos(b), r * std::sin(b));
    if (q.norm() <= reach) pts->push_back(q);
  }
}

// True if driving 'cmd' for 'horizon' s brings the robot's centre within
// 'keep' of a point that is not already that close (and getting closer).
bool CommandIsSafe(const VelocityCommand& cmd, const std::vector<Eigen::Vector2d>& pts, double keep,
                   double horizon) {
  if (cmd.v == 0.0) return true;  // a disc turning in place
  constexpr int kSamples = 10;
  Eigen::Vector2d arc[kSamples];
  for (int j = 0; j < kSamples; ++j) {
    arc[j] = IntegrateUnicycle({}, cmd, horizon * (j + 1) / kSamples).translation();
  }
  for (const Eigen::Vector2d& q : pts) {
    const double now = q.norm();
    for (const Eigen::Vector2d& a : arc) {
      const double d = (q - a).norm();
      if (d < keep && d < now - 1e-4) return false;
    }
  }
  return true;
}

}  // namespace

VelocityCommand SafeCommand(const VelocityCommand& desired, const LaserScan& scan,
                            const Pose2D& mount, const SteeringOptions& o, bool* overridden) {
  if (overridden) *overridden = false;
  const double keep = o.robot_radius + o.safety_margin_m;
  thread_local std::vector<Eigen::Vector2d> pts;
  ScanPoints(scan, mount, std::abs(desired.v) * o.safety_horizon_s + keep + 0.05, &pts);
  if (CommandIsSafe(desired, pts, keep, o.safety_horizon_s)) return desired;
  if (overridden) *overridden = true;
  // The nearest safe command of a fan of slower and sharper ones.
  VelocityCommand best{0.0, 0.0};
  double best_cost = std::numeric_limits<double>::infinity();
  for (double scale : {1.0, 0.75, 0.5, 0.25}) {
    for (int k = -4; k <= 4; ++k) {
      const VelocityCommand c{desired.v * scale,
                              std::clamp(desired.omega + 0.3 * k, -o.max_omega, o.max_omega)};
      const double cost = std::abs(c.omega - desired.omega) / o.max_omega + (1.0 - scale);
      if (cost < best_cost && CommandIsSafe(c, pts, keep, o.safety_horizon_s)) {
        best = c;
        best_cost = cost;
      }
    }
  }
  if (std::isfinite(best_cost)) return best;
  // None: turn in place, the way the network turns or else toward the side
  // whose beams read farther.
  double w = desired.omega;
  if (std::abs(w) < 0.2 * o.max_omega) {
    double left = 0.0, right = 0.0;
    for (size_t i = 0; i < scan.size(); ++i) {
      const double a = AngleDiff(scan.BeamAngle(i) + mount.theta, 0.0);
      const double r = std::isfinite(scan.ranges[i])
                           ? std::min<double>(scan.ranges[i], scan.max_range)
                           : scan.max_range;
      if (a > 0 && a < kPi / 2) left += r;
      if (a < 0 && a > -kPi / 2) right += r;
    }
    w = left >= right ? 1.0 : -1.0;
  }
  return {0.0, w >= 0 ? o.max_omega : -o.max_omega};
}

SteeringTeacher::SteeringTeacher(const WorldSpec& spec, std::vector<int> rooms,
                                 const SteeringOptions& o)
    : options_(o),
      rooms_(std::move(rooms)),
      planner_(spec.world.grid,
               {.robot_radius = spec.robot.radius, .clearance_margin = o.planner_margin_m}) {
  for (int room : rooms_) {
    const Polygon& area = spec.world.rooms.at(room).area;
    cells_.push_back(planner_.CellsInPolygon(area));
    std::vector<CellIndex> deep;
    for (const CellIndex& c : cells_.back()) {
      if (planner_.IsTraversable(c) &&
          area.DistanceToBoundary(planner_.CellCenter(c)) >= o.goal_depth_m) {
        deep.push_back(c);
      }
    }
    targets_.push_back(deep.empty() ? cells_.back() : deep);
    fields_.push_back(planner_.CostToGoal(
        targets_.back(), {.preferred_m = o.preferred_clearance_m, .weight = o.clearance_weight}));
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

std::optional<double> SteeringTeacher::Bearing(const Pose2D& pose, int goal) const {
  const CostToGo& f = fields_.at(goal);
  CellIndex c = planner_.WorldToCell(pose.translation());
  auto inside = [&](const CellIndex& q) {
    return q.x >= 0 && q.y >= 0 && q.x < f.width && q.y < f.height;
  };
  if (!inside(c)) return std::nullopt;
  if (!f.Reachable(c)) {
    // Near a wall (inside the inflation): join the field at the best nearby
    // reachable cell.
    const int k =
        static_cast<int>(std::ceil((options_.planner_margin_m + 0.15) / planner_.resolution()));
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
  if (d.norm() < 1e-9) return 0.0;
  return AngleDiff(std::atan2(d.y(), d.x()), pose.theta);
}

nn::TrainData BuildSteeringData(const Dataset& data, const SteeringTeacher& teacher,
                                double max_range, const SteeringOptions& o) {
  const int goals = teacher.num_goals();
  nn::TrainData td;
  td.num_inputs = SteeringInputs(o, goals);
  td.num_outputs = o.bins;
  std::vector<float> in(td.num_inputs), out(o.bins);
  for (const Sample& s : data.samples) {
    for (int g = 0; g < goals; ++g) {
      const auto b = teacher.Bearing(s.pose, g);
      if (!b) continue;
      const int shift = CanonicalShift(s.ranges, max_range, o);
      EncodeSteeringInput(s.ranges, max_range, g, goals, o, in, shift);
      EncodeBearing(*b - CanonicalAngle(shift, static_cast<int>(s.ranges.size())), out);
      td.Add(in, out);
    }
  }
  return td;
}

double BearingAccuracy(const nn::Network& net, const nn::TrainData& data) {
  if (data.size() == 0) return 0.0;
  const int bins = data.num_outputs;
  std::vector<float> out(bins);
  size_t right = 0;
  for (size_t i = 0; i < data.size(); ++i) {
    net.Run(data.input(i), out);
    const auto t = data.output(i);
    const int a = static_cast<int>(std::max_element(out.begin(), out.end()) - out.begin());
    const int b = static_cast<int>(std::max_element(t.begin(), t.end()) - t.begin());
    const int d = std::abs(a - b) % bins;
    if (std::min(d, bins - d) <= 1) ++right;
  }
  return static_cast<double>(right) / data.size();
}

nn::TrainData CollectOnPolicyRows(const nn::Network& net, const SteeringTeacher& teacher,
                                  const Simulator& sim, const SteeringOptions& o,
                                  const std::vector<Pose2D>& starts, const std::vector<int>& goals,
                                  double duration, int every, uint64_t seed, int threads) {
  Require(starts.size() == goals.size(), "steering: one goal per start");
  Require(every >= 1, "steering: 'every' must be >= 1");
  const int num_rooms = teacher.num_goals();
  const double max_range = sim.spec().laser.max_range;
  std::vector<nn::TrainData> parts(starts.size());
  const int t = std::max(1, std::min<int>(threads, static_cast<int>(starts.size())));
  std::vector<std::thread> pool;
  for (int w = 0; w < t; ++w) {
    pool.emplace_back([&, w] {
      std::vector<float> in(SteeringInputs(o, num_rooms)), out(o.bins);
      for (size_t i = w; i < starts.size(); i += t) {
        SteeringController c(net, goals[i], num_rooms, max_range, o);
        const SimRun run = sim.Drive(c, starts[i], duration, DeriveSeed(seed, i));
        nn::TrainData& td = parts[i];
        td.num_inputs = static_cast<int>(in.size());
        td.num_outputs = o.bins;
        for (size_t k = 0; k < run.steps.size(); k += every) {
          const RunStep& st = run.steps[k];
          if (st.ranges.empty()) continue;
          const auto b = teacher.Bearing(st.true_pose, goals[i]);
          if (!b) break;  // in the goal room (or cut off from it)
          const int shift = CanonicalShift(st.ranges, max_range, o);
          EncodeSteeringInput(st.ranges, max_range, goals[i], num_rooms, o, in, shift);
          EncodeBearing(*b - CanonicalAngle(shift, static_cast<int>(st.ranges.size())), out);
          td.Add(in, out);
        }
      }
    });
  }
  for (auto& th : pool) th.join();
  nn::TrainData all;
  all.num_inputs = SteeringInputs(o, num_rooms);
  all.num_outputs = o.bins;
  for (const nn::TrainData& p : parts) {
    all.inputs.insert(all.inputs.end(), p.inputs.begin(), p.inputs.end());
    all.outputs.insert(all.outputs.end(), p.outputs.begin(), p.outputs.end());
  }
  return all;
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
      in_(SteeringInputs(options, num_rooms)),
      out_(options.bins) {
  options_.Validate();
  if (net.num_inputs() != SteeringInputs(options, num_rooms) || net.num_outputs() != options.bins) {
    throw InputError("steering: the network does not fit " + std::to_string(options.sectors) +
                     " sectors + " + std::to_string(num_rooms) + " rooms -> " +
                     std::to_string(options.bins) + " bearing bins");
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
  ++steps_;
  const int shift = CanonicalShift(scan.ranges, max_range_, options_);
  EncodeSteeringInput(scan.ranges, max_range_, goal_, num_rooms_, options_, in_, shift);
  net_.Run(in_, out_);
  // The bins are in the network's frame; turn them into the robot frame
  // (bin k at 2 pi k / bins), by linear interpolation.
  const double frame = CanonicalAngle(shift, static_cast<int>(scan.ranges.size()));
  const int bins = options_.bins;
  auto rotate = [bins](const std::vector<float>& p, double angle, std::vector<float>* out) {
    out->assign(bins, 0.0f);
    const double u = angle / (2 * kPi) * bins;
    const double fl = std::floor(u);
    const double f = u - fl;
    const int k0 = static_cast<int>(fl);
    for (int j = 0; j < bins; ++j) {
      const int a = (((j + k0) % bins) + bins) % bins;
      (*out)[a] += static_cast<float>((1.0 - f) * p[j]);
      (*out)[(a + 1) % bins] += static_cast<float>(f * p[j]);
    }
  };
  rotate(out_, frame, &robot_);
  if (have_previous_ && options_.smoothing > 0) {
    // The belief of the last step, turned by the turn just commanded, mixed
    // with the new output.
    rotate(belief_, -last_command_.omega * (in.time - last_time_), &turned_);
    for (int j = 0; j < bins; ++j) {
      belief_[j] = static_cast<float>(options_.smoothing * turned_[j] +
                                      (1.0 - options_.smoothing) * robot_[j]);
    }
  } else {
    belief_ = robot_;
  }
  double bearing;
  if (have_previous_ && options_.mode_hysteresis > 0) {
    // Where the previous bearing is now, after the turn just commanded.
    const double predicted =
        AngleDiff(previous_bearing_, last_command_.omega * (in.time - last_time_));
    bearing = DecodeBearingNear(belief_, predicted, options_.mode_hysteresis);
  } else {
    bearing = DecodeBearing(belief_);
  }
  const VelocityCommand want = BearingCommand(bearing, options_);
  VelocityCommand cmd = want;
  if (options_.safety) {
    bool overridden = false;
    cmd = SafeCommand(want, scan, in.laser_mount, options_, &overridden);
    if (overridden) ++overrides_;
  }
  previous_bearing_ = bearing;
  have_previous_ = true;
  last_command_ = cmd;
  last_time_ = in.time;
  return cmd;
}

}  // namespace annloc
