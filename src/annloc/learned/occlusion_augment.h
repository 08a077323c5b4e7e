#ifndef ANNLOC_LEARNED_OCCLUSION_AUGMENT_H_
#define ANNLOC_LEARNED_OCCLUSION_AUGMENT_H_

// Occlusion augmentation of simulated training scans: with a stated
// probability a scan gets people (or robots) the map does not show, discs
// near the laser whose covered run of beams reads the disc instead of the
// wall. A network trained on such scans learns to read past short,
// unexplained readings, as a beam model absorbs them in its short-reading
// term (Thrun, Burgard & Fox, Probabilistic Robotics, 2005, section 6.3.1:
// "unexpected objects" such as people); corrupting a share of the training
// inputs at random is the input-dropout augmentation of Srivastava et al.,
// "Dropout", JMLR 15, 2014, with whole runs of beams instead of single
// inputs, as a body occludes them.
//
//   OcclusionAugmentOptions o;              // the product's defaults
//   AugmentOcclusions(train, o, noise_stddev_m, seed);

#include <cstdint>
#include <span>

#include "annloc/sim/dataset.h"

namespace annloc {

struct OcclusionAugmentOptions {
  // Probability that a training scan is occluded, [0, 1]; 0 (the default)
  // leaves the scans as the map alone gives them: on held-out crowded runs
  // the occluded training did not lower the networks' errors.
  double probability = 0.0;
  // The discs of an occluded scan (RandomOccluder): 1 to max_discs discs
  // (max_discs in [1, 100] when probability > 0), their distance from the
  // laser (m) and radius (m); 0.2-0.3 m is a person.
  OcclusionOptions discs{.max_discs = 4};

  // Throws InputError naming the field ("train: occlusion: ...").
  void Validate() const;
};

// Occludes the scans of 'data' in place. Scan i is occluded with
// probability options.probability, drawn from DeriveSeed(seed, i) (so the
// result depends only on the seed and the scan's index); an occluded scan
// gets a count uniform in [1, max_discs] of RandomOccluder discs around its
// laser (the sample's pose composed with data.meta.laser's mount). Each beam a
// disc covers nearer than its reading reads the exact distance to the disc
// plus Gaussian noise of 'noise_stddev_m' (m, >= 0), clamped to
// [0, max_range]; a reading below the laser's min_range reads max_range, as
// Laser does. Other beams keep their readings bit for bit. Returns the
// number of scans occluded.
int AugmentOcclusions(Dataset& data, const OcclusionAugmentOptions& options, double noise_stddev_m,
                      uint64_t seed);

// The same for one scan of 'laser' taken from 'robot_pose', drawing from
// 'rng': whether it is occluded, then its discs and noise. Returns whether
// it was. 'ranges' has laser.beams readings (m).
bool AugmentOcclusion(std::span<float> ranges, const Pose2D& robot_pose, const LaserOptions& laser,
                      const OcclusionAugmentOptions& options, double noise_stddev_m, Rng& rng);

}  // namespace annloc

#endif  // ANNLOC_LEARNED_OCCLUSION_AUGMENT_H_
