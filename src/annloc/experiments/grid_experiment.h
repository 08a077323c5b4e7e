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
#include "annloc/learned/scan_sets.h"
#include "annloc/sim/dataset.h"
#include "annloc/sim/paths.h"
#include "annloc/sim/world_spec.h"

namespace annloc {

// Reads the 'lattice' section into LatticeOptions (learned/scan_sets.h);
// quick: a coarse lattice. 'aligned': the networks read aligned features (a
// 360-degree laser), so the full lattice is one heading per point at 0.07 m,
// at most 200 000 points; otherwise two headings at 0.1 m, at most 40 000.
LatticeOptions ReadLatticeOptions(ConfigReader& section, bool quick, bool aligned = false);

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

// PoseErrors and EvaluateNets: learned/log_evaluation.h; the scan sets and
// tracking (CollectLattice, DriveScans, TrackScans): learned/scan_sets.h.

// The lattice on the map, coloured by region, with the test poses (thesis
// Fig 4.13); returns the figure.
FigureRef WriteLatticeFigure(const World& world, const Dataset& lattice, const RegionSplit& split,
                             const Dataset* test, const std::filesystem::path& png,
                             const std::string& caption);

// A LiveTrace of the steps with one named estimate series per entry (for
// SummarizeLive, WriteLiveCsv and WriteLiveFigures).
LiveTrace MakeTrace(
    const std::string& world, const std::string& path, const std::vector<ScanStep>& steps,
    const std::vector<std::pair<std::string, const std::vector<ResponsibleEstimate>*>>& series);

ExperimentResult RunGrid(const ExperimentContext& ctx);
ExperimentResult RunAdapt(const ExperimentContext& ctx);   // adapt_experiment.cc
ExperimentResult RunKidnap(const ExperimentContext& ctx);  // kidnap_experiment.cc

// Registers grid, adapt and kidnap.
void RegisterGrid();

}  // namespace annloc

#endif  // ANNLOC_EXPERIMENTS_GRID_EXPERIMENT_H_
