#include "annloc/io/dataset_io.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <string_view>

#include "annloc/common/error.h"
#include "annloc/io/atomic_file.h"
#include "annloc/io/carmen.h"
#include "annloc/io/fann_data_io.h"
#include "nlohmann/json.hpp"

namespace annloc::io {
namespace {

using nlohmann::json;

constexpr const char* kMagic = "annloc-dataset 1";

json Num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

double GetNum(const json& j, const char* key, double fallback) {
  if (!j.contains(key)) return fallback;
  const json& v = j.at(key);
  if (v.is_null()) return std::numeric_limits<double>::quiet_NaN();
  if (!v.is_number()) throw InputError(std::string("'") + key + "' must be a number");
  return v.get<double>();
}

int GetInt(const json& j, const char* key, int fallback) {
  if (!j.contains(key)) return fallback;
  const json& v = j.at(key);
  if (!v.is_number_integer()) throw InputError(std::string("'") + key + "' must be an integer");
  return v.get<int>();
}

json PoseJson(const Pose2D& p) { return json::array({p.x, p.y, p.theta}); }
Pose2D JsonPose(const json& j) {
  if (!j.is_array() || j.size() != 3) throw InputError("a pose must be [x, y, theta]");
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}
json VecJson(const Eigen::Vector2d& v) { return json::array({v.x(), v.y()}); }
Eigen::Vector2d JsonVec(const json& j) {
  if (!j.is_array() || j.size() != 2) throw InputError("a point must be [x, y]");
  return {j[0].get<double>(), j[1].get<double>()};
}

json MetaJson(const Dataset& d) {
  const DatasetMeta& m = d.meta;
  const CollectionSpec& s = m.spec;
  json points = json::array();
  for (const auto& p : s.rotation.points) points.push_back(VecJson(p));
  json j;
  j["world_source"] = m.world_source;
  j["seed"] = m.seed;
  j["robot_radius"] = m.robot_radius;
  j["laser"] = {{"fov", m.laser.fov},
                {"beams", m.laser.beams},
                {"min_range", m.laser.min_range},
                {"max_range", m.laser.max_range},
                {"mount", PoseJson(m.laser.mount)},
                {"range_noise_stddev", m.laser.range_noise_stddev},
                {"dropout_probability", m.laser.dropout_probability}};
  j["spec"] = {{"pattern", s.pattern},
               {"margin", s.margin},
               {"laser_noise", s.laser_noise},
               {"rotation",
                {{"points", points},
                 {"headings", s.rotation.headings},
                 {"heading_offset", s.rotation.heading_offset},
                 {"repeats", s.rotation.repeats}}},
               {"line",
                {{"points", s.line.points},
                 {"headings", s.line.headings},
                 {"heading_offset", s.line.heading_offset},
                 {"y", Num(s.line.y)},
                 {"x_min", Num(s.line.x_min)},
                 {"x_max", Num(s.line.x_max)}}},
               {"grid",
                {{"spacing", s.grid.spacing},
                 {"headings", s.grid.headings},
                 {"heading_offset", s.grid.heading_offset},
                 {"jitter", s.grid.jitter},
                 {"random_heading_offset", s.grid.random_heading_offset}}},
               {"rooms", {{"per_room", s.rooms.per_room}, {"headings", s.rooms.headings}}},
               {"random", {{"count", s.random.count}}}};
  j["room_names"] = m.room_names;
  j["world_min"] = VecJson(m.world_min);
  j["world_max"] = VecJson(m.world_max);
  j["samples"] = d.samples.size();
  j["beams"] = m.laser.beams;
  return j;
}

DatasetMeta JsonMeta(const json& j) {
  DatasetMeta m;
  m.world_source = j.at("world_source").get<std::string>();
  m.seed = j.at("seed").get<uint64_t>();
  m.robot_radius = GetNum(j, "robot_radius", m.robot_radius);
  const json& l = j.at("laser");
  m.laser.fov = GetNum(l, "fov", m.laser.fov);
  m.laser.beams = GetInt(l, "beams", m.laser.beams);
  m.laser.min_range = GetNum(l, "min_range", m.laser.min_range);
  m.laser.max_range = GetNum(l, "max_range", m.laser.max_range);
  if (l.contains("mount")) m.laser.mount = JsonPose(l.at("mount"));
  m.laser.range_noise_stddev = GetNum(l, "range_noise_stddev", m.laser.range_noise_stddev);
  m.laser.dropout_probability = GetNum(l, "dropout_probability", m.laser.dropout_probability);
  m.laser.Validate();
  const json& s = j.at("spec");
  CollectionSpec& c = m.spec;
  c.pattern = s.at("pattern").get<std::string>();
  c.margin = GetNum(s, "margin", c.margin);
  c.laser_noise = s.value("laser_noise", c.laser_noise);
  if (s.contains("rotation")) {
    const json& r = s.at("rotation");
    if (r.contains("points")) {
      for (const json& p : r.at("points")) c.rotation.points.push_back(JsonVec(p));
    }
    c.rotation.headings = GetInt(r, "headings", c.rotation.headings);
    c.rotation.heading_offset = GetNum(r, "heading_offset", c.rotation.heading_offset);
    c.rotation.repeats = GetInt(r, "repeats", c.rotation.repeats);
  }
  if (s.contains("line")) {
    const json& r = s.at("line");
    c.line.points = GetInt(r, "points", c.line.points);
    c.line.headings = GetInt(r, "headings", c.line.headings);
    c.line.heading_offset = GetNum(r, "heading_offset", c.line.heading_offset);
    c.line.y = GetNum(r, "y", c.line.y);
    c.line.x_min = GetNum(r, "x_min", c.line.x_min);
    c.line.x_max = GetNum(r, "x_max", c.line.x_max);
  }
  if (s.contains("grid")) {
    const json& r = s.at("grid");
    c.grid.spacing = GetNum(r, "spacing", c.grid.spacing);
    c.grid.headings = GetInt(r, "headings", c.grid.headings);
    c.grid.heading_offset = GetNum(r, "heading_offset", c.grid.heading_offset);
    c.grid.jitter = GetNum(r, "jitter", c.grid.jitter);
    c.grid.random_heading_offset = r.value("random_heading_offset", false);
  }
  if (s.contains("rooms")) {
    const json& r = s.at("rooms");
    c.rooms.per_room = GetInt(r, "per_room", c.rooms.per_room);
    c.rooms.headings = GetInt(r, "headings", c.rooms.headings);
  }
  if (s.contains("random")) c.random.count = GetInt(s.at("random"), "count", c.random.count);
  c.Validate();
  if (j.contains("room_names")) m.room_names = j.at("room_names").get<std::vector<std::string>>();
  if (j.contains("world_min")) m.world_min = JsonVec(j.at("world_min"));
  if (j.contains("world_max")) m.world_max = JsonVec(j.at("world_max"));
  return m;
}

template <typename T>
void AppendShortest(std::string* out, T v) {
  char buf[64];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof(buf), v);
  out->append(buf, ec == std::errc() ? ptr : buf);
}

template <typename T>
bool ParseNumber(std::string_view s, T* v) {
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), *v);
  return ec == std::errc() && ptr == s.data() + s.size() && !s.empty();
}

}  // namespace

std::string FormatDataset(const Dataset& data) {
  std::string out = kMagic;
  out += '\n';
  out += MetaJson(data).dump();
  out += '\n';
  for (const Sample& s : data.samples) {
    AppendShortest(&out, s.pose.x);
    out += ' ';
    AppendShortest(&out, s.pose.y);
    out += ' ';
    AppendShortest(&out, s.pose.theta);
    out += ' ';
    AppendShortest(&out, s.room);
    out += s.door ? " 1" : " 0";
    for (float r : s.ranges) {
      out += ' ';
      AppendShortest(&out, r);
    }
    out += '\n';
  }
  return out;
}

Dataset ParseDataset(const std::string& text, const std::string& origin) {
  Dataset data;
  size_t pos = 0;
  int line_no = 0;
  auto next_line = [&](std::string_view* line) {
    if (pos >= text.size()) return false;
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    *line = std::string_view(text.data() + pos, end - pos);
    if (!line->empty() && line->back() == '\r') line->remove_suffix(1);
    pos = end + 1;
    ++line_no;
    return true;
  };
  auto fail = [&](const std::string& message) {
    throw InputError(origin + ":" + std::to_string(line_no) + ": " + message);
  };
  std::string_view line;
  if (!next_line(&line) || line != kMagic) {
    fail("not an annloc dataset (expected '" + std::string(kMagic) + "')");
  }
  if (!next_line(&line)) fail("missing the metadata line");
  size_t declared = 0;
  try {
    const json j = json::parse(line);
    data.meta = JsonMeta(j);
    declared = j.value("samples", size_t{0});
  } catch (const json::exception& e) {
    fail(std::string("bad metadata: ") + e.what());
  } catch (const InputError& e) {
    fail(std::string("bad metadata: ") + e.what());
  }
  const int beams = data.meta.laser.beams;
  const int rooms = static_cast<int>(data.meta.room_names.size());
  // Each sample takes at least two bytes of text, whatever the header claims.
  data.samples.reserve(std::min(declared, (text.size() - pos) / 2 + 1));
  std::vector<std::string_view> tokens;
  while (next_line(&line)) {
    if (line.empty()) continue;
    tokens.clear();
    size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
      const size_t start = i;
      while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
      if (i > start) tokens.push_back(line.substr(start, i - start));
    }
    if (tokens.size() != static_cast<size_t>(beams) + 5) {
      fail("expected " + std::to_string(beams + 5) + " values (pose, room, door, " +
           std::to_string(beams) + " ranges), found " + std::to_string(tokens.size()));
    }
    Sample s;
    if (!ParseNumber(tokens[0], &s.pose.x) || !ParseNumber(tokens[1], &s.pose.y) ||
        !ParseNumber(tokens[2], &s.pose.theta) || !s.pose.IsFinite()) {
      fail("bad pose");
    }
    if (!ParseNumber(tokens[3], &s.room) || s.room < -1 || s.room >= rooms) {
      fail("bad room index '" + std::string(tokens[3]) + "' (" + std::to_string(rooms) + " rooms)");
    }
    int door = 0;
    if (!ParseNumber(tokens[4], &door) || (door != 0 && door != 1)) fail("bad door flag");
    s.door = door == 1;
    s.ranges.resize(beams);
    for (int b = 0; b < beams; ++b) {
      float r = 0;
      if (!ParseNumber(tokens[5 + b], &r) || !std::isfinite(r) || r < 0) {
        fail("bad range '" + std::string(tokens[5 + b]) + "'");
      }
      s.ranges[b] = r;
    }
    data.samples.push_back(std::move(s));
  }
  if (declared != 0 && declared != data.samples.size()) {
    fail("the metadata declares " + std::to_string(declared) + " samples, found " +
         std::to_string(data.samples.size()));
  }
  return data;
}

void WriteDataset(const std::filesystem::path& path, const Dataset& data, bool compress) {
  const std::string text = FormatDataset(data);
  WriteFileAtomic(path, compress ? GzipCompress(text, 6) : text);
}

Dataset ReadDataset(const std::filesystem::path& path) {
  return ParseDataset(ReadMaybeGzipped(path), path.string());
}

FannTarget ParseFannTarget(const std::string& name) {
  if (name == "heading") return FannTarget::kHeading;
  if (name == "sincos") return FannTarget::kSinCos;
  if (name == "x") return FannTarget::kX;
  if (name == "xy") return FannTarget::kXY;
  if (name == "pose") return FannTarget::kPose;
  if (name == "room") return FannTarget::kRoom;
  throw InputError("unknown target '" + name + "' (valid: heading, sincos, x, xy, pose, room)");
}

std::string FannTargetName(FannTarget target) {
  switch (target) {
    case FannTarget::kHeading:
      return "heading";
    case FannTarget::kSinCos:
      return "sincos";
    case FannTarget::kX:
      return "x";
    case FannTarget::kXY:
      return "xy";
    case FannTarget::kPose:
      return "pose";
    case FannTarget::kRoom:
      return "room";
  }
  return "?";
}

int FannTargetWidth(const DatasetMeta& meta, FannTarget target) {
  switch (target) {
    case FannTarget::kHeading:
      return 1;
    case FannTarget::kSinCos:
      return 2;
    case FannTarget::kX:
      return 1;
    case FannTarget::kXY:
      return 2;
    case FannTarget::kPose:
      return 4;
    case FannTarget::kRoom:
      return static_cast<int>(meta.room_names.size());
  }
  return 0;
}

nn::TrainData MakeTrainData(const Dataset& data, const FannExportOptions& options) {
  const DatasetMeta& m = data.meta;
  const int width = FannTargetWidth(m, options.target);
  Require(width > 0, "export: target 'room' needs a dataset with rooms");
  const Eigen::Vector2d lo = m.world_min, span = m.world_max - m.world_min;
  const bool need_box = options.target == FannTarget::kX || options.target == FannTarget::kXY ||
                        options.target == FannTarget::kPose;
  Require(!need_box || (span.x() > 0 && span.y() > 0),
          "export: the dataset has no world bounding box");
  auto scaled = [&](double v, int axis) {
    return static_cast<float>(2.0 * (v - lo[axis]) / span[axis] - 1.0);
  };
  const float low = options.scale == ScanScale::kSymmetric ? -1.0f : 0.0f;
  nn::TrainData out;
  out.num_inputs = m.laser.beams;
  out.num_outputs = width;
  std::vector<float> in(m.laser.beams), target(width);
  for (const Sample& s : data.samples) {
    const double th = s.pose.theta;
    switch (options.target) {
      case FannTarget::kHeading:
        target[0] = static_cast<float>(NormalizeAngle(th) / kPi);
        break;
      case FannTarget::kSinCos:
        target = {static_cast<float>(std::sin(th)), static_cast<float>(std::cos(th))};
        break;
      case FannTarget::kX:
        target[0] = scaled(s.pose.x, 0);
        break;
      case FannTarget::kXY:
        target = {scaled(s.pose.x, 0), scaled(s.pose.y, 1)};
        break;
      case FannTarget::kPose:
        target = {scaled(s.pose.x, 0), scaled(s.pose.y, 1), static_cast<float>(std::sin(th)),
                  static_cast<float>(std::cos(th))};
        break;
      case FannTarget::kRoom:
        if (s.room < 0) continue;
        std::fill(target.begin(), target.end(), low);
        target[s.room] = 1.0f;
        break;
    }
    NormalizeScan(s.ranges, m.laser.max_range, in, options.scale);
    out.Add(in, target);
  }
  return out;
}

void ExportFannData(const std::filesystem::path& path, const Dataset& data,
                    const FannExportOptions& options) {
  WriteFannData(path, MakeTrainData(data, options));
}

}  // namespace annloc::io
