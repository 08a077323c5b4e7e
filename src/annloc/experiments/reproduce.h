#ifndef ANNLOC_EXPERIMENTS_REPRODUCE_H_
#define ANNLOC_EXPERIMENTS_REPRODUCE_H_

// `annloc reproduce`: runs every registered experiment (or a chosen subset)
// into OUT/<name>/ and writes one report, OUT/report/index.html and
// OUT/report/report.md, with every figure (linked relatively, so the OUT
// tree can be moved as a whole), every table, every metric against its
// target, the seeds and the wall time per experiment.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "annloc/experiments/experiment.h"
#include "yaml-cpp/yaml.h"

namespace annloc {

struct ReproduceOptions {
  std::filesystem::path out_dir = "out";
  bool quick = false;  // every experiment's quick mode
  uint64_t seed = 1;   // the same seed is given to every experiment
  // Experiments to run, in this order; empty = all, in registration order.
  // Unknown names are an InputError (listing the valid ones).
  std::vector<std::string> only;
  int threads = 1;  // >= 1
  // Optional configs, keyed by experiment name ({rotation: {epochs: 50}}).
  // A key that is not a selected experiment is an InputError (with line).
  YAML::Node config;
  std::string config_source = "config";
  // World for every experiment; empty = each experiment's default.
  std::string world;
};

struct ReproduceSummary {
  std::vector<ExperimentRun> runs;  // one per experiment, failed ones included
  int failed = 0;                   // runs with a non-empty error
  int targets_met = 0;
  int targets_total = 0;
  std::filesystem::path report_md;
  std::filesystem::path report_html;
};

// Runs the experiments one after the other. An experiment that throws is
// recorded as failed (its error is in the report) and the others still run.
// Shows a progress line on a terminal, nothing when stderr is piped.
// Throws InputError for bad options (before running anything).
ReproduceSummary Reproduce(const ReproduceOptions& options);

}  // namespace annloc

#endif  // ANNLOC_EXPERIMENTS_REPRODUCE_H_
