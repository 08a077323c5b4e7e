#include "annloc/learned/building.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <utility>

#include "annloc/common/error.h"
#include "annloc/common/parallel.h"
#include "annloc/world/distance_map.h"

namespace annloc {

std::vector<CellIndex> FreeCells(const OccupancyGrid& map, double clearance_m) {
  Require(std::isfinite(clearance_m) && clearance_m >= 0, "free cells: clearance must be >= 0");
  const DistanceMap clearance(map, clearance_m + map.resolution(), true);
  std::vector<CellIndex> free;
  for (int y = 0; y < map.height(); ++y) {
    for (int x = 0; x < map.width(); ++x) {
      if (map.state(x, y) == CellState::kFree && clearance.At({x, y}) >= clearance_m) {
        free.push_back({x, y});
      }
    }
  }
  return free;
}

void SampleFreePoses(const OccupancyGrid& map, std::span<const CellIndex> cells, int count,
                     Rng& rng, std::vector<Pose2D>& out) {
  Require(count <= 0 || !cells.empty(), "free poses: no free cell to draw from");
  const double half = 0.5 * map.resolution();
  for (int k = 0; k < count; ++k) {
    const Eigen::Vector2d c = map.CellCenter(cells[UniformIndex(rng, cells.size())]);
    // Braced initialisation: the three draws in this order.
    out.push_back({c.x() + Uniform(rng, -half, half), c.y() + Uniform(rng, -half, half),
                   Uniform(rng, -kPi, kPi)});
  }
}

std::vector<ResponsibleNets> TrainEnsemble(const Dataset& train,
                                           const ResponsibleNetsOptions& options, int members,
                                           int regions, uint64_t seed_base, int threads) {
  Require(members >= 1, "ensemble: needs at least one member");
  std::vector<std::optional<ResponsibleNets>> trained(static_cast<size_t>(members));
  ParallelFor(members, threads, [&](int m) {
    ResponsibleNetsOptions o = options;
    if (regions > 0) o.split.regions = regions;
    o.seed = DeriveSeed(options.seed, seed_base + static_cast<uint64_t>(m));
    o.threads = members == 1 ? options.threads : 1;
    trained[static_cast<size_t>(m)] = ResponsibleNets::Train(train, o);
  });
  std::vector<ResponsibleNets> out;
  for (std::optional<ResponsibleNets>& t : trained) out.push_back(std::move(*t));
  return out;
}

RangeProfileNets TrainRangeProfilesInMap(const OccupancyGrid& map,
                                         const std::vector<Eigen::Vector2d>& positions,
                                         RangeProfileNetsOptions options, double max_range,
                                         int threads) {
  options.max_range = max_range;
  const RayCaster caster(map);
  std::vector<std::vector<float>> profiles(positions.size(), std::vector<float>(options.bearings));
  ParallelFor(static_cast<int>(positions.size()), threads, [&](int i) {
    for (int j = 0; j < options.bearings; ++j) {
      profiles[i][j] =
          static_cast<float>(caster.Cast(positions[i], 2 * kPi * j / options.bearings, max_range));
    }
  });
  return RangeProfileNets::Train(positions, profiles, options);
}

CandidateCheck ProfileCheck(const RangeProfileNets& nets, const LaserOptions& laser,
                            double tolerance_m, int stride) {
  return [&nets, laser, tolerance_m, stride](const Pose2D& pose, std::span<const float> ranges) {
    return nets.Check(pose, ranges, laser, tolerance_m, stride);
  };
}

CandidateCheck MapCheck(const RayCaster& caster, const LaserOptions& laser, double tolerance_m,
                        int stride, double max_range) {
  Require(stride >= 1, "map check: stride must be >= 1");
  return [&caster, laser, tolerance_m, stride, max_range](const Pose2D& pose,
                                                          std::span<const float> ranges) {
    int returns = 0, explained = 0;
    for (size_t k = 0; k < ranges.size(); k += static_cast<size_t>(stride)) {
      if (!(ranges[k] < max_range)) continue;
      ++returns;
      const double expected = caster.Cast(
          pose.translation(), pose.theta + laser.BeamAngle(static_cast<int>(k)), max_range);
      explained += std::abs(expected - ranges[k]) <= tolerance_m ? 1 : 0;
    }
    return returns ? static_cast<double>(explained) / returns : 0.0;
  };
}

SequenceVoteTrace RunSequenceVote(SequenceVote& vote, std::span<const SequenceScan> scans) {
  SequenceVoteTrace t;
  t.answers.resize(scans.size());
  for (size_t v = 0; v < scans.size(); ++v) {
    const SequenceScan& s = scans[v];
    if (!s.use) {
      vote.Reset();
      continue;
    }
    const double dt = v > 0 && scans[v - 1].use ? s.time_s - scans[v - 1].time_s : 0.0;
    t.time_reversals += dt < 0 ? 1 : 0;
    const auto t0 = std::chrono::steady_clock::now();
    t.answers[v] = vote.Update(s.ranges, std::max(0.0, dt)).pose;
    t.update_us.push_back(
        1e6 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return t;
}

}  // namespace annloc
