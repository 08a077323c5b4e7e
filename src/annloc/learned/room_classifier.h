#ifndef ANNLOC_LEARNED_ROOM_CLASSIFIER_H_
#define ANNLOC_LEARNED_ROOM_CLASSIFIER_H_
// Landmark (room) recognition from one laser scan (Swords 2012, sections 3.5
// and 4.2, Figs 4.18-4.21): a network maps a scan to the room the robot is
// in. Two output layers are offered:
//   kSoftmax  one output per room, softmax, trained with cross-entropy; the
//             outputs are the class probabilities (annloc's default);
//   kSigmoid  the thesis' layout: one output per room with a (unipolar)
//             sigmoid, trained to 1 for the robot's room and 0 for the
//             others with FANN's MSE; the "probabilities" are the outputs
//             normalised to sum 1, the confidence is the largest raw output.
// The classifier answers "unknown" when its confidence is below a threshold;
// callers count that separately, never as right.
//
// Inputs (RoomFeatures): a room label does not depend on the heading, so the
// default input is a set of heading-invariant shape features of the scan
// (RoomShapeFeatures below); the thesis' raw ranges and the magnitudes of the
// scan's DFT are offered for comparison. Whatever the features, they are
// standardised (zero mean, unit deviation over the training set) for
// training, and the standardisation is folded into the first layer's
// weights afterwards, so the saved network reads the raw features.
//
//   RoomClassifierOptions o;            // shape features, 1 hidden layer
//   RoomClassifier c = RoomClassifier::Train(dataset, &test_set, o, &info);
//   RoomClassification r = c.Classify(scan.ranges);
//   if (!r.unknown) Use(c.room_names()[r.room]);
#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "annloc/learned/scan_net.h"
#include "annloc/nn/network.h"
#include "annloc/sim/dataset.h"
#include "annloc/world/world.h"
namespace annloc {
enum class RoomOutput { kSoftmax, kSigmoid };
// What the classifier's network reads of a scan.
enum class RoomFeatures {
  // RoomShapeFeatures (default): heading-invariant for a 360-degree laser.
  kShape,
  // ScanFeatures::kFourierMagnitude of scan_net.h: |DFT| of the normalised
  // scan, fourier_terms values (heading-invariant for a 360-degree laser).
  kFourier,
  // The normalised ranges, one per beam (the thesis' input).
  kRanges,
};
// "shape" | "fourier" | "ranges".
std::string RoomFeaturesName(RoomFeatures f);
// Throws InputError "<where>'<name>' is not a room feature set (valid: ...)".
RoomFeatures RoomFeaturesFromName(const std::string& name, const std::string& where = "");
// Number of shape features for 'fourier_terms' DFT terms: 24 + fourier_terms.
int RoomShapeFeatureCount(int fourier_terms);
// Heading-invariant shape features of one scan (ranges clamped to
// [0, max_range], NaN read as max_range; 'angle_increment' rad between
// beams; the scan polygon is closed when 'full_circle'), into 'out' (size
// RoomShapeFeatureCount(fourier_terms)):
//   [0] area of the polygon of the scan's end points (m^2),
//   [1] its perimeter (m),
//   [2..22] 21 quantiles (0, 5, ..., 100 %) of the sorted ranges (m),
//   [23] fraction of beams reading max_range (no return),
//   [24..] |DFT| of the inverse ranges 1 / max(r, 0.1 m): the mean, then
//          2 |F_k| / N for k = 1 .. fourier_terms - 1 (1/m).
// The area and perimeter tell the room's size, the quantiles its shape, the
// inverse-range spectrum the nearby walls and corners.
void RoomShapeFeatures(std::span<const float> ranges, double max_range, double angle_increment,
                       bool full_circle, int fourier_terms, std::span<float> out);
// Turns scans into the classifier's (unstandardised) network inputs.
// Thread-compatible (const methods are thread-safe).
struct RoomFeatureEncoder {
  RoomFeatures features = RoomFeatures::kShape;
  int fourier_terms = 16;
  int beams = 360;
  double max_range = 8.0;
  double angle_increment = 2 * kPi / 360;
  bool full_circle = true;
  ScanNetCodec codec;  // kFourier / kRanges

  // Throws InputError if the terms do not fit the laser.
  static RoomFeatureEncoder For(const LaserOptions& laser, RoomFeatures features,
                                int fourier_terms);
  int num_inputs() const;
  // ranges.size() == beams, out.size() == num_inputs().
  void Encode(std::span<const float> ranges, std::span<float> out) const;
};
// Folds an input standardisation x' = (x - mean) / deviation into the first
// layer of a layered network, so that the returned network on x computes
// what 'net' computed on x'. deviation > 0.
void FoldInputStandardization(nn::Network& net, std::span<const float> mean,
                              std::span<const float> deviation);
// "softmax" | "sigmoid".
std::string RoomOutputName(RoomOutput o);
// Throws InputError "<where>'<name>' is not a room output (valid: softmax,
// sigmoid)".
RoomOutput RoomOutputFromName(const std::string& name, const std::string& where = "");
struct RoomClassifierOptions {
  RoomOutput output = RoomOutput::kSoftmax;
  // Network input (see RoomFeatures).
  RoomFeatures features = RoomFeatures::kShape;
  // DFT terms of the shape and Fourier features, [1, beams / 2 + 1].
  int fourier_terms = 16;
  // Network and trainer (hidden layers, activations are overridden for the
  // output layer by 'output'; epochs = trainer.max_epochs).
  ScanNetOptions network = [] {
    ScanNetOptions n;
    n.hidden = {32};
    n.trainer.max_epochs = 300;
    // The test set given to Train() is only monitored, never used to pick
    // the weights (it is the evaluation set).
    n.keep_best = false;
    return n;
  }();
  // Confidence below which the answer is "unknown", [0, 1].
  double unknown_threshold = 0.8;
  // Throws InputError naming the bad field ("room_classifier: ...").
  void Validate() const;
};
struct RoomClassification {
  std::vector<float> probabilities;  // one per room, sum 1 (all 0 if degenerate)
  int room = -1;                     // argmax (-1 only without rooms)
  double confidence = 0.0;           // [0, 1], see RoomOutput
  bool unknown = true;               // confidence < threshold
};
// A trained room classifier. Classify() is const and thread-safe.
class RoomClassifier {
 public:
  // Trains on the samples of 'train' that lie in a room (Sample::room >= 0;
  // door-zone samples are used with their room label when they have one),
  // on standardised features (folded into the network afterwards). 'test'
  // (may be null) gives the per-epoch test curve and, with keep_best, the
  // weights kept. Throws InputError when the dataset has fewer than two
  // rooms ("landmarks: the world has no rooms ...") or no labelled sample.
  static RoomClassifier Train(const Dataset& train, const Dataset* test,
                              const RoomClassifierOptions& options, TrainedScanNet* info = nullptr);
  // A classifier from a network (e.g. io::ReadRoomClassifier's); throws
  // InputError if its shape does not fit the options and laser.
  RoomClassifier(nn::Network network, std::vector<std::string> room_names,
                 const LaserOptions& laser, RoomClassifierOptions options);
  // ranges: the laser's beams (m).
  RoomClassification Classify(std::span<const float> ranges) const;
  const nn::Network& network() const { return network_; }
  const std::vector<std::string>& room_names() const { return room_names_; }
  const RoomClassifierOptions& options() const { return options_; }
  const RoomFeatureEncoder& encoder() const { return encoder_; }
  int num_rooms() const { return static_cast<int>(room_names_.size()); }

 private:
  RoomClassifier() = default;
  nn::Network network_;
  std::vector<std::string> room_names_;
  RoomClassifierOptions options_;
  RoomFeatureEncoder encoder_;
};
// Rooms accepted as right for a pose in a door zone: the room containing the
// pose and every room containing a point within 'radius' (m) of it (8
// directions), i.e. the rooms the doorway joins.
std::vector<int> AcceptableRooms(const World& world, const Eigen::Vector2d& p, double radius = 0.6);
// Scores of a classifier on labelled scans.
struct RoomScores {
  size_t total = 0, correct = 0, wrong = 0, unknown = 0;
  double accuracy() const { return total ? double(correct) / total : 0.0; }
  double unknown_rate() const { return total ? double(unknown) / total : 0.0; }
};
struct RoomEvaluation {
  RoomScores rooms;  // samples inside rooms (Sample::door false)
  RoomScores doors;  // samples in door zones (right: AcceptableRooms)
  // counts[true room][predicted room, or num_rooms for unknown]; samples in
  // rooms only.
  std::vector<std::vector<double>> confusion;
};
// Classifies every sample of 'data' (of 'world', whose non-door rooms are
// the classifier's rooms) on up to 'threads' threads.
RoomEvaluation EvaluateRooms(const RoomClassifier& classifier, const World& world,
                             const Dataset& data, int threads = 1);
// Random free poses (clear of walls by 'clearance' m) inside the world's door
// zones, uniform heading; throws InputError when the world has no door zone
// with room for the robot.
std::vector<Pose2D> DoorPoses(const World& world, double clearance, int count, Rng& rng);
}  // namespace annloc
#endif  // ANNLOC_LEARNED_ROOM_CLASSIFIER_H_
