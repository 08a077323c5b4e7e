#include "annloc/io/dataset_io.h"

#include <filesystem>

#include "annloc/common/error.h"
#include "annloc/io/atomic_file.h"
#include "annloc/io/fann_data_io.h"
#include "annloc/sim/collection.h"
#include "annloc/sim/test_worlds.h"
#include "gtest/gtest.h"

namespace annloc::io {
namespace {

namespace fs = std::filesystem;

fs::path TempPath(const std::string& name) {
  return fs::temp_directory_path() / ("annloc_dataset_io_test_" + name);
}

Dataset RoomsDataset() {
  const WorldSpec spec = sim_testing::MakeArena(10.0, 8.0, false, true);
  CollectionSpec cs;
  cs.pattern = "rooms";
  cs.rooms.per_room = 5;
  cs.rooms.headings = 2;
  return Collect(spec, cs, 3);
}

void ExpectSameDataset(const Dataset& a, const Dataset& b) {
  EXPECT_EQ(a.meta.world_source, b.meta.world_source);
  EXPECT_EQ(a.meta.seed, b.meta.seed);
  EXPECT_EQ(a.meta.laser.beams, b.meta.laser.beams);
  EXPECT_EQ(a.meta.laser.fov, b.meta.laser.fov);
  EXPECT_EQ(a.meta.laser.max_range, b.meta.laser.max_range);
  EXPECT_EQ(a.meta.spec.pattern, b.meta.spec.pattern);
  EXPECT_EQ(a.meta.spec.rooms.per_room, b.meta.spec.rooms.per_room);
  EXPECT_EQ(a.meta.room_names, b.meta.room_names);
  EXPECT_EQ(a.meta.world_max, b.meta.world_max);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.samples[i].pose.x, b.samples[i].pose.x);
    EXPECT_EQ(a.samples[i].pose.theta, b.samples[i].pose.theta);
    EXPECT_EQ(a.samples[i].room, b.samples[i].room);
    EXPECT_EQ(a.samples[i].door, b.samples[i].door);
    EXPECT_EQ(a.samples[i].ranges, b.samples[i].ranges);
  }
}

TEST(DatasetIoTest, RoundTripsExactlyCompressedAndPlain) {
  const Dataset d = RoomsDataset();
  for (bool compress : {true, false}) {
    const fs::path p = TempPath(compress ? "d.gz" : "d.txt");
    WriteDataset(p, d, compress);
    const std::string bytes = ReadFile(p);
    EXPECT_EQ(static_cast<unsigned char>(bytes[0]) == 0x1f, compress);
    ExpectSameDataset(d, ReadDataset(p));
    fs::remove(p);
  }
  // Same dataset, same bytes.
  EXPECT_EQ(FormatDataset(d), FormatDataset(RoomsDataset()));
}

TEST(DatasetIoTest, MetadataKeepsNanAndPatternOptions) {
  Dataset d;
  d.meta.world_source = "x";
  d.meta.spec.pattern = "line";
  d.meta.spec.line.points = 7;
  d.meta.spec.rotation.points = {{1.5, 2.5}};
  d.meta.laser.beams = 2;
  d.samples.push_back({{1, 2, 3}, {1.5f, 8.0f}, -1, false});
  const Dataset r = ParseDataset(FormatDataset(d), "mem");
  EXPECT_EQ(r.meta.spec.line.points, 7);
  EXPECT_TRUE(std::isnan(r.meta.spec.line.y));
  ASSERT_EQ(r.meta.spec.rotation.points.size(), 1u);
  EXPECT_EQ(r.meta.spec.rotation.points[0].y(), 2.5);
  EXPECT_EQ(r.samples[0].ranges[0], 1.5f);
}

TEST(DatasetIoTest, BadInputNamesTheLine) {
  Dataset d;
  d.meta.laser.beams = 2;
  d.meta.room_names = {"a"};
  d.samples.push_back({{1, 2, 3}, {1.5f, 8.0f}, 0, false});
  const std::string text = FormatDataset(d);
  auto expect_error = [](const std::string& t, const std::string& what) {
    try {
      ParseDataset(t, "d.txt");
      ADD_FAILURE() << "accepted " << t;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  expect_error("hello\n", "d.txt:1: not an annloc dataset");
  expect_error("annloc-dataset 1\n{bad json\n", "d.txt:2: bad metadata");
  const std::string head = text.substr(0, text.find('\n', text.find('\n') + 1) + 1);
  expect_error(head + "1 2 3 0 0 1.5\n", "d.txt:3: expected 7 values");
  expect_error(head + "1 2 3 5 0 1.5 2\n", "d.txt:3: bad room index");
  expect_error(head + "1 2 3 0 0 1.5 -2\n", "d.txt:3: bad range");
  expect_error(head + "1 2 3 0 0 1.5 2\n1 2 3 0 0 1.5 2\n", "declares 1 samples");
  EXPECT_THROW(ReadDataset(TempPath("missing")), InputError);
}

TEST(DatasetIoTest, TrainDataTargets) {
  const Dataset d = RoomsDataset();
  nn::TrainData room = MakeTrainData(d, {FannTarget::kRoom, ScanScale::kSymmetric});
  ASSERT_EQ(room.size(), d.size());
  EXPECT_EQ(room.num_inputs, 360);
  EXPECT_EQ(room.num_outputs, 2);
  for (size_t i = 0; i < d.size(); ++i) {
    const auto out = room.output(i);
    EXPECT_EQ(out[d.samples[i].room], 1.0f);
    EXPECT_EQ(out[1 - d.samples[i].room], -1.0f);
    for (float v : room.input(i)) {
      EXPECT_GE(v, -1.0f);
      EXPECT_LE(v, 1.0f);
    }
  }
  const nn::TrainData heading = MakeTrainData(d, {FannTarget::kHeading});
  EXPECT_NEAR(heading.output(0)[0], d.samples[0].pose.theta / kPi, 1e-6);
  const nn::TrainData pose = MakeTrainData(d, {FannTarget::kPose, ScanScale::kUnit});
  EXPECT_EQ(pose.num_outputs, 4);
  // World box [0, 10] x [0, 8]: x scaled to [-1, 1].
  EXPECT_NEAR(pose.output(0)[0], d.samples[0].pose.x / 5.0 - 1.0, 1e-6);
  EXPECT_NEAR(pose.output(0)[3], std::cos(d.samples[0].pose.theta), 1e-6);
  EXPECT_GE(pose.input(0)[0], 0.0f);
  EXPECT_EQ(ParseFannTarget("xy"), FannTarget::kXY);
  EXPECT_THROW(ParseFannTarget("z"), InputError);

  const fs::path p = TempPath("room.data");
  ExportFannData(p, d, {FannTarget::kRoom});
  const nn::TrainData back = ReadFannData(p);
  EXPECT_EQ(back.size(), d.size());
  EXPECT_EQ(back.num_outputs, 2);
  EXPECT_NEAR(back.input(3)[17], room.input(3)[17], 1e-5);
  fs::remove(p);
}

}  // namespace
}  // namespace annloc::io
