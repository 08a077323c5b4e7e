#include "annloc/learned/room_classifier.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "annloc/common/error.h"
#include "annloc/io/learned_io.h"
#include "annloc/io/world_file.h"
#include "annloc/learned/room_search.h"
#include "annloc/learned/scan_net.h"
#include "annloc/sim/collection.h"
#include "annloc/sim/test_worlds.h"

namespace annloc {
namespace {

namespace fs = std::filesystem;

RoomTrainingSettings TinySettings(RoomOutput output) {
  RoomTrainingSettings s;
  s.per_room = 120;
  s.headings = 1;
  s.test_per_room = 30;
  s.test_headings = 2;
  s.classifier.output = output;
  s.classifier.network.hidden = {16};
  s.classifier.network.trainer.max_epochs = 100;
  s.classifier.network.trainer.threads = 1;
  s.classifier.unknown_threshold = 0.6;
  return s;
}

// The rooms world is the reference world of the landmark experiments; a small
// classifier must already tell its seven rooms apart on held-out poses.
TEST(RoomClassifierTest, SoftmaxRecognisesRoomsOfTheRoomsWorld) {
  const WorldSpec spec = io::LoadWorld("rooms");
  TrainedRooms t = TrainRoomClassifier(spec, TinySettings(RoomOutput::kSoftmax), 7);
  EXPECT_EQ(t.classifier.num_rooms(), 7);
  const RoomEvaluation e = EvaluateRooms(t.classifier, spec.world, t.test, 2);
  // Held-out samples inside door zones are scored apart.
  EXPECT_EQ(e.rooms.total + e.doors.total, t.test.size());
  EXPECT_EQ(e.rooms.correct + e.rooms.wrong + e.rooms.unknown, e.rooms.total);
  EXPECT_GE(e.rooms.accuracy(), 0.9);  // measured 0.95
  // Probabilities of a softmax classifier sum to one.
  const RoomClassification c = t.classifier.Classify(t.test.samples[0].ranges);
  double sum = 0;
  for (float p : c.probabilities) sum += p;
  EXPECT_NEAR(sum, 1.0, 1e-4);
  EXPECT_EQ(c.unknown, c.confidence < 0.6);
}

TEST(RoomClassifierTest, SigmoidOutputsAreNormalisedAndConfidenceIsRawMax) {
  const WorldSpec spec = io::LoadWorld("rooms");
  TrainedRooms t = TrainRoomClassifier(spec, TinySettings(RoomOutput::kSigmoid), 7);
  const RoomEvaluation e = EvaluateRooms(t.classifier, spec.world, t.test, 1);
  EXPECT_GE(e.rooms.accuracy(), 0.85);  // measured 0.94
  const RoomClassification c = t.classifier.Classify(t.test.samples[3].ranges);
  double sum = 0;
  for (float p : c.probabilities) sum += p;
  EXPECT_NEAR(sum, 1.0, 1e-4);
  EXPECT_GE(c.confidence, 0.0);
  EXPECT_LE(c.confidence, 1.0);
}

TEST(RoomClassifierTest, SaveLoadRoundTripGivesTheSameAnswers) {
  const WorldSpec spec = io::LoadWorld("rooms");
  RoomTrainingSettings s = TinySettings(RoomOutput::kSoftmax);
  s.classifier.network.trainer.max_epochs = 5;
  TrainedRooms t = TrainRoomClassifier(spec, s, 3);
  const fs::path p =
      fs::temp_directory_path() / ("annloc_rooms_" + std::to_string(::getpid()) + ".net");
  io::WriteRoomClassifier(p, t.classifier);
  const RoomClassifier back =
      io::ReadRoomClassifier(p, t.classifier.room_names(), spec.laser, s.classifier);
  fs::remove(p);
  for (size_t i = 0; i < t.test.size(); i += 7) {
    const auto a = t.classifier.Classify(t.test.samples[i].ranges);
    const auto b = back.Classify(t.test.samples[i].ranges);
    EXPECT_EQ(a.room, b.room);
    EXPECT_NEAR(a.confidence, b.confidence, 1e-5);
  }
  // A network of the wrong shape is rejected.
  EXPECT_THROW(RoomClassifier(t.classifier.network(), {"a", "b"}, spec.laser, s.classifier),
               InputError);
}

TEST(RoomClassifierTest, WorldWithoutRoomsIsAClearError) {
  const WorldSpec spec = sim_testing::MakeArena(4.0, 3.0, false, false, 0.1);
  try {
    RequireRooms(spec, "landmarks");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("rooms"), std::string::npos) << e.what();
  }
}

TEST(RoomClassifierTest, DoorPosesLieInDoorZonesAndAcceptBothSides) {
  const WorldSpec spec = sim_testing::MakeArena(6.0, 4.0, false, true, 0.05);
  Rng rng(4);
  const auto poses = DoorPoses(spec.world, 0.2, 30, rng);
  ASSERT_EQ(poses.size(), 30u);
  for (const Pose2D& p : poses) {
    EXPECT_TRUE(spec.world.DoorAt(p.translation()).has_value());
    // The doorway joins west and east: both are acceptable answers.
    EXPECT_EQ(AcceptableRooms(spec.world, p.translation(), 0.6).size(), 2u);
  }
  Rng rng2(4);
  EXPECT_THROW(DoorPoses(sim_testing::MakeArena(4.0, 3.0, false, false, 0.1).world, 0.2, 3, rng2),
               InputError);
}

TEST(RoomShapeFeaturesTest, InvariantToTheHeadingAndRightOnACircle) {
  // A robot at the centre of a circle of radius 2 m: area pi r^2 (polygon of
  // 360 chords), every quantile 2 m, inverse-range spectrum 1/2 then 0.
  std::vector<float> r(360, 2.0f), f(RoomShapeFeatureCount(8));
  RoomShapeFeatures(r, 8.0, 2 * kPi / 360, true, 8, f);
  EXPECT_NEAR(f[0], 0.5 * 360 * 4.0 * std::sin(2 * kPi / 360), 1e-4);
  EXPECT_NEAR(f[0], kPi * 4.0, 1e-3);
  EXPECT_NEAR(f[1], 2 * kPi * 2.0, 1e-3);
  for (int q = 2; q <= 22; ++q) EXPECT_FLOAT_EQ(f[q], 2.0f);
  EXPECT_FLOAT_EQ(f[23], 0.0f);
  EXPECT_NEAR(f[24], 0.5, 1e-6);
  for (int k = 25; k < 32; ++k) EXPECT_NEAR(f[k], 0.0, 1e-6);
  // A real scan and the same scan turned by any number of beams.
  const WorldSpec spec = io::LoadWorld("rooms");
  const Dataset d = ScanPoses(spec, {{3.0, 9.0, 0.4}}, false, 1);
  const std::vector<float>& a = d.samples[0].ranges;
  std::vector<float> fa(RoomShapeFeatureCount(16)), fb(fa.size()), b(a.size());
  RoomShapeFeatures(a, 8.0, spec.laser.angle_increment(), true, 16, fa);
  for (int k : {1, 45, 180, 359}) {
    for (size_t i = 0; i < a.size(); ++i) b[i] = a[(i + k) % a.size()];
    RoomShapeFeatures(b, 8.0, spec.laser.angle_increment(), true, 16, fb);
    for (size_t j = 0; j < fa.size(); ++j) EXPECT_NEAR(fa[j], fb[j], 1e-4 * (1 + fa[j])) << j;
  }
  EXPECT_THROW(RoomShapeFeatures(a, 8.0, 0.01, true, 200, fa), InputError);
}

TEST(RoomClassifierTest, FoldedStandardisationComputesTheSameNetwork) {
  nn::NetworkOptions no;
  no.layers = {3, 4, 2};
  Rng rng(3);
  const nn::Network net = nn::Network::Create(no, rng);
  const std::vector<float> mean = {1.0f, -2.0f, 10.0f}, dev = {0.5f, 2.0f, 4.0f};
  nn::Network folded = net;
  FoldInputStandardization(folded, mean, dev);
  const std::vector<float> x = {1.3f, -1.0f, 14.0f};
  std::vector<float> z(3), a(2), b(2);
  for (int i = 0; i < 3; ++i) z[i] = (x[i] - mean[i]) / dev[i];
  net.Run(z, a);
  folded.Run(x, b);
  EXPECT_NEAR(a[0], b[0], 1e-5);
  EXPECT_NEAR(a[1], b[1], 1e-5);
  const std::vector<float> one = {1.0f};
  EXPECT_THROW(FoldInputStandardization(folded, one, one), InputError);
}

TEST(RoomClassifierTest, OptionsAreValidated) {
  RoomClassifierOptions o;
  o.unknown_threshold = 1.5;
  EXPECT_THROW(o.Validate(), InputError);
  EXPECT_THROW(RoomOutputFromName("tanh"), InputError);
  EXPECT_THROW(RoomFeaturesFromName("pixels"), InputError);
  EXPECT_EQ(RoomFeaturesFromName(RoomFeaturesName(RoomFeatures::kFourier)), RoomFeatures::kFourier);
}

}  // namespace
}  // namespace annloc
