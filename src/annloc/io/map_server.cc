#include "annloc/io/map_server.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <iomanip>
#include <set>
#include <sstream>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/io/atomic_file.h"

namespace annloc::io {
namespace {

namespace fs = std::filesystem;

std::string Where(const std::string& file, const YAML::Node& node) {
  const YAML::Mark m = node.Mark();
  if (m.line < 0) return file;
  return file + ":" + std::to_string(m.line + 1);
}

double GetDouble(const std::string& file, const std::string& key, const YAML::Node& n) {
  if (!n.IsScalar()) throw InputError(Where(file, n) + ": '" + key + "' must be a number");
  try {
    const double v = n.as<double>();
    if (!std::isfinite(v)) throw YAML::Exception(n.Mark(), "not finite");
    return v;
  } catch (const YAML::Exception&) {
    throw InputError(Where(file, n) + ": '" + key + "' must be a number, got '" + n.Scalar() + "'");
  }
}

bool GetBoolOrInt(const std::string& file, const std::string& key, const YAML::Node& n) {
  if (n.IsScalar()) {
    const std::string& s = n.Scalar();
    if (s == "0" || s == "false" || s == "False" || s == "FALSE") return false;
    if (s == "1" || s == "true" || s == "True" || s == "TRUE") return true;
  }
  throw InputError(Where(file, n) + ": '" + key + "' must be 0, 1, true or false");
}

}  // namespace

MapMetadata ReadMapMetadata(const std::string& yaml_path) {
  const std::string text = ReadFile(yaml_path);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(yaml_path + ":" + std::to_string(e.mark.line + 1) +
                     ": invalid YAML: " + e.msg);
  }
  if (!root.IsMap()) {
    throw InputError(yaml_path + ": not a map_server YAML (expected a mapping of keys)");
  }
  MapMetadata m;
  bool have_image = false, have_resolution = false;
  std::set<std::string> seen;
  for (const auto& kv : root) {
    const std::string key = kv.first.Scalar();
    if (!seen.insert(key).second) {
      throw InputError(Where(yaml_path, kv.first) + ": duplicate key '" + key + "'");
    }
    const YAML::Node& v = kv.second;
    if (key == "image") {
      if (!v.IsScalar() || v.Scalar().empty()) {
        throw InputError(Where(yaml_path, v) + ": 'image' must be a file name");
      }
      m.image = v.Scalar();
      have_image = true;
    } else if (key == "resolution") {
      m.resolution = GetDouble(yaml_path, key, v);
      if (!(m.resolution > 0)) {
        throw InputError(Where(yaml_path, v) + ": 'resolution' must be > 0 (m per pixel)");
      }
      have_resolution = true;
    } else if (key == "origin") {
      if (!v.IsSequence() || v.size() != 3) {
        throw InputError(Where(yaml_path, v) + ": 'origin' must be [x, y, yaw]");
      }
      m.origin = {GetDouble(yaml_path, "origin", v[0]), GetDouble(yaml_path, "origin", v[1]),
                  GetDouble(yaml_path, "origin", v[2])};
    } else if (key == "negate") {
      m.negate = GetBoolOrInt(yaml_path, key, v);
    } else if (key == "occupied_thresh") {
      m.occupied_thresh = GetDouble(yaml_path, key, v);
    } else if (key == "free_thresh") {
      m.free_thresh = GetDouble(yaml_path, key, v);
    } else if (key == "mode") {
      const std::string s = v.IsScalar() ? v.Scalar() : "";
      if (s == "trinary")
        m.mode = MapMode::kTrinary;
      else if (s == "scale")
        m.mode = MapMode::kScale;
      else if (s == "raw")
        m.mode = MapMode::kRaw;
      else
        throw InputError(Where(yaml_path, v) + ": 'mode' must be trinary, scale or raw");
    } else {
      throw InputError(Where(yaml_path, kv.first) + ": unknown key '" + key +
                       "' (valid: image, resolution, origin, negate, occupied_thresh, "
                       "free_thresh, mode)");
    }
  }
  if (!have_image) throw InputError(yaml_path + ": missing key 'image'");
  if (!have_resolution) throw InputError(yaml_path + ": missing key 'resolution'");
  if (!(m.free_thresh >= 0 && m.free_thresh <= m.occupied_thresh && m.occupied_thresh <= 1)) {
    throw InputError(yaml_path +
                     ": thresholds must satisfy 0 <= 'free_thresh' <= 'occupied_thresh' <= 1");
  }
  return m;
}

OccupancyGrid ImageToGrid(const RawImage& img, const MapMetadata& meta, const std::string& name) {
  Require(img.width > 0 && img.height > 0, name + ": empty image");
  OccupancyGrid grid(img.width, img.height, meta.resolution, meta.origin, CellState::kUnknown);
  const int n = img.channels;
  // map_server averages every channel in trinary mode, the colour channels
  // only otherwise (image_loader.cpp: avg_channels).
  const int avg_channels = (meta.mode == MapMode::kTrinary || !img.has_alpha()) ? n : n - 1;
  const double to_255 = 255.0 / img.max_value;
  for (int j = 0; j < img.height; ++j) {
    const int y = img.height - 1 - j;  // Row 0 of the image is the top.
    for (int i = 0; i < img.width; ++i) {
      double sum = 0;
      for (int k = 0; k < avg_channels; ++k) sum += img.Sample(i, j, k);
      double color = sum / avg_channels * to_255;
      const double alpha = img.has_alpha() ? img.Sample(i, j, n - 1) * to_255 : 255.0;
      if (meta.negate) color = 255.0 - color;
      if (meta.mode == MapMode::kRaw) {
        // The value goes straight into the int8 map (255 wraps to -1 = unknown).
        const int v = static_cast<int>(color);
        const int8_t value = static_cast<int8_t>(v > 127 ? v - 256 : v);
        CellState s = CellState::kUnknown;
        if (v <= 100) {
          const double p = v / 100.0;
          s = p > meta.occupied_thresh ? CellState::kOccupied
              : p < meta.free_thresh   ? CellState::kFree
                                       : CellState::kUnknown;
        }
        grid.Set({i, y}, s, value);
        continue;
      }
      const double occ = (255.0 - color) / 255.0;
      if (occ > meta.occupied_thresh) {
        grid.Set({i, y}, CellState::kOccupied);
      } else if (occ < meta.free_thresh) {
        grid.Set({i, y}, CellState::kFree);
      } else if (meta.mode == MapMode::kTrinary || alpha < 1.0) {
        grid.Set({i, y}, CellState::kUnknown);
      } else {
        const double ratio = (occ - meta.free_thresh) / (meta.occupied_thresh - meta.free_thresh);
        grid.Set({i, y}, CellState::kUnknown, static_cast<int8_t>(1 + 98 * ratio));
      }
    }
  }
  return grid;
}

OccupancyGrid LoadMapServer(const std::string& yaml_path) {
  const MapMetadata meta = ReadMapMetadata(yaml_path);
  fs::path image = meta.image;
  if (image.is_relative()) image = fs::path(yaml_path).parent_path() / image;
  if (!fs::exists(image)) {
    throw InputError(yaml_path + ": 'image' file '" + image.string() + "' does not exist");
  }
  return ImageToGrid(ReadImage(image.string()), meta, image.string());
}

void WriteMapServer(const std::string& yaml_path, const OccupancyGrid& grid) {
  Require(!grid.empty(), yaml_path + ": cannot write an empty map");
  const fs::path yaml(yaml_path);
  fs::path pgm = yaml;
  pgm.replace_extension(".pgm");
  const int w = grid.width(), h = grid.height();
  std::vector<uint8_t> pixels(static_cast<size_t>(w) * h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const CellState s = grid.state(x, y);
      pixels[static_cast<size_t>(h - 1 - y) * w + x] = s == CellState::kOccupied ? 0
                                                       : s == CellState::kFree   ? 254
                                                                                 : 205;
    }
  }
  std::ostringstream out;
  out.imbue(std::locale::classic());
  out << std::setprecision(17);
  out << "image: " << pgm.filename().string() << "\n"
      << "resolution: " << grid.resolution() << "\n"
      << "origin: [" << grid.origin().x << ", " << grid.origin().y << ", " << grid.origin().theta
      << "]\n"
      << "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\nmode: trinary\n";
  WritePgm(pgm.string(), w, h, pixels);
  WriteFileAtomic(yaml_path, out.str());
}

}  // namespace annloc::io
