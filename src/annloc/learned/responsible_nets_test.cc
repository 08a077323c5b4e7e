#include "annloc/learned/responsible_nets.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/io/learned_io.h"
#include "annloc/io/report.h"
#include "annloc/learned/metrics.h"
#include "annloc/sim/collection.h"
#include "annloc/sim/test_worlds.h"

namespace annloc {
namespace {

namespace fs = std::filesystem;

// A 6 x 4 m walled arena with a box and a disc, a 72-beam laser: small
// enough for the sanitizer build.
WorldSpec TinyWorld() {
  WorldSpec spec = sim_testing::MakeArena(6.0, 4.0, /*items=*/true, /*rooms=*/false, 0.05);
  spec.laser.beams = 72;
  spec.laser.max_range = 8.0;
  spec.laser.range_noise_stddev = 0.01;
  return spec;
}

Dataset Lattice(const WorldSpec& spec, double spacing, int headings, uint64_t seed) {
  CollectionSpec c;
  c.pattern = "grid";
  c.grid.spacing = spacing;
  c.grid.headings = headings;
  c.grid.jitter = 0.05;
  c.grid.random_heading_offset = true;
  c.margin = 0.1;
  return Collect(spec, c, seed);
}

Dataset RandomPoses(const WorldSpec& spec, int count, uint64_t seed) {
  CollectionSpec c;
  c.pattern = "random";
  c.random.count = count;
  c.margin = 0.1;
  return Collect(spec, c, seed);
}

ResponsibleNetsOptions SmallOptions(int regions, int epochs) {
  ResponsibleNetsOptions o;
  o.split.regions = regions;
  o.split.overlap_m = 0.4;
  o.region_net.hidden = {10};
  o.region_net.trainer.max_epochs = epochs;
  o.classifier.hidden = {8};
  o.classifier.trainer.max_epochs = epochs;
  o.seed = 7;
  o.threads = 2;
  return o;
}

// Saves 'nets' into a fresh per-process temporary directory named by 'tag'.
fs::path SavedTo(const ResponsibleNets& nets, const std::string& tag) {
  const fs::path dir =
      fs::temp_directory_path() / ("annloc_responsible_" + tag + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  io::WriteResponsibleNets(dir, nets);
  return dir;
}

double MedianPositionError(const ResponsibleNets& nets, const Dataset& test) {
  std::vector<double> e;
  for (const Sample& s : test.samples) e.push_back(Distance(nets.Estimate(s.ranges).pose, s.pose));
  return Summarize(e).median;
}

TEST(RegionSplitTest, KMeansCoversEveryPointAndOverlapOnlyAdds) {
  Rng rng(3);
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < 200; ++i) pts.emplace_back(Uniform(rng, 0, 10), Uniform(rng, 0, 6));
  RegionSplitOptions o;
  o.regions = 5;
  Rng split_rng(11);
  const RegionSplit split = SplitRegions(pts, o, split_rng);
  ASSERT_EQ(split.size(), 5);
  std::vector<int> count(5, 0);
  for (const auto& p : pts) {
    const int n = split.Nearest(p);
    ++count[n];
    // Without overlap a point trains exactly its nearest region.
    EXPECT_EQ(split.Members(p, 0.0), std::vector<int>{n});
    // With overlap it trains a superset that still holds the nearest one.
    const std::vector<int> m = split.Members(p, 1.0);
    EXPECT_TRUE(std::find(m.begin(), m.end(), n) != m.end());
    for (int k : m) {
      // The bisector test: k is within 1 m of the n|k border.
      const double sep = (split.centers[k] - split.centers[n]).norm();
      if (k != n) {
        EXPECT_LE(((p - split.centers[k]).squaredNorm() - (p - split.centers[n]).squaredNorm()) /
                      (2 * sep),
                  1.0 + 1e-9);
      }
    }
  }
  for (int c : count) EXPECT_GT(c, 0);  // no empty region
  // Lloyd's fixed point: every centre is the mean of its points.
  for (int k = 0; k < 5; ++k) {
    Eigen::Vector2d sum(0, 0);
    for (const auto& p : pts) {
      if (split.Nearest(p) == k) sum += p;
    }
    EXPECT_NEAR((sum / count[k] - split.centers[k]).norm(), 0.0, 1e-9);
  }
  // Same seed, same split.
  Rng again(11);
  EXPECT_EQ(SplitRegions(pts, o, again).centers, split.centers);
}

TEST(RegionSplitTest, RegularSplitsTheBoxIntoCells) {
  std::vector<Eigen::Vector2d> pts = {{0, 0}, {4, 0}, {0, 2}, {4, 2}, {1, 1}, {3, 1}};
  RegionSplitOptions o;
  o.method = "regular";
  o.regions = 4;
  Rng rng(1);
  const RegionSplit split = SplitRegions(pts, o, rng);
  ASSERT_EQ(split.size(), 4);
  EXPECT_NEAR(split.centers[0].x(), 1.0, 1e-12);
  EXPECT_NEAR(split.centers[0].y(), 0.5, 1e-12);
  EXPECT_NEAR(split.centers[3].x(), 3.0, 1e-12);
  EXPECT_NEAR(split.centers[3].y(), 1.5, 1e-12);
  // K = 6 on a wide box: 3 columns x 2 rows.
  o.regions = 6;
  std::vector<Eigen::Vector2d> grid;
  for (int x = 0; x <= 6; ++x) {
    for (int y = 0; y <= 2; ++y) grid.emplace_back(x, y);
  }
  EXPECT_EQ(SplitRegions(grid, o, rng).size(), 6);
}

TEST(RegionSplitTest, CoveredAreaCountsHalfMetreCells) {
  // A 4 m x 2 m lattice at 0.1 m: 8 x 4 cells of 0.5 m.
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < 40; ++i) {
    for (int j = 0; j < 20; ++j) pts.emplace_back(0.05 + 0.1 * i, 0.05 + 0.1 * j);
  }
  EXPECT_DOUBLE_EQ(CoveredArea(pts), 8.0);
  EXPECT_DOUBLE_EQ(CoveredArea(pts, 1.0), 8.0);
  // Negative coordinates floor into their own cells.
  EXPECT_DOUBLE_EQ(CoveredArea({{-0.1, -0.1}, {0.1, 0.1}}), 0.5);
  EXPECT_EQ(RegionsForArea(pts, 2.0), 4);
  EXPECT_EQ(RegionsForArea(pts, 100.0), 1);           // at least one
  EXPECT_EQ(RegionsForArea(pts, 1e-3), kMaxRegions);  // at most kMaxRegions
}

TEST(RegionSplitTest, ZeroRegionsMeansOnePerRegionArea) {
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < 40; ++i) {
    for (int j = 0; j < 20; ++j) pts.emplace_back(0.05 + 0.1 * i, 0.05 + 0.1 * j);
  }
  RegionSplitOptions o;
  o.regions = 0;
  o.region_area_m2 = 2.0;  // 8 m^2 -> 4 regions
  Rng rng(3);
  EXPECT_EQ(SplitRegions(pts, o, rng).size(), 4);
  o.method = "regular";
  EXPECT_EQ(SplitRegions(pts, o, rng).size(), 4);
}

TEST(ResponsibleNetsTest, AutoClassifierHiddenFollowsTheRegions) {
  EXPECT_EQ(AutoClassifierHidden(1), 64);
  EXPECT_EQ(AutoClassifierHidden(64), 64);
  EXPECT_EQ(AutoClassifierHidden(65), 96);
  EXPECT_EQ(AutoClassifierHidden(200), 224);
  EXPECT_EQ(AutoClassifierHidden(256), 256);
}

TEST(RegionSplitTest, BadOptionsNameTheKey) {
  RegionSplitOptions o;
  o.regions = -1;
  std::vector<Eigen::Vector2d> pts = {{0, 0}};
  Rng rng(1);
  try {
    SplitRegions(pts, o, rng);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("split.regions"), std::string::npos) << e.what();
  }
  o = {};
  o.regions = kMaxRegions + 1;
  EXPECT_THROW(SplitRegions(pts, o, rng), InputError);
  o = {};
  o.regions = 0;
  o.region_area_m2 = 0.0;
  try {
    SplitRegions(pts, o, rng);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("split.region_area_m2"), std::string::npos) << e.what();
  }
  o = {};
  o.method = "voronoi";
  EXPECT_THROW(SplitRegions(pts, o, rng), InputError);
  EXPECT_THROW(SplitRegions({}, RegionSplitOptions{}, rng), InputError);
}

TEST(ResponsibleNetsTest, EveryTrainingSampleTrainsItsRegion) {
  const WorldSpec spec = TinyWorld();
  const Dataset train = Lattice(spec, 0.5, 2, 5);
  ResponsibleNetsTraining info;
  const ResponsibleNets nets = ResponsibleNets::Train(train, SmallOptions(4, 3), nullptr, &info);
  ASSERT_EQ(nets.regions(), 4);
  ASSERT_EQ(info.region_train_sizes.size(), 4u);
  size_t total = 0;
  for (size_t n : info.region_train_sizes) {
    EXPECT_GT(n, 0u);
    total += n;
  }
  // Overlap only adds: the regions hold every sample at least once.
  EXPECT_GE(total, train.size());
  size_t nearest_total = 0;
  for (int k = 0; k < 4; ++k) {
    for (const Sample& s : train.samples) {
      const auto m = nets.split().Members(s.pose.translation(), 0.4);
      if (std::find(m.begin(), m.end(), k) != m.end()) ++nearest_total;
    }
  }
  EXPECT_EQ(nearest_total, total);
  // Each region box contains the training positions that belong to it.
  for (const Sample& s : train.samples) {
    const int k = nets.split().Nearest(s.pose.translation());
    const PositionScaler& box = nets.region_codec(k).positions;
    EXPECT_GE(s.pose.x, box.min.x());
    EXPECT_LE(s.pose.x, box.max.x());
  }
}

TEST(ResponsibleNetsTest, HypothesesStartWithTheEstimateAndStayInTheirRegions) {
  const WorldSpec spec = TinyWorld();
  const Dataset train = Lattice(spec, 0.4, 2, 5);
  const ResponsibleNets nets = ResponsibleNets::Train(train, SmallOptions(4, 60));
  const Dataset test = RandomPoses(spec, 40, 8);
  int several = 0;
  for (const Sample& s : test.samples) {
    const ResponsibleEstimate e = nets.Estimate(s.ranges);
    const std::vector<double> p = nets.RegionProbabilities(s.ranges);
    const std::vector<ResponsibleEstimate> h = nets.Hypotheses(s.ranges, 3, 0.0);
    ASSERT_FALSE(h.empty());
    ASSERT_LE(h.size(), 3u);
    // The first is the estimate itself.
    EXPECT_EQ(h[0].region, e.region);
    EXPECT_EQ(h[0].pose.x, e.pose.x);
    EXPECT_EQ(h[0].confidence, e.confidence);
    std::set<int> seen{h[0].region};
    for (size_t j = 1; j < h.size(); ++j) {
      // Other regions, by decreasing probability, each answering inside
      // itself, confidence = probability * min(1, |(sin, cos)|).
      EXPECT_TRUE(seen.insert(h[j].region).second);
      EXPECT_DOUBLE_EQ(h[j].probability, p[h[j].region]);
      if (j > 1) {
        EXPECT_LE(h[j].probability, h[j - 1].probability);
      }
      EXPECT_NEAR(h[j].confidence, p[h[j].region] * std::min(1.0, h[j].heading_norm), 1e-12);
      const auto m = nets.split().Members(h[j].pose.translation(), 0.4);
      EXPECT_NE(std::find(m.begin(), m.end(), h[j].region), m.end());
      const Pose2D alone = nets.RegionEstimate(h[j].region, s.ranges);
      EXPECT_EQ(h[j].pose.x, alone.x);
    }
    several += h.size() > 1;
    // A probability floor above every alternative leaves the estimate alone.
    EXPECT_EQ(nets.Hypotheses(s.ranges, 3, 1.01).size(), 1u);
    EXPECT_EQ(nets.Hypotheses(s.ranges, 1, 0.0).size(), 1u);
  }
  EXPECT_GT(several, 0);  // the checks above were not vacuous
  EXPECT_THROW(nets.Hypotheses(test.samples[0].ranges, 0, 0.0), InputError);
}

// The self-consistency check on a constructed failure: region k's network
// is rewired to answer a corner of its box that lies in another region, so
// every scan the classifier gives to k gets a wrong answer from k. The
// check must then take the next region's answer (when it lies inside that
// region), never k's.
TEST(ResponsibleNetsTest, SelfCheckReplacesAnAnswerOutsideItsRegion) {
  const WorldSpec spec = TinyWorld();
  const Dataset train = Lattice(spec, 0.4, 2, 5);
  ResponsibleNetsOptions o = SmallOptions(4, 60);
  o.max_alternatives = 3;
  o.min_alternative_probability = 0.0;
  ResponsibleNets nets = ResponsibleNets::Train(train, o);
  // A region and a corner of its box that is outside the region.
  int k = -1;
  Pose2D corner;
  for (int r = 0; r < nets.regions() && k < 0; ++r) {
    const PositionScaler& box = nets.region_codec(r).positions;
    for (int c = 0; c < 4 && k < 0; ++c) {
      const Eigen::Vector2d p{c & 1 ? box.max.x() : box.min.x(), c & 2 ? box.max.y() : box.min.y()};
      const std::vector<int> m = nets.split().Members(p, o.split.overlap_m);
      if (std::find(m.begin(), m.end(), r) == m.end()) {
        k = r;
        corner = {p.x(), p.y(), 0.0};
      }
    }
  }
  ASSERT_GE(k, 0) << "no box corner outside its region";
  // Output layer: no weights, biases saturating at the corner's targets.
  nn::Network& net = nets.mutable_region_network(k);
  const int last = net.num_layers() - 1;
  nn::Network::Matrix w = net.layers().back().weights;
  w.setZero();
  std::vector<float> target(nets.region_codec(k).num_outputs());
  nets.region_codec(k).EncodeTarget(corner, -1, target, 0.0);
  for (size_t j = 0; j < target.size(); ++j) {
    w(static_cast<Eigen::Index>(j), w.cols() - 1) =
        target[j] > 0.5f ? 100.0f : (target[j] < -0.5f ? -100.0f : 0.0f);
  }
  net.SetWeights(last, w);

  const Dataset test = RandomPoses(spec, 200, 8);
  int classified_k = 0, checked = 0;
  for (const Sample& s : test.samples) {
    const ResponsibleEstimate e = nets.Estimate(s.ranges);
    if (e.classified_region != k) continue;
    ++classified_k;
    const Pose2D alone = nets.RegionEstimate(k, s.ranges);
    ASSERT_NEAR(alone.x, corner.x, 1e-3);  // the rewired network
    ASSERT_NEAR(alone.y, corner.y, 1e-3);
    if (e.self_checked) {
      ++checked;
      EXPECT_NE(e.region, k);
      const std::vector<int> m = nets.split().Members(e.pose.translation(), o.split.overlap_m);
      EXPECT_NE(std::find(m.begin(), m.end(), e.region), m.end());
    } else {
      // No other region answered inside itself: k's answer stands.
      EXPECT_EQ(e.region, k);
    }
  }
  ASSERT_GT(classified_k, 5);
  // Most scans of region k are rescued by a neighbour.
  EXPECT_GT(checked, classified_k / 2) << checked << " of " << classified_k;
}

// Fixed seed: on poses not in the training set the classifier picks the
// right region and the responsible networks beat one network of the same
// size.
TEST(ResponsibleNetsTest, PicksTheRightRegionAndBeatsASingleNetwork) {
  const WorldSpec spec = TinyWorld();
  const Dataset train = Lattice(spec, 0.4, 4, 5);
  const Dataset test = RandomPoses(spec, 80, 9);
  ResponsibleNetsOptions ro = SmallOptions(4, 150), so = SmallOptions(1, 150);
  ro.heading_augment = so.heading_augment = 5;
  const ResponsibleNets resp = ResponsibleNets::Train(train, ro);
  const ResponsibleNets single = ResponsibleNets::Train(train, so);
  EXPECT_EQ(single.regions(), 1);
  size_t right = 0;
  for (const Sample& s : test.samples) {
    const ResponsibleEstimate e = resp.Estimate(s.ranges);
    if (e.classified_region == resp.split().Nearest(s.pose.translation())) ++right;
    EXPECT_GE(e.confidence, 0.0);
    EXPECT_LE(e.confidence, 1.0);
  }
  // Chance is about 1/4 (4 regions of similar size); 80 draws at p = 0.25
  // exceed 0.45 with probability < 1e-4. Measured: 0.54.
  EXPECT_GE(static_cast<double>(right) / test.size(), 0.45);
  const double er = MedianPositionError(resp, test), es = MedianPositionError(single, test);
  EXPECT_LT(er, es) << "responsible " << er << " m, single " << es << " m";
}

ResponsibleNetsOptions AlignedOptions(int regions, int epochs) {
  ResponsibleNetsOptions o = SmallOptions(regions, epochs);
  o.features = ScanFeatures::kAlignedFourier;
  o.fourier_terms = 8;
  o.standardize = true;
  o.region_net.hidden = {24};
  o.classifier.hidden = {16};
  return o;
}

// Aligned features make the networks' job a function of the position only:
// a lattice with two headings per point answers for random poses with any
// heading. Fixed seeds; the bounds leave about 2x over what the seeds give.
TEST(ResponsibleNetsTest, AlignedFeaturesGeneraliseToUnseenPosesAndHeadings) {
  const WorldSpec spec = TinyWorld();
  const Dataset train = Lattice(spec, 0.2, 2, 5);
  const Dataset test = RandomPoses(spec, 150, 9);
  const ResponsibleNets resp = ResponsibleNets::Train(train, AlignedOptions(4, 400));
  std::vector<double> pos, head;
  size_t right = 0;
  for (const Sample& s : test.samples) {
    const ResponsibleEstimate e = resp.Estimate(s.ranges);
    pos.push_back(Distance(e.pose, s.pose));
    head.push_back(std::abs(RadToDeg(AngleDiff(e.pose.theta, s.pose.theta))));
    if (e.classified_region == resp.split().Nearest(s.pose.translation())) ++right;
  }
  const ErrorStats p = Summarize(pos), h = Summarize(head);
  std::printf(
      "aligned: region accuracy %.3f, position median %.3f m p95 %.3f m, "
      "heading median %.2f deg p95 %.2f deg\n",
      static_cast<double>(right) / test.size(), p.median, p.p95, h.median, h.p95);
  // Seeds 5 / 9 / 7 gave 0.947, 0.090 m and 3.0 deg (72 beams, 5 deg apart).
  EXPECT_GE(static_cast<double>(right) / test.size(), 0.85);
  EXPECT_LT(p.median, 0.2);
  EXPECT_LT(h.median, 6.0);
  // Self-consistency: whenever another region answered because the top
  // region's network placed the robot outside its region, the answer lies
  // inside the region that gave it.
  int checked = 0;
  for (const Sample& s : test.samples) {
    const ResponsibleEstimate e = resp.Estimate(s.ranges);
    if (!e.self_checked) continue;
    ++checked;
    EXPECT_NE(e.region, e.classified_region);
    const std::vector<int> m =
        resp.split().Members(e.pose.translation(), resp.options().split.overlap_m);
    EXPECT_NE(std::find(m.begin(), m.end(), e.region), m.end());
  }
  std::printf("self-checked answers: %d of %zu\n", checked, test.size());
  // The same networks on raw ranges, trained on the same two headings per
  // point, cannot know the heading of an unseen pose.
  ResponsibleNetsOptions raw = SmallOptions(4, 400);
  raw.region_net.hidden = {24};
  raw.classifier.hidden = {16};
  const ResponsibleNets r2 = ResponsibleNets::Train(train, raw);
  const double raw_median = MedianPositionError(r2, test);
  std::printf("raw ranges: position median %.3f m\n", raw_median);
  EXPECT_GT(raw_median, 2 * p.median);
}

// Every stride-th sample of 'data' gets the same answer from both.
void ExpectSameEstimates(const ResponsibleNets& nets, const ResponsibleNets& back,
                         const Dataset& data, size_t stride) {
  for (size_t i = 0; i < data.size(); i += stride) {
    const ResponsibleEstimate a = nets.Estimate(data.samples[i].ranges);
    const ResponsibleEstimate b = back.Estimate(data.samples[i].ranges);
    EXPECT_EQ(a.region, b.region) << i;
    EXPECT_NEAR(a.pose.x, b.pose.x, 1e-5) << i;
    EXPECT_NEAR(a.pose.theta, b.pose.theta, 1e-5) << i;
  }
}

TEST(ResponsibleNetsTest, AlignedNetworksSaveAndLoadWithTheirStandardization) {
  const WorldSpec spec = TinyWorld();
  const Dataset train = Lattice(spec, 0.5, 2, 5);
  const ResponsibleNets nets = ResponsibleNets::Train(train, AlignedOptions(3, 30));
  const fs::path dir = SavedTo(nets, "aligned");
  const ResponsibleNets back = io::ReadResponsibleNets(dir);
  EXPECT_EQ(back.options().features, ScanFeatures::kAlignedFourier);
  EXPECT_TRUE(back.options().standardize);
  EXPECT_EQ(back.region_codec(0).input_mean, nets.region_codec(0).input_mean);
  ExpectSameEstimates(nets, back, train, 5);
  fs::remove_all(dir);
}

// Wall-aligned features on a 180-degree laser: the saved codec keeps the
// beam geometry (a codec that assumed a full circle would put every beam in
// another bin and answer differently).
TEST(ResponsibleNetsTest, WallAlignedNetworksOnAPartialLaserSaveAndLoad) {
  WorldSpec spec = TinyWorld();
  spec.laser.fov = kPi;
  spec.laser.beams = 91;
  const Dataset train = Lattice(spec, 0.5, 4, 5);
  ResponsibleNetsOptions o = AlignedOptions(3, 30);
  o.features = ScanFeatures::kWallAligned;
  const ResponsibleNets nets = ResponsibleNets::Train(train, o);
  EXPECT_EQ(nets.region_network(0).num_inputs(), 2 * kWallBins);
  EXPECT_NEAR(nets.region_codec(0).angle_min, -kPi / 2, 1e-12);
  EXPECT_NEAR(nets.region_codec(0).angle_increment, kPi / 90, 1e-12);
  const fs::path dir = SavedTo(nets, "wall");
  const ResponsibleNets back = io::ReadResponsibleNets(dir);
  EXPECT_EQ(back.options().features, ScanFeatures::kWallAligned);
  EXPECT_NEAR(back.region_codec(0).angle_min, -kPi / 2, 1e-12);
  EXPECT_NEAR(back.classifier_codec().angle_increment, kPi / 90, 1e-12);
  ExpectSameEstimates(nets, back, train, 7);
  fs::remove_all(dir);
}

// The ensemble's vote, checked by hand: every member proposes its answer,
// the proposal whose regions the members' classifiers find most probable
// (summed) wins.
// Three members of 3 regions on 'train', seeds 11, 12, 13.
std::vector<ResponsibleNets> ThreeMembers(const Dataset& train) {
  std::vector<ResponsibleNets> members;
  for (uint64_t seed : {11, 12, 13}) {
    ResponsibleNetsOptions o = SmallOptions(3, 20);
    o.seed = seed;
    members.push_back(ResponsibleNets::Train(train, o));
  }
  return members;
}

TEST(ResponsibleNetsTest, EnsembleKeepsTheProposalTheMembersAgreeOn) {
  const Dataset train = Lattice(TinyWorld(), 0.5, 2, 5);
  const std::vector<ResponsibleNets> members = ThreeMembers(train);
  // The splits differ with the seed.
  EXPECT_TRUE(members[0].split().centers[0] != members[1].split().centers[0]);
  const auto same = [](const Pose2D& a, const Pose2D& b) {
    return a.x == b.x && a.y == b.y && a.theta == b.theta;
  };
  int wins[3] = {0, 0, 0};
  for (size_t i = 0; i < train.size(); i += 9) {
    const std::span<const float> ranges = train.samples[i].ranges;
    const EnsembleEstimate one =
        EstimateByEnsemble(std::span<const ResponsibleNets>(members.data(), 1), ranges);
    EXPECT_TRUE(same(one.pose, members[0].Estimate(ranges).pose));
    EXPECT_EQ(one.member, 0);
    const EnsembleEstimate e = EstimateByEnsemble(members, ranges);
    ASSERT_GE(e.member, 0);
    ASSERT_LT(e.member, 3);
    EXPECT_TRUE(same(e.pose, members[e.member].Estimate(ranges).pose));
    double score[3] = {0, 0, 0};
    for (int c = 0; c < 3; ++c) {
      const Pose2D proposal = members[c].Estimate(ranges).pose;
      for (const ResponsibleNets& m : members) {
        score[c] += m.RegionProbabilities(ranges)[m.split().Nearest(proposal.translation())];
      }
    }
    EXPECT_NEAR(e.score, score[e.member], 1e-9);
    for (int c = 0; c < 3; ++c) EXPECT_LE(score[c], e.score + 1e-12) << i << " " << c;
    EXPECT_LE(e.score, 3.0 + 1e-9);
    ++wins[e.member];
  }
  std::printf("ensemble wins by member: %d %d %d\n", wins[0], wins[1], wins[2]);
  EXPECT_THROW(EstimateByEnsemble(std::span<const ResponsibleNets>(), train.samples[0].ranges),
               InputError);
}

// The hybrid's candidates from an ensemble: the vote's answer first, then
// every member's other hypotheses, each scored by all classifiers. Also the
// one-pass EstimateWithProbabilities / Hypotheses' probabilities they use.
TEST(ResponsibleNetsTest, EnsembleHypothesesStartWithTheVoteAndScoreEveryCandidate) {
  const Dataset train = Lattice(TinyWorld(), 0.5, 2, 5);
  const std::vector<ResponsibleNets> members = ThreeMembers(train);
  const auto same = [](const Pose2D& a, const Pose2D& b) {
    return a.x == b.x && a.y == b.y && a.theta == b.theta;
  };
  size_t most = 0;
  for (size_t i = 0; i < train.size(); i += 9) {
    const std::span<const float> ranges = train.samples[i].ranges;
    // One classifier pass for the estimate (or the hypotheses) and the
    // probabilities: the same answers as the separate calls.
    std::vector<double> p, q;
    const ResponsibleEstimate est = members[1].EstimateWithProbabilities(ranges, &p);
    EXPECT_TRUE(same(est.pose, members[1].Estimate(ranges).pose));
    EXPECT_EQ(p, members[1].RegionProbabilities(ranges));
    members[2].Hypotheses(ranges, 2, 0.0, &q);
    EXPECT_EQ(q, members[2].RegionProbabilities(ranges));
    const std::vector<EnsembleEstimate> h = EnsembleHypotheses(members, ranges, 2, 0.0);
    const EnsembleEstimate vote = EstimateByEnsemble(members, ranges);
    ASSERT_FALSE(h.empty());
    EXPECT_TRUE(same(h[0].pose, vote.pose));
    EXPECT_EQ(h[0].member, vote.member);
    EXPECT_NEAR(h[0].score, vote.score, 1e-12);
    // As many as the members' own hypotheses, each one of them.
    size_t expected = 0;
    for (const ResponsibleNets& m : members) expected += m.Hypotheses(ranges, 2, 0.0).size();
    ASSERT_EQ(h.size(), expected);
    most = std::max(most, h.size());
    for (size_t c = 0; c < h.size(); ++c) {
      bool found = false;
      for (const ResponsibleEstimate& e : members[h[c].member].Hypotheses(ranges, 2, 0.0)) {
        found = found || same(e.pose, h[c].pose);
      }
      EXPECT_TRUE(found) << i << " " << c;
      double score = 0.0;
      for (const ResponsibleNets& m : members) {
        score += m.RegionProbabilities(ranges)[m.split().Nearest(h[c].pose.translation())];
      }
      EXPECT_NEAR(h[c].score, score, 1e-9);
      if (c >= 2) {
        EXPECT_GE(h[c - 1].score, h[c].score);
      }
    }
  }
  EXPECT_GT(most, 3u);  // some member had a second hypothesis
  // Extra poses (the sequence vote's carried candidates) follow the
  // networks' own, in order, member -1, scored alike.
  {
    const std::span<const float> ranges = train.samples[4].ranges;
    const std::vector<Pose2D> extra = {{0.7, 0.6, 0.2}, {2.1, 1.3, -1.0}};
    const std::vector<EnsembleEstimate> plain = EnsembleHypotheses(members, ranges, 2, 0.0);
    const std::vector<EnsembleEstimate> h = EnsembleHypotheses(members, ranges, 2, 0.0, extra);
    ASSERT_EQ(h.size(), plain.size() + 2);
    for (size_t c = 0; c < plain.size(); ++c) EXPECT_TRUE(same(h[c].pose, plain[c].pose));
    for (size_t e = 0; e < extra.size(); ++e) {
      const EnsembleEstimate& x = h[plain.size() + e];
      EXPECT_TRUE(same(x.pose, extra[e]));
      EXPECT_EQ(x.member, -1);
      double score = 0.0;
      for (const ResponsibleNets& m : members) {
        score += m.RegionProbabilities(ranges)[m.split().Nearest(extra[e].translation())];
      }
      EXPECT_NEAR(x.score, score, 1e-9);
    }
  }
  EXPECT_THROW(EnsembleHypotheses(members, train.samples[0].ranges, 0, 0.0), InputError);
  EXPECT_THROW(
      EnsembleHypotheses(std::span<const ResponsibleNets>(), train.samples[0].ranges, 2, 0.0),
      InputError);
}

TEST(ResponsibleNetsTest, ClassifierWithItsOwnFeaturesSavesAndLoads) {
  const WorldSpec spec = TinyWorld();
  const Dataset train = Lattice(spec, 0.5, 2, 5);
  ResponsibleNetsOptions o = AlignedOptions(3, 30);
  o.classifier_features = ScanFeatures::kFourierMagnitude;
  o.classifier_fourier_terms = 12;
  const ResponsibleNets nets = ResponsibleNets::Train(train, o);
  // The classifier reads 12 magnitudes; the regions 2 * terms - 2 aligned
  // values.
  EXPECT_EQ(nets.classifier_codec().features, ScanFeatures::kFourierMagnitude);
  EXPECT_EQ(nets.classifier().num_inputs(), 12);
  EXPECT_EQ(nets.region_network(0).num_inputs(), nets.region_codec(0).num_inputs());
  EXPECT_NE(nets.classifier().num_inputs(), nets.region_codec(0).num_inputs());
  EXPECT_FALSE(nets.classifier_codec().input_mean.empty());  // standardised too
  const fs::path dir = SavedTo(nets, "cls");
  const ResponsibleNets back = io::ReadResponsibleNets(dir);
  EXPECT_EQ(back.classifier_codec().features, ScanFeatures::kFourierMagnitude);
  EXPECT_EQ(back.classifier_codec().fourier_terms, 12);
  ASSERT_TRUE(back.options().classifier_features.has_value());
  for (size_t i = 0; i < train.size(); i += 5) {
    const std::vector<double> pa = nets.RegionProbabilities(train.samples[i].ranges);
    const std::vector<double> pb = back.RegionProbabilities(train.samples[i].ranges);
    ASSERT_EQ(pa.size(), pb.size());
    for (size_t k = 0; k < pa.size(); ++k) EXPECT_NEAR(pa[k], pb[k], 1e-6);
    const ResponsibleEstimate a = nets.Estimate(train.samples[i].ranges);
    const ResponsibleEstimate b = back.Estimate(train.samples[i].ranges);
    EXPECT_EQ(a.region, b.region);
    EXPECT_NEAR(a.pose.x, b.pose.x, 1e-5);
  }
  fs::remove_all(dir);
}

TEST(ResponsibleNetsTest, LoadRejectsRegionsThatReadTheScanDifferently) {
  const WorldSpec spec = TinyWorld();
  const Dataset train = Lattice(spec, 0.5, 2, 5);
  const ResponsibleNets nets = ResponsibleNets::Train(train, AlignedOptions(3, 10));
  const fs::path dir = SavedTo(nets, "enc");
  nlohmann::json j = io::ReadJsonFile(dir / "responsible.json");
  j["regions"][1]["input_mean"][0] = 42.0;
  io::WriteJsonFile(dir / "responsible.json", j);
  try {
    io::ReadResponsibleNets(dir);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("region 1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("input encoding"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(ResponsibleNetsTest, PredictionBreaksTiesAndScoresConsistency) {
  const WorldSpec spec = TinyWorld();
  const Dataset train = Lattice(spec, 0.5, 2, 5);
  ResponsibleNetsOptions o = SmallOptions(4, 30);
  o.tie_margin = 1.0;  // always compare the candidates with the prediction
  const ResponsibleNets nets = ResponsibleNets::Train(train, o);
  const Sample& s = train.samples[train.size() / 2];
  const ResponsibleEstimate free = nets.Estimate(s.ranges);
  EXPECT_DOUBLE_EQ(free.consistency, 1.0);
  EXPECT_FALSE(free.tie_broken);
  // With a prediction at one region's own answer, that region answers.
  for (int k = 0; k < nets.regions(); ++k) {
    const Pose2D own = nets.RegionEstimate(k, s.ranges);
    const ResponsibleEstimate e = nets.Estimate(s.ranges, own);
    EXPECT_EQ(e.region, k);
    EXPECT_DOUBLE_EQ(e.consistency, 1.0);
  }
  // The consistency is the Gaussian of the distance to the prediction.
  const Pose2D pred{free.pose.x + 3, free.pose.y, 0};
  const ResponsibleEstimate far = nets.Estimate(s.ranges, pred);
  const double d = Distance(far.pose, pred), sd = o.consistency_stddev_m;
  EXPECT_NEAR(far.consistency, std::exp(-0.5 * d * d / (sd * sd)), 1e-12);
  EXPECT_LE(far.confidence, far.consistency + 1e-12);
  // Wrong beam count.
  std::vector<float> bad(5, 1.0f);
  EXPECT_THROW(nets.Estimate(bad), InputError);
}

TEST(ResponsibleNetsTest, SaveLoadRoundTripsAsFannFiles) {
  const WorldSpec spec = TinyWorld();
  const Dataset train = Lattice(spec, 0.5, 2, 5);
  const ResponsibleNets nets = ResponsibleNets::Train(train, SmallOptions(3, 20));
  const fs::path dir = SavedTo(nets, "test");
  EXPECT_TRUE(fs::exists(dir / "classifier.net"));
  EXPECT_TRUE(fs::exists(dir / "region_2.net"));
  const ResponsibleNets back = io::ReadResponsibleNets(dir);
  ASSERT_EQ(back.regions(), nets.regions());
  for (size_t i = 0; i < train.size(); i += 7) {
    const ResponsibleEstimate a = nets.Estimate(train.samples[i].ranges);
    const ResponsibleEstimate b = back.Estimate(train.samples[i].ranges);
    EXPECT_EQ(a.region, b.region);
    EXPECT_NEAR(a.pose.x, b.pose.x, 1e-5);
    EXPECT_NEAR(a.pose.y, b.pose.y, 1e-5);
    EXPECT_NEAR(a.pose.theta, b.pose.theta, 1e-5);
    EXPECT_NEAR(a.confidence, b.confidence, 1e-5);
  }
  fs::remove(dir / "region_1.net");
  EXPECT_THROW(io::ReadResponsibleNets(dir), InputError);
  fs::remove_all(dir);
}

TEST(OnlineLearnerTest, LearningLabelledScansReducesTheirError) {
  const WorldSpec spec = TinyWorld();
  const Dataset train = Lattice(spec, 0.5, 2, 5);
  ResponsibleNets nets = ResponsibleNets::Train(train, SmallOptions(2, 5));  // barely trained
  const Dataset seen = RandomPoses(spec, 24, 13);
  const double before = MedianPositionError(nets, seen);
  OnlineLearningOptions o;
  o.recent = 24;
  o.reservoir = 0;
  o.steps_per_scan = 3;
  OnlineLearner learner(nets, o);
  for (int pass = 0; pass < 4; ++pass) {
    for (const Sample& s : seen.samples) learner.Learn(s.ranges, s.pose);
  }
  EXPECT_GT(learner.updates(), 0);
  const double after = MedianPositionError(nets, seen);
  EXPECT_LT(after, 0.8 * before) << "before " << before << " after " << after;
  OnlineLearningOptions bad;
  bad.recent = 0;
  try {
    OnlineLearner l(nets, bad);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("adapt.recent"), std::string::npos);
  }
}

}  // namespace
}  // namespace annloc
