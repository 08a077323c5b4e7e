#ifndef ANNLOC_EXPERIMENTS_SELECTION_EXPERIMENT_H_
#define ANNLOC_EXPERIMENTS_SELECTION_EXPERIMENT_H_

// The `selection` experiment: the thesis' Appendix A grids (see learned/selection.h)
// on the datasets of the coordinate experiments, or on FANN .data files.
//
//   annloc experiment selection -o OUT --problems rotation-vacant,line
//       --methods rprop,quickprop --activations all --epochs 2000 --seeds 3
//       --threads 2 --shard 2/8
//   annloc experiment selection --merge OUT1 OUT2 -o OUT
//
// The CLI's flags --problems, --data, --methods, --activations, --epochs,
// --seeds, --shard and --merge set the config keys of the same names (which
// --config FILE and --set key=value reach too).
//
// Config keys (lists may also be given as one comma-separated string):
//   problems     built-in problems (default: all three; none when 'data' is
//                given): rotation-vacant, rotation-items, line
//   data         FANN .data files; each is a problem named after the file
//                stem; every 4th row (rows 3, 7, ...) is its test set
//   methods      training methods of grid 1 (default all: incremental,
//                batch, rprop, quickprop, sarprop, irprop-, irprop+, adam)
//   activations  functions of grid 2 (default all trainable but SOFTMAX)
//   epochs       per training (default 2000; quick 200)
//   seeds        seeds per cell, medians reported (default 3; quick 1)
//   hidden       hidden neurons (default 16): networks inputs-16-outputs
//   shard        "I/N": only cells with index % N == I-1 (default "1/1")
//   merge        shard output directories to join into OUT (no training)
//   max_cells    stop after training this many cells (-1: all; for tests)
//   beams, rotation_headings, line_points, line_headings: problem sizes
//
// The built-in problems (laser reduced to 36 beams over 360 deg, 8 m, the
// worlds' noise; inputs scaled to [-1, 1] as in scan_net.h):
//   rotation-vacant  world 'arena', robot at (3.53, 5.47) m, 240 headings 1.5
//                    deg apart; target (sin, cos) of the heading; every 4th
//                    heading is test: 180 train / 60 test; net 36-16-2
//   rotation-items   the same in 'arena-items'; 36-16-2
//   line             world 'arena', 40 points along the x axis through the
//                    most open point, 8 headings each; target x in [-1, 1];
//                    every 4th point (all its headings) is test: 240 train /
//                    80 test; net 36-16-1
// The point of the rotation problems is off the arena's centre so that the
// vacant arena's view does not repeat every 90 degrees.
//
// Quick mode (<= 20 s): all three problems with 72 headings (rotation) and
// 16 points x 4 headings (line), 200 epochs, 1 seed, every training method,
// and the activation subset LINEAR, SIGMOID, SIGMOID_SYMMETRIC, GAUSSIAN,
// ELLIOT_SYMMETRIC, SIN_SYMMETRIC, RELU (7 x 7).

#include <filesystem>
#include <string>
#include <vector>

#include "annloc/experiments/experiment.h"
#include "annloc/experiments/selection_run.h"

namespace annloc {

// Sizes of the built-in problems.
struct SelectionProblemSizes {
  int beams = 36;               // laser beams over 360 deg, [1, 3600]
  int rotation_headings = 240;  // headings per rotation problem, [4, 100000]
  int line_points = 40;         // points on the line, [4, 100000]
  int line_headings = 8;        // headings per line point, [1, 3600]
};

// "rotation-vacant", "rotation-items", "line".
std::vector<std::string> SelectionProblemNames();

// Collects and encodes the named built-in problems (InputError listing the
// valid names for an unknown one). Laser noise from 'seed'.
std::vector<SelectionProblem> BuildSelectionProblems(const std::vector<std::string>& names,
                                                     const SelectionProblemSizes& sizes,
                                                     uint64_t seed);

// A problem from a FANN .data file: rows 3, 7, 11, ... (0-based) are the
// test set, the others the training set (>= 4 rows needed). The name is the
// file stem in lower case, other characters than [a-z0-9_-] replaced by '-'.
SelectionProblem SelectionProblemFromFannData(const std::filesystem::path& path);

// The experiment function (registered as "selection").
ExperimentResult RunSelectionExperiment(const ExperimentContext& ctx);
void RegisterSelection();

}  // namespace annloc

#endif  // ANNLOC_EXPERIMENTS_SELECTION_EXPERIMENT_H_
