#ifndef ANNLOC_LEARNED_RESPONSIBLE_NETS_H_
#define ANNLOC_LEARNED_RESPONSIBLE_NETS_H_

// Responsible location networks (Swords 2012, section 4.1.3, Fig 4.13): the
// free space is split into K regions, one network per region maps a laser
// scan to (x, y, heading) inside its region, and a region classifier network
// (softmax over the K regions, from the same scan) chooses which network
// answers. When the classifier hesitates (its top-two margin is below
// 'tie_margin') the previous estimate, moved by the odometry, breaks the tie
// among the regions whose probability is within the margin of the best one.
//
// Every estimate carries a confidence in [0, 1] (the thesis' "evidential
// response", section 1.2):
//   confidence = p_region * min(1, |(sin, cos)|) * consistency
// where p_region is the classifier's probability of the region that
// answered, |(sin, cos)| the norm of the heading outputs (near 0 when the
// network hedges between opposite headings) and consistency =
// exp(-d^2 / (2 s^2)) with d the distance (m) between the estimate and the
// predicted pose given to Estimate() (1 without one), s =
// consistency_stddev_m. A kidnapped robot therefore shows a confidence drop
// at the first scan after the teleport, and recovers once the estimates
// agree with their own prediction again.
//
// K = 1 is a single global network (no classifier): the baseline design.
//
//   ResponsibleNetsOptions opt;  opt.split.regions = 4;
//   ResponsibleNetsTraining info;
//   ResponsibleNets nets = ResponsibleNets::Train(dataset, opt, &validation,
//   &info); ResponsibleEstimate e = nets.Estimate(scan.ranges, predicted_pose);
//
// Files: io/learned_io.h (WriteResponsibleNets, ReadResponsibleNets).

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "Eigen/Core"
#include "annloc/common/random.h"
#include "annloc/geometry/pose2d.h"
#include "annloc/learned/scan_net.h"
#include "annloc/nn/network.h"
#include "annloc/nn/trainer.h"
#include "annloc/sim/dataset.h"

namespace annloc {

// ---------------------------------------------------------------------------
// Region split

struct RegionSplitOptions {
  // "kmeans": Lloyd's k-means on the training positions, k-means++ seeding
  // (Arthur & Vassilvitskii 2007) from the injected Rng; "regular": the
  // positions' bounding box cut into an a x b grid of cells with a * b = K
  // (a the largest divisor of K not above sqrt(K)), centres at the cells'
  // centres. Either way a point belongs to the region of its nearest centre
  // (a Voronoi partition).
  std::string method = "kmeans";
  // Number of regions K, [0, kMaxRegions]; 0: from the area the training
  // positions cover (CoveredArea), K = clamp(round(A / region_area_m2), 1,
  // kMaxRegions).
  int regions = 4;
  double region_area_m2 = 2.5;  // m^2 per region when regions == 0, > 0
  // A training sample also trains region k when it lies within this distance
  // (m, >= 0) of the bisector between its own region and k, so region
  // networks stay accurate near their borders.
  double overlap_m = 0.5;
  // Lloyd iterations at most, [1, 1000].
  int kmeans_iterations = 100;

  void Validate() const;  // InputError naming the field ("split.regions", ...)
};

inline constexpr int kMaxRegions = 256;

// The area (m^2) of the cell_m x cell_m cells (an axis-aligned grid through
// the origin) that hold at least one of 'points': the free area a training
// lattice covers, for a lattice spacing below cell_m.
double CoveredArea(const std::vector<Eigen::Vector2d>& points, double cell_m = 0.5);
// RegionSplitOptions' automatic K for these points.
int RegionsForArea(const std::vector<Eigen::Vector2d>& points, double region_area_m2);
// The classifier's hidden width when ResponsibleNetsOptions::classifier has
// no hidden layers: K rounded up to a multiple of 32, within [64, 256].
inline int AutoClassifierHidden(int regions) {
  const int w = (regions + 31) / 32 * 32;
  return w < 64 ? 64 : (w > 256 ? 256 : w);
}

// A Voronoi partition of the plane by its centres (map frame, m).
struct RegionSplit {
  std::vector<Eigen::Vector2d> centers;

  int size() const { return static_cast<int>(centers.size()); }
  // Index of the nearest centre (ties: the lowest index).
  int Nearest(const Eigen::Vector2d& p) const;
  // The nearest region and every region k whose bisector with it is within
  // 'overlap_m' of p: (|p - c_k|^2 - |p - c_n|^2) / (2 |c_k - c_n|) <=
  // overlap_m. Ascending; the nearest region is always included.
  std::vector<int> Members(const Eigen::Vector2d& p, double overlap_m) const;
};

// Splits 'points' (>= 1) into min(K, #distinct points) regions. Throws
// InputError for bad options or no points. Deterministic for a given Rng
// state; 'regular' draws nothing.
RegionSplit SplitRegions(const std::vector<Eigen::Vector2d>& points,
                         const RegionSplitOptions& options, Rng& rng);

// ---------------------------------------------------------------------------
// Responsible networks

struct ResponsibleNetsOptions {
  RegionSplitOptions split;
  // Each region's (x, y, heading) network; outputs x, y (scaled over the
  // region's box, overlap included) and the heading in 'heading'. The seed
  // of region k's network is DeriveSeed(seed, k + 1).
  ScanNetOptions region_net = [] {
    ScanNetOptions o;
    o.hidden = {32};
    o.trainer.max_epochs = 300;
    return o;
  }();
  // The region classifier: output SOFTMAX (cross-entropy) over the K
  // regions, one-hot targets; seed DeriveSeed(seed, 0). Unused for K = 1.
  // No hidden layers given: one of AutoClassifierHidden(K) neurons.
  ScanNetOptions classifier = [] {
    ScanNetOptions o;
    o.hidden = {16};
    o.output_activation = nn::Activation::kSoftmax;
    o.output_steepness = 1.0f;
    o.trainer.max_epochs = 200;
    return o;
  }();
  HeadingEncoding heading = HeadingEncoding::kSinCos;
  // What every network (classifier and regions) reads of a scan; see
  // ScanFeatures. kAlignedFourier makes the inputs independent of the
  // heading and the heading outputs a function of the position, which is
  // what lets small networks reach centimetres on a 2-D lattice.
  ScanFeatures features = ScanFeatures::kRanges;
  int fourier_terms = 32;  // Fourier features, [2, beams / 2 + 1]
  // What the region classifier reads, if not the same as the region
  // networks: telling one office of a large building from the next needs
  // more of the scan's detail (higher harmonics) than placing the robot
  // inside a region that is already known. Unset: 'features'.
  std::optional<ScanFeatures> classifier_features;
  // Fourier terms of the classifier's features, [2, beams / 2 + 1]; 0:
  // 'fourier_terms'.
  int classifier_fourier_terms = 0;
  // Standardise every input column on the training set (ScanNetCodec::
  // FitStandardization; stored with the networks; classifier included).
  bool standardize = false;
  // Extra copies of every training scan at other headings (>= 0, <= 359):
  // for a 360-degree laser at the robot centre a turn of the robot by s beam
  // steps is exactly a circular shift of the scan (new[i] = old[i + s]), so
  // copy a = 1..M is the scan shifted by round(a N / (M + 1)) beams, labelled
  // with heading theta + s * increment. Dense headings are what lets a
  // network trained on a few headings per lattice point answer for any
  // heading. Throws InputError for other lasers.
  int heading_augment = 0;
  // Classifier margin (top-1 minus top-2 probability, [0, 1]) below which
  // the predicted pose breaks the tie.
  double tie_margin = 0.3;
  // Self-consistency check of an answer (see Estimate): how many other
  // regions may answer when the chosen network places the robot outside
  // its own region ([0, 255]; 0 = off), and the least classifier probability
  // ([0, 1]) such a region needs.
  int max_alternatives = 2;
  double min_alternative_probability = 0.02;
  // s of the consistency term of the confidence (m, > 0).
  double consistency_stddev_m = 0.5;
  // Root seed of the networks' initialisation.
  uint64_t seed = 1;
  // Networks trained at the same time (classifier and regions), [1, 256];
  // each training runs single-threaded, so the result does not depend on it.
  int threads = 1;

  void Validate() const;  // InputError naming the field
};

// One answer.
struct ResponsibleEstimate {
  Pose2D pose;                // map frame (m, rad)
  int region = 0;             // the network that answered
  int classified_region = 0;  // the classifier's argmax
  double probability = 1.0;   // classifier probability of 'region'
  double margin = 1.0;        // top-1 minus top-2 probability (1 for K = 1)
  double heading_norm = 1.0;  // |(sin, cos)| (1 for a single heading output)
  double consistency = 1.0;   // exp(-d^2 / 2 s^2), 1 without a prediction
  double confidence = 1.0;    // product of the three, [0, 1]
  bool tie_broken = false;    // the prediction chose the region
  bool self_checked = false;  // the top region placed the robot outside itself
};

// What training produced, for the tables and curves.
struct ResponsibleNetsTraining {
  std::optional<TrainedScanNet> classifier;  // absent for K = 1
  std::vector<TrainedScanNet> regions;       // networks are moved out (empty)
  std::vector<size_t> region_train_sizes;    // samples per region (overlap included)
  std::vector<size_t> region_test_sizes;
  double wall_time_s = 0.0;  // all trainings, parallel wall time
  double cpu_time_s = 0.0;   // sum of the trainings' times
};

class ResponsibleNets {
 public:
  ResponsibleNets() = default;

  // Trains on every sample of 'train'. 'validation' (may be null) gives the
  // per-epoch test MSE of each network (its samples go to the region of
  // their nearest centre). 'info' (may be null) receives the curves.
  // Throws InputError for bad options, an empty dataset or a region
  // without samples.
  static ResponsibleNets Train(const Dataset& train, const ResponsibleNetsOptions& options,
                               const Dataset* validation = nullptr,
                               ResponsibleNetsTraining* info = nullptr);

  // The pose from one scan (ranges of the training laser, beams() values).
  // 'predicted' is the previous estimate moved by the odometry since then;
  // it breaks classifier ties and scores the consistency. Thread-compatible.
  ResponsibleEstimate Estimate(std::span<const float> ranges,
                               const std::optional<Pose2D>& predicted = std::nullopt) const;
  // Candidate poses for one scan: Estimate(ranges) first, then the other
  // regions by decreasing classifier probability (each >= min_probability,
  // at most max_count candidates in all) whose network places the robot in
  // its own region (overlap included; a network that answers outside its
  // region was asked the wrong question). A candidate's confidence is its
  // region's probability times min(1, heading_norm). REQUIRES max_count >= 1.
  // 'probabilities' (may be null) receives RegionProbabilities(ranges) of
  // the same classifier pass.
  std::vector<ResponsibleEstimate> Hypotheses(std::span<const float> ranges, int max_count,
                                              double min_probability,
                                              std::vector<double>* probabilities = nullptr) const;
  // Estimate(ranges) and RegionProbabilities(ranges) from one encoding and
  // one classifier pass ('probabilities' must not be null).
  ResponsibleEstimate EstimateWithProbabilities(std::span<const float> ranges,
                                                std::vector<double>* probabilities) const;
  // The classifier's probabilities over the regions (size K; {1} for K = 1).
  std::vector<double> RegionProbabilities(std::span<const float> ranges) const;
  // The answer of region k's network alone.
  Pose2D RegionEstimate(int k, std::span<const float> ranges, double* heading_norm = nullptr) const;

  int regions() const { return split_.size(); }
  int beams() const { return region_codecs_.empty() ? 0 : region_codecs_[0].beams; }
  const RegionSplit& split() const { return split_; }
  const ResponsibleNetsOptions& options() const { return options_; }
  const nn::Network& classifier() const { return classifier_; }  // LINEAR logits
  const nn::Network& region_network(int k) const { return region_nets_[k]; }
  nn::Network& mutable_region_network(int k) { return region_nets_[k]; }
  nn::Network& mutable_classifier() { return classifier_; }
  const ScanNetCodec& region_codec(int k) const { return region_codecs_[k]; }
  // The classifier's input encoding (K > 1; region_codec(0)'s input part
  // unless classifier_features was set).
  const ScanNetCodec& classifier_codec() const { return classifier_codec_; }
  // The classifier's target encoding: one output per region.
  void EncodeRegionTarget(int region, std::span<float> out) const;
  // Weight bytes of all networks (nn::Network::ByteSize).
  size_t ByteSize() const;

  // What a trained set consists of (what a file holds).
  struct Parts {
    ResponsibleNetsOptions options;
    RegionSplit split;                     // K centres
    nn::Network classifier;                // LINEAR logits over K; unused for K = 1
    ScanNetCodec classifier_codec;         // K > 1
    std::vector<nn::Network> region_nets;  // K
    std::vector<ScanNetCodec> region_codecs;
  };
  // A trained set from its parts (e.g. read from files). Throws InputError
  // when the counts or the networks' widths do not fit.
  static ResponsibleNets FromParts(Parts parts);

 private:
  // A scan encoded once for every network that reads it.
  struct EncodedScan {
    std::vector<float> region_in;      // region_codec(k).EncodeInput, any k
    double reference = 0.0;            // its reference angle
    std::vector<float> classifier_in;  // unless classifier_shares_input_
  };
  void Encode(std::span<const float> ranges, EncodedScan* e) const;
  // The classifier's probabilities over the regions ({1} for K = 1).
  std::vector<double> Probabilities(const EncodedScan& e) const;
  // Estimate() with the classifier's probabilities 'p' already computed.
  ResponsibleEstimate EstimateWith(const EncodedScan& scan, const std::vector<double>& p,
                                   const std::optional<Pose2D>& predicted) const;
  // Region k's network on an already encoded scan (region_codec(k)'s
  // EncodeInput output and its reference angle).
  Pose2D RegionEstimateEncoded(int k, std::span<const float> in, double reference,
                               double* heading_norm) const;
  // Whether 'pose' lies in region k, overlap included (Members contains k).
  bool InRegion(int k, const Pose2D& pose) const;
  // InputError unless trained and n == beams().
  void CheckBeams(size_t n) const;

  ResponsibleNetsOptions options_;
  RegionSplit split_;
  nn::Network classifier_;  // empty for K = 1
  ScanNetCodec classifier_codec_;
  // The classifier reads exactly the region networks' input.
  bool classifier_shares_input_ = true;
  std::vector<nn::Network> region_nets_;
  std::vector<ScanNetCodec> region_codecs_;
};

// Heading-and-position network output decoded with a codec into a pose
// ('reference': the scan's reference angle, ScanNetCodec::EncodeInput).
Pose2D DecodePose(const ScanNetCodec& codec, std::span<const float> out,
                  double* heading_norm = nullptr, double reference = 0.0);

// ---------------------------------------------------------------------------
// Run-time learning (thesis section 1.2, "adaptivity"; the network update at
// run time of the abstract).

struct OnlineLearningOptions {
  // Samples kept per network: the most recent ones ...
  int recent = 32;  // [1, 100000]
  // ... plus a uniform reservoir (Vitter's algorithm R) of all seen (>= 0).
  int reservoir = 64;
  // Training epochs over the buffer after each labelled scan, [1, 1000].
  int steps_per_scan = 2;
  // The trainer of the updates (FANN's RPROP by default, with a small
  // initial step so the first updates stay gentle).
  nn::TrainerOptions trainer = [] {
    nn::TrainerOptions t;
    t.algorithm = nn::Algorithm::kRprop;
    t.rprop_delta_zero = 0.01f;
    t.rprop_delta_max = 0.5f;
    return t;
  }();
  // Also update the region classifier (K > 1).
  bool classifier = true;
  uint64_t seed = 1;  // reservoir draws

  void Validate() const;  // InputError naming the field ("adapt.recent", ...)
};

// An ensemble of responsible networks trained with different seeds (so on
// different region splits), answering as a product of experts: every
// member proposes its Estimate, each proposal c scores sum_j p_j(R_j(c))
// (member j's classifier probability of the region of its split that holds
// c), and the best-scored proposal wins (ties: the lower member). The vote
// needs no map, and it keeps a proposal only if other members' classifiers
// put the scan there too. One member: its Estimate.
struct EnsembleEstimate {
  Pose2D pose;
  int member = 0;    // whose proposal won
  double score = 0;  // its score, in [0, members]
};
// Throws InputError when 'members' is empty.
EnsembleEstimate EstimateByEnsemble(std::span<const ResponsibleNets> members,
                                    std::span<const float> ranges);
// Candidate poses of the ensemble, for a localizer that checks them against
// its map (the hybrid's proposals): EstimateByEnsemble's answer first, then
// every member's other Hypotheses (at most per_member >= 1 per member, each
// region probability >= min_probability), scored alike (sum_j p_j(R_j(c)),
// also for one member), by decreasing score (ties: member order). Throws
// InputError when 'members' is empty or per_member < 1.
// 'extra' poses (e.g. a tracker's own) follow, scored alike, member -1.
std::vector<EnsembleEstimate> EnsembleHypotheses(std::span<const ResponsibleNets> members,
                                                 std::span<const float> ranges, int per_member,
                                                 double min_probability,
                                                 std::span<const Pose2D> extra = {});

// Keeps training the networks of a ResponsibleNets from scans labelled by an
// independent reference (e.g. a calibration run): each labelled scan is
// added to the replay buffers of the regions it belongs to (Members with
// the split's overlap) and of the classifier, then every changed network
// runs steps_per_scan epochs on its buffer. Holds a reference to 'nets'.
class OnlineLearner {
 public:
  OnlineLearner(ResponsibleNets& nets, OnlineLearningOptions options);
  ~OnlineLearner();
  OnlineLearner(const OnlineLearner&) = delete;
  OnlineLearner& operator=(const OnlineLearner&) = delete;

  void Learn(std::span<const float> ranges, const Pose2D& truth);
  long updates() const { return updates_; }

 private:
  struct Buffer;
  void Add(Buffer& b, std::span<const float> in, std::span<const float> out);
  void Step(int net_index);  // -1: classifier

  ResponsibleNets& nets_;
  OnlineLearningOptions options_;
  Rng rng_;
  std::vector<Buffer> buffers_;  // K regions, then the classifier
  std::vector<std::optional<nn::Trainer>> trainers_;
  long updates_ = 0;
};

// The networks' defaults for a laser: 'regions' regions (0: one per
// split.region_area_m2 of lattice area, 2.5 m^2, 8 with 'quick'; the
// classifier's hidden width then follows K), aligned Fourier features (8
// terms, standardised; Swords 2012 reads raw ranges) for a 360-degree laser,
// raw ranges otherwise; smaller and shorter with 'quick'. The classifier
// trains with mini-batch Adam (Kingma & Ba 2015) outside 'quick': hundreds
// of updates per epoch on lattices of 10^5 scans, where RPROP takes one.
ResponsibleNetsOptions DefaultGridNets(const LaserOptions& laser, bool quick, int regions);

// The networks for scans of a real building with a laser of any field of
// view (the real-data experiment's and a model's, localization_model.h):
// 'regions' regions ([1, 256]); wall-aligned features (ScanFeatures::
// kWallAligned: the scan turned into its dominant wall direction modulo 90
// degrees on a 360-bin ring, so a partial field of view reads like a full
// one), not standardised (the rarely seen bins at a partial scan's edges
// would get inverse deviations in the hundreds), FANN's uniform +-0.1
// initial weights, a 256-wide classifier with softmax steepness 1 and
// 64-wide region networks (32 / 16 with 'quick'), both trained by
// mini-batch Adam (Kingma & Ba 2015: batches of 256, rate 0.003, 100 epochs;
// 20 with 'quick').
ResponsibleNetsOptions WallAlignedNets(bool quick, int regions);

}  // namespace annloc

#endif  // ANNLOC_LEARNED_RESPONSIBLE_NETS_H_
