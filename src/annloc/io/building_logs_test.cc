#include "annloc/io/building_logs.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "annloc/common/error.h"
#include "annloc/io/csail_pairing.h"
#include "annloc/source_dir.h"

namespace annloc::io {
namespace {

using ::testing::HasSubstr;

// The MIT CSAIL excerpt in the shipped building layout: 60 pairs, the raw
// log's scans 0-59.
const std::filesystem::path kRoot =
    std::filesystem::path(ANNLOC_SOURCE_DIR) / "src/annloc/experiments/testdata";

TEST(BuildingLogsTest, NamesAndShippedFiles) {
  EXPECT_EQ(LogStem("a/b.log.gz"), "b");
  EXPECT_EQ(LogStem("b.clf"), "b");
  EXPECT_EQ(ShippedBuildings(), (std::vector<std::string>{"intel-lab", "aces", "mit-csail"}));
  const BuildingSource aces = ShippedBuilding("/d", "aces");
  EXPECT_EQ(aces.log, std::filesystem::path("/d/aces/aces-corrected.log.gz"));
  EXPECT_TRUE(aces.raw.empty() && aces.pairing.empty());
  EXPECT_EQ(aces.seed_index, 1u);
  const BuildingSource csail = ShippedBuilding(kRoot, "mit-csail");
  EXPECT_EQ(csail.seed_index, 2u);
  EXPECT_EQ(csail.raw.filename(), "mit-csail.clf.gz");
  EXPECT_EQ(csail.pairing.filename(), "csail-corrected-to-raw.txt");
}

TEST(BuildingLogsTest, CorrectedLogAloneGivesItsScansAtTheirPoses) {
  BuildingSource src = ShippedBuilding(kRoot, "mit-csail");
  src.raw.clear();
  src.pairing.clear();
  int skipped = -1;
  std::string first_error = "x";
  const ReferenceLog b = ReadBuildingLogs(src, 25, &skipped, &first_error);
  EXPECT_EQ(b.name, "mit-csail");
  EXPECT_EQ(b.scans.size(), 25u);  // max_scans
  EXPECT_EQ(b.times.size(), 25u);
  EXPECT_EQ(skipped, 0);
  EXPECT_TRUE(first_error.empty());
  EXPECT_TRUE(b.raw_scans.empty() && b.all_raw_scans.empty());
}

TEST(BuildingLogsTest, RawLogFollowsThePairing) {
  const BuildingSource src = ShippedBuilding(kRoot, "mit-csail");
  int skipped = -1;
  std::string first_error;
  const ReferenceLog b = ReadBuildingLogs(src, 1000000, &skipped, &first_error);
  const std::vector<CsailPair> pairs = ReadCsailPairing(src.pairing);
  ASSERT_EQ(b.scans.size(), pairs.size());
  ASSERT_EQ(b.raw_scans.size(), pairs.size());
  ASSERT_EQ(b.raw_odometry.size(), pairs.size());
  for (size_t i = 0; i < pairs.size(); ++i) {
    EXPECT_EQ(b.scans[i].robot_pose.x, pairs[i].corrected.x);
    EXPECT_EQ(b.scans[i].robot_pose.theta, pairs[i].corrected.theta);
    EXPECT_EQ(b.times[i], pairs[i].logger_time);
    EXPECT_NEAR(b.raw_odometry[i].x, pairs[i].raw_odometry.x, 1e-3);
  }
  EXPECT_EQ(b.raw_name, "mit-csail.clf.gz");
  // Every raw scan from the first to the last paired one; the paired ones
  // carry the reference pose.
  const size_t span = pairs.back().raw_index - pairs.front().raw_index + 1;
  EXPECT_EQ(b.all_raw_first, pairs.front().raw_index);
  ASSERT_EQ(b.all_raw_scans.size(), span);
  ASSERT_EQ(b.all_raw_truth.size(), span);
  size_t with_truth = 0;
  for (const auto& t : b.all_raw_truth) with_truth += t.has_value() ? 1 : 0;
  EXPECT_EQ(with_truth, pairs.size());
}

TEST(BuildingLogsTest, TooFewPairsAndMissingFilesNameTheFile) {
  BuildingSource src = ShippedBuilding(kRoot, "mit-csail");
  int skipped = 0;
  std::string first_error;
  try {
    ReadBuildingLogs(src, 1, &skipped, &first_error);  // one corrected scan: one pair left
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("csail-corrected-to-raw.txt: fewer than 2 usable pairs"));
  }
  src.raw = kRoot / "mit-csail" / "missing.clf.gz";
  try {
    ReadBuildingLogs(src, 1000000, &skipped, &first_error);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("missing.clf.gz"));
  }
}

}  // namespace
}  // namespace annloc::io
