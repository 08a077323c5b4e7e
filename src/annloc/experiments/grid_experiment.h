#ifndef ANNLOC_EXPERIMENTS_GRID_EXPERIMENT_H_
#define ANNLOC_EXPERIMENTS_GRID_EXPERIMENT_H_

// The 2-D localization experiments (Swords 2012, section 4.1.3, Figs
// 4.13-4.16) and what goes beyond them:
//
//   grid    a training lattice over the free space (N headings per point,
//           jitter), two designs side by side - one global (x, y, heading)
//           network and K responsible location networks with a region
//           classifier (responsible_nets.h) - scored on poses that are not
//           in the training set (uniform random free poses, laser noise on)
//           and live on a 2-D path (loop or lawnmower) against odometry.
//   adapt   network update at run time: train, move an item, drive with and
//           without on-line learning from reference-labelled scans
//           (adapt_experiment.cc).
//   kidnap  evidential response: the robot is teleported during a live run;
//           the confidence drops and the estimate recovers
//           (kidnap_experiment.cc).
//
// The world defaults to arena-items; --world takes any world (a bare ROS
// map_server map too): the lattice, the test poses and the path are laid
// out over its free space automatically, the lattice spacing grown until
// at most 'lattice.max_points' points fit.

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "annloc/experiments/config.h"
#include "annloc/experiments/experiment.h"
#include "annloc/experiments/live_run.h"
#include "annloc/learned/log_evaluation.h"
#include "annloc/learned/responsible_nets.h"
#include "annloc/sim/dataset.h"
#include "annloc/sim/paths.h"
#include "annloc/sim/world_spec.h"

namespace annloc {

// The training lattice (config section 'lattice').
struct LatticeOptions {
  double spacing_m = 0.5;             // lattice spacing (m, (0, 100]); grown to fit max_points
  int headings = 8;                   // headings per point, [1, 360]
  double jitter_m = 0.1;              // uniform jitter per axis (m, >= 0)
  bool random_heading_offset = true;  // a random heading offset per point
  double margin_m = 0.1;              // wall clearance beyond the robot radius (m, >= 0)
  int max_points = 600;               // [1, 1000000]
};

// Reads the 'lattice' section (quick: a coarse lattice). 'aligned': the
// networks read aligned features (a 360-degree laser), so the full lattice
// is one heading per point at 0.07 m, at most 200 000 points; otherwise two
// headings at 0.1 m, at most 40 000 points.
LatticeOptions ReadLatticeOptions(ConfigReader& section, bool quick, bool aligned = false);

// Collects the training lattice of 'spec' (laser noise on). The spacing is
// grown (x1.25 per try) until at most max_points lattice points fit; the
// spacing used is returned in *spacing_used (may be null).
Dataset CollectLattice(const WorldSpec& spec, const LatticeOptions& options, uint64_t seed,
                       double* spacing_used = nullptr);

// 'count' uniformly random free poses (random headings), laser noise on:
// poses that are not in the training set.
Dataset CollectTestPoses(const WorldSpec& spec, int count, double margin_m, uint64_t seed);

// Reads a networks section: regions, method, overlap_m, classifier_hidden,
// classifier_epochs, tie_margin, max_alternatives and
// min_alternative_probability (all read only when 'fixed_regions' is 0; else
// K = fixed_regions), then hidden, epochs, consistency_stddev_m,
// heading_augment, features (ranges | fourier | aligned), fourier_terms,
// standardize. 'defaults' gives
// the values used when a key is absent.
ResponsibleNetsOptions ReadNetsOptions(ConfigReader& section,
                                       const ResponsibleNetsOptions& defaults,
                                       int fixed_regions = 0);

// PoseErrors and EvaluateNets: learned/log_evaluation.h.

// Median microseconds of one ResponsibleNets::Estimate over 'test' scans.
double EstimateMicros(const ResponsibleNets& nets, const Dataset& test, int calls = 2000);

// The lattice on the map, coloured by region, with the test poses (thesis
// Fig 4.13); returns the figure.
FigureRef WriteLatticeFigure(const World& world, const Dataset& lattice, const RegionSplit& split,
                             const Dataset* test, const std::filesystem::path& png,
                             const std::string& caption);

// One scan of a simulated drive.
struct ScanStep {
  double time = 0.0;  // s
  Pose2D truth;       // map frame
  Pose2D odometry;    // odometry pose (starts at the true start)
  std::vector<float> ranges;
};
// Drives the named path (laser and odometry noise of the world on) and keeps
// the steps that carry a scan.
std::vector<ScanStep> DriveScans(const WorldSpec& spec, const std::string& path, double duration_s,
                                 uint64_t seed, const PathOptions& path_options = {});

// Estimates every scan in order, each with the previous estimate moved by
// the odometry as the prediction (none for the first). With a learner, each
// scan is learnt (labelled with its truth) after it was estimated, every
// 'learn_every' scans (>= 1), from scan index 'learn_from' on.
std::vector<ResponsibleEstimate> TrackScans(const ResponsibleNets& nets,
                                            const std::vector<ScanStep>& steps,
                                            OnlineLearner* learner = nullptr, int learn_every = 1,
                                            size_t learn_from = 0);

// A LiveTrace of the steps with one named estimate series per entry (for
// SummarizeLive, WriteLiveCsv and WriteLiveFigures).
LiveTrace MakeTrace(
    const std::string& world, const std::string& path, const std::vector<ScanStep>& steps,
    const std::vector<std::pair<std::string, const std::vector<ResponsibleEstimate>*>>& series);

// A copy of 'spec' with item 'index' moved by 'shift' (m): its old cells
// cleared, the item drawn at the new pose (adapt_experiment.cc). Assumes the
// item does not overlap walls. Throws InputError for a bad index.
WorldSpec MoveItem(const WorldSpec& spec, size_t index, const Eigen::Vector2d& shift);

ExperimentResult RunGrid(const ExperimentContext& ctx);
ExperimentResult RunAdapt(const ExperimentContext& ctx);   // adapt_experiment.cc
ExperimentResult RunKidnap(const ExperimentContext& ctx);  // kidnap_experiment.cc

// Registers grid, adapt and kidnap.
void RegisterGrid();

}  // namespace annloc

#endif  // ANNLOC_EXPERIMENTS_GRID_EXPERIMENT_H_
