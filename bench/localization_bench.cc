// Localization and planning speed: MCL update time against particle count
// and beam count, Markov grid update time against world size, the
// responsible networks' answer against their region count, the ensemble
// that `real` scores and its wall direction, A* and the
// cost-to-go field on a 20 m x 12 m map.
//
// The MCL goal: <= 2 ms per update at 5000 particles and 60
// beams on one core. Run: build/release/bench/localization_bench
//   --benchmark_filter=Mcl

#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "annloc/common/random.h"
#include "annloc/learned/range_profile_nets.h"
#include "annloc/learned/responsible_nets.h"
#include "annloc/learned/scan_net.h"
#include "annloc/learned/sequence_vote.h"
#include "annloc/learned/steering_net.h"
#include "annloc/localization/markov.h"
#include "annloc/localization/mcl.h"
#include "annloc/nn/trainer.h"
#include "annloc/planning/astar.h"
#include "annloc/sensor/laser.h"
#include "annloc/sensor/ray_caster.h"
#include "annloc/sim/motion_model.h"
#include "annloc/world/world.h"

namespace annloc {
namespace {

// A walled 'w' x 'h' m world at 'res' with a fixed, seeded set of boxes
// (about one per 6 m^2), like an office floor.
OccupancyGrid BenchWorld(double w, double h, double res) {
  const int cw = static_cast<int>(std::lround(w / res));
  const int ch = static_cast<int>(std::lround(h / res));
  OccupancyGrid g(cw, ch, res);
  for (int x = 0; x < cw; ++x) {
    g.Set({x, 0}, CellState::kOccupied);
    g.Set({x, ch - 1}, CellState::kOccupied);
  }
  for (int y = 0; y < ch; ++y) {
    g.Set({0, y}, CellState::kOccupied);
    g.Set({cw - 1, y}, CellState::kOccupied);
  }
  Rng rng(42);
  std::vector<Item> items;
  const int n = static_cast<int>(w * h / 6.0);
  for (int i = 0; i < n; ++i) {
    Item it;
    it.pose = {Uniform(rng, 1.0, w - 1.0), Uniform(rng, 1.0, h - 1.0), Uniform(rng, -kPi, kPi)};
    it.size = {Uniform(rng, 0.2, 1.5), Uniform(rng, 0.2, 0.6)};
    items.push_back(it);
  }
  return DrawItems(g, items);
}

// A free pose near the middle of the world.
Pose2D FreePoseNear(const OccupancyGrid& g, double x, double y) {
  for (double r = 0.0; r < 5.0; r += 0.1) {
    for (int k = 0; k < 16; ++k) {
      const Eigen::Vector2d p(x + r * std::cos(k * kPi / 8), y + r * std::sin(k * kPi / 8));
      if (g.IsFreeAt(p) && g.IsFreeAt(p + Eigen::Vector2d(0.3, 0)) &&
          g.IsFreeAt(p - Eigen::Vector2d(0.3, 0))) {
        return {p.x(), p.y(), 0.3};
      }
    }
  }
  return {x, y, 0.3};
}

struct MclFixture {
  OccupancyGrid grid = BenchWorld(20.0, 12.0, 0.05);
  LaserOptions laser = LaserPreset("sick");  // 181 beams, 8 m
  std::vector<LaserScan> scans;
  Pose2D pose;

  MclFixture() {
    pose = FreePoseNear(grid, 10.0, 6.0);
    const RayCaster caster(grid);
    const Laser l(laser);
    Rng rng(7);
    // Scans around the pose (the robot wiggles in place).
    for (int i = 0; i < 8; ++i) {
      const Pose2D p{pose.x + 0.02 * i, pose.y, pose.theta + 0.01 * i};
      scans.push_back(l.Scan(caster, p, &rng));
    }
  }
};

const MclFixture& Fixture() {
  static const MclFixture* f = new MclFixture();
  return *f;
}

void RunMcl(benchmark::State& state, int particles, int beams) {
  const MclFixture& f = Fixture();
  MclOptions o;
  o.kld_sampling = false;
  o.min_particles = o.max_particles = particles;
  o.sensor.max_beams = beams;
  o.update_min_d = 0.0;  // every call runs the full filter update
  o.update_min_a = 0.0;
  o.resample_interval = 1;
  MclLocalizer mcl(f.grid, f.laser, o);
  mcl.Reset(f.pose, Eigen::Vector3d(0.04, 0.04, 0.01).asDiagonal());
  Pose2D odom;
  size_t i = 0;
  for (auto _ : state) {
    // 2 cm forward and back: a real (noisy) motion update every time.
    const Pose2D next = odom * Pose2D{(i % 2 == 0) ? 0.02 : -0.02, 0.0, 0.01};
    benchmark::DoNotOptimize(mcl.Update({odom, next}, f.scans[i % f.scans.size()]));
    odom = next;
    ++i;
  }
  state.counters["particles/s"] = benchmark::Counter(static_cast<double>(particles),
                                                     benchmark::Counter::kIsIterationInvariantRate);
  state.counters["runtime_MB"] = static_cast<double>(mcl.RuntimeBytes()) / 1e6;
}

// MCL update vs particle count at 60 beams (nav2's max_beams).
void BM_MclUpdateParticles(benchmark::State& state) {
  RunMcl(state, static_cast<int>(state.range(0)), 60);
  state.SetComplexityN(state.range(0));
}
BENCHMARK(BM_MclUpdateParticles)
    ->Arg(500)
    ->Arg(1000)
    ->Arg(2000)
    ->Arg(5000)  // the 2 ms target
    ->Arg(10000)
    ->Arg(20000)
    ->Complexity(benchmark::oN)
    ->Unit(benchmark::kMillisecond);

// MCL update vs beams used at 5000 particles (the scan has 181 beams).
void BM_MclUpdateBeams(benchmark::State& state) {
  RunMcl(state, 5000, static_cast<int>(state.range(0)));
  state.SetComplexityN(state.range(0));
}
BENCHMARK(BM_MclUpdateBeams)
    ->Arg(30)  // AMCL laser_max_beams
    ->Arg(60)  // nav2 max_beams
    ->Arg(90)
    ->Arg(180)
    ->Complexity(benchmark::oN)
    ->Unit(benchmark::kMillisecond);

// Beam model (ray casting per particle and beam), for comparison.
void BM_MclUpdateBeamModel(benchmark::State& state) {
  const MclFixture& f = Fixture();
  MclOptions o;
  o.kld_sampling = false;
  o.min_particles = o.max_particles = static_cast<int>(state.range(0));
  o.sensor.type = SensorModelType::kBeam;
  o.sensor.max_beams = 60;
  o.update_min_d = o.update_min_a = 0.0;
  o.resample_interval = 1;
  MclLocalizer mcl(f.grid, f.laser, o);
  mcl.Reset(f.pose, Eigen::Vector3d(0.04, 0.04, 0.01).asDiagonal());
  Pose2D odom;
  size_t i = 0;
  for (auto _ : state) {
    const Pose2D next = odom * Pose2D{(i % 2 == 0) ? 0.02 : -0.02, 0.0, 0.01};
    benchmark::DoNotOptimize(mcl.Update({odom, next}, f.scans[i % f.scans.size()]));
    odom = next;
    ++i;
  }
}
BENCHMARK(BM_MclUpdateBeamModel)->Arg(500)->Arg(5000)->Unit(benchmark::kMillisecond);

// Markov grid update (0.2 m x 5 degrees, 30 beams) vs world size; range(0)
// is the world's width in metres, height = 0.6 width.
void BM_MarkovUpdate(benchmark::State& state) {
  const double w = static_cast<double>(state.range(0));
  const OccupancyGrid grid = BenchWorld(w, 0.6 * w, 0.05);
  const LaserOptions laser = LaserPreset("sick");
  const Pose2D pose = FreePoseNear(grid, w / 2, 0.3 * w);
  const RayCaster caster(grid);
  const Laser l(laser);
  Rng rng(3);
  const LaserScan scan = l.Scan(caster, pose, &rng);
  MarkovOptions o;
  o.update_min_d = o.update_min_a = 0.0;
  MarkovLocalizer markov(grid, laser, o);
  markov.ResetGlobal();  // every cell alive: the worst case
  Pose2D odom;
  size_t i = 0;
  for (auto _ : state) {
    state.PauseTiming();
    markov.ResetGlobal();
    state.ResumeTiming();
    const Pose2D next = odom * Pose2D{(i % 2 == 0) ? 0.2 : -0.2, 0.0, 0.05};
    benchmark::DoNotOptimize(markov.Update({odom, next}, scan));
    odom = next;
    ++i;
  }
  const double cells = static_cast<double>(markov.nx()) * markov.ny() * markov.ntheta();
  state.counters["cells"] = cells;
  state.counters["cells/s"] =
      benchmark::Counter(cells, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["runtime_MB"] = static_cast<double>(markov.RuntimeBytes()) / 1e6;
  state.SetComplexityN(static_cast<int64_t>(cells));
}
BENCHMARK(BM_MarkovUpdate)
    ->Arg(5)   // 5 m x 3 m
    ->Arg(10)  // 10 m x 6 m
    ->Arg(20)  // 20 m x 12 m
    ->Complexity(benchmark::oN)
    ->Unit(benchmark::kMillisecond);

// The responsible networks' answer per scan (the network's cost
// against an MCL update): K regions on the same 20 m x 12 m world, aligned
// features of a 360-beam laser (8 terms), region networks 64 hidden, the
// classifier AutoClassifierHidden(K) wide, as grid's defaults, trained
// briefly (region networks 200 RPROP epochs, the classifier 30 epochs of
// mini-batch Adam). The cost depends on the networks' shapes and on how
// often the answering network places the robot outside its region (the
// self-check then asks up to 2 more), so the networks must be trained.
struct NetsFixture {
  ResponsibleNets nets;
  std::vector<std::vector<float>> scans;
  double self_checked = 0.0;  // share of the scans whose answer was self-checked
};

const NetsFixture& Nets(int regions) {
  static std::map<int, std::unique_ptr<NetsFixture>> cache;
  std::unique_ptr<NetsFixture>& f = cache[regions];
  if (f) return *f;
  f = std::make_unique<NetsFixture>();
  WorldSpec spec;
  spec.world.grid = BenchWorld(20.0, 12.0, 0.05);
  spec.laser = LaserPreset("360");
  Rng rng(11);
  std::vector<Pose2D> poses;
  for (double y = 0.3; y < 11.7; y += 0.2) {
    for (double x = 0.3; x < 19.7; x += 0.2) {
      if (spec.world.grid.IsFreeAt({x, y})) poses.push_back({x, y, Uniform(rng, -kPi, kPi)});
    }
  }
  const Dataset data = ScanPoses(spec, poses, true, 12);
  ResponsibleNetsOptions o;
  o.split.regions = regions;
  o.features = ScanFeatures::kAlignedFourier;
  o.fourier_terms = 8;
  o.standardize = true;
  o.region_net.hidden = {64};
  o.region_net.trainer.max_epochs = 200;
  o.classifier.hidden = {AutoClassifierHidden(regions)};
  o.classifier.trainer.algorithm = nn::Algorithm::kAdam;
  o.classifier.trainer.batch_size = 256;
  o.classifier.trainer.adam_learning_rate = 0.005f;
  o.classifier.trainer.max_epochs = 30;
  o.threads = 2;
  f->nets = ResponsibleNets::Train(data, o);
  int checked = 0;
  for (size_t i = 0; i < data.size(); i += data.size() / 64) {
    f->scans.push_back(data.samples[i].ranges);
    checked += f->nets.Estimate(f->scans.back()).self_checked ? 1 : 0;
  }
  f->self_checked = static_cast<double>(checked) / static_cast<double>(f->scans.size());
  return *f;
}

// ResponsibleNets::Estimate (classifier, then the chosen region's network)
// vs regions; compare with BM_MclUpdateParticles/5000 (the hybrid runs both).
void BM_ResponsibleEstimate(benchmark::State& state) {
  const NetsFixture& f = Nets(static_cast<int>(state.range(0)));
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(f.nets.Estimate(f.scans[i++ % f.scans.size()]).pose.x);
  }
  state.counters["network_bytes"] = static_cast<double>(f.nets.ByteSize());
  state.counters["self_checked"] = f.self_checked;
}
BENCHMARK(BM_ResponsibleEstimate)->Arg(9)->Arg(39)->Arg(256)->Unit(benchmark::kMicrosecond);

// The hybrid's proposal: up to 4 candidate poses per scan.
void BM_ResponsibleHypotheses4(benchmark::State& state) {
  const NetsFixture& f = Nets(static_cast<int>(state.range(0)));
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(f.nets.Hypotheses(f.scans[i++ % f.scans.size()], 4, 0.0).size());
  }
}
BENCHMARK(BM_ResponsibleHypotheses4)->Arg(9)->Arg(39)->Arg(256)->Unit(benchmark::kMicrosecond);

// The ANN that `real` scores against dead reckoning, per scan: an ensemble
// of M members of 8 responsible networks each on wall-aligned features of a
// 181-beam, 180-degree laser (720 inputs), classifier 256 hidden, region
// networks 64, as real's defaults, trained briefly (10 epochs of mini-batch
// Adam) on the 20 m x 12 m world. M = 1 is one member's Estimate; M = 3
// runs every member's Estimate, whose classifier pass also gives the
// vote's probabilities. Compare with BM_MclUpdateParticles/5000.
struct EnsembleFixture {
  std::vector<ResponsibleNets> members;
  std::vector<std::vector<float>> scans;
  std::vector<Pose2D> scan_poses;
  LaserOptions laser;
  // Range-profile networks of the same world at the sizes experiment real
  // uses (128 regions, 72 bearings, 2 x 64 hidden), briefly trained: the
  // cost of a check does not depend on how well they learned.
  std::optional<RangeProfileNets> profile;
};

const EnsembleFixture& Ensemble() {
  static std::unique_ptr<EnsembleFixture> f;
  if (f) return *f;
  f = std::make_unique<EnsembleFixture>();
  WorldSpec spec;
  spec.world.grid = BenchWorld(20.0, 12.0, 0.05);
  spec.laser = LaserPreset("sick");
  spec.laser.max_range = 20.0;
  f->laser = spec.laser;
  Rng rng(13);
  std::vector<Pose2D> poses;
  while (poses.size() < 3000) {
    const Pose2D p{Uniform(rng, 0.3, 19.7), Uniform(rng, 0.3, 11.7), Uniform(rng, -kPi, kPi)};
    if (spec.world.grid.IsFreeAt(p.translation())) poses.push_back(p);
  }
  const Dataset data = ScanPoses(spec, poses, true, 14);
  for (int m = 0; m < 3; ++m) {
    ResponsibleNetsOptions o;
    o.split.regions = 8;
    o.features = ScanFeatures::kWallAligned;
    o.classifier.hidden = {256};
    o.region_net.hidden = {64};
    for (nn::TrainerOptions* t : {&o.classifier.trainer, &o.region_net.trainer}) {
      t->algorithm = nn::Algorithm::kAdam;
      t->batch_size = 256;
      t->adam_learning_rate = 0.003f;
      t->max_epochs = 10;
    }
    o.seed = static_cast<uint64_t>(m + 1);
    o.threads = 2;
    f->members.push_back(ResponsibleNets::Train(data, o));
  }
  for (size_t i = 0; i < data.size(); i += data.size() / 64) {
    f->scans.push_back(data.samples[i].ranges);
    f->scan_poses.push_back(data.samples[i].pose);
  }
  const RayCaster caster(spec.world.grid);
  std::vector<Eigen::Vector2d> positions;
  std::vector<std::vector<float>> profiles;
  for (const Pose2D& p : poses) {
    positions.push_back(p.translation());
    std::vector<float> pr(72);
    for (int j = 0; j < 72; ++j)
      pr[j] = static_cast<float>(caster.Cast(p.translation(), 2 * kPi * j / 72, 20.0));
    profiles.push_back(std::move(pr));
  }
  RangeProfileNetsOptions po;
  po.max_range = 20.0;
  po.net.trainer.max_epochs = 2;
  po.threads = 2;
  f->profile = RangeProfileNets::Train(positions, profiles, po);
  return *f;
}

void BM_EnsembleEstimate(benchmark::State& state) {
  const EnsembleFixture& f = Ensemble();
  const std::span<const ResponsibleNets> members(f.members.data(),
                                                 static_cast<size_t>(state.range(0)));
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(EstimateByEnsemble(members, f.scans[i++ % f.scans.size()]).pose.x);
  }
}
BENCHMARK(BM_EnsembleEstimate)->Arg(1)->Arg(3)->Unit(benchmark::kMicrosecond);

// The sequence vote on the same scans (default options: up to 24 candidates
// per member, the Viterbi step over the previous scan's candidates), to
// set beside BM_EnsembleEstimate.
void BM_SequenceVoteUpdate(benchmark::State& state) {
  const EnsembleFixture& f = Ensemble();
  const std::span<const ResponsibleNets> members(f.members.data(),
                                                 static_cast<size_t>(state.range(0)));
  SequenceVote vote(members, SequenceVoteOptions{});
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(vote.Update(f.scans[i++ % f.scans.size()], 1.0).pose.x);
  }
}
BENCHMARK(BM_SequenceVoteUpdate)->Arg(1)->Arg(3)->Unit(benchmark::kMicrosecond);

// One range-profile check of a 181-beam scan at its own pose, every 4th
// beam (experiment real's stride): a forward pass of the pose's region
// network and 46 interpolated comparisons.
void BM_RangeProfileCheck(benchmark::State& state) {
  const EnsembleFixture& f = Ensemble();
  size_t i = 0;
  for (auto _ : state) {
    const size_t k = i++ % f.scans.size();
    benchmark::DoNotOptimize(f.profile->Check(f.scan_poses[k], f.scans[k], f.laser, 0.3, 4));
  }
}
BENCHMARK(BM_RangeProfileCheck)->Unit(benchmark::kMicrosecond);

// The sequence vote with experiment real's check: every candidate refined
// on the range-profile networks (up to 48 checks), 8 carried, weight 20;
// to set beside BM_SequenceVoteUpdate.
void BM_SequenceVoteUpdateChecked(benchmark::State& state) {
  const EnsembleFixture& f = Ensemble();
  const std::span<const ResponsibleNets> members(f.members.data(),
                                                 static_cast<size_t>(state.range(0)));
  SequenceVoteOptions o;
  o.check_weight = 20.0;
  o.refine_evaluations = 48;
  o.carry = 8;
  SequenceVote vote(members, o, [&](const Pose2D& pose, std::span<const float> ranges) {
    return f.profile->Check(pose, ranges, f.laser, 0.3, 4);
  });
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(vote.Update(f.scans[i++ % f.scans.size()], 1.0).pose.x);
  }
}
BENCHMARK(BM_SequenceVoteUpdateChecked)->Arg(3)->Unit(benchmark::kMicrosecond);

// DominantWallDirection alone on the same 181-beam scans (line fits over
// 25-beam windows by prefix sums, a 90-bin histogram).
void BM_DominantWallDirection(benchmark::State& state) {
  const EnsembleFixture& f = Ensemble();
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(DominantWallDirection(f.scans[i++ % f.scans.size()],
                                                   f.laser.angle_min(), f.laser.angle_increment(),
                                                   f.laser.max_range));
  }
}
BENCHMARK(BM_DominantWallDirection)->Unit(benchmark::kMicrosecond);

// A* corner to corner on 20 m x 12 m at 0.05 m (400 x 240 cells).
void BM_AStar(benchmark::State& state) {
  const OccupancyGrid grid = BenchWorld(20.0, 12.0, 0.05);
  const GridPlanner planner(grid, {});
  const Pose2D a = FreePoseNear(grid, 1.0, 1.0), b = FreePoseNear(grid, 19.0, 11.0);
  size_t expansions = 0;
  for (auto _ : state) {
    const Plan p = planner.PlanPath(a.translation(), b.translation());
    expansions = p.expansions;
    benchmark::DoNotOptimize(p.length_m);
  }
  state.counters["expansions"] = static_cast<double>(expansions);
}
BENCHMARK(BM_AStar)->Unit(benchmark::kMillisecond);

// The cost-to-go field to one room-sized goal set on the same map.
void BM_CostToGo(benchmark::State& state) {
  const OccupancyGrid grid = BenchWorld(20.0, 12.0, 0.05);
  const GridPlanner planner(grid, {});
  std::vector<CellIndex> goals;
  for (int y = 20; y < 60; ++y)
    for (int x = 20; x < 80; ++x) goals.push_back({x, y});
  for (auto _ : state) benchmark::DoNotOptimize(planner.CostToGoal(goals).cost.data());
}
BENCHMARK(BM_CostToGo)->Unit(benchmark::kMillisecond);

// One epoch of the responsible networks' classifier as compare trains it on
// willow (DefaultGridNets, full): 16 standardised aligned-Fourier inputs, 64
// SIGMOID_SYMMETRIC hidden, a softmax over K = range(0) regions, mini-batch
// Adam (batches of 256), one thread, on 16384 random samples. Willow's
// 141k samples x 200 epochs at K = 256 are the longest single training in
// `annloc reproduce` (compare's critical path); the per-sample time here
// times 2.8e7 gives it.
void BM_ClassifierAdamEpoch(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  constexpr int kInputs = 16, kSamples = 16384;
  Rng rng(5);
  nn::TrainData data;
  std::vector<float> in(kInputs), out(k);
  for (int i = 0; i < kSamples; ++i) {
    for (float& v : in) v = static_cast<float>(Gaussian(rng, 0.0, 1.0));
    std::fill(out.begin(), out.end(), 0.0f);
    out[UniformIndex(rng, static_cast<size_t>(k))] = 1.0f;
    data.Add(in, out);
  }
  nn::NetworkOptions no;
  no.layers = {kInputs, 64, k};
  no.hidden_activation = nn::Activation::kSigmoidSymmetric;
  no.output_activation = nn::Activation::kSoftmax;
  no.output_steepness = 1.0f;
  no.init = nn::WeightInit::kNguyenWidrow;
  nn::TrainerOptions to;
  to.algorithm = nn::Algorithm::kAdam;
  to.batch_size = 256;
  to.adam_learning_rate = 0.005f;
  nn::Trainer trainer(nn::Network::Create(no, rng), to);
  for (auto _ : state) benchmark::DoNotOptimize(trainer.TrainEpoch(data).mse);
  state.SetItemsProcessed(state.iterations() * kSamples);
}
BENCHMARK(BM_ClassifierAdamEpoch)->Arg(39)->Arg(256)->Unit(benchmark::kMillisecond);

// The steering network's canonical frame (steering_net.h CanonicalShift)
// on 360-degree, 120-beam scans of the bench world: arg 0 the first
// harmonic, 1 the walls (the default: DominantWallDirection, then the axis
// nearest the harmonic). To set beside BM_SteeringEncode, the rest of the
// controller's input encoding, in the same run.
struct SteeringFixture {
  std::vector<std::vector<float>> scans;
  double max_range = 8.0;
};

const SteeringFixture& Steering() {
  static std::unique_ptr<SteeringFixture> f;
  if (f) return *f;
  f = std::make_unique<SteeringFixture>();
  const OccupancyGrid grid = BenchWorld(20.0, 12.0, 0.05);
  const RayCaster caster(grid);
  LaserOptions lo;
  lo.fov = 2 * kPi;
  lo.beams = 120;
  lo.max_range = f->max_range;
  const Laser laser(lo);
  Rng rng(21);
  while (f->scans.size() < 256) {
    const Pose2D p{Uniform(rng, 0.3, 19.7), Uniform(rng, 0.3, 11.7), Uniform(rng, -kPi, kPi)};
    if (grid.IsFreeAt(p.translation())) f->scans.push_back(laser.Scan(caster, p, &rng).ranges);
  }
  return *f;
}

void BM_CanonicalShift(benchmark::State& state) {
  const SteeringFixture& f = Steering();
  SteeringOptions o;
  o.frame = state.range(0) == 0 ? SteeringFrame::kHarmonic : SteeringFrame::kWalls;
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(CanonicalShift(f.scans[i++ % f.scans.size()], f.max_range, o));
  }
}
BENCHMARK(BM_CanonicalShift)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_SteeringEncode(benchmark::State& state) {
  const SteeringFixture& f = Steering();
  const SteeringOptions o;
  constexpr int kRooms = 4;
  std::vector<float> in(static_cast<size_t>(SteeringInputs(o, kRooms)));
  size_t i = 0;
  for (auto _ : state) {
    EncodeSteeringInput(f.scans[i++ % f.scans.size()], f.max_range, 1, kRooms, o, in, 17);
    benchmark::DoNotOptimize(in.data());
  }
}
BENCHMARK(BM_SteeringEncode)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace annloc

BENCHMARK_MAIN();
