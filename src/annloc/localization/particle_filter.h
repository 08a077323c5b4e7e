#ifndef ANNLOC_LOCALIZATION_PARTICLE_FILTER_H_
#define ANNLOC_LOCALIZATION_PARTICLE_FILTER_H_

// Particle-filter building blocks shared by MCL and the hybrid localizer:
// the low-variance resampler (Thrun, Burgard & Fox, "Probabilistic
// Robotics", Table 4.4), the KLD-sampling bound (D. Fox, "Adapting the
// Sample Size in Particle Filters Through KLD-Sampling", IJRR 22(12), 2003;
// Thrun Table 8.4), a histogram of pose bins that counts occupied bins
// without allocating, and clustering of particles by connected bins (AMCL's
// pf_cluster_stats, without its kd-tree).

#include <cstddef>
#include <cstdint>
#include <vector>

#include "annloc/common/random.h"
#include "annloc/geometry/pose2d.h"

namespace annloc {

// Low-variance (systematic) resampling, Table 4.4: one uniform draw
// r ~ U[0, 1/m), then the particle whose cumulative normalised weight
// interval contains r + j/m, for j < m. Every particle i is copied
// floor(m w_i) or ceil(m w_i) times, so E[copies] = m w_i exactly.
// 'weights' >= 0, not all 0 (they need not be normalised). Writes m indices
// into 'out' in increasing order (no allocation once 'out' has capacity).
void LowVarianceResample(const std::vector<double>& weights, size_t m, Rng& rng,
                         std::vector<uint32_t>* out);

// The KLD-sampling bound (Fox 2003, eq. 9; Thrun Table 8.4 line 14): the
// number of samples needed so that, with probability 1 - delta, the K-L
// divergence between the sample-based maximum likelihood estimate and the
// true posterior stays below epsilon when the samples fall into k bins:
//   n = (k - 1) / (2 epsilon) * (1 - 2 / (9 (k - 1)) + sqrt(2 / (9 (k - 1))) z)^3
// with z the upper 1 - delta quantile of the standard normal (z = 2.326 for
// delta = 0.01). Returns ceil(n), and 0 for k <= 1.
size_t KldBound(size_t k, double epsilon, double z);

// A set of occupied (x, y, theta) bins: x and y in cells of 'bin_xy' metres,
// theta in 'bins_theta' sectors of the circle. Open addressing with
// generation stamps, so Clear() is O(1) and Insert() never allocates once
// Reserve()d.
class PoseBinSet {
 public:
  PoseBinSet(double bin_xy, double bin_theta);
  // Room for 'n' bins at load <= 1/2.
  void Reserve(size_t n);
  void Clear();
  // Adds the bin of (x, y, theta); true when it was not there yet.
  bool Insert(double x, double y, double theta);
  size_t size() const { return size_; }

  // Integer key of a bin (x index, y index, theta index packed; 21 bits
  // each).
  uint64_t Key(double x, double y, double theta) const;
  int bins_theta() const { return bins_theta_; }

 private:
  void Grow();

  double inv_xy_;
  int bins_theta_;
  std::vector<uint64_t> keys_;
  std::vector<uint32_t> stamps_;
  uint32_t stamp_ = 1;
  size_t size_ = 0;
};

// Groups poses into clusters of 26-connected occupied bins (theta wraps) and
// returns, per pose, its cluster id in [0, *count). The bins are those of
// 'bins' (only its geometry is used).
std::vector<int> ClusterPoses(const std::vector<Pose2D>& poses, const PoseBinSet& bins, int* count);

}  // namespace annloc

#endif  // ANNLOC_LOCALIZATION_PARTICLE_FILTER_H_
