#ifndef ANNLOC_EXPERIMENTS_SPIRAL_EXPERIMENT_H_
#define ANNLOC_EXPERIMENTS_SPIRAL_EXPERIMENT_H_
// Landmark-recognition path-finding (Swords 2012, section 3.5, Figs 3.11 and
// 4.20): a robot that does not know where it is drives an expanding spiral
// that turns away from obstacles (SpiralController) and stops once the room
// classifier has named the same room with confidence at or above its
// threshold for K consecutive scans.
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
#include <optional>
#include <string>
#include <vector>

#include "annloc/experiments/config.h"
#include "annloc/learned/room_classifier.h"
#include "annloc/sim/controller.h"
namespace annloc {
// One classifier answer during the search.
struct SearchObservation {
  double time = 0.0;
  RoomClassification result;
};
// SpiralController + the room classifier. Uses only the scan (the pose in
// ControllerInput is ignored). done() once recognised (or after the spiral's
// duration). Keeps a reference to the classifier.
class LandmarkSearchController : public Controller {
 public:
  LandmarkSearchController(const RoomClassifier& classifier, SpiralOptions spiral, int consecutive);
  VelocityCommand Update(const ControllerInput& input) override;
  bool done() const override { return recognised_.has_value() || spiral_.done(); }
  std::string name() const override { return "landmark-search"; }
  // The recognised room (classifier index), once done by recognition.
  std::optional<int> recognised() const { return recognised_; }
  // Time (s) of the scan that completed the recognition.
  double recognition_time() const { return recognition_time_; }
  // Every classifier answer, one per scan.
  const std::vector<SearchObservation>& observations() const { return observations_; }

 private:
  const RoomClassifier& classifier_;
  SpiralController spiral_;
  int consecutive_;
  int streak_ = 0;
  int streak_room_ = -1;
  std::optional<int> recognised_;
  double recognition_time_ = 0.0;
  std::vector<SearchObservation> observations_;
};
// Reads the 'spiral' section (keys above) over 'defaults'.
SpiralOptions ReadSpiralOptions(ConfigReader& c, const SpiralOptions& defaults);
}  // namespace annloc
#endif  // ANNLOC_EXPERIMENTS_SPIRAL_EXPERIMENT_H_
