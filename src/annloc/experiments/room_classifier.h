#ifndef ANNLOC_EXPERIMENTS_ROOM_CLASSIFIER_H_
#define ANNLOC_EXPERIMENTS_ROOM_CLASSIFIER_H_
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
//   RoomClassifierOptions o;            // Fourier features, 1 hidden layer
//   RoomClassifier c = RoomClassifier::Train(dataset, &test_set, o, &info);
//   RoomClassification r = c.Classify(scan.ranges);
//   if (!r.unknown) Use(c.room_names()[r.room]);
#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <vector>
#include "annloc/experiments/config.h"
#include "annloc/experiments/scan_net.h"
#include "annloc/nn/network.h"
#include "annloc/sim/dataset.h"
#include "annloc/world/world.h"
namespace annloc {
enum class RoomOutput { kSoftmax, kSigmoid };
// "softmax" | "sigmoid".
std::string RoomOutputName(RoomOutput o);
// Throws InputError "<where>'<name>' is not a room output (valid: softmax,
// sigmoid)".
RoomOutput RoomOutputFromName(const std::string& name, const std::string& where = "");
struct RoomClassifierOptions {
  RoomOutput output = RoomOutput::kSoftmax;
  // Network input: kFourierMagnitude (default) is invariant to the heading,
  // which a room label does not depend on; kRanges is the thesis' input.
  ScanFeatures features = ScanFeatures::kFourierMagnitude;
  int fourier_terms = 32;  // [1, beams / 2 + 1]
  // Network and trainer (hidden layers, activations are overridden for the
  // output layer by 'output'; epochs = trainer.max_epochs).
  ScanNetOptions network = [] {
    ScanNetOptions n;
    n.hidden = {24};
    n.trainer.max_epochs = 300;
    n.keep_best = true;
    return n;
  }();
  // Confidence below which the answer is "unknown", [0, 1].
  double unknown_threshold = 0.8;
  // Throws InputError naming the bad field ("room_classifier: ...").
  void Validate() const;
};
// Reads a "classifier" config section over 'defaults': output, features,
// fourier_terms, unknown_threshold and the network keys of
// ReadScanNetOptions.
RoomClassifierOptions ReadRoomClassifierOptions(ConfigReader& section,
                                                const RoomClassifierOptions& defaults,
                                                uint64_t seed, int threads);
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
  // door-zone samples are used with their room label when they have one).
  // 'test' (may be null) gives the per-epoch test curve and, with keep_best,
  // the weights kept. Throws InputError when the dataset has fewer than two
  // rooms ("landmarks: the world has no rooms ...") or no labelled sample.
  static RoomClassifier Train(const Dataset& train, const Dataset* test,
                              const RoomClassifierOptions& options,
                              TrainedScanNet* info = nullptr);
  // A classifier from a network (e.g. ReadFannNet of a saved one); throws
  // InputError if its shape does not fit the options and laser.
  RoomClassifier(nn::Network network, std::vector<std::string> room_names,
                 const LaserOptions& laser, RoomClassifierOptions options);
  // Loads Save()'s file.
  static RoomClassifier Load(const std::filesystem::path& path,
                             std::vector<std::string> room_names,
                             const LaserOptions& laser, RoomClassifierOptions options);
  // Writes the network as a FANN .net file (atomically). FANN files cannot
  // hold SOFTMAX, so a softmax output layer is written as LINEAR (the
  // logits); Load() puts the softmax back.
  void Save(const std::filesystem::path& path) const;
  // ranges: the laser's beams (m).
  RoomClassification Classify(std::span<const float> ranges) const;
  const nn::Network& network() const { return network_; }
  const std::vector<std::string>& room_names() const { return room_names_; }
  const RoomClassifierOptions& options() const { return options_; }
  const ScanNetCodec& codec() const { return codec_; }
  int num_rooms() const { return static_cast<int>(room_names_.size()); }
 private:
  RoomClassifier() = default;
  nn::Network network_;
  std::vector<std::string> room_names_;
  RoomClassifierOptions options_;
  ScanNetCodec codec_;
};
// Rooms accepted as right for a pose in a door zone: the room containing the
// pose and every room containing a point within 'radius' (m) of it (8
// directions), i.e. the rooms the doorway joins.
std::vector<int> AcceptableRooms(const World& world, const Eigen::Vector2d& p,
                                 double radius = 0.6);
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
#endif  // ANNLOC_EXPERIMENTS_ROOM_CLASSIFIER_H_
