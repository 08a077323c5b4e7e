#include "annloc/sim/collection.h"

#include <algorithm>
#include <cmath>

#include "annloc/common/error.h"
#include "annloc/sensor/ray_caster.h"
#include "annloc/sim/paths.h"

namespace annloc {
namespace {

void AddHeadings(const Eigen::Vector2d& p, int n, double offset, std::vector<Pose2D>* out) {
  for (int k = 0; k < n; ++k) {
    out->push_back({p.x(), p.y(), NormalizeAngle(offset + 2 * kPi * k / n)});
  }
}

// The free run of the row through 'p' (cells whose disc of 'clearance' is free).
void RowRun(const FreeSpace& fs, const Eigen::Vector2d& p, double clearance, Eigen::Vector2d* a,
            Eigen::Vector2d* b) {
  const OccupancyGrid& g = fs.grid();
  const CellIndex c = g.WorldToCell(p);
  auto ok = [&](int x) {
    return x >= 0 && x < g.width() && fs.DiscIsFree(g.CellCenter({x, c.y}), clearance);
  };
  int x0 = c.x, x1 = c.x;
  while (ok(x0 - 1)) --x0;
  while (ok(x1 + 1)) ++x1;
  *a = g.CellCenter({x0, c.y});
  *b = g.CellCenter({x1, c.y});
}

}  // namespace

void OcclusionOptions::Validate() const {
  Require(max_discs >= 0 && max_discs <= 100, "occlusion: 'max_discs' must be in [0, 100]");
  Require(std::isfinite(min_distance) && std::isfinite(max_distance) && min_distance > 0 &&
              min_distance <= max_distance && max_distance <= 100,
          "occlusion: 'min_distance' and 'max_distance' must satisfy 0 < min <= max <= 100 m");
  Require(std::isfinite(min_radius) && std::isfinite(max_radius) && min_radius > 0 &&
              min_radius <= max_radius && max_radius <= 2,
          "occlusion: 'min_radius' and 'max_radius' must satisfy 0 < min <= max <= 2 m");
}

std::vector<Disc> RandomOccluders(const OcclusionOptions& options,
                                  const Eigen::Vector2d& laser_origin, Rng& rng) {
  std::vector<Disc> discs;
  if (options.max_discs == 0) return discs;
  const int n = static_cast<int>(UniformIndex(rng, static_cast<uint64_t>(options.max_discs) + 1));
  for (int i = 0; i < n; ++i) discs.push_back(RandomOccluder(options, laser_origin, rng));
  return discs;
}

Disc RandomOccluder(const OcclusionOptions& options, const Eigen::Vector2d& laser_origin,
                    Rng& rng) {
  const double bearing = Uniform(rng, -kPi, kPi);
  const double d = Uniform(rng, options.min_distance, options.max_distance);
  const double r = Uniform(rng, options.min_radius, options.max_radius);
  return {laser_origin + d * Eigen::Vector2d(std::cos(bearing), std::sin(bearing)), r};
}

void CollectionSpec::Validate() const {
  occlusion.Validate();
  const auto names = CollectionPatternNames();
  Require(
      std::find(names.begin(), names.end(), pattern) != names.end(),
      "collection: unknown pattern '" + pattern + "' (valid: rotation, line, grid, rooms, random)");
  Require(std::isfinite(margin) && margin >= 0, "collection: 'margin' must be >= 0");
  Require(rotation.headings >= 1, "collection: rotation 'headings' must be >= 1");
  Require(rotation.repeats >= 1, "collection: rotation 'repeats' must be >= 1");
  for (const auto& p : rotation.points) {
    Require(p.allFinite(), "collection: rotation 'points' must be finite");
  }
  Require(line.points >= 1, "collection: line 'points' must be >= 1");
  Require(line.headings >= 1, "collection: line 'headings' must be >= 1");
  Require(std::isnan(line.x_min) == std::isnan(line.x_max),
          "collection: line 'x_min' and 'x_max' must be given together");
  Require(std::isnan(line.x_min) || line.x_min <= line.x_max,
          "collection: line 'x_min' must be <= 'x_max'");
  Require(std::isfinite(grid.spacing) && grid.spacing > 0,
          "collection: grid 'spacing' must be > 0");
  Require(grid.headings >= 1, "collection: grid 'headings' must be >= 1");
  Require(std::isfinite(grid.jitter) && grid.jitter >= 0, "collection: grid 'jitter' must be >= 0");
  Require(rooms.per_room >= 1, "collection: rooms 'per_room' must be >= 1");
  Require(rooms.headings >= 1, "collection: rooms 'headings' must be >= 1");
  Require(random.count >= 1, "collection: random 'count' must be >= 1");
}

std::vector<std::string> CollectionPatternNames() {
  return {"rotation", "line", "grid", "rooms", "random"};
}

std::vector<Pose2D> CollectionPoses(const World& world, const FreeSpace& fs, double robot_radius,
                                    const CollectionSpec& spec, Rng& rng) {
  spec.Validate();
  Require(std::isfinite(robot_radius) && robot_radius > 0, "collection: robot radius must be > 0");
  const double clear = robot_radius + spec.margin;
  const OccupancyGrid& g = fs.grid();
  std::vector<Pose2D> poses;

  if (spec.pattern == "rotation") {
    const auto& o = spec.rotation;
    std::vector<Eigen::Vector2d> points = o.points;
    if (points.empty()) points.push_back(OpenStartPose(fs, clear).translation());
    for (const auto& p : points) {
      Require(fs.DiscIsFree(p, clear), "collection: rotation point (" + std::to_string(p.x()) +
                                           ", " + std::to_string(p.y()) +
                                           ") is not clear of obstacles");
    }
    for (int r = 0; r < o.repeats; ++r) {
      for (const auto& p : points) AddHeadings(p, o.headings, o.heading_offset, &poses);
    }
    return poses;
  }

  if (spec.pattern == "line") {
    const auto& o = spec.line;
    Eigen::Vector2d a, b;
    const Eigen::Vector2d open = OpenStartPose(fs, clear).translation();
    const double y = std::isnan(o.y) ? open.y() : o.y;
    if (std::isnan(o.x_min)) {
      RowRun(fs, {open.x(), y}, clear, &a, &b);
      if (!std::isnan(o.y)) {
        // A user-chosen row: take its longest clear run.
        const CellIndex c = g.WorldToCell({open.x(), y});
        int best0 = 0, best1 = -1, start = -1;
        for (int x = 0; x <= g.width(); ++x) {
          const bool in = x < g.width() && fs.DiscIsFree(g.CellCenter({x, c.y}), clear);
          if (in && start < 0) start = x;
          if (!in && start >= 0) {
            if (x - 1 - start > best1 - best0) best0 = start, best1 = x - 1;
            start = -1;
          }
        }
        Require(best1 >= best0, "collection: no clear run on the line y = " + std::to_string(y));
        a = g.CellCenter({best0, c.y});
        b = g.CellCenter({best1, c.y});
      }
    } else {
      a = {o.x_min, y};
      b = {o.x_max, y};
    }
    for (int i = 0; i < o.points; ++i) {
      const double t = o.points == 1 ? 0.5 : static_cast<double>(i) / (o.points - 1);
      const Eigen::Vector2d p = a + (b - a) * t;
      if (fs.DiscIsFree(p, clear)) AddHeadings(p, o.headings, o.heading_offset, &poses);
    }
    Require(!poses.empty(), "collection: no clear point on the line");
    return poses;
  }

  if (spec.pattern == "grid") {
    const auto& o = spec.grid;
    const Eigen::Vector2d size = g.size_m();
    const int nx = std::max(1, static_cast<int>(std::floor(size.x() / o.spacing)));
    const int ny = std::max(1, static_cast<int>(std::floor(size.y() / o.spacing)));
    // Lattice centred on the grid (in the grid frame).
    const double ox = 0.5 * (size.x() - (nx - 1) * o.spacing);
    const double oy = 0.5 * (size.y() - (ny - 1) * o.spacing);
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        const Eigen::Vector2d q = g.GridToMap({ox + i * o.spacing, oy + j * o.spacing});
        Eigen::Vector2d p = q;
        if (o.jitter > 0) {
          bool found = false;
          for (int attempt = 0; attempt < 20 && !found; ++attempt) {
            const Eigen::Vector2d c(q.x() + Uniform(rng, -o.jitter, o.jitter),
                                    q.y() + Uniform(rng, -o.jitter, o.jitter));
            if (fs.DiscIsFree(c, clear)) {
              p = c;
              found = true;
            }
          }
        }
        if (!fs.DiscIsFree(p, clear)) continue;
        const double offset = o.random_heading_offset ? Uniform(rng, -kPi, kPi) : o.heading_offset;
        AddHeadings(p, o.headings, offset, &poses);
      }
    }
    Require(!poses.empty(), "collection: no grid point is clear of obstacles");
    return poses;
  }

  if (spec.pattern == "rooms") {
    const auto& o = spec.rooms;
    Require(!world.RoomNames().empty(), "collection: the world has no rooms");
    for (size_t ri = 0; ri < world.rooms.size(); ++ri) {
      const Room& room = world.rooms[ri];
      if (room.is_door) continue;
      const Eigen::Vector2d lo = room.area.Min(), hi = room.area.Max();
      int found = 0;
      long attempts = 0;
      const long max_attempts = 10000L * o.per_room;
      while (found < o.per_room) {
        Require(++attempts <= max_attempts,
                "collection: room '" + room.name + "' has no clear space");
        const Eigen::Vector2d p(Uniform(rng, lo.x(), hi.x()), Uniform(rng, lo.y(), hi.y()));
        const auto at = world.RoomAt(p);
        if (!at || *at != static_cast<int>(ri) || !fs.DiscIsFree(p, clear)) continue;
        AddHeadings(p, o.headings, Uniform(rng, -kPi, kPi), &poses);
        ++found;
      }
    }
    return poses;
  }

  // random: a uniformly chosen clear cell, a uniform point inside it.
  const double res = g.resolution();
  std::vector<CellIndex> cells;
  for (int y = 0; y < g.height(); ++y) {
    for (int x = 0; x < g.width(); ++x) {
      // Cells that may hold a clear point (the exact test follows).
      if (fs.Clearance({x, y}) + res >= clear) cells.push_back({x, y});
    }
  }
  Require(!cells.empty(), "collection: no free space clear of the robot radius");
  const int count = spec.random.count;
  long attempts = 0;
  while (static_cast<int>(poses.size()) < count) {
    Require(++attempts <= 1000L * count + 100000,
            "collection: too little free space clear of the robot radius");
    const CellIndex c = cells[UniformIndex(rng, cells.size())];
    const Eigen::Vector2d p =
        g.GridToMap({(c.x + UniformUnit(rng)) * res, (c.y + UniformUnit(rng)) * res});
    const double theta = Uniform(rng, -kPi, kPi);
    if (!fs.DiscIsFree(p, clear)) continue;
    poses.push_back({p.x(), p.y(), theta});
  }
  return poses;
}

Dataset Collect(const WorldSpec& world, const CollectionSpec& spec, uint64_t seed) {
  spec.Validate();
  world.robot.Validate();
  const FreeSpace fs(world.world.grid);
  const RayCaster caster(world.world.grid);
  const Laser laser(world.laser);
  Rng pose_rng(DeriveSeed(seed, 0));
  Rng laser_rng(DeriveSeed(seed, 1));
  Rng occlusion_rng(DeriveSeed(seed, 2));
  Dataset data;
  DatasetMeta& m = data.meta;
  m.world_source = world.source;
  m.laser = world.laser;
  m.robot_radius = world.robot.radius;
  m.spec = spec;
  m.seed = seed;
  m.room_names = world.world.RoomNames();
  m.world_min = world.world.grid.MinCorner();
  m.world_max = world.world.grid.MaxCorner();
  // Index of each world room among the non-door rooms.
  std::vector<int> label(world.world.rooms.size(), -1);
  int next = 0;
  for (size_t i = 0; i < world.world.rooms.size(); ++i) {
    if (!world.world.rooms[i].is_door) label[i] = next++;
  }
  const std::vector<Pose2D> poses =
      CollectionPoses(world.world, fs, world.robot.radius, spec, pose_rng);
  data.samples.resize(poses.size());
  for (size_t i = 0; i < poses.size(); ++i) {
    Sample& s = data.samples[i];
    s.pose = poses[i];
    s.ranges.resize(laser.options().beams);
    const std::vector<Disc> occluders =
        RandomOccluders(spec.occlusion, s.pose * world.laser.mount.translation(), occlusion_rng);
    laser.ScanInto(caster, s.pose, spec.laser_noise ? &laser_rng : nullptr, s.ranges.data(),
                   occluders);
    const auto room = world.world.RoomAt(s.pose.translation());
    s.room = room ? label[*room] : -1;
    s.door = world.world.DoorAt(s.pose.translation()).has_value();
  }
  return data;
}

}  // namespace annloc
