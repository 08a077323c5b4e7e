#ifndef ANNLOC_EXPERIMENTS_RANGE_PROFILE_NETS_H_
#define ANNLOC_EXPERIMENTS_RANGE_PROFILE_NETS_H_

// Range-profile networks: the inverse of the responsible networks. Where a
// region network maps a scan to a pose, a range-profile network maps a
// position to what a laser there sees: the range along each of B evenly
// spaced map-frame bearings (the omnidirectional range profile, bearing j
// at 2 pi j / B). The free space is split into regions (k-means, as the
// responsible networks' split) and each region has its own small network of
// the position in its box, since the profile is far from smooth across a
// building but smooth enough inside a few square metres.
//
// A pose's check (Check) compares a scan with the profile the networks
// predict there, rotated by the pose's heading and interpolated between
// bearings: the fraction of the scan's returns within a tolerance of the
// predicted range. It tells a candidate pose that explains the scan from
// one in a place that merely looks alike, which the scan-to-pose networks'
// own classifiers cannot (SequenceVote's CandidateCheck). The networks have
// learned the map's ranges from ray casts; at run time there is no map,
// only networks, as in the thesis (Swords 2012, section 1.2). Learning what
// a place looks like from the place is the decoder half of an
// autoencoder-style place model; the range profile as the target follows
// the ray-cast likelihood of the beam model (Thrun, Burgard & Fox,
// Probabilistic Robotics, 2005, section 6.3).
//
//   RangeProfileNets nets = RangeProfileNets::Train(positions, profiles, opt);
//   double fit = nets.Check(pose, scan.ranges, laser, 0.3);

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "Eigen/Core"
#include "annloc/experiments/responsible_nets.h"
#include "annloc/experiments/scan_net.h"
#include "annloc/geometry/pose2d.h"
#include "annloc/nn/network.h"
#include "annloc/sensor/laser.h"

namespace annloc {

struct RangeProfileNetsOptions {
  // The split of the training positions (regions, overlap, k-means).
  RegionSplitOptions split = [] {
    RegionSplitOptions s;
    s.regions = 128;
    s.overlap_m = 0.5;
    return s;
  }();
  // Bearings per profile, [4, 3600].
  int bearings = 72;
  // Ranges are learned up to this (m, > 0); farther ones read as it.
  double max_range = 20.0;
  // Each region's network: 2 inputs (the position in the region's box,
  // overlap included, scaled to [-1, 1]) -> hidden -> 'bearings' outputs
  // (range / max_range mapped to [-1, 1]). The seed of region k's network
  // is DeriveSeed(seed, k + 1).
  ScanNetOptions net = [] {
    ScanNetOptions o;
    o.hidden = {64, 64};
    o.trainer.algorithm = nn::Algorithm::kAdam;
    o.trainer.batch_size = 64;
    o.trainer.adam_learning_rate = 0.003f;
    o.trainer.max_epochs = 200;
    return o;
  }();
  uint64_t seed = 1;
  int threads = 1;  // regions trained at once, [1, 256]

  void Validate() const;  // InputError naming the field ("profile.bearings", ...)
};

class RangeProfileNets {
 public:
  // positions[i] (map frame, m) and profiles[i] (options.bearings ranges in
  // m, bearing j at 2 pi j / bearings in the map frame) are the training
  // samples, e.g. ray casts in a map. Throws InputError for bad options, no
  // samples or profiles of the wrong length.
  static RangeProfileNets Train(const std::vector<Eigen::Vector2d>& positions,
                                const std::vector<std::vector<float>>& profiles,
                                const RangeProfileNetsOptions& options);

  // The predicted profile at 'p' (m; out.size() == bearings()), from the
  // network of p's region.
  void Profile(const Eigen::Vector2d& p, std::span<float> out) const;
  // The fraction, in [0, 1], of the scan's returns (every 'stride'-th beam
  // with a range below max_range()) that the profile predicted at 'pose'
  // explains: the beam's map-frame bearing falls between two of the
  // profile's bearings, and its range is within 'tolerance_m' of the band
  // between their two predicted ranges. A band, not a linear interpolation:
  // at a depth edge between two bearings (a door frame, a corner; 5 degrees
  // apart by default, 1.7 m at 20 m) the interpolation matches neither
  // side. On MIT CSAIL (experiment real, seed 1) the check at the 406
  // reference poses averages 0.756 against 0.625 interpolated, the map's
  // own ray casts 0.878. 0 when the scan has no returns. 'laser' gives the
  // beam angles. Throws InputError when the scan has not laser.beams ranges
  // or stride < 1.
  double Check(const Pose2D& pose, std::span<const float> ranges, const LaserOptions& laser,
               double tolerance_m, int stride = 1) const;

  int bearings() const { return bearings_; }
  double max_range() const { return max_range_; }
  const RegionSplit& split() const { return split_; }

  // One region's network: input the position scaled from its box to
  // [-1, 1] per axis, output 'bearings' ranges r mapped to 2 r / max_range
  // - 1.
  struct Region {
    Eigen::Vector2d lo, hi;  // box of the region's training positions (m)
    nn::Network net;
  };
  const Region& region(int k) const { return regions_[static_cast<size_t>(k)]; }
  const nn::Network& region_network(int k) const { return region(k).net; }
  // Trained networks put together again (e.g. read from files): one region
  // per centre of 'split', each network 2 -> bearings. Throws InputError
  // (prefixed 'where') when sizes disagree or a box is not finite.
  static RangeProfileNets FromParts(RegionSplit split, std::vector<Region> regions, int bearings,
                                    double max_range, const std::string& where);

 private:
  RegionSplit split_;
  std::vector<Region> regions_;
  int bearings_ = 0;
  double max_range_ = 0.0;
};

}  // namespace annloc

#endif  // ANNLOC_EXPERIMENTS_RANGE_PROFILE_NETS_H_
