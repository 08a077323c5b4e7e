#include "annloc/io/world_file.h"

#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <set>

#include "annloc/common/error.h"
#include "annloc/io/atomic_file.h"
#include "annloc/io/image.h"
#include "annloc/io/map_server.h"
#include "annloc/sim/free_space.h"
#include "annloc/source_dir.h"

namespace annloc::io {
namespace {

namespace fs = std::filesystem;

// Reading context: the file name for messages.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}
  const std::string& file() const { return file_; }

  std::string Where(const YAML::Node& n) const {
    const YAML::Mark m = n.Mark();
    return m.line < 0 ? file_ : file_ + ":" + std::to_string(m.line + 1);
  }
  [[noreturn]] void Fail(const YAML::Node& n, const std::string& what) const {
    throw InputError(Where(n) + ": " + what);
  }

  // Iterates a mapping, dispatching each key to its handler; an unknown key
  // is an error listing the valid ones.
  void ForEachKey(
      const YAML::Node& map, const std::string& context,
      const std::map<std::string, std::function<void(const YAML::Node&)>>& handlers) const {
    if (!map.IsMap()) Fail(map, "'" + context + "' must be a mapping of keys");
    std::set<std::string> seen;
    for (const auto& kv : map) {
      const std::string key = kv.first.Scalar();
      const auto it = handlers.find(key);
      if (it == handlers.end()) {
        std::string valid;
        for (const auto& h : handlers) valid += (valid.empty() ? "" : ", ") + h.first;
        Fail(kv.first, "unknown key '" + key + "' in " + context + " (valid: " + valid + ")");
      }
      if (!seen.insert(key).second) Fail(kv.first, "duplicate key '" + key + "'");
      it->second(kv.second);
    }
  }

  double Double(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) Fail(n, "'" + key + "' must be a number");
    double v = 0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      Fail(n, "'" + key + "' must be a number, got '" + n.Scalar() + "'");
    }
    if (!std::isfinite(v)) Fail(n, "'" + key + "' must be finite");
    return v;
  }
  int Int(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) Fail(n, "'" + key + "' must be an integer");
    try {
      return n.as<int>();
    } catch (const YAML::Exception&) {
      Fail(n, "'" + key + "' must be an integer, got '" + n.Scalar() + "'");
    }
  }
  bool Bool(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) Fail(n, "'" + key + "' must be true or false");
    try {
      return n.as<bool>();
    } catch (const YAML::Exception&) {
      Fail(n, "'" + key + "' must be true or false, got '" + n.Scalar() + "'");
    }
  }
  std::string String(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) Fail(n, "'" + key + "' must be a string");
    return n.Scalar();
  }
  std::vector<double> Doubles(const YAML::Node& n, const std::string& key, size_t count,
                              const std::string& shape) const {
    if (!n.IsSequence() || n.size() != count) Fail(n, "'" + key + "' must be " + shape);
    std::vector<double> v;
    for (size_t i = 0; i < count; ++i) v.push_back(Double(n[i], key));
    return v;
  }
  // [x, y, theta_deg] -> Pose2D (rad).
  Pose2D Pose(const YAML::Node& n, const std::string& key) const {
    const std::vector<double> v = Doubles(n, key, 3, "[x, y, theta_deg]");
    return {v[0], v[1], NormalizeAngle(DegToRad(v[2]))};
  }
  // Throws at 'n' if a Validate() call fails, keeping its message.
  template <typename F>
  void Check(const YAML::Node& n, F&& validate) const {
    try {
      validate();
    } catch (const InputError& e) {
      Fail(n, e.what());
    }
  }

 private:
  std::string file_;
};

std::string FormatNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", v);
  return buf;
}

YAML::Node LoadYaml(const std::string& path) {
  const std::string text = ReadFile(path);
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(path + ":" + std::to_string(e.mark.line + 1) + ": invalid YAML: " + e.msg);
  }
}

bool LooksLikeMapServer(const YAML::Node& root) {
  return root.IsMap() && root["image"] && root["resolution"] && !root["map"];
}

fs::path Resolve(const std::string& file, const std::string& relative) {
  const fs::path p(relative);
  return p.is_relative() ? fs::path(file).parent_path() / p : p;
}

OccupancyGrid ReadMap(const Reader& r, const YAML::Node& n) {
  std::optional<std::string> yaml, image;
  std::optional<std::vector<double>> size;
  std::optional<Pose2D> origin;
  r.ForEachKey(n, "map",
               {{"yaml", [&](const YAML::Node& v) { yaml = r.String(v, "yaml"); }},
                {"image", [&](const YAML::Node& v) { image = r.String(v, "image"); }},
                {"size",
                 [&](const YAML::Node& v) {
                   size = r.Doubles(v, "size", 2, "[width_m, height_m]");
                   if (!((*size)[0] > 0 && (*size)[1] > 0)) r.Fail(v, "'size' must be > 0");
                 }},
                {"origin", [&](const YAML::Node& v) { origin = r.Pose(v, "origin"); }}});
  if (yaml.has_value() == image.has_value()) {
    r.Fail(n, "'map' needs exactly one of 'yaml' (map_server file) or 'image' (bitmap)");
  }
  if (yaml) {
    if (size || origin) r.Fail(n, "'size' and 'origin' go with 'image', not with 'yaml'");
    const fs::path p = Resolve(r.file(), *yaml);
    if (!fs::exists(p)) r.Fail(n["yaml"], "map file '" + p.string() + "' does not exist");
    return LoadMapServer(p.string());
  }
  if (!size) r.Fail(n, "'map' with 'image' needs 'size: [width_m, height_m]'");
  const fs::path p = Resolve(r.file(), *image);
  if (!fs::exists(p)) r.Fail(n["image"], "image file '" + p.string() + "' does not exist");
  const RawImage img = ReadImage(p.string());
  const double rx = (*size)[0] / img.width, ry = (*size)[1] / img.height;
  if (std::abs(rx - ry) > 1e-6 * std::max(rx, ry)) {
    r.Fail(n["size"], "'size' gives non-square pixels (" + std::to_string(rx) + " x " +
                          std::to_string(ry) + " m); cells must be square");
  }
  MapMetadata meta;
  meta.image = p.string();
  meta.resolution = rx;
  meta.origin = origin.value_or(Pose2D{});
  return ImageToGrid(img, meta, p.string());
}

Item ReadItem(const Reader& r, const YAML::Node& n) {
  Item item;
  std::optional<std::string> shape;
  bool have_pose = false, have_size = false, have_radius = false;
  r.ForEachKey(n, "item",
               {{"name", [&](const YAML::Node& v) { item.name = r.String(v, "name"); }},
                {"shape", [&](const YAML::Node& v) { shape = r.String(v, "shape"); }},
                {"pose",
                 [&](const YAML::Node& v) {
                   item.pose = r.Pose(v, "pose");
                   have_pose = true;
                 }},
                {"size",
                 [&](const YAML::Node& v) {
                   const auto s = r.Doubles(v, "size", 2, "[width_m, height_m]");
                   if (!(s[0] > 0 && s[1] > 0)) r.Fail(v, "'size' must be > 0");
                   item.size = {s[0], s[1]};
                   have_size = true;
                 }},
                {"radius", [&](const YAML::Node& v) {
                   item.radius = r.Double(v, "radius");
                   if (!(item.radius > 0)) r.Fail(v, "'radius' must be > 0");
                   have_radius = true;
                 }}});
  if (!have_pose) r.Fail(n, "item '" + item.name + "' needs 'pose: [x, y, theta_deg]'");
  const std::string s = shape.value_or("rectangle");
  if (s == "rectangle") {
    if (!have_size) r.Fail(n, "rectangle item '" + item.name + "' needs 'size'");
    if (have_radius) r.Fail(n, "rectangle item '" + item.name + "' takes 'size', not 'radius'");
    item.shape = Item::Shape::kRectangle;
  } else if (s == "circle") {
    if (!have_radius) r.Fail(n, "circle item '" + item.name + "' needs 'radius'");
    if (have_size) r.Fail(n, "circle item '" + item.name + "' takes 'radius', not 'size'");
    item.shape = Item::Shape::kCircle;
  } else {
    r.Fail(n["shape"], "'shape' must be rectangle or circle, got '" + s + "'");
  }
  return item;
}

Room ReadRoom(const Reader& r, const YAML::Node& n) {
  Room room;
  bool have_polygon = false;
  r.ForEachKey(n, "room",
               {{"name", [&](const YAML::Node& v) { room.name = r.String(v, "name"); }},
                {"door", [&](const YAML::Node& v) { room.is_door = r.Bool(v, "door"); }},
                {"polygon", [&](const YAML::Node& v) {
                   if (!v.IsSequence() || v.size() < 3) {
                     r.Fail(v, "'polygon' must be a list of at least 3 [x, y] points");
                   }
                   for (const auto& pt : v) {
                     const auto xy = r.Doubles(pt, "polygon", 2, "a list of [x, y] points");
                     room.area.vertices.emplace_back(xy[0], xy[1]);
                   }
                   if (room.area.Area() <= 0) r.Fail(v, "'polygon' has zero area");
                   have_polygon = true;
                 }}});
  if (room.name.empty()) r.Fail(n, "room needs a 'name'");
  if (!have_polygon) r.Fail(n, "room '" + room.name + "' needs a 'polygon'");
  return room;
}

LaserOptions ReadLaser(const Reader& r, const YAML::Node& n) {
  if (!n.IsMap()) r.Fail(n, "'laser' must be a mapping of keys");
  LaserOptions laser;
  if (n["preset"]) {
    try {
      laser = LaserPreset(r.String(n["preset"], "preset"));
    } catch (const InputError& e) {
      r.Fail(n["preset"], e.what());
    }
  }
  r.ForEachKey(
      n, "laser",
      {{"preset", [](const YAML::Node&) {}},
       {"fov_deg", [&](const YAML::Node& v) { laser.fov = DegToRad(r.Double(v, "fov_deg")); }},
       {"beams", [&](const YAML::Node& v) { laser.beams = r.Int(v, "beams"); }},
       {"min_range", [&](const YAML::Node& v) { laser.min_range = r.Double(v, "min_range"); }},
       {"max_range", [&](const YAML::Node& v) { laser.max_range = r.Double(v, "max_range"); }},
       {"noise", [&](const YAML::Node& v) { laser.range_noise_stddev = r.Double(v, "noise"); }},
       {"dropout",
        [&](const YAML::Node& v) { laser.dropout_probability = r.Double(v, "dropout"); }},
       {"mount", [&](const YAML::Node& v) { laser.mount = r.Pose(v, "mount"); }}});
  r.Check(n, [&] { laser.Validate(); });
  return laser;
}

RobotOptions ReadRobot(const Reader& r, const YAML::Node& n) {
  RobotOptions robot;
  auto number = [&](double* field, const char* key) {
    return [&r, field, key](const YAML::Node& v) { *field = r.Double(v, key); };
  };
  OdometryNoise& on = robot.odometry_noise;
  r.ForEachKey(n, "robot",
               {{"radius", number(&robot.radius, "radius")},
                {"max_linear_speed", number(&robot.max_linear_speed, "max_linear_speed")},
                {"max_angular_speed", number(&robot.max_angular_speed, "max_angular_speed")},
                {"dt", number(&robot.dt, "dt")},
                {"odometry_noise", [&](const YAML::Node& v) {
                   r.ForEachKey(v, "odometry_noise",
                                {{"alpha1", number(&on.alpha1, "alpha1")},
                                 {"alpha2", number(&on.alpha2, "alpha2")},
                                 {"alpha3", number(&on.alpha3, "alpha3")},
                                 {"alpha4", number(&on.alpha4, "alpha4")}});
                 }}});
  r.Check(n, [&] { robot.Validate(); });
  return robot;
}

WorldSpec FromMapServer(const std::string& path) {
  WorldSpec spec;
  spec.world.name = fs::path(path).stem().string();
  spec.world.grid = LoadMapServer(path);
  spec.source = path;
  return spec;
}

bool IsExecutableWorldsDir(const fs::path& dir) {
  std::error_code ec;
  return fs::is_directory(dir, ec) && fs::exists(dir / "arena.yaml", ec);
}

// ---------------------------------------------------------------------------
// Robots, people and movable items (the multi-robot part of a world file).

// [x, y] -> a map point (m).
Eigen::Vector2d Point(const Reader& r, const YAML::Node& n, const std::string& key) {
  const std::vector<double> v = r.Doubles(n, key, 2, "[x, y]");
  return {v[0], v[1]};
}

std::vector<Eigen::Vector2d> Points(const Reader& r, const YAML::Node& n, const std::string& key,
                                    size_t min_count) {
  if (!n.IsSequence() || n.size() < min_count || n.size() > 10000) {
    r.Fail(n, "'" + key + "' must be a list of " + std::to_string(min_count) +
                  " to 10000 [x, y] points");
  }
  std::vector<Eigen::Vector2d> out;
  for (const auto& p : n) out.push_back(Point(r, p, key));
  return out;
}

// What was read of one entity, with the nodes its errors point at.
struct EntityNodes {
  YAML::Node entry, start;
};

SceneRobot ReadSceneRobot(const Reader& r, const YAML::Node& n, const WorldSpec& spec,
                          EntityNodes* nodes) {
  SceneRobot robot;
  robot.robot = spec.robot;
  bool have_laser = false, have_start = false, have_path = false, have_pattern = false;
  nodes->entry = n;
  r.ForEachKey(n, "robot",
               {{"name", [&](const YAML::Node& v) { robot.name = r.String(v, "name"); }},
                {"start",
                 [&](const YAML::Node& v) {
                   robot.start = r.Pose(v, "start");
                   nodes->start = v;
                   have_start = true;
                 }},
                {"laser",
                 [&](const YAML::Node& v) {
                   robot.laser = ReadLaser(r, v);
                   have_laser = true;
                 }},
                {"robot", [&](const YAML::Node& v) { robot.robot = ReadRobot(r, v); }},
                {"path",
                 [&](const YAML::Node& v) {
                   robot.path = Points(r, v, "path", 1);
                   have_path = true;
                 }},
                {"pattern",
                 [&](const YAML::Node& v) {
                   robot.pattern = r.String(v, "pattern");
                   have_pattern = true;
                 }},
                {"laps", [&](const YAML::Node& v) { robot.laps = r.Int(v, "laps"); }},
                {"turns", [&](const YAML::Node& v) { robot.turns = r.Int(v, "turns"); }}});
  const std::string who = "robot '" + robot.name + "'";
  if (robot.name.empty()) r.Fail(n, "a robot needs a 'name'");
  if (!have_laser) r.Fail(n, who + " has no laser (give it 'laser: {preset: \"360\"}' or more)");
  if (!have_start) r.Fail(n, who + " needs 'start: [x, y, theta_deg]'");
  if (have_path == have_pattern) {
    r.Fail(n,
           who + " needs exactly one of 'path' (waypoints) or 'pattern' (spiral, rotate, stand)");
  }
  r.Check(n, [&] { robot.Validate(); });
  return robot;
}

PersonOptions ReadPerson(const Reader& r, const YAML::Node& n, bool movable, EntityNodes* nodes) {
  PersonOptions p;
  p.name = movable ? "item" : "person";
  bool have_start = false, have_path = false;
  nodes->entry = n;
  auto number = [&](double* field, const char* key) {
    return [&r, field, key](const YAML::Node& v) { *field = r.Double(v, key); };
  };
  std::map<std::string, std::function<void(const YAML::Node&)>> keys = {
      {"name", [&](const YAML::Node& v) { p.name = r.String(v, "name"); }},
      {"radius", number(&p.radius, "radius")},
      {movable ? "position" : "start", [&](const YAML::Node& v) {
         p.start = Point(r, v, movable ? "position" : "start");
         nodes->start = v;
         have_start = true;
       }}};
  if (!movable) {
    keys["speed"] = number(&p.speed, "speed");
    keys["turn_stddev"] = number(&p.turn_stddev, "turn_stddev");
    keys["path"] = [&](const YAML::Node& v) {
      p.waypoints = Points(r, v, "path", 2);
      nodes->start = v[0];
      have_path = true;
    };
  }
  r.ForEachKey(n, movable ? "movable item" : "person", keys);
  const std::string who = (movable ? "movable item '" : "person '") + p.name + "'";
  if (movable) {
    if (!have_start) r.Fail(n, who + " needs 'position: [x, y]'");
    p.speed = 0;
    p.turn_stddev = 0;
  } else if (have_start == have_path) {
    r.Fail(n, who +
                  " needs exactly one of 'path' (a closed loop of waypoints) or 'start' "
                  "(a random walk)");
  }
  r.Check(n, [&] { p.Validate(); });
  return p;
}

std::string At(const Eigen::Vector2d& p) {
  return "(" + FormatNumber(p.x()) + ", " + FormatNumber(p.y()) + ")";
}

// Reads the 'robots', 'people' and 'movables' lists into 'spec' and checks
// them against its drawn grid: every body in the free space, no two bodies
// overlapping at the start, every leg of a person's loop and of a robot's
// path clear of walls.
void ReadEntities(const Reader& r, const YAML::Node* robots, const YAML::Node* people,
                  const YAML::Node* movables, WorldSpec* spec) {
  std::vector<EntityNodes> robot_nodes, person_nodes;
  auto list = [&](const YAML::Node* n, const std::string& key) {
    if (n != nullptr && !n->IsSequence()) r.Fail(*n, "'" + key + "' must be a list");
    if (n != nullptr && n->size() > 10000) r.Fail(*n, "'" + key + "' has more than 10000 entries");
    return n != nullptr;
  };
  if (list(robots, "robots")) {
    for (const auto& it : *robots) {
      robot_nodes.emplace_back();
      spec->robots.push_back(ReadSceneRobot(r, it, *spec, &robot_nodes.back()));
    }
  }
  for (const auto& [node, movable] : {std::pair{people, false}, std::pair{movables, true}}) {
    if (!list(node, movable ? "movables" : "people")) continue;
    for (const auto& it : *node) {
      person_nodes.emplace_back();
      spec->people.push_back(ReadPerson(r, it, movable, &person_nodes.back()));
    }
  }
  if (spec->robots.empty() && spec->people.empty()) return;
  const FreeSpace free(spec->world.grid);
  std::set<std::string> names;
  for (size_t i = 0; i < spec->robots.size(); ++i) {
    const SceneRobot& a = spec->robots[i];
    const YAML::Node& at = robot_nodes[i].start;
    const std::string who = "robot '" + a.name + "'";
    if (!names.insert(a.name).second)
      r.Fail(robot_nodes[i].entry, "two robots are named '" + a.name + "'");
    if (!free.DiscIsFree(a.start.translation(), a.robot.radius)) {
      r.Fail(at, who + " starts inside a wall or off the map at " + At(a.start.translation()));
    }
    for (size_t j = 0; j < i; ++j) {
      const SceneRobot& b = spec->robots[j];
      if ((a.start.translation() - b.start.translation()).norm() <=
          a.robot.radius + b.robot.radius) {
        r.Fail(at, who + " overlaps robot '" + b.name + "' at the start");
      }
    }
    Eigen::Vector2d from = a.start.translation();
    for (size_t k = 0; k < a.path.size(); ++k) {
      if (!free.SegmentIsClear(from, a.path[k], a.robot.radius)) {
        r.Fail(robot_nodes[i].entry["path"][k], who + ": the path to point " + std::to_string(k) +
                                                    " " + At(a.path[k]) + " leaves the free space");
      }
      from = a.path[k];
    }
  }
  for (size_t i = 0; i < spec->people.size(); ++i) {
    const PersonOptions& p = spec->people[i];
    const bool item = p.speed == 0 && p.waypoints.empty();
    const std::string who = (item ? "movable item '" : "person '") + p.name + "'";
    const EntityNodes& nodes = person_nodes[i];
    const Eigen::Vector2d start = p.waypoints.empty() ? p.start : p.waypoints.front();
    if (!free.DiscIsFree(start, p.radius)) {
      r.Fail(nodes.start, who + " is inside a wall or off the map at " + At(start));
    }
    for (size_t k = 0; k < p.waypoints.size(); ++k) {
      const size_t next = (k + 1) % p.waypoints.size();
      if (!free.SegmentIsClear(p.waypoints[k], p.waypoints[next], p.radius)) {
        r.Fail(nodes.entry["path"][k], who + ": the leg from waypoint " + std::to_string(k) + " " +
                                           At(p.waypoints[k]) + " to " + std::to_string(next) +
                                           " " + At(p.waypoints[next]) + " leaves the free space");
      }
    }
    for (const SceneRobot& a : spec->robots) {
      if ((a.start.translation() - start).norm() <= a.robot.radius + p.radius) {
        r.Fail(nodes.start, who + " overlaps robot '" + a.name + "' at the start");
      }
    }
  }
}

}  // namespace

WorldSpec LoadWorldFile(const std::string& path) {
  const YAML::Node root = LoadYaml(path);
  if (LooksLikeMapServer(root)) return FromMapServer(path);
  const Reader r(path);
  if (!root.IsMap()) throw InputError(path + ": not a world file (expected a mapping of keys)");
  WorldSpec spec;
  spec.source = path;
  spec.world.name = fs::path(path).stem().string();
  OccupancyGrid base;
  bool have_map = false;
  std::vector<YAML::Node> item_nodes;
  std::optional<YAML::Node> entity_nodes[3];
  r.ForEachKey(root, "world",
               {{"name", [&](const YAML::Node& v) { spec.world.name = r.String(v, "name"); }},
                {"description", [&](const YAML::Node& v) { r.String(v, "description"); }},
                {"map",
                 [&](const YAML::Node& v) {
                   base = ReadMap(r, v);
                   have_map = true;
                 }},
                {"items",
                 [&](const YAML::Node& v) {
                   if (!v.IsSequence()) r.Fail(v, "'items' must be a list");
                   for (const auto& it : v) {
                     spec.world.items.push_back(ReadItem(r, it));
                     item_nodes.push_back(it);
                   }
                 }},
                {"rooms",
                 [&](const YAML::Node& v) {
                   if (!v.IsSequence()) r.Fail(v, "'rooms' must be a list");
                   for (const auto& it : v) spec.world.rooms.push_back(ReadRoom(r, it));
                 }},
                {"laser", [&](const YAML::Node& v) { spec.laser = ReadLaser(r, v); }},
                {"robot", [&](const YAML::Node& v) { spec.robot = ReadRobot(r, v); }},
                {"robots", [&](const YAML::Node& v) { entity_nodes[0] = v; }},
                {"people", [&](const YAML::Node& v) { entity_nodes[1] = v; }},
                {"movables", [&](const YAML::Node& v) { entity_nodes[2] = v; }}});
  if (!have_map) throw InputError(path + ": missing key 'map'");
  // An item that does not touch the map is a typo (a pose in cm, a sign),
  // not an obstacle.
  for (size_t i = 0; i < spec.world.items.size(); ++i) {
    const Item& item = spec.world.items[i];
    const double reach = item.shape == Item::Shape::kCircle ? item.radius : 0.5 * item.size.norm();
    const Eigen::Vector2d g = base.MapToGrid(item.pose.translation());
    const double w = base.width() * base.resolution(), h = base.height() * base.resolution();
    if (g.x() + reach < 0 || g.y() + reach < 0 || g.x() - reach > w || g.y() - reach > h) {
      r.Fail(item_nodes[i], "item '" + item.name + "' at (" + FormatNumber(item.pose.x) + ", " +
                                FormatNumber(item.pose.y) + ") m lies outside the map (" +
                                FormatNumber(w) + " x " + FormatNumber(h) + " m)");
    }
  }
  spec.world.grid = DrawItems(base, spec.world.items);
  auto entity = [&](int i) { return entity_nodes[i] ? &*entity_nodes[i] : nullptr; };
  ReadEntities(r, entity(0), entity(1), entity(2), &spec);
  return spec;
}

fs::path WorldsDirectory() {
  if (const char* env = std::getenv("ANNLOC_WORLDS_DIR"); env != nullptr && *env != '\0') {
    const fs::path dir(env);
    if (!fs::is_directory(dir)) {
      throw InputError("ANNLOC_WORLDS_DIR='" + dir.string() + "' is not a directory");
    }
    return dir;
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    // build/<preset>/apps/annloc, build/<preset>/src/annloc/io/io_test, an
    // installed bin/annloc: walk up looking for worlds/ or share/annloc/worlds.
    for (fs::path dir = exe.parent_path(); !dir.empty(); dir = dir.parent_path()) {
      if (IsExecutableWorldsDir(dir / "worlds")) return dir / "worlds";
      if (IsExecutableWorldsDir(dir / "share/annloc/worlds")) return dir / "share/annloc/worlds";
      if (dir == dir.root_path()) break;
    }
  }
  const fs::path source = fs::path(ANNLOC_SOURCE_DIR) / "worlds";
  if (fs::is_directory(source)) return source;
  throw InputError("cannot find the built-in worlds; set ANNLOC_WORLDS_DIR");
}

std::vector<std::string> BuiltinWorldNames() {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(WorldsDirectory())) {
    if (e.is_regular_file() && e.path().extension() == ".yaml") {
      names.push_back(e.path().stem().string());
    }
  }
  std::sort(names.begin(), names.end());
  return names;
}

WorldSpec LoadWorld(const std::string& name_or_path) {
  Require(!name_or_path.empty(), "empty world name");
  const bool looks_like_path = name_or_path.find('/') != std::string::npos ||
                               name_or_path.ends_with(".yaml") || name_or_path.ends_with(".yml");
  if (looks_like_path || (fs::exists(name_or_path) && !fs::is_directory(name_or_path))) {
    if (!fs::exists(name_or_path)) {
      throw InputError("world file '" + name_or_path + "' does not exist");
    }
    return LoadWorldFile(name_or_path);
  }
  const fs::path file = WorldsDirectory() / (name_or_path + ".yaml");
  if (!fs::exists(file)) {
    std::string valid;
    for (const std::string& n : BuiltinWorldNames()) valid += (valid.empty() ? "" : ", ") + n;
    throw InputError("unknown world '" + name_or_path + "' (built-in: " + valid +
                     "; or give a path to a world or map_server .yaml)");
  }
  WorldSpec spec = LoadWorldFile(file.string());
  spec.source = name_or_path;
  return spec;
}

LaserOptions ApplyLaserOverrides(const LaserOptions& base, const LaserOverrides& o) {
  LaserOptions laser = base;
  if (o.preset) {
    laser = LaserPreset(*o.preset);
    laser.mount = base.mount;
  }
  if (o.fov_deg) laser.fov = DegToRad(*o.fov_deg);
  if (o.beams) laser.beams = *o.beams;
  if (o.min_range) laser.min_range = *o.min_range;
  if (o.max_range) laser.max_range = *o.max_range;
  if (o.noise) laser.range_noise_stddev = *o.noise;
  if (o.dropout) laser.dropout_probability = *o.dropout;
  laser.Validate();
  return laser;
}

}  // namespace annloc::io
