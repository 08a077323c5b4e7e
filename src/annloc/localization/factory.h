#ifndef ANNLOC_LOCALIZATION_FACTORY_H_
#define ANNLOC_LOCALIZATION_FACTORY_H_

// One entry point for experiments and the CLI: builds any localizer by name.

#include <cstdint>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "annloc/localization/dead_reckoning.h"
#include "annloc/localization/ekf.h"
#include "annloc/localization/hybrid.h"
#include "annloc/localization/localizer.h"
#include "annloc/localization/markov.h"
#include "annloc/localization/mcl.h"
#include "annloc/world/distance_map.h"

namespace annloc {

// The options of every method; MakeLocalizer uses the one it needs.
struct LocalizerOptions {
  DeadReckoningOptions dr;
  MarkovOptions markov;
  MclOptions mcl;
  EkfOptions ekf;
  HybridOptions hybrid;
};

// "dr", "markov", "mcl", "ekf", "hybrid".
std::vector<std::string> LocalizerMethods();

// Builds the localizer 'method' for 'grid' and 'laser'. 'seed' replaces the
// seed in the options of the randomised methods (mcl, hybrid). 'source' is
// required by "hybrid", optional for "ekf" (without it the EKF only
// predicts), ignored otherwise; it must outlive the localizer, as must 'grid'.
// 'distance_map' (optional) shares a precomputed likelihood-field distance
// map between localizers; it must match the grid (InputError otherwise).
// When 'log' is set, one line describing the localizer (method, seed, main
// sizes) is written to it. Throws InputError for an unknown method or bad
// options.
std::unique_ptr<Localizer> MakeLocalizer(const std::string& method, const OccupancyGrid& grid,
                                         const LaserOptions& laser, const LocalizerOptions& options,
                                         uint64_t seed, PoseMeasurementSource* source = nullptr,
                                         std::shared_ptr<const DistanceMap> distance_map = nullptr,
                                         std::ostream* log = nullptr);

}  // namespace annloc

#endif  // ANNLOC_LOCALIZATION_FACTORY_H_
