#include "annloc/localization/factory.h"

#include <ostream>

#include "annloc/common/error.h"

namespace annloc {

std::vector<std::string> LocalizerMethods() { return {"dr", "markov", "mcl", "ekf", "hybrid"}; }

std::unique_ptr<Localizer> MakeLocalizer(const std::string& method, const OccupancyGrid& grid,
                                         const LaserOptions& laser, const LocalizerOptions& options,
                                         uint64_t seed, PoseMeasurementSource* source,
                                         std::shared_ptr<const DistanceMap> distance_map,
                                         std::ostream* log) {
  std::unique_ptr<Localizer> loc;
  std::string detail;
  if (method == "dr") {
    loc = std::make_unique<DeadReckoning>(laser, options.dr);
  } else if (method == "markov") {
    auto m =
        std::make_unique<MarkovLocalizer>(grid, laser, options.markov, std::move(distance_map));
    detail = std::to_string(m->nx()) + "x" + std::to_string(m->ny()) + "x" +
             std::to_string(m->ntheta()) + " cells";
    loc = std::move(m);
  } else if (method == "mcl") {
    MclOptions o = options.mcl;
    o.seed = seed;
    loc = distance_map ? std::make_unique<MclLocalizer>(grid, laser, o, std::move(distance_map))
                       : std::make_unique<MclLocalizer>(grid, laser, o);
    detail = "seed " + std::to_string(seed) + ", " + std::to_string(o.min_particles) + ".." +
             std::to_string(o.max_particles) + " particles";
  } else if (method == "ekf") {
    loc = std::make_unique<EkfLocalizer>(laser, options.ekf, source);
    detail = source ? "with measurements" : "prediction only";
  } else if (method == "hybrid") {
    HybridOptions o = options.hybrid;
    o.mcl.seed = seed;
    loc = std::make_unique<HybridLocalizer>(grid, laser, o, source, std::move(distance_map));
    detail = "seed " + std::to_string(seed) + ", " + std::to_string(o.mcl.min_particles) + ".." +
             std::to_string(o.mcl.max_particles) + " particles";
  } else {
    throw InputError("unknown localization method '" + method +
                     "' (valid: dr, markov, mcl, ekf, hybrid)");
  }
  if (log != nullptr) {
    *log << "localizer " << loc->name() << (detail.empty() ? "" : ": ") << detail << ", "
         << loc->RuntimeBytes() << " bytes\n";
  }
  return loc;
}

}  // namespace annloc
