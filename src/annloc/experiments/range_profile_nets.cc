#include "annloc/experiments/range_profile_nets.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "annloc/common/error.h"
#include "annloc/common/parallel.h"
#include "annloc/common/random.h"
#include "annloc/nn/train_data.h"

namespace annloc {

void RangeProfileNetsOptions::Validate() const {
  split.Validate();
  Require(split.regions >= 1, "profile.regions: must be >= 1");
  Require(bearings >= 4 && bearings <= 3600, "profile.bearings: must be in [4, 3600]");
  Require(std::isfinite(max_range) && max_range > 0, "profile.max_range: must be > 0");
  net.Validate();
  Require(threads >= 1 && threads <= 256, "profile.threads: must be in [1, 256]");
}

namespace {

// Position -> network input: the region's box mapped to [-1, 1] (a
// degenerate side maps to 0).
void ToInput(const Eigen::Vector2d& p, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi,
             float* in) {
  for (int a = 0; a < 2; ++a) {
    const double side = hi[a] - lo[a];
    in[a] = side > 0 ? static_cast<float>(2 * (p[a] - lo[a]) / side - 1) : 0.0f;
  }
}

}  // namespace

RangeProfileNets RangeProfileNets::Train(const std::vector<Eigen::Vector2d>& positions,
                                         const std::vector<std::vector<float>>& profiles,
                                         const RangeProfileNetsOptions& options) {
  options.Validate();
  Require(!positions.empty(), "range profile nets: no training positions");
  Require(positions.size() == profiles.size(),
          "range profile nets: positions and profiles differ in number");
  for (const std::vector<float>& pr : profiles) {
    Require(static_cast<int>(pr.size()) == options.bearings,
            "range profile nets: a profile has " + std::to_string(pr.size()) +
                " ranges, expected profile.bearings = " + std::to_string(options.bearings));
  }
  RangeProfileNets out;
  out.bearings_ = options.bearings;
  out.max_range_ = options.max_range;
  Rng split_rng(DeriveSeed(options.seed, 0));
  out.split_ = SplitRegions(positions, options.split, split_rng);
  const int k_regions = out.split_.size();
  std::vector<std::vector<size_t>> members(k_regions);
  for (size_t i = 0; i < positions.size(); ++i) {
    for (int k : out.split_.Members(positions[i], options.split.overlap_m)) members[k].push_back(i);
  }
  std::vector<std::optional<Region>> trained(k_regions);
  ParallelFor(k_regions, options.threads, [&](int k) {
    Region r;
    r.lo = r.hi = out.split_.centers[k];
    for (size_t i : members[k]) {
      r.lo = r.lo.cwiseMin(positions[i]);
      r.hi = r.hi.cwiseMax(positions[i]);
    }
    nn::TrainData data;
    data.num_inputs = 2;
    data.num_outputs = options.bearings;
    std::vector<float> in(2), target(options.bearings);
    for (size_t i : members[k]) {
      ToInput(positions[i], r.lo, r.hi, in.data());
      for (int j = 0; j < options.bearings; ++j) {
        const double v = std::clamp(static_cast<double>(profiles[i][j]), 0.0, options.max_range);
        target[j] = static_cast<float>(2 * v / options.max_range - 1);
      }
      data.Add(in, target);
    }
    ScanNetOptions no = options.net;
    no.seed = DeriveSeed(options.seed, static_cast<uint64_t>(k) + 1);
    no.trainer.seed = no.seed;
    if (data.size() == 0) {
      // A region without samples of its own cannot occur (every centre is
      // the mean of its points), but keep the network defined: its centre
      // at the farthest range.
      ToInput(out.split_.centers[k], r.lo, r.hi, in.data());
      std::fill(target.begin(), target.end(), 1.0f);
      data.Add(in, target);
    }
    r.net = TrainScanNetwork(no, data, nullptr, "range profile " + std::to_string(k)).network;
    trained[k] = std::move(r);
  });
  for (std::optional<Region>& r : trained) out.regions_.push_back(std::move(*r));
  return out;
}

RangeProfileNets RangeProfileNets::FromParts(RegionSplit split, std::vector<Region> regions,
                                             int bearings, double max_range,
                                             const std::string& where) {
  Require(bearings >= 4 && bearings <= 3600, where + "bearings must be in [4, 3600]");
  Require(max_range > 0 && std::isfinite(max_range), where + "max_range must be > 0");
  Require(!regions.empty() && regions.size() == split.centers.size(),
          where + "one network per region centre needed");
  for (const Region& r : regions) {
    Require(r.lo.allFinite() && r.hi.allFinite() && (r.hi - r.lo).minCoeff() >= 0,
            where + "bad region box");
    Require(
        r.net.num_inputs() == 2 && r.net.num_outputs() == bearings,
        where + "a region network must have 2 inputs and " + std::to_string(bearings) + " outputs");
  }
  RangeProfileNets out;
  out.split_ = std::move(split);
  out.regions_ = std::move(regions);
  out.bearings_ = bearings;
  out.max_range_ = max_range;
  return out;
}

void RangeProfileNets::Profile(const Eigen::Vector2d& p, std::span<float> out) const {
  Require(static_cast<int>(out.size()) == bearings_,
          "range profile nets: the output has the wrong size");
  const Region& r = regions_[split_.Nearest(p)];
  float in[2];
  ToInput(p, r.lo, r.hi, in);
  r.net.Run(std::span<const float>(in, 2), out);
  for (float& v : out) v = static_cast<float>((v + 1) * 0.5 * max_range_);
}

double RangeProfileNets::Check(const Pose2D& pose, std::span<const float> ranges,
                               const LaserOptions& laser, double tolerance_m, int stride) const {
  Require(stride >= 1, "range profile nets: stride must be >= 1");
  Require(static_cast<int>(ranges.size()) == laser.beams,
          "range profile nets: the scan has " + std::to_string(ranges.size()) +
              " ranges, the laser " + std::to_string(laser.beams) + " beams");
  thread_local std::vector<float> profile;
  profile.resize(bearings_);
  Profile(pose.translation(), profile);
  const double per_rad = bearings_ / (2 * kPi);
  int returns = 0, explained = 0;
  for (size_t i = 0; i < ranges.size(); i += static_cast<size_t>(stride)) {
    const double z = ranges[i];
    if (!(z < max_range_)) continue;  // no return (NaN included)
    ++returns;
    double u = (pose.theta + laser.BeamAngle(static_cast<int>(i))) * per_rad;
    u -= bearings_ * std::floor(u / bearings_);  // [0, bearings)
    const int j0 = std::min(static_cast<int>(u), bearings_ - 1);
    const int j1 = j0 + 1 == bearings_ ? 0 : j0 + 1;
    const double lo = std::min(profile[j0], profile[j1]) - tolerance_m;
    const double hi = std::max(profile[j0], profile[j1]) + tolerance_m;
    explained += z >= lo && z <= hi ? 1 : 0;
  }
  return returns ? static_cast<double>(explained) / returns : 0.0;
}

}  // namespace annloc
