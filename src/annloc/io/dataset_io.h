#ifndef ANNLOC_IO_DATASET_IO_H_
#define ANNLOC_IO_DATASET_IO_H_

// annloc scan datasets (sim/dataset.h) on disk.
//
// Format "annloc-dataset 1": UTF-8 text, gzip-compressed by default (read
// either way; detected by the gzip magic bytes, not the extension):
//
//   annloc-dataset 1
//   {"world_source": "arena-items", "seed": 1, "laser": {...}, ...}
//   x y theta room door r_0 r_1 ... r_{n-1}
//   ...
//
// Line 2 is the metadata (DatasetMeta) as one line of JSON: world_source,
// seed, robot_radius, laser {fov, beams, min_range, max_range, mount [x, y,
// theta], range_noise_stddev, dropout_probability} (radians, metres),
// spec {pattern, margin, laser_noise, rotation {...}, line {...}, grid
// {...}, rooms {...}, random {...}} (the CollectionSpec; NaN as null),
// room_names, world_min, world_max, and samples (the count) and beams.
// Then one sample per line: the true pose (m, m, rad), the room index
// (-1: none), the door flag (0/1) and the n = laser.beams ranges (m).
// Numbers are the shortest decimal that reads back to the same double /
// float (std::to_chars), so a dataset round-trips exactly and the same
// dataset always gives the same bytes.

#include <filesystem>
#include <string>

#include "annloc/nn/train_data.h"
#include "annloc/sim/dataset.h"

namespace annloc::io {

// Writes 'data' atomically (io::AtomicFile); gzip-compressed unless
// 'compress' is false.
void WriteDataset(const std::filesystem::path& path, const Dataset& data, bool compress = true);
// Reads a dataset; throws InputError "file:line: message" for bad input
// (unknown version, bad JSON, wrong number of ranges, bad room index, ...).
Dataset ReadDataset(const std::filesystem::path& path);

std::string FormatDataset(const Dataset& data);
Dataset ParseDataset(const std::string& text, const std::string& origin);

// What a network learns from a dataset (the thesis' experiments):
//   heading   1 output: theta / pi in [-1, 1)            (rotation, 4.1.1)
//   sincos    2 outputs: sin theta, cos theta             (no wrap-around)
//   x         1 output: x scaled to [-1, 1] over the world's bounding box
//   xy        2 outputs: x, y scaled likewise              (2-D, 4.1.3)
//   pose      4 outputs: x, y scaled, sin theta, cos theta
//   room      one output per room (DatasetMeta::room_names), 1 for the
//             sample's room and -1 (or 0 with ScanScale::kUnit) for the
//             others; samples outside every room are skipped (4.2)
enum class FannTarget { kHeading, kSinCos, kX, kXY, kPose, kRoom };

FannTarget ParseFannTarget(const std::string& name);
std::string FannTargetName(FannTarget target);
// Number of outputs of 'target' for a dataset with 'meta'.
int FannTargetWidth(const DatasetMeta& meta, FannTarget target);

struct FannExportOptions {
  FannTarget target = FannTarget::kHeading;
  // Inputs: NormalizeScan(ranges, laser.max_range, scale) (sim/dataset.h);
  // the scale also picks the low value of the room one-hot (-1 or 0).
  ScanScale scale = ScanScale::kSymmetric;
};

// Inputs and targets of every sample (see above).
nn::TrainData MakeTrainData(const Dataset& data, const FannExportOptions& options);
// Writes them as a FANN .data file (io/fann_data_io.h).
void ExportFannData(const std::filesystem::path& path, const Dataset& data,
                    const FannExportOptions& options);

}  // namespace annloc::io

#endif  // ANNLOC_IO_DATASET_IO_H_
