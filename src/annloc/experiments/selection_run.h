#ifndef ANNLOC_EXPERIMENTS_SELECTION_RUN_H_
#define ANNLOC_EXPERIMENTS_SELECTION_RUN_H_

// Running the model-selection grids of learned/selection.h into an output
// directory: resumable, shardable, rendered as the thesis' tables.
//
// Files (all written atomically with io::AtomicFile / io::WriteJsonFile):
//
//   OUT/plan.json            the grid: settings, problems, cells (no results)
//   OUT/cells/<id>.json      one per finished cell; a rerun skips every cell
//                            whose file is valid for the same settings and
//                            data (fingerprint), so a killed run resumes
//                            without losing finished cells
//   OUT/selection.json       every cell of the plan (missing ones marked
//                            "missing"), the best cells, the skipped functions
//   OUT/selection.md         the tables in the thesis' layout
//   OUT/figures/*.png        heatmaps (gnuplot) with the best cell outlined
//
// The results do not depend on threads, sharding, resuming or merging.
// Sharding: shard I/N computes only the cells whose index (in the plan's
// fixed order) satisfies index % N == I - 1; MergeSelection() joins the cell
// files of several output directories and renders the complete grid.

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "annloc/io/plot.h"
#include "annloc/io/report.h"
#include "annloc/learned/selection.h"
#include "nlohmann/json.hpp"

namespace annloc {

struct SelectionRunOptions {
  int threads = 1;      // worker threads over cells, [1, 256]
  int shard_index = 1;  // this run's shard, [1, shard_count]
  int shard_count = 1;  // [1, 1000000]
  // Compute at most this many cells in this run, then stop as if killed
  // (-1 = no limit); for tests of resuming.
  long max_cells = -1;
  bool progress = true;  // progress line on a terminal (silent when piped)
  bool render = true;    // write selection.json/.md and figures afterwards
};

// Parses "I/N" (1 <= I <= N). Throws InputError "shard 'text': ...".
void ParseShard(const std::string& text, int* index, int* count);

// What a render produced, for the experiment's report.
struct SelectionSummary {
  nlohmann::json selection;  // the content of selection.json
  bool complete = false;     // no cell missing
  long cells_total = 0, cells_done = 0;
  long cells_computed = 0;          // trained in this run (RunSelection only)
  long cells_skipped_existing = 0;  // valid files found (RunSelection only)
  double compute_seconds = 0.0;     // wall time of the training phase
  std::vector<io::ReportTable> tables;
  // (figure files, caption)
  std::vector<std::pair<io::FigureFiles, std::string>> figures;
};

// Writes plan.json, trains every missing cell of this shard in parallel
// (each cell written to OUT/cells/<id>.json as soon as it is done), then
// renders. 'problems' must be those the plan was made from. Throws
// InputError for bad run options or unwritable files; an exception in a
// cell stops the run after the running cells finish (finished cells stay).
SelectionSummary RunSelection(const SelectionPlan& plan,
                              const std::vector<SelectionProblem>& problems,
                              const SelectionRunOptions& run, const std::filesystem::path& out_dir);

// Reads OUT/cells for the plan's cells and writes selection.json,
// selection.md and the heatmaps (figures/). Missing cells are marked.
SelectionSummary RenderSelection(const SelectionPlan& plan, const std::filesystem::path& out_dir);

// Joins the shards in 'dirs' (each with plan.json and cells/): their plans
// must be identical (InputError otherwise, naming the directory); every
// valid cell file is copied to OUT/cells, plan.json written, and the result
// rendered into 'out_dir' (which may be one of 'dirs').
SelectionSummary MergeSelection(const std::vector<std::filesystem::path>& dirs,
                                const std::filesystem::path& out_dir);
}  // namespace annloc

#endif  // ANNLOC_EXPERIMENTS_SELECTION_RUN_H_
