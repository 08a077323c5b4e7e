#ifndef ANNLOC_EXPERIMENTS_SPIRAL_EXPERIMENT_H_
#define ANNLOC_EXPERIMENTS_SPIRAL_EXPERIMENT_H_
// Landmark-recognition path-finding (Swords 2012, section 3.5, Figs 3.11 and
// 4.20): a robot that does not know where it is drives an expanding spiral
// that turns away from obstacles and stops once the room classifier has
// named the same room K times in a row (LandmarkSearchController,
// learned/room_search.h).
//
// `spiral` experiment config keys (defaults; quick in brackets):
//   starts: 60 [20]           random unknown start poses, >= 1
//   max_time_s: 120 [60]      give up after this long (s, > 0)
//   consecutive: 5            K, scans in a row needed, >= 1
//   figure_runs: 4            runs drawn on the map, >= 0
//   compare_features: ranges  also search with a classifier on these inputs
//                             (none | shape | fourier | ranges; ranges is the
//                             thesis' raw scan, a weaker, less certain
//                             classifier), reported under metrics.<features>
//   spiral: {linear_speed: 0.3, start_radius: 0.3, spacing: 0.5,
//            max_radius: 6, lookahead: 0.5, side_margin: 0.1,
//            avoid_angular_speed: 1.0}   (SpiralOptions; robot radius = world's)
//   + the room classifier keys of `landmarks` (per_room, headings, ...,
//     classifier: {...}).
#include "annloc/experiments/config.h"
#include "annloc/learned/room_search.h"
#include "annloc/sim/controller.h"
namespace annloc {
// Reads the 'spiral' section (keys above) over 'defaults'.
SpiralOptions ReadSpiralOptions(ConfigReader& c, const SpiralOptions& defaults);
}  // namespace annloc
#endif  // ANNLOC_EXPERIMENTS_SPIRAL_EXPERIMENT_H_
