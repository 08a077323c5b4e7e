#include "annloc/io/csail_pairing.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/io/carmen.h"
#include "annloc/io/datasets.h"
#include "annloc/source_dir.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace annloc::io {
namespace {

using ::testing::HasSubstr;

std::filesystem::path TempPath(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("csail_" + name + "_" + std::to_string(::getpid()));
}

TEST(CsailPairingTest, ReadsTheShippedPairing) {
  const auto pairs = ReadCsailPairing(std::string(ANNLOC_SOURCE_DIR) +
                                      "/src/annloc/experiments/testdata/mit-csail/"
                                      "csail-corrected-to-raw.txt");
  ASSERT_EQ(pairs.size(), 60u);
  EXPECT_EQ(pairs[0].corrected_index, 0);
  EXPECT_NEAR(pairs[0].raw_odometry.x, 576.480680, 1e-9);
  EXPECT_NEAR(pairs[0].corrected.theta, 0.562729, 1e-9);
}

TEST(CsailPairingTest, RejectsBadRowsNamingTheLine) {
  const std::filesystem::path bad = TempPath("pairs.txt");
  for (const auto& [text, message] : std::initializer_list<std::pair<const char*, const char*>>{
           {"# comment\n0 0 1 2 3 4 5 6 7 8\n1 1 1 2 3 4 5 6 7\n", ":3: expected 10 numbers"},
           {"0 0 1 2 3 4 5 6 7 8\n0 1 1 2 3 4 5 6 7 8\n", ":2: scan indices must increase"},
           {"-1 0 1 2 3 4 5 6 7 8\n", ":1: negative index"},
           {"# only a comment\n", ": no pairs"}}) {
    {
      std::ofstream out(bad);
      out << text;
    }
    try {
      ReadCsailPairing(bad);
      FAIL() << text;
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr(bad.string() + message));
    }
  }
  std::filesystem::remove(bad);
  EXPECT_THROW(ReadCsailPairing(bad), InputError);  // missing file
}

TEST(CsailPairingTest, ChecksThePairingAgainstItsRawLog) {
  const std::string dir =
      std::string(ANNLOC_SOURCE_DIR) + "/src/annloc/experiments/testdata/mit-csail/";
  const std::filesystem::path pairing = dir + "csail-corrected-to-raw.txt";
  std::vector<CsailPair> pairs = ReadCsailPairing(pairing);
  EXPECT_EQ(pairs.front().line, 3);  // after the two comment lines
  const CarmenLog raw = ReadCarmenLog(dir + "mit-csail.clf.gz");
  EXPECT_NO_THROW(CheckCsailPairing(pairs, pairing, raw, "raw.clf"));
  // The corrected log's odometry is the corrected pose, not the raw one.
  const CarmenLog corrected = ReadCarmenLog(dir + "csail-corrected.log.gz");
  try {
    CheckCsailPairing(pairs, pairing, corrected, "corrected.log");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(pairing.string() + ":3: raw odometry"));
    EXPECT_THAT(e.what(), HasSubstr("scan 0 of 'corrected.log'"));
  }
  pairs.back().raw_index = 1000;
  try {
    CheckCsailPairing(pairs, pairing, raw, "raw.clf");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(pairing.string() + ":62: raw scan 1000, but 'raw.clf' has 60"));
  }
  // Within the tolerance (1 mm, 1 mrad) the same scan; beyond it not.
  pairs.back().raw_index = 59;
  pairs[5].raw_odometry.x += 0.5e-3;
  EXPECT_NO_THROW(CheckCsailPairing(pairs, pairing, raw, "raw.clf"));
  pairs[5].raw_odometry.theta += 2e-3;
  EXPECT_THROW(CheckCsailPairing(pairs, pairing, raw, "raw.clf"), InputError);
}

TEST(DatasetsTest, MissingFolderNamesEveryPlaceTried) {
  try {
    FindDatasetsDirectory("/nonexistent/real_datasets");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'/nonexistent/real_datasets'"));
  }
  EXPECT_EQ(FindDatasetsDirectory(std::string(ANNLOC_SOURCE_DIR) + "/data"),
            std::filesystem::weakly_canonical(std::string(ANNLOC_SOURCE_DIR) + "/data"));
}

}  // namespace
}  // namespace annloc::io
