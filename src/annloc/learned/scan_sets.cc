#include "annloc/learned/scan_sets.h"

#include <optional>

#include "annloc/common/error.h"
#include "annloc/common/random.h"
#include "annloc/learned/scan_net.h"
#include "annloc/sim/collection.h"
#include "annloc/sim/free_space.h"
#include "annloc/sim/simulator.h"

namespace annloc {

Dataset CollectLattice(const WorldSpec& spec, const LatticeOptions& o, uint64_t seed,
                       double* spacing_used) {
  CollectionSpec c;
  c.pattern = "grid";
  c.grid.headings = o.headings;
  c.grid.jitter = o.jitter_m;
  c.grid.random_heading_offset = o.random_heading_offset;
  c.margin = o.margin_m;
  c.laser_noise = true;
  const FreeSpace free_space(spec.world.grid);
  double spacing = o.spacing_m;
  for (int tries = 0; tries < 60; ++tries) {
    c.grid.spacing = spacing;
    Rng rng(DeriveSeed(seed, 0));
    const size_t poses = CollectionPoses(spec.world, free_space, spec.robot.radius, c, rng).size();
    if (poses <= static_cast<size_t>(o.max_points) * o.headings) break;
    spacing *= 1.25;
  }
  c.grid.spacing = spacing;
  if (spacing_used) *spacing_used = spacing;
  return Collect(spec, c, seed);
}

Dataset CollectTestPoses(const WorldSpec& spec, int count, double margin_m, uint64_t seed) {
  CollectionSpec c;
  c.pattern = "random";
  c.random.count = count;
  c.margin = margin_m;
  c.laser_noise = true;
  return Collect(spec, c, seed);
}

double EstimateMicros(const ResponsibleNets& nets, const Dataset& test, int calls) {
  Require(test.size() > 0, "EstimateMicros: no scans");
  volatile double sink = 0;
  const double us = MedianMicros(
      [&](size_t i) {
        const ResponsibleEstimate r = nets.Estimate(test.samples[i % test.size()].ranges);
        sink = sink + r.pose.x;
      },
      calls);
  (void)sink;
  return us;
}

std::vector<ScanStep> DriveScans(const WorldSpec& spec, const std::string& path, double duration_s,
                                 uint64_t seed, const PathOptions& path_options) {
  SimulatorOptions so;
  so.laser_noise = true;
  const SimRun run = Drive(spec, path, duration_s, seed, path_options, so);
  std::vector<ScanStep> out;
  for (const RunStep& st : run.steps) {
    if (st.ranges.empty()) continue;
    out.push_back({st.time, st.true_pose, st.odom_pose, st.ranges});
  }
  return out;
}

std::vector<ResponsibleEstimate> TrackScans(const ResponsibleNets& nets,
                                            const std::vector<ScanStep>& steps,
                                            OnlineLearner* learner, int learn_every,
                                            size_t learn_from) {
  Require(learn_every >= 1, "TrackScans: learn_every must be >= 1");
  std::vector<ResponsibleEstimate> out;
  out.reserve(steps.size());
  for (size_t i = 0; i < steps.size(); ++i) {
    std::optional<Pose2D> predicted;
    if (i > 0) {
      predicted = out.back().pose * Between(steps[i - 1].odometry, steps[i].odometry);
    }
    out.push_back(nets.Estimate(steps[i].ranges, predicted));
    if (learner && i >= learn_from && (i - learn_from) % learn_every == 0) {
      learner->Learn(steps[i].ranges, steps[i].truth);
    }
  }
  return out;
}

}  // namespace annloc
