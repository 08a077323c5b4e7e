#ifndef ANNLOC_IO_MAP_SERVER_H_
#define ANNLOC_IO_MAP_SERVER_H_

// ROS map_server maps: a YAML metadata file plus an image (PGM or PNG).
//
//   OccupancyGrid grid = io::LoadMapServer("maps/willow/map.yaml");
//   io::WriteMapServer("/tmp/copy.yaml", grid);   // copy.yaml + copy.pgm
//
// Semantics follow ROS 1 map_server (image_loader.cpp) exactly: for each
// pixel the mean of its channels c (alpha included in trinary mode, as
// map_server does), c = 255 - c when 'negate', then p = (255 - c) / 255;
// occupied if p > occupied_thresh, free if p < free_thresh, otherwise
// unknown (trinary) or, in scale mode, value 1 + 98 * (p - free) / (occ -
// free) (unknown when the pixel is fully transparent). Raw mode stores c as
// the value. Image row 0 is the top of the map (highest y). PGM samples with
// maxval != 255 (16-bit PGM included) are rescaled to [0, 255] first.

#include <string>

#include "annloc/geometry/pose2d.h"
#include "annloc/io/image.h"
#include "annloc/world/occupancy_grid.h"

namespace annloc::io {

enum class MapMode { kTrinary, kScale, kRaw };

// The keys of a map_server YAML file.
struct MapMetadata {
  // Image path as written in the YAML (relative to the YAML's folder).
  std::string image;
  // Cell size (m, > 0).
  double resolution = 0.05;
  // Pose of the lower-left pixel's corner (m, m, rad).
  Pose2D origin;
  // Dark pixels free, light pixels occupied.
  bool negate = false;
  // Occupancy probability thresholds, 0 <= free_thresh <= occupied_thresh <= 1.
  double occupied_thresh = 0.65;
  double free_thresh = 0.196;
  MapMode mode = MapMode::kTrinary;
};

// Parses the YAML only. Keys: image, resolution (required); origin
// [x, y, yaw] (default 0 0 0), negate (0/1 or bool, default 0),
// occupied_thresh (0.65), free_thresh (0.196), mode (trinary|scale|raw).
// Any other key is an error. Throws InputError "path:line: ..." naming the
// key.
MapMetadata ReadMapMetadata(const std::string& yaml_path);

// Converts an image to a grid with map_server semantics. 'name' is used in
// error messages.
OccupancyGrid ImageToGrid(const RawImage& image, const MapMetadata& meta, const std::string& name);

// Loads the YAML and its image (path relative to the YAML).
OccupancyGrid LoadMapServer(const std::string& yaml_path);

// Writes 'yaml_path' and an 8-bit PGM beside it (same stem, ".pgm") in
// trinary mode: 0 occupied, 254 free, 205 unknown, thresholds 0.65 / 0.196,
// so LoadMapServer gives back the same states, resolution and origin.
// Intermediate (scale-mode) values are not kept. Both files atomically.
void WriteMapServer(const std::string& yaml_path, const OccupancyGrid& grid);

}  // namespace annloc::io

#endif  // ANNLOC_IO_MAP_SERVER_H_
