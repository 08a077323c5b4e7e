#include "annloc/io/model_io.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/io/atomic_file.h"
#include "annloc/io/fann_net_io.h"
#include "annloc/io/report.h"
#include "annloc/io/world_file.h"
#include "annloc/learned/localization_model.h"
#include "gtest/gtest.h"

#if __has_include(<floatfann.h>) && defined(ANNLOC_HAVE_FANN)
#include <floatfann.h>
#define ANNLOC_MODEL_TEST_FANN 1
#endif

namespace annloc {
namespace {

namespace fs = std::filesystem;

fs::path TempDir(const std::string& tag) {
  const fs::path p =
      fs::temp_directory_path() / ("annloc_model_" + tag + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

// A small model of a built-in world: 2 members so both roles are written.
ModelTrainingOptions TinyOptions() {
  ModelTrainingOptions o = ModelTrainingOptions::Quick();
  o.poses = 300;
  o.members = 2;
  o.regions = 2;
  o.sequence_regions = 3;
  o.profile_positions = 200;
  o.profile.split.regions = 2;
  o.profile.net.trainer.max_epochs = 3;
  o.seed = 7;
  return o;
}

struct Fixture {
  WorldSpec spec;
  LocalizationModel model;
};

const Fixture& Tiny() {
  static const Fixture f = [] {
    Fixture x;
    x.spec = io::LoadWorld("arena");
    x.spec.laser.fov = kPi;
    x.spec.laser.beams = 91;
    x.model = TrainModel(x.spec.world.grid, x.spec.laser, TinyOptions(), "arena");
    return x;
  }();
  return f;
}

std::vector<std::vector<float>> Scans(const WorldSpec& spec, int n) {
  std::vector<Pose2D> poses;
  for (int i = 0; i < n; ++i) poses.push_back({1.0 + 0.3 * i, 1.5, 0.4 * i});
  const Dataset d = ScanPoses(spec, poses, true, 3);
  std::vector<std::vector<float>> out;
  for (const Sample& s : d.samples) out.push_back(s.ranges);
  return out;
}

// Answers of every part of a model on some scans, for bit-for-bit
// comparison.
std::vector<double> Answers(const LocalizationModel& m, const WorldSpec& spec) {
  std::vector<double> out;
  SequenceLocalizer seq(m);
  LaserScan scan;
  scan.angle_min = m.laser.angle_min();
  scan.angle_increment = m.laser.angle_increment();
  scan.max_range = m.laser.max_range;
  for (const std::vector<float>& r : Scans(spec, 6)) {
    const EnsembleEstimate e = EstimateByEnsemble(m.members, r);
    out.insert(out.end(), {e.pose.x, e.pose.y, e.pose.theta, e.score});
    scan.ranges = r;
    const PoseEstimate s = seq.Update({}, scan);
    out.insert(out.end(), {s.pose.x, s.pose.y, s.pose.theta, s.confidence});
    out.push_back(m.profile->Check({1.0, 1.0, 0.0}, r, m.laser, 0.3, 1));
  }
  return out;
}

TEST(LocalizationModelTest, RoundTripGivesTheSameAnswersBitForBit) {
  const Fixture& f = Tiny();
  const fs::path dir = TempDir("roundtrip");
  io::WriteModel(dir, f.model, &f.spec.world.grid);
  const io::LoadedModel back = io::ReadModel(dir);
  ASSERT_TRUE(back.map.has_value());
  EXPECT_EQ(IdentifyMap(*back.map).hash, f.model.map.hash);
  EXPECT_EQ(back.model.map.hash, f.model.map.hash);
  EXPECT_EQ(back.model.members.size(), 2u);
  EXPECT_EQ(back.model.sequence_members.size(), 2u);
  EXPECT_EQ(back.model.laser.beams, 91);
  EXPECT_EQ(back.model.encoding, ScanFeatures::kWallAligned);
  EXPECT_EQ(back.model.provenance.seed, 7u);
  EXPECT_EQ(Answers(back.model, f.spec), Answers(f.model, f.spec));
  fs::remove_all(dir);
}

TEST(LocalizationModelTest, SameSeedGivesTheSameFilesWhateverTheThreads) {
  const Fixture& f = Tiny();
  ModelTrainingOptions o = TinyOptions();
  o.threads = 2;
  const LocalizationModel again = TrainModel(f.spec.world.grid, f.spec.laser, o, "arena");
  const fs::path a = TempDir("det_a"), b = TempDir("det_b");
  io::WriteModel(a, f.model, &f.spec.world.grid);
  io::WriteModel(b, again, &f.spec.world.grid);
  int files = 0;
  for (const auto& e : fs::recursive_directory_iterator(a)) {
    if (!e.is_regular_file()) continue;
    const fs::path rel = fs::relative(e.path(), a);
    std::string x = io::ReadFile(e.path()), y = io::ReadFile(b / rel);
    if (rel == "model.json") {
      // The training's wall time is the one field that differs.
      nlohmann::json jx = nlohmann::json::parse(x), jy = nlohmann::json::parse(y);
      jx["training"].erase("wall_time_s");
      jy["training"].erase("wall_time_s");
      EXPECT_EQ(jx.dump(), jy.dump());
    } else {
      EXPECT_EQ(x, y) << rel;
    }
    ++files;
  }
  EXPECT_GT(files, 10);
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST(LocalizationModelTest, MissingTruncatedOrEditedFilesNameTheFile) {
  const Fixture& f = Tiny();
  const fs::path dir = TempDir("bad");
  const auto expect_error = [&](const std::string& needle) {
    try {
      io::ReadModel(dir);
      ADD_FAILURE() << "no error for " << needle;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  io::WriteModel(dir, f.model, &f.spec.world.grid);
  fs::remove(dir / "member_1" / "region_0.net");
  expect_error("member_1/region_0.net: missing");

  io::WriteModel(dir, f.model, &f.spec.world.grid);
  {
    const std::string text = io::ReadFile(dir / "profile" / "region_1.net");
    io::WriteFileAtomic(dir / "profile" / "region_1.net", text.substr(0, text.size() / 2));
  }
  expect_error("profile/region_1.net: checksum");

  io::WriteModel(dir, f.model, &f.spec.world.grid);
  {
    std::string text = io::ReadFile(dir / "sequence_0" / "classifier.net");
    text[text.size() - 3] = text[text.size() - 3] == '1' ? '2' : '1';
    io::WriteFileAtomic(dir / "sequence_0" / "classifier.net", text);
  }
  expect_error("sequence_0/classifier.net: checksum");

  io::WriteModel(dir, f.model, &f.spec.world.grid);
  {
    const std::string text = io::ReadFile(dir / "model.json");
    io::WriteFileAtomic(dir / "model.json", text.substr(0, text.size() - 40));
  }
  expect_error("model.json");
  fs::remove_all(dir);
  expect_error("model.json: missing");
}

TEST(LocalizationModelTest, LaserOfAnotherGeometryIsRejectedNamingBoth) {
  const Fixture& f = Tiny();
  LaserOptions other = f.model.laser;
  other.beams = 181;
  try {
    CheckModelLaser(f.model, other, "m", "the log 'x.log'");
    ADD_FAILURE();
  } catch (const InputError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("91 beams"), std::string::npos) << w;
    EXPECT_NE(w.find("181 beams"), std::string::npos) << w;
  }
  EXPECT_NO_THROW(CheckModelLaser(f.model, f.model.laser, "m", "x"));
}

TEST(LocalizationModelTest, MapHashFollowsTheCells) {
  OccupancyGrid g(10, 8, 0.05, {1.0, 2.0, 0.0});
  const std::string h0 = IdentifyMap(g).hash;
  EXPECT_EQ(h0.rfind("fnv1a64:", 0), 0u);
  EXPECT_EQ(h0.size(), 8u + 16u);
  OccupancyGrid g2 = g;
  g2.Set({3, 4}, CellState::kOccupied);
  EXPECT_NE(IdentifyMap(g2).hash, h0);
  OccupancyGrid g3(10, 8, 0.05, {1.0 + 1e-9, 2.0, 0.0});
  EXPECT_EQ(IdentifyMap(g3).hash, h0);  // below what a map YAML keeps
}

TEST(LocalizationModelTest, EncodingFollowsTheFieldOfView) {
  LaserOptions l;
  EXPECT_EQ(EncodingForLaser(l), ScanFeatures::kAlignedFourier);
  l.fov = DegToRad(270);
  EXPECT_EQ(EncodingForLaser(l), ScanFeatures::kWallAligned);
  EXPECT_EQ(ModelLaserPreset("sick-lms-0.5deg").beams, 361);
  EXPECT_NEAR(RadToDeg(ModelLaserPreset("hokuyo-utm30lx").angle_increment()), 0.25, 1e-12);
  EXPECT_THROW(ModelLaserPreset("nope"), InputError);
}

TEST(LocalizationModelTest, MembersAreTheWallAlignedNetsForAnyFieldOfView) {
  const ResponsibleNetsOptions w = WallAlignedNets(false, 8);
  EXPECT_EQ(w.features, ScanFeatures::kWallAligned);
  EXPECT_FALSE(w.standardize);
  EXPECT_EQ(w.split.regions, 8);
  EXPECT_EQ(w.classifier.hidden, std::vector<int>{256});
  EXPECT_EQ(w.region_net.hidden, std::vector<int>{64});
  EXPECT_EQ(w.classifier.trainer.algorithm, nn::Algorithm::kAdam);
  EXPECT_EQ(w.region_net.trainer.max_epochs, 100);
  EXPECT_EQ(WallAlignedNets(true, 4).classifier.hidden, std::vector<int>{32});
  for (const char* name : {"sick-lms-1deg", "sick-lms-0.5deg", "hokuyo-utm30lx", "scan360"}) {
    const LaserOptions l = ModelLaserPreset(name);
    const ResponsibleNetsOptions m = ModelMemberOptions(l, false, 8);
    EXPECT_EQ(m.features, EncodingForLaser(l)) << name;
    EXPECT_EQ(m.standardize, w.standardize) << name;
    EXPECT_EQ(m.classifier.hidden, w.classifier.hidden) << name;
    EXPECT_EQ(m.region_net.hidden, w.region_net.hidden) << name;
    EXPECT_EQ(m.fourier_terms, 8) << name;
  }
}

#ifdef ANNLOC_MODEL_TEST_FANN
// libfann loads every network file of a model on its own and computes what
// annloc computes (float builds of both; 1e-5 absolute).
TEST(LocalizationModelTest, LibfannLoadsEveryNetFileWithTheSameOutputs) {
  const Fixture& f = Tiny();
  const fs::path dir = TempDir("fann");
  io::WriteModel(dir, f.model, &f.spec.world.grid);
  int nets = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.path().extension() != ".net") continue;
    struct fann* ann = fann_create_from_file(e.path().c_str());
    ASSERT_NE(ann, nullptr) << e.path();
    const nn::Network ours = io::ReadFannNet(e.path());
    ASSERT_EQ(static_cast<int>(fann_get_num_input(ann)), ours.num_inputs());
    std::vector<float> in(static_cast<size_t>(ours.num_inputs()));
    std::vector<float> out(static_cast<size_t>(ours.num_outputs()));
    Rng rng(5);
    for (int t = 0; t < 3; ++t) {
      for (float& v : in) v = static_cast<float>(Uniform(rng, -1.0, 1.0));
      ours.Run(in, out);
      const float* ref = fann_run(ann, in.data());
      for (size_t k = 0; k < out.size(); ++k) EXPECT_NEAR(out[k], ref[k], 1e-5) << e.path();
    }
    fann_destroy(ann);
    ++nets;
  }
  EXPECT_EQ(nets, 2 * 3 + 2 * 4 + 2);  // members (K + classifier), sequence, profile
  fs::remove_all(dir);
}
#endif

}  // namespace
}  // namespace annloc
