#ifndef ANNLOC_SIM_DATASET_H_
#define ANNLOC_SIM_DATASET_H_

#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "Eigen/Core"
#include "annloc/common/random.h"
#include "annloc/geometry/pose2d.h"
#include "annloc/sensor/discs.h"
#include "annloc/sensor/laser.h"

namespace annloc {

// rotation: scans at N evenly spaced headings at given points (thesis
// section 4.1.1, Fig 4.2).
struct RotationPatternOptions {
  // Points (map frame, m). Empty: the most open point of the largest free
  // component (OpenStartPose).
  std::vector<Eigen::Vector2d> points;
  // Headings per point (>= 1), evenly spaced from heading_offset (rad).
  int headings = 36;
  double heading_offset = 0.0;
  // Repetitions of the whole pattern (>= 1): with laser noise each repeat
  // gives new readings at the same poses.
  int repeats = 1;
};

// line: points along the map x axis, N headings each (thesis 1-D + rotation,
// section 4.1.2, Fig 4.8).
struct LinePatternOptions {
  // Number of points on the line (>= 1), evenly spaced over [x_min, x_max].
  int points = 20;
  int headings = 36;
  double heading_offset = 0.0;
  // y of the line and its x extent (m). NaN: the row through the most open
  // point and the free run of that row (eroded by the robot radius).
  double y = std::numeric_limits<double>::quiet_NaN();
  double x_min = std::numeric_limits<double>::quiet_NaN();
  double x_max = std::numeric_limits<double>::quiet_NaN();
};

// grid: a 2-D lattice over the free space (thesis 2-D, section 4.1.3).
struct GridPatternOptions {
  // Lattice spacing (m, > 0); the lattice is aligned with the grid's cells.
  double spacing = 0.5;
  int headings = 8;
  double heading_offset = 0.0;
  // Uniform jitter of each point in [-jitter, jitter] per axis (m, >= 0),
  // redrawn (up to 20 times) until the pose is clear; 0: an exact lattice.
  double jitter = 0.0;
  // A random heading offset per point instead of heading_offset.
  bool random_heading_offset = false;
};

// rooms: points sampled uniformly inside each room polygon (door zones
// excluded), labelled with the room (thesis landmark recognition, 4.2).
struct RoomsPatternOptions {
  // Points per room (>= 1), headings per point (>= 1, evenly spaced from a
  // random offset, so 1 means a uniformly random heading).
  int per_room = 100;
  int headings = 1;
};

// random: uniformly distributed free poses.
struct RandomPatternOptions {
  int count = 1000;  // >= 1
};

// Simulated occlusion of training scans: people (or other robots) standing
// near the robot that the map does not show, so that a network trained on the
// scans learns to read past short, unexplained readings. Each scan gets a
// number of discs drawn uniformly from [0, max_discs], each at a uniform
// bearing and a distance uniform in [min_distance, max_distance] from the
// laser, of a radius uniform in [min_radius, max_radius]; the beams they
// cover read the disc (OccludeByDiscs), before noise. max_discs = 0 (the
// default) collects the map alone.
struct OcclusionOptions {
  // Discs per scan, at most (0 = off), [0, 100].
  int max_discs = 0;
  // Distance of a disc's centre from the laser (m), 0 < min <= max <= 100.
  double min_distance = 0.6;
  double max_distance = 4.0;
  // Disc radius (m), 0 < min <= max <= 2; 0.2-0.3 m: a person.
  double min_radius = 0.2;
  double max_radius = 0.3;

  // Throws InputError naming the bad field ("occlusion: 'max_discs' ...").
  void Validate() const;
};

// The occluders of one scan taken from 'laser_origin' (map frame, m) under
// 'options', drawn from 'rng' (1 draw, then 3 per disc). Empty when
// options.max_discs is 0, without drawing.
std::vector<Disc> RandomOccluders(const OcclusionOptions& options,
                                  const Eigen::Vector2d& laser_origin, Rng& rng);
// One occluder as RandomOccluders draws each (3 draws: bearing, distance,
// radius).
Disc RandomOccluder(const OcclusionOptions& options, const Eigen::Vector2d& laser_origin, Rng& rng);

// One of the patterns and its options; 'pattern' selects which is used.
struct CollectionSpec {
  std::string pattern = "random";  // rotation | line | grid | rooms | random
  RotationPatternOptions rotation;
  LinePatternOptions line;
  GridPatternOptions grid;
  RoomsPatternOptions rooms;
  RandomPatternOptions random;
  // Poses keep at least robot radius + margin (m, >= 0) from walls.
  double margin = 0.0;
  // Simulate the laser's noise and dropouts (LaserOptions).
  bool laser_noise = true;
  // Occluders the map does not show, drawn per scan from their own stream
  // (see Collect), so the poses and noise do not change with them.
  OcclusionOptions occlusion;

  // Throws InputError naming the bad field.
  void Validate() const;
};

// One collected scan.
struct Sample {
  // True pose of the robot (map frame, m, rad).
  Pose2D pose;
  // Ranges (m) of the laser in DatasetMeta::laser; max_range = no return.
  std::vector<float> ranges;
  // Index into DatasetMeta::room_names of the room containing the pose
  // (World::RoomAt, door zones excluded), or -1 when in none.
  int room = -1;
  // The pose lies in a door zone (World::DoorAt).
  bool door = false;
};

// Everything needed to regenerate a dataset: Collect(LoadWorld(world_source)
// with 'laser' and 'robot_radius', spec, seed) reproduces it exactly.
struct DatasetMeta {
  std::string world_source;
  LaserOptions laser;
  double robot_radius = 0.2;
  CollectionSpec spec;
  uint64_t seed = 0;
  // Names of the rooms (non-door), the class labels of Sample::room.
  std::vector<std::string> room_names;
  // Bounding box of the world's grid in the map frame (m), for normalising
  // positions.
  Eigen::Vector2d world_min{0.0, 0.0};
  Eigen::Vector2d world_max{0.0, 0.0};
};

struct Dataset {
  DatasetMeta meta;
  std::vector<Sample> samples;

  size_t size() const { return samples.size(); }
};

// How a scan is turned into network inputs.
enum class ScanScale {
  kSymmetric,  // r / max_range mapped to [-1, 1]: 2 r / max_range - 1
  kUnit,       // r / max_range in [0, 1]
};

// The network input normalisation of annloc, used for training and at run
// time alike: each range is clamped to [0, max_range] (NaN and no-return
// readings count as max_range), divided by max_range and, for kSymmetric
// (the default, matching FANN's symmetric activations), mapped to [-1, 1].
// 'out' must have ranges.size() elements. max_range > 0.
void NormalizeScan(std::span<const float> ranges, double max_range, std::span<float> out,
                   ScanScale scale = ScanScale::kSymmetric);

}  // namespace annloc

#endif  // ANNLOC_SIM_DATASET_H_
