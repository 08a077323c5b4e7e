#ifndef ANNLOC_LEARNED_SCAN_NET_H_
#define ANNLOC_LEARNED_SCAN_NET_H_

// Networks that read one laser scan and output where the robot is (thesis
// sections 3.4 and 4.1): the encodings of the targets (heading, position,
// room), building nn::TrainData from a sim::Dataset, holdout splits with
// disjoint train/test poses, training with per-epoch train/test MSE, the
// thesis-style network table (Tables 4.1-4.3), and inference timing.
//
//   ScanNetCodec codec = ScanNetCodec::ForDataset(dataset.meta,
//       {.x = true, .heading = HeadingEncoding::kSinCos});
//   HoldoutSplit split = SplitByPose(dataset, 0.2, rng);
//   nn::TrainData train = BuildTrainData(dataset, codec, split.train);
//   nn::TrainData test = BuildTrainData(dataset, codec, split.test);
//   ScanNetOptions opt;               // RPROP, one hidden layer of 20, tanh
//   TrainedScanNet t = TrainScanNetwork(opt, train, &test, "rotation");
//   ScanNetOutput out = codec.Predict(t.network, scan.ranges);  // x, theta

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "Eigen/Core"
#include "annloc/common/random.h"
#include "annloc/geometry/pose2d.h"
#include "annloc/localization/localizer.h"
#include "annloc/nn/network.h"
#include "annloc/nn/train_data.h"
#include "annloc/nn/trainer.h"
#include "annloc/sim/dataset.h"
#include "annloc/sim/world_spec.h"
#include "annloc/world/world.h"

namespace annloc {

// ---------------------------------------------------------------------------
// Heading encodings

enum class HeadingEncoding {
  // Two outputs (sin theta, cos theta) in [-1, 1]; decoded with atan2, so
  // 359 deg and 1 deg are close targets. annloc's default.
  kSinCos,
  // The thesis' single output: theta in [-pi, pi) mapped linearly onto
  // [-1, 1) (theta / pi). 359 deg and 1 deg are at opposite ends.
  kSingle,
};

// "sincos" | "single".
std::string_view HeadingEncodingName(HeadingEncoding e);
// Parses a name; throws InputError "<where>'<name>' is not a heading
// encoding (valid: sincos, single)".
HeadingEncoding HeadingEncodingFromName(const std::string& name, const std::string& where = "");
// Number of network outputs the encoding uses (2 or 1).
int HeadingOutputs(HeadingEncoding e);
// Writes HeadingOutputs(e) values for 'theta' (rad, any value; wrapped).
void EncodeHeading(double theta, HeadingEncoding e, std::span<float> out);
// The heading (rad, in [-pi, pi)) the outputs encode. sincos: atan2 of
// the two outputs (0 when both are 0); single: pi * clamp(v, -1, 1).
double DecodeHeading(std::span<const float> out, HeadingEncoding e);

// ---------------------------------------------------------------------------
// Position scaling: map coordinates <-> [-1, 1] over a bounding box.

struct PositionScaler {
  Eigen::Vector2d min{0.0, 0.0};  // map frame (m); max > min per axis
  Eigen::Vector2d max{1.0, 1.0};

  // The box of a dataset (DatasetMeta::world_min/max) or of a world's grid.
  static PositionScaler FromMeta(const DatasetMeta& meta);
  static PositionScaler FromWorld(const World& world);

  // axis 0 = x, 1 = y. Scale: min -> -1, max -> +1 (not clamped).
  float Scale(int axis, double v) const;
  double Descale(int axis, float v) const;
  // Metres per unit of scaled output on 'axis' ((max - min) / 2).
  double HalfExtent(int axis) const { return 0.5 * (max[axis] - min[axis]); }
};

// ---------------------------------------------------------------------------
// Targets and the codec between samples and network rows.

// What a network outputs, in this order: [x] [y] [heading (1 or 2)] [rooms
// one-hot (num_rooms)].
struct TargetSpec {
  bool x = false;
  bool y = false;
  std::optional<HeadingEncoding> heading;
  // One output per room of DatasetMeta::room_names, +1 for the sample's
  // room and -1 for the others (samples in no room: all -1).
  bool room = false;

  // Throws InputError when no output is selected.
  void Validate() const;
  // "x,y,heading(sincos),room" style description for tables.
  std::string Describe() const;
};

// A network's decoded output.
struct ScanNetOutput {
  std::optional<double> x, y;   // map frame (m)
  std::optional<double> theta;  // rad, [-pi, pi)
  // sincos only: the norm of (sin, cos) outputs; ~1 for a confident net,
  // near 0 when the net hedges between opposite headings.
  std::optional<double> heading_norm;
  int room = -1;                   // argmax of the room outputs (-1: none)
  std::vector<float> room_scores;  // raw room outputs
};

// What the network reads of a scan.
enum class ScanFeatures {
  // The normalised ranges (NormalizeScan), one input per beam (thesis).
  kRanges,
  // Rotation-invariant: for a 360-degree laser a change of heading is a
  // circular shift of the scan, which leaves the magnitudes of its discrete
  // Fourier transform unchanged. Inputs: the mean of the normalised scan and
  // 2 |F_k| / N for k = 1 .. fourier_terms - 1. For position networks whose
  // output must not depend on the heading.
  kFourierMagnitude,
  // Rotation-invariant without losing the phase relations (annloc's
  // heading-equivariant encoding; needs a 360-degree laser whose beams are
  // 2 pi / N apart). With F_k = sum_i s_i exp(+i 2 pi k i / N) the DFT of
  // the normalised scan and psi = arg F_1 (the direction of the scan's
  // first harmonic in the beam frame), the inputs are the aligned terms
  // G_k = (2 / N) F_k exp(-i k psi): G_0 and |G_1| (real), then Re and Im
  // of G_k for k = 2 .. fourier_terms - 1 (2 fourier_terms - 2 inputs).
  // A turn of the robot by m beams maps psi to psi - 2 pi m / N and leaves
  // every G_k unchanged, so theta + psi depends on the position only: the
  // heading outputs encode gamma = theta + psi (the scan's reference
  // direction in the map frame) and the heading is decoded as gamma - psi.
  // The network therefore learns functions of the position alone, however
  // few headings the training set has. psi is the reference angle
  // EncodeInput returns; it is ill-defined only where |F_1| is ~0 (a scan
  // with no first harmonic, e.g. the centre of a vacant symmetric room).
  kAlignedFourier,
  // Heading-equivariant up to quarter turns, for a laser of any field of
  // view in a mostly rectilinear building (annloc's wall-aligned encoding,
  // the partial-scan analogue of kAlignedFourier). psi =
  // DominantWallDirection(scan) is the direction of the scan's walls modulo
  // 90 degrees in the sensor frame; every beam goes into bin round((a_i -
  // psi + pi) / (2 pi) kWallBins) of a ring of kWallBins bins (a_i its
  // angle; the bin holds the mean normalised range of its beams). Inputs:
  // the ring (bins no beam reached hold 0), then kWallBins flags, 1 where a
  // beam reached the bin and 0 elsewhere. If the building's walls run along
  // w and w + 90 degrees, theta + psi is w plus a multiple of 90 degrees, so
  // the ring is the map-frame range function around the position, turned by
  // one of four angles and seen through the laser's window: the inputs no
  // longer move with small turns of the robot, and the network learns the
  // position and which of the four quarter turns it is. The heading outputs
  // encode theta + psi, decoded as gamma - psi (as for kAlignedFourier).
  kWallAligned,
};

// Bins of the kWallAligned ring (1 degree each).
inline constexpr int kWallBins = 360;
// DominantWallDirection's constants (see there).
inline constexpr double kWallWindowHalfAngle = 12.0 * kPi / 180.0;  // rad
inline constexpr double kWallMaxResidualM = 0.05;                   // m, RMS
inline constexpr double kWallMaxGapM = 0.3;                         // m
inline constexpr double kWallGapBeams = 5.0;                        // beam spacings
inline constexpr int kWallHistogramBins = 90;                       // over 4 phi
inline constexpr double kWallModeHalfWidth = 8.0 * kPi / 180.0;     // rad, of phi

// The dominant wall direction of a scan modulo 90 degrees (rad, in [-pi/4,
// pi/4), sensor frame), from the straight runs of its end points:
//  - beams i and i + 1 are linked when both return (finite, in (0,
//    max_range)) and their end points are at most max(kWallMaxGapM,
//    kWallGapBeams r_i angle_increment) apart (on one surface the gap grows
//    with the range and the incidence; a jump between surfaces is longer);
//  - every window of 2h + 1 linked beams, h = round(kWallWindowHalfAngle /
//    angle_increment) (at least 2), whose end points lie within
//    kWallMaxResidualM (RMS) of their least-squares line is a straight run,
//    with direction phi (principal axis) and weight its chord length;
//  - psi is the mode of the runs' 4 phi (a kWallHistogramBins-bin weighted
//    histogram, Gaussian-smoothed over 2 bins either side), refined by the
//    weighted circular mean of the runs within kWallModeHalfWidth of it,
//    divided by 4.
// Fitting lines over a 25-degree window and taking the mode keep psi to
// under a degree on most real scans, where a mean over the segments between
// neighbouring beams is swamped by range noise and pulled by clutter.
// Without a straight run it falls back to the length-weighted 4-fold
// circular mean of the linked segments; 0 when there is none.
double DominantWallDirection(std::span<const float> ranges, double angle_min,
                             double angle_increment, double max_range);
// "ranges" | "fourier" | "aligned" | "wall"; throws InputError naming 'where'
// otherwise.
std::string_view ScanFeaturesName(ScanFeatures f);
ScanFeatures ScanFeaturesFromName(const std::string& name, const std::string& where = "");

// Encodes scans and targets for one target spec and decodes outputs. Cheap
// to copy; thread-compatible (const methods are thread-safe).
struct ScanNetCodec {
  TargetSpec targets;
  PositionScaler positions;
  int num_rooms = 0;
  double max_range = 8.0;  // of the laser, > 0
  ScanScale scan_scale = ScanScale::kSymmetric;
  int beams = 360;
  ScanFeatures features = ScanFeatures::kRanges;
  int fourier_terms = 32;  // Fourier features: [2, beams / 2 + 1] ([1, ..] for magnitudes)
  // Beam geometry of the laser (sensor frame, rad; ForDataset copies the
  // dataset's), used by kWallAligned.
  double angle_min = -kPi;
  double angle_increment = 2 * kPi / 360;
  // Per-input standardisation applied after the features: in = (f - mean) *
  // inv_std. Empty: none. Fitted by FitStandardization.
  std::vector<float> input_mean, input_inv_std;
  // cos/sin table of the DFT (built by ForDataset / SetFeatures; rebuilt per
  // call when null).
  std::shared_ptr<const std::vector<float>> dft_table;

  static ScanNetCodec ForDataset(const DatasetMeta& meta, const TargetSpec& targets,
                                 ScanScale scale = ScanScale::kSymmetric,
                                 ScanFeatures features = ScanFeatures::kRanges,
                                 int fourier_terms = 32);
  // Sets the features (and builds the table).
  void SetFeatures(ScanFeatures f, int terms = 32);

  int num_inputs() const;
  int num_outputs() const;
  // Column names of the outputs ("x", "y", "sin", "cos" | "heading", rooms).
  std::vector<std::string> OutputNames(const std::vector<std::string>& rooms = {}) const;

  // NormalizeScan of 'ranges' (size beams), then the features, then the
  // standardisation, into 'out' (size num_inputs()). Returns the scan's
  // reference angle psi (rad; kAlignedFourier only, else 0), which
  // EncodeTarget and Decode take for the heading.
  double EncodeInput(std::span<const float> ranges, std::span<float> out) const;
  // Targets of a pose (and room index, or -1) into 'out' (num_outputs());
  // 'reference' is EncodeInput's return value for the pose's scan.
  void EncodeTarget(const Pose2D& pose, int room, std::span<float> out,
                    double reference = 0.0) const;
  // Decodes num_outputs() values ('reference' as for EncodeTarget).
  ScanNetOutput Decode(std::span<const float> out, double reference = 0.0) const;
  // Fits input_mean / input_inv_std on the features of the given samples
  // (all when 'indices' is empty); columns with a standard deviation below
  // 1e-6 get inv_std 1 (a constant input stays finite).
  void FitStandardization(const Dataset& data, std::span<const size_t> indices = {});
  // Normalise, run, decode (allocates two small buffers).
  ScanNetOutput Predict(const nn::Network& net, std::span<const float> ranges) const;
  // Throws InputError unless 'net' has num_inputs() inputs and
  // num_outputs() outputs ("<who>: ...").
  void CheckNetwork(const nn::Network& net, const std::string& who) const;
};

// What a codec feeds the network, for tables: e.g. "360 ranges / 8 m ->
// [-1, 1], aligned DFT terms 0..7 (rotation-invariant), standardised".
std::string DescribeInput(const ScanNetCodec& codec);

// A dataset of scans at the given poses (e.g. held-out evaluation poses off
// the collection pattern), laid out as Collect() does: meta from the world
// (pattern "poses"), rooms labelled, laser noise from 'seed' when
// 'laser_noise'. Poses are not checked for collisions.
Dataset ScanPoses(const WorldSpec& world, const std::vector<Pose2D>& poses, bool laser_noise,
                  uint64_t seed);

// Rows for 'indices' of the dataset (all samples when empty). Throws
// InputError if a sample has a different number of beams than the codec.
nn::TrainData BuildTrainData(const Dataset& data, const ScanNetCodec& codec,
                             std::span<const size_t> indices = {});

// ---------------------------------------------------------------------------
// Holdout splits. Samples are grouped by pose (or by position only) and
// whole groups go to one side, so no pose (position) of the test set is
// also in the training set - repeats of a pose with new laser noise stay on
// one side.

enum class SplitGroup {
  kPose,      // same (x, y, theta) up to 1e-6 m / 1e-6 rad
  kPosition,  // same (x, y) up to 1e-6 m: every heading of a point together
};

struct HoldoutSplit {
  std::vector<size_t> train;  // sample indices, ascending
  std::vector<size_t> test;
};

// Assigns a random fraction (test_fraction in [0, 1), at least one group when
// > 0 and there are >= 2 groups) of the groups to the test set.
HoldoutSplit SplitByGroup(const Dataset& data, double test_fraction, Rng& rng,
                          SplitGroup group = SplitGroup::kPose);
// Every k-th group (in first-appearance order, starting at 'offset') to the
// test set; k >= 2. Deterministic, e.g. alternate headings.
HoldoutSplit SplitEveryKth(const Dataset& data, int k, int offset = 0,
                           SplitGroup group = SplitGroup::kPose);
// True if no group of 'split.test' has a sample in 'split.train'.
bool SplitIsDisjoint(const Dataset& data, const HoldoutSplit& split,
                     SplitGroup group = SplitGroup::kPose);

// ---------------------------------------------------------------------------
// Training

struct ScanNetOptions {
  // Hidden layer sizes (each in [1, 10000]); empty: no hidden layer.
  std::vector<int> hidden = {20};
  nn::Activation hidden_activation = nn::Activation::kSigmoidSymmetric;
  nn::Activation output_activation = nn::Activation::kSigmoidSymmetric;
  float hidden_steepness = 0.5f;  // (0, 1000]
  float output_steepness = 0.5f;  // (0, 1000]
  nn::WeightInit init = nn::WeightInit::kNguyenWidrow;
  // Trainer: RPROP (FANN's) by default; max_epochs is the training length.
  nn::TrainerOptions trainer = [] {
    nn::TrainerOptions t;
    t.algorithm = nn::Algorithm::kRprop;
    t.max_epochs = 500;
    return t;
  }();
  // Return the weights of the epoch with the lowest test MSE (when a test
  // set is given) instead of the last epoch's.
  bool keep_best = false;
  uint64_t seed = 1;  // weight initialisation (trainer.seed for shuffling)

  // Throws InputError naming the bad field.
  void Validate() const;
};

struct TrainedScanNet {
  nn::Network network;
  std::vector<nn::EpochStats> curve;  // one per epoch
  int epochs = 0;                     // epochs run
  int best_epoch = 0;
  double training_time_s = 0.0;  // wall time of the training loop
  size_t train_size = 0, test_size = 0;
  ScanNetOptions options;
};

// Builds a network of train.num_inputs -> hidden -> train.num_outputs and
// trains it; 'test' (may be null) gives the per-epoch test MSE. 'label' is
// the progress line's label (a terminal-only progress display).
TrainedScanNet TrainScanNetwork(const ScanNetOptions& options, const nn::TrainData& train,
                                const nn::TrainData* test, const std::string& label);

// ---------------------------------------------------------------------------
// Timing

// Median wall time (us) of one call of fn(i), over 'calls' calls (i = 0..
// calls-1) after 'warmup' untimed calls. Timing is for reporting only.
double MedianMicros(const std::function<void(size_t)>& fn, int calls = 2000, int warmup = 50);
// Median us per scan of codec.EncodeInput + net.Run + codec.Decode over the
// given scans (cycled), preallocated buffers.
double InferenceMicrosPerScan(const nn::Network& net, const ScanNetCodec& codec,
                              const std::vector<std::vector<float>>& scans, int calls = 2000);

// ---------------------------------------------------------------------------
// The network as a pose measurement for the EKF / hybrid localizer.

// One network and how to read it; several parts may share the work (e.g.
// one network for x, another for the heading). Later parts override
// components of earlier ones.
struct NetworkPart {
  const nn::Network* network = nullptr;  // must outlive the source
  ScanNetCodec codec;
};

struct NetworkPoseSourceOptions {
  // Measurement noise of each component the networks produce (standard
  // deviations; m, m, rad; > 0), e.g. from the test-set errors.
  double stddev_x = 0.1;
  double stddev_y = 0.1;
  double stddev_theta = DegToRad(3.0);
  // Standard deviation (> 0) given to components no network produces (their
  // value is 0): large enough that the EKF effectively ignores them.
  double unknown_stddev = 1e3;
  // confidence = 1 / (1 + var_xy / s^2) over the produced position
  // components (1 when none), times, for a sincos heading, the clamped norm
  // of the (sin, cos) outputs (m, > 0).
  double confidence_stddev_m = 0.3;

  void Validate() const;  // InputError naming the field
};

// Implements localization's PoseMeasurementSource with trained networks.
// Thread-compatible (Measure uses internal buffers).
class NetworkPoseSource : public PoseMeasurementSource {
 public:
  // Throws InputError if a part's network does not fit its codec.
  NetworkPoseSource(std::vector<NetworkPart> parts, NetworkPoseSourceOptions options = {});
  // nullopt if the scan's beam count does not fit the networks.
  std::optional<PoseEstimate> Measure(const LaserScan& scan) override;
  // The merged decoded output of all parts for raw ranges.
  ScanNetOutput Predict(std::span<const float> ranges) const;

 private:
  std::vector<NetworkPart> parts_;
  NetworkPoseSourceOptions options_;
};

}  // namespace annloc

#endif  // ANNLOC_LEARNED_SCAN_NET_H_
