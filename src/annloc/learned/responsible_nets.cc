#include "annloc/learned/responsible_nets.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <mutex>
#include <numeric>
#include <thread>
#include <utility>

#include "annloc/common/error.h"
#include "annloc/common/parallel.h"

namespace annloc {
namespace {

// The largest divisor of k not above sqrt(k).
int GridRows(int k) {
  int a = 1;
  for (int d = 1; d * d <= k; ++d) {
    if (k % d == 0) a = d;
  }
  return a;
}

// k-means++ seeding then Lloyd iterations; empty clusters are re-seeded with
// the point farthest from its centre.
std::vector<Eigen::Vector2d> KMeans(const std::vector<Eigen::Vector2d>& pts, int k, int iters,
                                    Rng& rng) {
  std::vector<Eigen::Vector2d> c;
  c.push_back(pts[UniformIndex(rng, pts.size())]);
  std::vector<double> d2(pts.size(), std::numeric_limits<double>::infinity());
  while (static_cast<int>(c.size()) < k) {
    double total = 0;
    for (size_t i = 0; i < pts.size(); ++i) {
      d2[i] = std::min(d2[i], (pts[i] - c.back()).squaredNorm());
      total += d2[i];
    }
    if (total <= 0) break;  // fewer distinct points than k
    double r = Uniform(rng, 0.0, total);
    size_t pick = pts.size() - 1;
    for (size_t i = 0; i < pts.size(); ++i) {
      r -= d2[i];
      if (r < 0) {
        pick = i;
        break;
      }
    }
    c.push_back(pts[pick]);
  }
  RegionSplit split;
  std::vector<int> label(pts.size(), -1);
  for (int it = 0; it < iters; ++it) {
    split.centers = c;
    bool changed = false;
    for (size_t i = 0; i < pts.size(); ++i) {
      const int n = split.Nearest(pts[i]);
      if (n != label[i]) changed = true;
      label[i] = n;
    }
    std::vector<Eigen::Vector2d> sum(c.size(), Eigen::Vector2d::Zero());
    std::vector<size_t> count(c.size(), 0);
    for (size_t i = 0; i < pts.size(); ++i) {
      sum[label[i]] += pts[i];
      ++count[label[i]];
    }
    for (size_t j = 0; j < c.size(); ++j) {
      if (count[j] > 0) {
        c[j] = sum[j] / static_cast<double>(count[j]);
      } else {
        size_t far = 0;
        double best = -1;
        for (size_t i = 0; i < pts.size(); ++i) {
          const double d = (pts[i] - c[label[i]]).squaredNorm();
          if (d > best) {
            best = d;
            far = i;
          }
        }
        c[j] = pts[far];
        changed = true;
      }
    }
    if (!changed && it > 0) break;
  }
  return c;
}

void SoftmaxInPlace(std::vector<double>& v) {
  const double mx = *std::max_element(v.begin(), v.end());
  double sum = 0;
  for (double& x : v) {
    // e^-50 is 2e-22: below anything a caller thresholds on.
    x = x - mx > -50.0 ? std::exp(x - mx) : 0.0;
    sum += x;
  }
  for (double& x : v) x /= sum;
}

}  // namespace

// ---------------------------------------------------------------------------
// Region split

void RegionSplitOptions::Validate() const {
  Require(method == "kmeans" || method == "regular",
          "split.method: must be 'kmeans' or 'regular', got '" + method + "'");
  Require(regions >= 0 && regions <= kMaxRegions, "split.regions: must be in [0, 256]");
  Require(std::isfinite(region_area_m2) && region_area_m2 > 0, "split.region_area_m2: must be > 0");
  Require(std::isfinite(overlap_m) && overlap_m >= 0, "split.overlap_m: must be >= 0");
  Require(kmeans_iterations >= 1 && kmeans_iterations <= 1000,
          "split.kmeans_iterations: must be in [1, 1000]");
}

int RegionSplit::Nearest(const Eigen::Vector2d& p) const {
  int best = 0;
  double bd = std::numeric_limits<double>::infinity();
  for (int k = 0; k < size(); ++k) {
    const double d = (p - centers[k]).squaredNorm();
    if (d < bd) {
      bd = d;
      best = k;
    }
  }
  return best;
}

std::vector<int> RegionSplit::Members(const Eigen::Vector2d& p, double overlap_m) const {
  const int n = Nearest(p);
  const double dn = (p - centers[n]).squaredNorm();
  std::vector<int> out;
  for (int k = 0; k < size(); ++k) {
    if (k == n) {
      out.push_back(k);
      continue;
    }
    const double sep = (centers[k] - centers[n]).norm();
    if (sep <= 0) continue;
    const double to_bisector = ((p - centers[k]).squaredNorm() - dn) / (2.0 * sep);
    if (to_bisector <= overlap_m) out.push_back(k);
  }
  return out;
}

double CoveredArea(const std::vector<Eigen::Vector2d>& points, double cell_m) {
  std::vector<std::pair<int64_t, int64_t>> cells;
  cells.reserve(points.size());
  for (const Eigen::Vector2d& p : points) {
    cells.emplace_back(static_cast<int64_t>(std::floor(p.x() / cell_m)),
                       static_cast<int64_t>(std::floor(p.y() / cell_m)));
  }
  std::sort(cells.begin(), cells.end());
  const auto distinct = std::unique(cells.begin(), cells.end()) - cells.begin();
  return static_cast<double>(distinct) * cell_m * cell_m;
}

int RegionsForArea(const std::vector<Eigen::Vector2d>& points, double region_area_m2) {
  const double k = std::round(CoveredArea(points) / region_area_m2);
  return static_cast<int>(std::clamp(k, 1.0, static_cast<double>(kMaxRegions)));
}

RegionSplit SplitRegions(const std::vector<Eigen::Vector2d>& points,
                         const RegionSplitOptions& options, Rng& rng) {
  options.Validate();
  Require(!points.empty(), "region split: no points");
  const int k_regions =
      options.regions > 0 ? options.regions : RegionsForArea(points, options.region_area_m2);
  RegionSplit split;
  if (options.method == "regular") {
    Eigen::Vector2d lo = points[0], hi = points[0];
    for (const auto& p : points) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    const int a = GridRows(k_regions);
    const int b = k_regions / a;
    // The longer side of the box gets the larger count.
    const bool wide = (hi.x() - lo.x()) >= (hi.y() - lo.y());
    const int nx = wide ? b : a, ny = wide ? a : b;
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        split.centers.emplace_back(lo.x() + (i + 0.5) * (hi.x() - lo.x()) / nx,
                                   lo.y() + (j + 0.5) * (hi.y() - lo.y()) / ny);
      }
    }
  } else {
    split.centers = KMeans(points, k_regions, options.kmeans_iterations, rng);
  }
  // Drop regions that no point is nearest to (degenerate boxes, duplicates).
  std::vector<int> count(split.centers.size(), 0);
  for (const auto& p : points) ++count[split.Nearest(p)];
  RegionSplit kept;
  for (size_t k = 0; k < split.centers.size(); ++k) {
    if (count[k] > 0) kept.centers.push_back(split.centers[k]);
  }
  return kept;
}

// ---------------------------------------------------------------------------
// Options

void ResponsibleNetsOptions::Validate() const {
  split.Validate();
  region_net.Validate();
  classifier.Validate();
  Require(classifier.output_activation == nn::Activation::kSoftmax,
          "classifier.output_activation: must be SOFTMAX");
  Require(std::isfinite(tie_margin) && tie_margin >= 0 && tie_margin <= 1,
          "tie_margin: must be in [0, 1]");
  Require(max_alternatives >= 0 && max_alternatives <= 255,
          "max_alternatives: must be in [0, 255]");
  Require(classifier_fourier_terms == 0 || classifier_fourier_terms >= 2,
          "classifier_fourier_terms: must be 0 (as fourier_terms) or >= 2");
  Require(std::isfinite(min_alternative_probability) && min_alternative_probability >= 0 &&
              min_alternative_probability <= 1,
          "min_alternative_probability: must be in [0, 1]");
  Require(std::isfinite(consistency_stddev_m) && consistency_stddev_m > 0,
          "consistency_stddev_m: must be > 0");
  Require(threads >= 1 && threads <= 256, "threads: must be in [1, 256]");
  Require(heading_augment >= 0 && heading_augment <= 359, "heading_augment: must be in [0, 359]");
}

void OnlineLearningOptions::Validate() const {
  Require(recent >= 1 && recent <= 100000, "adapt.recent: must be in [1, 100000]");
  Require(reservoir >= 0 && reservoir <= 100000, "adapt.reservoir: must be in [0, 100000]");
  Require(steps_per_scan >= 1 && steps_per_scan <= 1000,
          "adapt.steps_per_scan: must be in [1, 1000]");
  trainer.Validate();
}

// ---------------------------------------------------------------------------
// Decoding

Pose2D DecodePose(const ScanNetCodec& codec, std::span<const float> out, double* heading_norm,
                  double reference) {
  const ScanNetOutput o = codec.Decode(out, reference);
  if (heading_norm) *heading_norm = o.heading_norm.value_or(1.0);
  return {o.x.value_or(0.0), o.y.value_or(0.0), o.theta.value_or(0.0)};
}

// ---------------------------------------------------------------------------
// Training

namespace {

// The training set with heading_augment circularly shifted copies per scan.
Dataset AugmentHeadings(const Dataset& in, int copies) {
  const LaserOptions& l = in.meta.laser;
  Require(
      std::abs(l.fov - 2 * kPi) < 1e-9 && std::abs(l.mount.x) < 1e-9 && std::abs(l.mount.y) < 1e-9,
      "heading_augment: needs a 360-degree laser mounted at the robot centre");
  Dataset out;
  out.meta = in.meta;
  out.samples.reserve(in.size() * (copies + 1));
  for (const Sample& s : in.samples) {
    out.samples.push_back(s);
    const int n = static_cast<int>(s.ranges.size());
    for (int a = 1; a <= copies; ++a) {
      const int shift =
          static_cast<int>(std::lround(static_cast<double>(a) * n / (copies + 1))) % n;
      Sample c = s;
      for (int i = 0; i < n; ++i) c.ranges[i] = s.ranges[(i + shift) % n];
      c.pose.theta = NormalizeAngle(s.pose.theta + shift * l.angle_increment());
      out.samples.push_back(std::move(c));
    }
  }
  return out;
}

}  // namespace

ResponsibleNets ResponsibleNets::Train(const Dataset& train_in,
                                       const ResponsibleNetsOptions& options,
                                       const Dataset* validation, ResponsibleNetsTraining* info) {
  options.Validate();
  Require(train_in.size() > 0, "responsible nets: empty training set");
  Dataset augmented;
  if (options.heading_augment > 0) augmented = AugmentHeadings(train_in, options.heading_augment);
  const Dataset& train = options.heading_augment > 0 ? augmented : train_in;
  ResponsibleNets nets;
  nets.options_ = options;

  std::vector<Eigen::Vector2d> pts;
  pts.reserve(train.size());
  for (const Sample& s : train.samples) pts.push_back(s.pose.translation());
  Rng split_rng(DeriveSeed(options.seed, 1000));
  nets.split_ = SplitRegions(pts, options.split, split_rng);
  const int k_regions = nets.split_.size();
  nets.options_.split.regions = k_regions;
  if (nets.options_.classifier.hidden.empty()) {
    nets.options_.classifier.hidden = {AutoClassifierHidden(k_regions)};
  }

  // Region membership of every training sample (overlap included) and the
  // nearest region of every validation sample.
  std::vector<std::vector<size_t>> members(k_regions), val_members(k_regions);
  for (size_t i = 0; i < train.size(); ++i) {
    for (int k : nets.split_.Members(pts[i], options.split.overlap_m)) members[k].push_back(i);
  }
  if (validation) {
    for (size_t i = 0; i < validation->size(); ++i) {
      val_members[nets.split_.Nearest(validation->samples[i].pose.translation())].push_back(i);
    }
  }

  TargetSpec spec;
  spec.x = spec.y = true;
  spec.heading = options.heading;
  if (options.features == ScanFeatures::kAlignedFourier) {
    const LaserOptions& l = train.meta.laser;
    Require(std::abs(l.fov - 2 * kPi) < 1e-9,
            "responsible nets: aligned features need a 360-degree laser");
  }
  ScanNetCodec base = ScanNetCodec::ForDataset(train.meta, spec, ScanScale::kSymmetric,
                                               options.features, options.fourier_terms);
  if (options.standardize) base.FitStandardization(train);
  nets.region_codecs_.assign(k_regions, base);
  const ScanFeatures cf = options.classifier_features.value_or(options.features);
  const int ct = options.classifier_fourier_terms > 0 ? options.classifier_fourier_terms
                                                      : options.fourier_terms;
  nets.classifier_shares_input_ = cf == options.features && ct == options.fourier_terms;
  if (nets.classifier_shares_input_) {
    nets.classifier_codec_ = base;
  } else {
    if (cf == ScanFeatures::kAlignedFourier) {
      Require(std::abs(train.meta.laser.fov - 2 * kPi) < 1e-9,
              "responsible nets: aligned classifier features need a 360-degree laser");
    }
    nets.classifier_codec_ =
        ScanNetCodec::ForDataset(train.meta, spec, ScanScale::kSymmetric, cf, ct);
    if (options.standardize) nets.classifier_codec_.FitStandardization(train);
  }
  const ScanNetCodec& ccodec = nets.classifier_codec_;
  for (int k = 0; k < k_regions; ++k) {
    Require(!members[k].empty(),
            "responsible nets: region " + std::to_string(k) + " has no training samples");
    Eigen::Vector2d lo = pts[members[k][0]], hi = lo;
    for (size_t i : members[k]) {
      lo = lo.cwiseMin(pts[i]);
      hi = hi.cwiseMax(pts[i]);
    }
    // A small pad keeps estimates just outside the samples representable
    // and the box non-degenerate.
    const Eigen::Vector2d pad(0.25, 0.25);
    nets.region_codecs_[k].positions.min = lo - pad;
    nets.region_codecs_[k].positions.max = hi + pad;
  }

  ResponsibleNetsTraining local;
  ResponsibleNetsTraining& out = info ? *info : local;
  out = {};
  out.regions.resize(k_regions);
  for (int k = 0; k < k_regions; ++k) {
    out.region_train_sizes.push_back(members[k].size());
    out.region_test_sizes.push_back(val_members[k].size());
  }
  const bool classify = k_regions > 1;
  std::optional<TrainedScanNet> classifier;

  const auto t0 = std::chrono::steady_clock::now();
  // Job 0 is the classifier (the longest when K is large), 1..K the regions.
  ParallelFor(k_regions + 1, options.threads, [&](int job) {
    if (job == 0) {
      if (!classify) return;
      nn::TrainData data, vdata;
      std::vector<float> in(ccodec.num_inputs()), target(k_regions);
      auto add = [&](const Dataset& d, size_t i, nn::TrainData& td) {
        ccodec.EncodeInput(d.samples[i].ranges, in);
        nets.EncodeRegionTarget(nets.split_.Nearest(d.samples[i].pose.translation()), target);
        td.Add(in, target);
      };
      for (size_t i = 0; i < train.size(); ++i) add(train, i, data);
      if (validation) {
        for (size_t i = 0; i < validation->size(); ++i) add(*validation, i, vdata);
      }
      ScanNetOptions o = options.classifier;
      if (o.hidden.empty()) o.hidden = {AutoClassifierHidden(k_regions)};
      o.seed = DeriveSeed(options.seed, 0);
      o.trainer.threads = 1;
      classifier = TrainScanNetwork(o, data, vdata.size() ? &vdata : nullptr, "classifier");
      return;
    }
    const int k = job - 1;
    const nn::TrainData data = BuildTrainData(train, nets.region_codecs_[k], members[k]);
    nn::TrainData vdata;
    if (validation && !val_members[k].empty()) {
      vdata = BuildTrainData(*validation, nets.region_codecs_[k], val_members[k]);
    }
    ScanNetOptions o = options.region_net;
    o.seed = DeriveSeed(options.seed, static_cast<uint64_t>(k) + 1);
    o.trainer.threads = 1;
    out.regions[k] =
        TrainScanNetwork(o, data, vdata.size() ? &vdata : nullptr, "region " + std::to_string(k));
  });
  out.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  nets.region_nets_.resize(k_regions);
  for (int k = 0; k < k_regions; ++k) {
    out.cpu_time_s += out.regions[k].training_time_s;
    nets.region_nets_[k] = out.regions[k].network;
  }
  if (classify) {
    out.cpu_time_s += classifier->training_time_s;
    nets.classifier_ = classifier->network;
    // Keep the logits: LINEAR gives u = s * net, the softmax's argument.
    nets.classifier_.SetActivation(nets.classifier_.num_layers() - 1, nn::Activation::kLinear);
    out.classifier = std::move(classifier);
  }
  return nets;
}

void ResponsibleNets::EncodeRegionTarget(int region, std::span<float> out) const {
  for (size_t j = 0; j < out.size(); ++j) out[j] = static_cast<int>(j) == region ? 1.0f : 0.0f;
}

// ---------------------------------------------------------------------------
// Inference

void ResponsibleNets::Encode(std::span<const float> ranges, EncodedScan* e) const {
  e->region_in.resize(region_codecs_[0].num_inputs());
  e->reference = region_codecs_[0].EncodeInput(ranges, e->region_in);
  if (regions() > 1 && !classifier_shares_input_) {
    e->classifier_in.resize(classifier_codec_.num_inputs());
    classifier_codec_.EncodeInput(ranges, e->classifier_in);
  }
}

std::vector<double> ResponsibleNets::Probabilities(const EncodedScan& e) const {
  const int k_regions = regions();
  if (k_regions <= 1) return {1.0};
  thread_local std::vector<float> logits;
  logits.resize(k_regions);
  classifier_.Run(classifier_shares_input_ ? e.region_in : e.classifier_in, logits);
  std::vector<double> p(logits.begin(), logits.end());
  SoftmaxInPlace(p);
  return p;
}

std::vector<double> ResponsibleNets::RegionProbabilities(std::span<const float> ranges) const {
  if (regions() <= 1) return {1.0};
  CheckBeams(ranges.size());
  thread_local EncodedScan e;
  Encode(ranges, &e);
  return Probabilities(e);
}

Pose2D ResponsibleNets::RegionEstimate(int k, std::span<const float> ranges,
                                       double* heading_norm) const {
  const ScanNetCodec& codec = region_codecs_.at(k);
  std::vector<float> in(codec.num_inputs());
  const double reference = codec.EncodeInput(ranges, in);
  return RegionEstimateEncoded(k, in, reference, heading_norm);
}

Pose2D ResponsibleNets::RegionEstimateEncoded(int k, std::span<const float> in, double reference,
                                              double* heading_norm) const {
  const ScanNetCodec& codec = region_codecs_[k];
  std::array<float, 8> out{};  // x, y and at most two heading outputs
  const std::span<float> o(out.data(), static_cast<size_t>(codec.num_outputs()));
  region_nets_[k].Run(in, o);
  return DecodePose(codec, o, heading_norm, reference);
}

void ResponsibleNets::CheckBeams(size_t n) const {
  if (regions() == 0) throw InputError("responsible nets: not trained");
  if (static_cast<int>(n) != beams()) {
    throw InputError("responsible nets: scan has " + std::to_string(n) + " beams, expected " +
                     std::to_string(beams()));
  }
}

ResponsibleEstimate ResponsibleNets::Estimate(std::span<const float> ranges,
                                              const std::optional<Pose2D>& predicted) const {
  CheckBeams(ranges.size());
  thread_local EncodedScan e;
  Encode(ranges, &e);
  return EstimateWith(e, Probabilities(e), predicted);
}

ResponsibleEstimate ResponsibleNets::EstimateWithProbabilities(
    std::span<const float> ranges, std::vector<double>* probabilities) const {
  CheckBeams(ranges.size());
  thread_local EncodedScan e;
  Encode(ranges, &e);
  *probabilities = Probabilities(e);
  return EstimateWith(e, *probabilities, std::nullopt);
}

namespace {

// The regions with p >= threshold, by decreasing probability (ties: the
// lower index first); the most probable region is always first.
std::vector<int> RegionsByProbability(const std::vector<double>& p, double threshold) {
  std::vector<int> order;
  int best = 0;
  for (int k = 0; k < static_cast<int>(p.size()); ++k) {
    if (p[k] > p[best]) best = k;
  }
  order.push_back(best);
  for (int k = 0; k < static_cast<int>(p.size()); ++k) {
    if (k != best && p[k] >= threshold) order.push_back(k);
  }
  std::sort(order.begin() + 1, order.end(),
            [&](int a, int b) { return p[a] > p[b] || (p[a] == p[b] && a < b); });
  return order;
}

}  // namespace

ResponsibleEstimate ResponsibleNets::EstimateWith(const EncodedScan& scan,
                                                  const std::vector<double>& p,
                                                  const std::optional<Pose2D>& predicted) const {
  // Only regions that can answer are ranked: an alternative needs
  // min_alternative_probability, a tie p_best - tie_margin (or less).
  double p_best = 0.0;
  for (double q : p) p_best = std::max(p_best, q);
  const std::vector<int> order = RegionsByProbability(
      p, std::min(options_.min_alternative_probability, p_best - options_.tie_margin));
  ResponsibleEstimate e;
  e.classified_region = order[0];
  if (p.size() > 1) {
    double second = 0.0;  // the runner-up, ranked or not
    for (int k = 0; k < static_cast<int>(p.size()); ++k) {
      if (k != order[0]) second = std::max(second, p[k]);
    }
    e.margin = p[order[0]] - second;
  } else {
    e.margin = 1.0;
  }
  const std::vector<float>& in = scan.region_in;
  const double reference = scan.reference;

  const double s = options_.consistency_stddev_m;
  auto consistency = [&](const Pose2D& pose) {
    if (!predicted) return 1.0;
    const double d = Distance(pose, *predicted);
    return std::exp(-0.5 * d * d / (s * s));
  };
  double hn = 1.0;
  e.region = order[0];
  e.pose = RegionEstimateEncoded(e.region, in, reference, &hn);
  // Self-consistency: a region network that places the robot outside its
  // own region (overlap included) was probably asked the wrong question.
  // The next regions by probability (at most max_alternatives of them,
  // each with probability >= min_alternative_probability) answer in turn;
  // the first whose estimate lies in its region wins.
  if (!InRegion(e.region, e.pose)) {
    for (size_t r = 1; r < order.size() && static_cast<int>(r) <= options_.max_alternatives &&
                       p[order[r]] >= options_.min_alternative_probability;
         ++r) {
      double hn_r = 1.0;
      const Pose2D cand = RegionEstimateEncoded(order[r], in, reference, &hn_r);
      if (InRegion(order[r], cand)) {
        e.pose = cand;
        e.region = order[r];
        hn = hn_r;
        e.self_checked = true;
        break;
      }
    }
  }
  if (predicted && e.margin < options_.tie_margin) {
    // Every region close to the best competes; the nearest to the
    // prediction wins.
    double best_d = Distance(e.pose, *predicted);
    for (size_t r = 1; r < order.size() && p[order[0]] - p[order[r]] < options_.tie_margin; ++r) {
      double hn_r = 1.0;
      const Pose2D cand = RegionEstimateEncoded(order[r], in, reference, &hn_r);
      const double d = Distance(cand, *predicted);
      if (d < best_d) {
        best_d = d;
        e.pose = cand;
        e.region = order[r];
        hn = hn_r;
        e.tie_broken = true;
      }
    }
  }
  e.probability = p[e.region];
  e.heading_norm = hn;
  e.consistency = consistency(e.pose);
  e.confidence = std::clamp(e.probability * std::min(1.0, hn) * e.consistency, 0.0, 1.0);
  return e;
}

bool ResponsibleNets::InRegion(int k, const Pose2D& pose) const {
  // Members(p, overlap) contains k iff k is the nearest region or p lies
  // within overlap_m of the bisector between k and the nearest one.
  const Eigen::Vector2d q = pose.translation();
  const int n = split_.Nearest(q);
  if (n == k) return true;
  const Eigen::Vector2d& ck = split_.centers[k];
  const Eigen::Vector2d& cn = split_.centers[n];
  const double gap = (ck - cn).norm();
  if (gap <= 0) return false;  // a duplicate centre never wins (as Members)
  return ((q - ck).squaredNorm() - (q - cn).squaredNorm()) / (2 * gap) <= options_.split.overlap_m;
}

std::vector<ResponsibleEstimate> ResponsibleNets::Hypotheses(
    std::span<const float> ranges, int max_count, double min_probability,
    std::vector<double>* probabilities) const {
  if (max_count < 1) throw InputError("responsible nets: max_count must be >= 1");
  CheckBeams(ranges.size());
  // One encoding and one classifier run for the estimate and the
  // alternatives.
  thread_local EncodedScan scan;
  Encode(ranges, &scan);
  const std::vector<double> p = Probabilities(scan);
  if (probabilities != nullptr) *probabilities = p;
  std::vector<ResponsibleEstimate> out;
  out.push_back(EstimateWith(scan, p, std::nullopt));
  if (max_count == 1 || regions() == 1) return out;
  const std::vector<int> order = RegionsByProbability(p, min_probability);
  const std::vector<float>& in = scan.region_in;
  const double reference = scan.reference;
  for (int k : order) {
    if (static_cast<int>(out.size()) >= max_count || p[k] < min_probability) break;
    if (k == out.front().region) continue;
    ResponsibleEstimate e;
    e.pose = RegionEstimateEncoded(k, in, reference, &e.heading_norm);
    if (!InRegion(k, e.pose)) continue;
    e.region = k;
    e.classified_region = order[0];
    e.probability = p[k];
    e.margin = p[order[0]] - p[k];
    e.confidence = std::clamp(p[k] * std::min(1.0, e.heading_norm), 0.0, 1.0);
    out.push_back(e);
  }
  return out;
}

size_t ResponsibleNets::ByteSize() const {
  size_t b = regions() > 1 ? classifier_.ByteSize() : 0;
  for (const nn::Network& n : region_nets_) b += n.ByteSize();
  return b;
}

// ---------------------------------------------------------------------------
// Assembly

ResponsibleNets ResponsibleNets::FromParts(Parts parts) {
  const int k = static_cast<int>(parts.split.centers.size());
  Require(k >= 1 && k <= kMaxRegions, "responsible nets: 1..256 regions needed");
  Require(parts.region_nets.size() == static_cast<size_t>(k) &&
              parts.region_codecs.size() == static_cast<size_t>(k),
          "responsible nets: one network and one codec per region needed");
  for (int r = 0; r < k; ++r) {
    parts.region_codecs[r].CheckNetwork(parts.region_nets[r],
                                        "responsible nets: region " + std::to_string(r));
  }
  ResponsibleNets nets;
  nets.options_ = std::move(parts.options);
  nets.options_.split.regions = k;
  nets.split_ = std::move(parts.split);
  nets.region_nets_ = std::move(parts.region_nets);
  nets.region_codecs_ = std::move(parts.region_codecs);
  nets.classifier_codec_ = k > 1 ? std::move(parts.classifier_codec) : nets.region_codecs_[0];
  nets.classifier_ = std::move(parts.classifier);
  if (k > 1) {
    const int want_in = nets.classifier_codec_.num_inputs();
    Require(nets.classifier_.num_inputs() == want_in && nets.classifier_.num_outputs() == k,
            "responsible nets: the classifier has " +
                std::to_string(nets.classifier_.num_inputs()) + " inputs and " +
                std::to_string(nets.classifier_.num_outputs()) + " outputs, expected " +
                std::to_string(want_in) + " and " + std::to_string(k));
  }
  const ScanNetCodec& a = nets.classifier_codec_;
  const ScanNetCodec& b = nets.region_codecs_[0];
  nets.classifier_shares_input_ = a.features == b.features && a.fourier_terms == b.fourier_terms &&
                                  a.max_range == b.max_range && a.scan_scale == b.scan_scale &&
                                  a.input_mean == b.input_mean &&
                                  a.input_inv_std == b.input_inv_std;
  nets.options_.Validate();
  return nets;
}

// ---------------------------------------------------------------------------
// Online learning

struct OnlineLearner::Buffer {
  nn::TrainData recent;     // ring of 'options.recent' rows
  size_t next = 0;          // ring position
  nn::TrainData reservoir;  // algorithm R sample of everything seen
  long seen = 0;
  bool dirty = false;
};

EnsembleEstimate EstimateByEnsemble(std::span<const ResponsibleNets> members,
                                    std::span<const float> ranges) {
  Require(!members.empty(), "responsible nets: an ensemble needs at least one member");
  EnsembleEstimate best;
  if (members.size() == 1) {
    best.pose = members[0].Estimate(ranges).pose;
    best.score = 1.0;
    return best;
  }
  std::vector<std::vector<double>> p;
  std::vector<Pose2D> proposals;
  for (const ResponsibleNets& m : members) {
    p.emplace_back();
    proposals.push_back(m.EstimateWithProbabilities(ranges, &p.back()).pose);
  }
  best.score = -1.0;
  for (size_t c = 0; c < proposals.size(); ++c) {
    double score = 0.0;
    for (size_t j = 0; j < members.size(); ++j) {
      score += p[j][members[j].split().Nearest(proposals[c].translation())];
    }
    if (score > best.score) {
      best = {proposals[c], static_cast<int>(c), score};
    }
  }
  return best;
}

std::vector<EnsembleEstimate> EnsembleHypotheses(std::span<const ResponsibleNets> members,
                                                 std::span<const float> ranges, int per_member,
                                                 double min_probability,
                                                 std::span<const Pose2D> extra) {
  Require(!members.empty(), "responsible nets: an ensemble needs at least one member");
  Require(per_member >= 1, "responsible nets: per_member must be >= 1");
  std::vector<std::vector<double>> p(members.size());
  std::vector<std::vector<ResponsibleEstimate>> h(members.size());
  for (size_t m = 0; m < members.size(); ++m) {
    h[m] = members[m].Hypotheses(ranges, per_member, min_probability, &p[m]);
  }
  const auto score = [&](const Pose2D& c) {
    double s = 0.0;
    for (size_t j = 0; j < members.size(); ++j)
      s += p[j][members[j].split().Nearest(c.translation())];
    return s;
  };
  // Each member's Hypotheses start with its Estimate.
  std::vector<EnsembleEstimate> firsts, others;
  for (size_t m = 0; m < members.size(); ++m) {
    for (size_t k = 0; k < h[m].size(); ++k) {
      EnsembleEstimate e{h[m][k].pose, static_cast<int>(m), score(h[m][k].pose)};
      (k == 0 ? firsts : others).push_back(e);
    }
  }
  // EstimateByEnsemble's choice: the best-scored Estimate, ties to the
  // lower member; then the rest by score.
  size_t best = 0;
  for (size_t c = 1; c < firsts.size(); ++c) {
    if (firsts[c].score > firsts[best].score) best = c;
  }
  std::vector<EnsembleEstimate> out = {firsts[best]};
  firsts.erase(firsts.begin() + static_cast<std::ptrdiff_t>(best));
  others.insert(others.begin(), firsts.begin(), firsts.end());
  std::stable_sort(
      others.begin(), others.end(),
      [](const EnsembleEstimate& a, const EnsembleEstimate& b) { return a.score > b.score; });
  out.insert(out.end(), others.begin(), others.end());
  for (const Pose2D& e : extra) out.push_back({e, -1, score(e)});
  return out;
}

OnlineLearner::OnlineLearner(ResponsibleNets& nets, OnlineLearningOptions options)
    : nets_(nets), options_(std::move(options)), rng_(options_.seed) {
  options_.Validate();
  const int k_regions = nets_.regions();
  Require(k_regions > 0, "online learning: the networks are not trained");
  buffers_.resize(k_regions + 1);
  trainers_.resize(k_regions + 1);
  nn::TrainerOptions t = options_.trainer;
  t.threads = 1;
  for (int k = 0; k < k_regions; ++k) {
    trainers_[k].emplace(nets_.region_network(k), t);
  }
  if (k_regions > 1 && options_.classifier) {
    nn::Network c = nets_.classifier();
    c.SetActivation(c.num_layers() - 1, nn::Activation::kSoftmax);
    trainers_[k_regions].emplace(std::move(c), t);
  }
}

OnlineLearner::~OnlineLearner() = default;

void OnlineLearner::Add(Buffer& b, std::span<const float> in, std::span<const float> out) {
  if (b.recent.size() < static_cast<size_t>(options_.recent)) {
    b.recent.Add(in, out);
  } else {
    std::copy(in.begin(), in.end(), b.recent.inputs.begin() + b.next * in.size());
    std::copy(out.begin(), out.end(), b.recent.outputs.begin() + b.next * out.size());
    b.next = (b.next + 1) % static_cast<size_t>(options_.recent);
  }
  ++b.seen;
  if (options_.reservoir > 0) {
    if (b.reservoir.size() < static_cast<size_t>(options_.reservoir)) {
      b.reservoir.Add(in, out);
    } else {
      const uint64_t j = UniformIndex(rng_, static_cast<uint64_t>(b.seen));
      if (j < static_cast<uint64_t>(options_.reservoir)) {
        std::copy(in.begin(), in.end(), b.reservoir.inputs.begin() + j * in.size());
        std::copy(out.begin(), out.end(), b.reservoir.outputs.begin() + j * out.size());
      }
    }
  }
  b.dirty = true;
}

void OnlineLearner::Step(int index) {
  Buffer& b = buffers_[index];
  nn::TrainData data = b.recent;
  for (size_t i = 0; i < b.reservoir.size(); ++i)
    data.Add(b.reservoir.input(i), b.reservoir.output(i));
  nn::Trainer& t = *trainers_[index];
  for (int s = 0; s < options_.steps_per_scan; ++s) t.TrainEpoch(data);
  if (index < nets_.regions()) {
    nets_.mutable_region_network(index) = t.network();
  } else {
    nn::Network c = t.network();
    c.SetActivation(c.num_layers() - 1, nn::Activation::kLinear);
    nets_.mutable_classifier() = std::move(c);
  }
  b.dirty = false;
  ++updates_;
}

void OnlineLearner::Learn(std::span<const float> ranges, const Pose2D& truth) {
  Require(static_cast<int>(ranges.size()) == nets_.beams(),
          "online learning: scan has " + std::to_string(ranges.size()) + " beams, expected " +
              std::to_string(nets_.beams()));
  const int k_regions = nets_.regions();
  const ScanNetCodec& c0 = nets_.region_codec(0);
  std::vector<float> in(c0.num_inputs());
  const double reference = c0.EncodeInput(ranges, in);
  for (int k : nets_.split().Members(truth.translation(), nets_.options().split.overlap_m)) {
    std::vector<float> out(nets_.region_codec(k).num_outputs());
    nets_.region_codec(k).EncodeTarget(truth, -1, out, reference);
    Add(buffers_[k], in, out);
  }
  if (trainers_[k_regions]) {
    std::vector<float> cin(nets_.classifier_codec().num_inputs()), out(k_regions);
    nets_.classifier_codec().EncodeInput(ranges, cin);
    nets_.EncodeRegionTarget(nets_.split().Nearest(truth.translation()), out);
    Add(buffers_[k_regions], cin, out);
  }
  for (int i = 0; i <= k_regions; ++i) {
    if (buffers_[i].dirty && trainers_[i]) Step(i);
  }
}

ResponsibleNetsOptions DefaultGridNets(const LaserOptions& laser, bool quick, int regions) {
  ResponsibleNetsOptions o;
  o.split.regions = regions;
  o.split.region_area_m2 = quick ? 8.0 : 2.5;
  o.region_net.hidden = {quick ? 32 : 64};
  o.region_net.trainer.max_epochs = quick ? 300 : 800;
  o.classifier.hidden = regions == 0 ? std::vector<int>{} : std::vector<int>{quick ? 32 : 64};
  o.classifier.trainer.max_epochs = quick ? 200 : 400;
  if (!quick) {
    o.classifier.trainer.algorithm = nn::Algorithm::kAdam;
    o.classifier.trainer.batch_size = 256;
    o.classifier.trainer.adam_learning_rate = 0.005f;
    o.classifier.trainer.max_epochs = 200;
  }
  const bool full_circle = std::abs(laser.fov - 2 * kPi) < 1e-9;
  // Higher harmonics carry the range noise and the occlusion edges, and the
  // networks overfit them: 8 terms.
  o.features = full_circle ? ScanFeatures::kAlignedFourier : ScanFeatures::kRanges;
  o.fourier_terms = 8;
  o.standardize = full_circle;
  // Headings come for free with aligned features; a partial scan needs real
  // ones.
  o.heading_augment = 0;
  return o;
}

ResponsibleNetsOptions WallAlignedNets(bool quick, int regions) {
  LaserOptions partial;
  partial.fov = kPi;
  ResponsibleNetsOptions o = DefaultGridNets(partial, quick, regions);
  o.features = ScanFeatures::kWallAligned;
  o.fourier_terms = 8;
  o.standardize = false;
  o.classifier.hidden = {quick ? 32 : 256};
  o.region_net.hidden = {quick ? 16 : 64};
  o.classifier.init = o.region_net.init = nn::WeightInit::kUniform;
  o.classifier.output_steepness = 1.0f;
  for (nn::TrainerOptions* t : {&o.classifier.trainer, &o.region_net.trainer}) {
    t->algorithm = nn::Algorithm::kAdam;
    t->batch_size = 256;
    t->adam_learning_rate = 0.003f;
    t->max_epochs = quick ? 20 : 100;
  }
  return o;
}

}  // namespace annloc
