// The node's localizer (ros/node_core.h) without ROS, on the shipped MIT
// CSAIL data: the map built from the corrected log, a quick model trained on
// it (`annloc train --quick`), scans and raw odometry of the raw log with
// the corrected log's poses as reference (csail-corrected-to-raw.txt).
//
// Global localization from no pose is checked over several seeds, each one
// an independent run (filter and particle spread seeded by ~seed): every
// seed must localize (10 consecutive reference poses within 0.5 m and 10
// deg, starting within the first 30 scans). A kidnapping (the robot moved
// to a far part of the log with no odometry across the jump) must be
// recovered from. The model's map check, a model for another laser and the
// map-free methods are checked too.
#include "ros/node_core.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/experiments/localize_run.h"
#include "annloc/io/carmen.h"
#include "annloc/io/csail_pairing.h"
#include "annloc/io/model_io.h"
#include "annloc/io/posed_scans.h"
#include "annloc/learned/known_pose_mapper.h"
#include "annloc/learned/localization_model.h"

namespace annloc::node {
namespace {

namespace fs = std::filesystem;

constexpr size_t kFirst = 61;  // the first raw scan with a reference pose

struct Data {
  OccupancyGrid grid;
  Grid node_grid;
  LaserOptions laser;                   // the raw log's
  std::vector<LocalizeRecord> records;  // the raw log from kFirst on
  fs::path model_dir;
};

const Data& Shared() {
  static const Data* d = [] {
    auto* out = new Data;
    const std::string corrected = "data/mit-csail/csail-corrected.log.gz";
    io::CarmenReadOptions ro;
    ro.skip_bad_lines = true;
    const io::CarmenLog clog = io::ReadCarmenLog(corrected, ro);
    KnownPoseMapperOptions mo;
    mo.max_range = 20.0;  // as `annloc map ... --max-range 20`
    out->grid = BuildKnownPoseMap(io::PosedScansFromCarmen(clog, corrected), mo).grid;
    out->node_grid.width = out->grid.width();
    out->node_grid.height = out->grid.height();
    out->node_grid.resolution = out->grid.resolution();
    out->node_grid.origin = {out->grid.origin().x, out->grid.origin().y, out->grid.origin().theta};
    for (const CellState c : out->grid.states()) {
      out->node_grid.data.push_back(c == CellState::kFree       ? 0
                                    : c == CellState::kOccupied ? 100
                                                                : -1);
    }
    const std::string raw = "data/mit-csail/mit-csail.clf.gz";
    const io::CarmenLog rlog = io::ReadCarmenLog(raw);
    out->laser = LaserFromCarmen(rlog, LaserOptions{}, raw);
    std::vector<LocalizeRecord> rec = RecordsFromCarmen(rlog, out->laser, raw);
    for (const io::CsailPair& p :
         io::ReadCsailPairing("data/mit-csail/csail-corrected-to-raw.txt")) {
      if (static_cast<size_t>(p.raw_index) < rec.size()) rec[p.raw_index].truth = p.corrected;
    }
    out->records.assign(rec.begin() + kFirst, rec.end());
    // The model, as `annloc train MAP --beams 361 --fov-deg 180 --max-range 20 --quick`.
    LaserOptions ml;
    ml.beams = out->laser.beams;
    ml.fov = out->laser.fov;
    ml.max_range = 20.0;
    ml.range_noise_stddev = 0.03;
    ModelTrainingOptions to = ModelTrainingOptions::Quick();
    to.threads = 2;
    out->model_dir = fs::temp_directory_path() / ("annloc_node_core_" + std::to_string(::getpid()));
    fs::remove_all(out->model_dir);
    io::WriteModel(out->model_dir, TrainModel(out->grid, ml, to, "csail"), &out->grid);
    std::atexit([] { fs::remove_all(Shared().model_dir); });
    return out;
  }();
  return *d;
}

Scan ToNodeScan(const LocalizeRecord& r) {
  Scan s;
  s.angle_min = r.scan.angle_min;
  s.angle_increment = r.scan.angle_increment;
  s.range_min = r.scan.min_range;
  s.range_max = r.scan.max_range;
  s.ranges = r.scan.ranges;
  s.stamp = r.time;
  return s;
}

// The filter settings of ros/config/csail.yaml (the node test's).
Params CsailParams(const std::string& method, uint64_t seed) {
  Params p;
  p.method = method;
  p.min_particles = 2000;
  p.max_particles = 5000;
  p.laser_max_beams = 60;
  p.resample_interval = 1;
  p.update_min_d = 0.0;
  p.update_min_a = 0.0;
  p.laser_max_range = 20.0;
  p.global_particles = 100000;
  p.recovery_alpha_slow = 0.001;
  p.recovery_alpha_fast = 0.1;
  p.seed = seed;
  p.model = Shared().model_dir.string();
  return p;
}

struct Trace {
  std::vector<double> error_m;    // per record with a reference pose
  std::vector<double> error_deg;  // same
  std::vector<size_t> index;      // its record index
};

// Feeds records [from, to) to 'core'; with 'kidnap_to', record
// kidnap_to + (k - kidnap_at) is fed in place of record k >= kidnap_at (a
// kidnapping: the odometry goes on from where it was, unaware of the jump).
Trace Feed(Core& core, size_t from, size_t to, std::optional<size_t> kidnap_to = std::nullopt,
           size_t kidnap_at = 0) {
  const Data& d = Shared();
  Trace out;
  bool jumped = false;
  Pose2D base;  // odometry frame correction after the jump
  for (size_t k = from; k < to; ++k) {
    size_t i = k;
    if (kidnap_to && k >= kidnap_at) {
      i = *kidnap_to + (k - kidnap_at);
      if (!jumped) {
        // Odometry continues from where it was: (last pose) * (new pose)^-1.
        const Pose2D before = d.records[kidnap_at - 1].odometry.current;
        const Pose2D after = d.records[i].odometry.previous;
        base = before * after.inverse();
        jumped = true;
      }
    }
    const LocalizeRecord& r = d.records[i];
    const Pose2D o = jumped ? base * r.odometry.current : r.odometry.current;
    std::string error;
    const Estimate e = core.Update({o.x, o.y, o.theta}, ToNodeScan(r),
                                   {d.laser.mount.x, d.laser.mount.y, d.laser.mount.theta}, &error);
    EXPECT_EQ(error, "");
    if (!r.truth) continue;
    out.index.push_back(k - from);
    if (!e.valid) {
      out.error_m.push_back(INFINITY);
      out.error_deg.push_back(INFINITY);
      continue;
    }
    out.error_m.push_back(std::hypot(e.pose.x - r.truth->x, e.pose.y - r.truth->y));
    out.error_deg.push_back(std::abs(RadToDeg(NormalizeAngle(e.pose.theta - r.truth->theta))));
  }
  return out;
}

// The record index (from the start of the run) of the first of 'hold'
// consecutive reference poses within 0.5 m and 10 deg at or after index
// 'after'; nullopt when none.
std::optional<size_t> LocalizedAt(const Trace& r, size_t after = 0, int hold = 10) {
  int run = 0;
  size_t start = 0;
  for (size_t j = 0; j < r.index.size(); ++j) {
    if (r.index[j] < after) continue;
    if (r.error_m[j] <= 0.5 && r.error_deg[j] <= 10.0) {
      if (run == 0) start = r.index[j];
      if (++run == hold) return start;
    } else {
      run = 0;
    }
  }
  return std::nullopt;
}

TEST(NodeCore, GlobalLocalizationOnEverySeed) {
  const char* env = std::getenv("ANNLOC_NODE_CORE_SEEDS");
  const int seeds = env ? std::max(1, std::atoi(env)) : 3;
  int localized = 0;
  for (int seed = 1; seed <= seeds; ++seed) {
    std::unique_ptr<Core> core = Core::Create(CsailParams("hybrid", seed), Shared().node_grid);
    core->GlobalLocalization();
    const Trace r = Feed(*core, 0, 100);
    const std::optional<size_t> at = LocalizedAt(r);
    std::printf("seed %d: localized at scan %s\n", seed,
                at ? std::to_string(*at).c_str() : "never");
    EXPECT_TRUE(at && *at < 30) << "seed " << seed;
    localized += at && *at < 30;
  }
  std::printf("%d of %d seeds localized within 30 scans\n", localized, seeds);
}

}  // namespace
}  // namespace annloc::node

namespace annloc::node {
namespace {

Covariance SmallCov() { return {0.01, 0, 0, 0, 0.01, 0, 0, 0, 0.0076}; }

TEST(NodeCore, RecoversFromAKidnapping) {
  const Data& d = Shared();
  // 40 scans of tracking, then the robot is 14 m away (record 400 on), the
  // odometry unaware of the jump.
  const size_t jump_at = 40, to = 400;
  const Params p = CsailParams("hybrid", 1);
  std::unique_ptr<Core> core = Core::Create(p, d.node_grid);
  const Pose2D start = *d.records[0].truth;
  core->SetPose({start.x, start.y, start.theta}, SmallCov());
  const Trace r = Feed(*core, 0, jump_at + 150, to, jump_at);
  size_t tt = to;
  while (!d.records[tt].truth) ++tt;
  const Pose2D a = *d.records[jump_at - 1].truth, b = *d.records[tt].truth;
  std::printf("jump of %.1f m\n", Distance(a, b));
  const std::optional<size_t> back = LocalizedAt(r, jump_at);
  std::printf("relocalized at scan %s\n", back ? std::to_string(*back).c_str() : "never");
  for (size_t j = 0; j < r.index.size() && r.index[j] < jump_at; ++j) {
    EXPECT_LT(r.error_m[j], 0.5) << "tracking before the jump, scan " << r.index[j];
  }
  EXPECT_GT(Distance(a, b), 5.0);
  ASSERT_TRUE(back.has_value());
  EXPECT_LT(*back, jump_at + 60);
}

TEST(NodeCore, ModelForAnotherMapIsAnErrorNamingBothHashes) {
  Grid other = Shared().node_grid;
  for (size_t i = 0; i < other.data.size(); i += 997) {
    if (other.data[i] == 0) other.data[i] = 100;
  }
  try {
    Core::Create(CsailParams("hybrid", 1), other);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("parameter '~model'"), std::string::npos) << what;
    EXPECT_NE(what.find("was trained on map fnv1a64:"), std::string::npos) << what;
    EXPECT_NE(what.find("the map given is map fnv1a64:"), std::string::npos) << what;
    EXPECT_NE(what.find("~allow_other_map"), std::string::npos) << what;
  }
  Params p = CsailParams("hybrid", 1);
  p.allow_other_map = true;
  EXPECT_NO_THROW(Core::Create(p, other));
}

TEST(NodeCore, ModelForAnotherLaserFallsBackToMcl) {
  const Data& d = Shared();
  // A model for a 1-degree SICK (181 beams) on the same map.
  const fs::path dir = d.model_dir.string() + "_sick1";
  io::WriteModel(
      dir,
      TrainModel(d.grid, ModelLaserPreset("sick-lms-1deg"), ModelTrainingOptions::Quick(), "csail"),
      &d.grid);
  Params p = CsailParams("hybrid", 1);
  p.model = dir.string();
  std::unique_ptr<Core> core = Core::Create(p, d.node_grid);
  fs::remove_all(dir);
  const Pose2D start = *d.records[0].truth;
  core->SetPose({start.x, start.y, start.theta}, SmallCov());
  std::string error;
  const LocalizeRecord& r = d.records[0];
  const Estimate e =
      core->Update({r.odometry.current.x, r.odometry.current.y, r.odometry.current.theta},
                   ToNodeScan(r), {d.laser.mount.x, d.laser.mount.y, 0.0}, &error);
  EXPECT_NE(error.find("181 beams"), std::string::npos) << error;
  EXPECT_NE(error.find("361 beams"), std::string::npos) << error;
  EXPECT_NE(error.find("continuing with MCL alone"), std::string::npos) << error;
  EXPECT_EQ(core->status().method, "mcl");
  EXPECT_EQ(core->status().fallback, error);
  EXPECT_TRUE(e.valid);
  EXPECT_LT(Distance(Pose2D{e.pose.x, e.pose.y, 0.0}, Pose2D{start.x, start.y, 0.0}), 0.5);
  // The next scan: no second error.
  const LocalizeRecord& r1 = d.records[1];
  error.clear();
  core->Update({r1.odometry.current.x, r1.odometry.current.y, r1.odometry.current.theta},
               ToNodeScan(r1), {d.laser.mount.x, d.laser.mount.y, 0.0}, &error);
  EXPECT_EQ(error, "");
}

// ann and sequence need no map: Create with an empty grid, estimates at
// every scan from the model alone.
TEST(NodeCore, MapFreeMethodsRunOnTheModel) {
  for (const std::string method : {"ann", "sequence"}) {
    std::unique_ptr<Core> core = Core::Create(CsailParams(method, 1), Grid{});
    const Trace r = Feed(*core, 0, 30);
    EXPECT_EQ(core->status().method, method);
    EXPECT_EQ(core->status().model, Shared().model_dir.string());
    EXPECT_TRUE(core->Particles().empty());
    EXPECT_FALSE(core->Candidates().empty()) << method;
    for (double e : r.error_m) EXPECT_TRUE(std::isfinite(e)) << method;
  }
  // sequence without a model: an error naming ~model.
  Params p = CsailParams("sequence", 1);
  p.model.clear();
  try {
    Core::Create(p, Shared().node_grid);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("~model"), std::string::npos) << e.what();
  }
  // A map-based method with no map: an error.
  EXPECT_THROW(Core::Create(CsailParams("hybrid", 1), Grid{}), InputError);
}

}  // namespace
}  // namespace annloc::node

namespace annloc::node {
namespace {

// A wrong initialpose (a click at the wrong place): the pose of the first
// record whose reference pose is 10 m (+-0.5 m) from the robot's, with the
// robot's heading. The scans do not fit there (Params::relocalize_fit): the
// node relocalizes globally and must hold the robot (10 consecutive
// reference poses within 0.5 m and 10 deg) from scan 10 on at the latest.
// A correct start relocalizes at none of the first 200 scans.
TEST(NodeCore, RelocalizesAfterAWrongInitialPose) {
  const Data& d = Shared();
  const Pose2D start = *d.records[0].truth;
  std::optional<Pose2D> wrong;
  for (const LocalizeRecord& r : d.records) {
    if (r.truth && std::abs(Distance(*r.truth, start) - 10.0) < 0.5) {
      wrong = Pose2D{r.truth->x, r.truth->y, start.theta};
      break;
    }
  }
  ASSERT_TRUE(wrong.has_value());
  std::unique_ptr<Core> core = Core::Create(CsailParams("hybrid", 1), d.node_grid);
  core->SetPose({wrong->x, wrong->y, wrong->theta}, SmallCov());
  const Trace r = Feed(*core, 0, 60);
  const std::optional<size_t> back = LocalizedAt(r);
  std::printf("wrong pose %.1f m off: %ld relocalization(s), localized at scan %s\n",
              Distance(*wrong, start), core->status().relocalizations,
              back ? std::to_string(*back).c_str() : "never");
  ASSERT_FALSE(r.error_m.empty());
  EXPECT_GT(r.error_m.front(), 5.0);  // the first estimate is at the wrong pose
  EXPECT_GE(core->status().relocalizations, 1);
  ASSERT_TRUE(back.has_value());
  EXPECT_LE(*back, 10u);

  std::unique_ptr<Core> right = Core::Create(CsailParams("hybrid", 1), d.node_grid);
  right->SetPose({start.x, start.y, start.theta}, SmallCov());
  const Trace t = Feed(*right, 0, 200);
  EXPECT_EQ(right->status().relocalizations, 0);
  EXPECT_LT(*std::max_element(t.error_m.begin(), t.error_m.end()), 0.5);
}

}  // namespace
}  // namespace annloc::node
