#include "annloc/io/carmen.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "annloc/common/error.h"
#include "annloc/io/atomic_file.h"
#include "annloc/sim/simulator.h"
#include "annloc/sim/test_worlds.h"
#include "annloc/source_dir.h"
#include "gtest/gtest.h"

namespace annloc::io {
namespace {

namespace fs = std::filesystem;

const std::string kTestData = std::string(ANNLOC_SOURCE_DIR) + "/src/annloc/io/testdata/";
// The shipped logs: $ANNLOC_DATASETS_DIR, else data/ in the source tree.
const std::string kDatasets = [] {
  const char* env = std::getenv("ANNLOC_DATASETS_DIR");
  return std::string(env != nullptr ? env : ANNLOC_SOURCE_DIR "/data") + "/";
}();

fs::path TempPath(const std::string& name) {
  return fs::temp_directory_path() / ("annloc_carmen_test_" + name);
}

TEST(CarmenReadTest, IntelExcerpt) {
  const CarmenLog log = ReadCarmenLog(kTestData + "intel-head.log");
  ASSERT_EQ(log.lasers.size(), 2u);
  EXPECT_EQ(log.odometry.size(), 180u);
  EXPECT_EQ(log.params.size(), 2u);
  EXPECT_EQ(log.neff.size(), 1u);
  const CarmenLaser& l = log.lasers[0];
  EXPECT_EQ(l.kind, CarmenLaser::Kind::kFlaser);
  ASSERT_EQ(l.scan.size(), 180u);
  EXPECT_FLOAT_EQ(l.scan.ranges[0], 1.09f);
  EXPECT_FLOAT_EQ(l.scan.ranges[1], 1.08f);
  // 180 beams: 1 degree steps from -90 degrees.
  EXPECT_NEAR(l.scan.angle_min, -kPi / 2, 1e-12);
  EXPECT_NEAR(l.scan.angle_increment, DegToRad(1.0), 1e-12);
  // The SICK no-echo value is the no-return threshold.
  EXPECT_NEAR(l.scan.max_range, 81.83, 1e-5);
  int no_return = 0;
  for (float r : l.scan.ranges) no_return += r >= l.scan.max_range;
  EXPECT_EQ(no_return, 15);
  EXPECT_NEAR(l.pose.x, 0.600266, 1e-9);
  EXPECT_NEAR(l.pose.y, -0.0320327, 1e-9);
  EXPECT_NEAR(l.pose.theta, -0.354665, 1e-9);
  EXPECT_NEAR(l.odom.x, l.pose.x, 1e-12);  // gfs logs: both corrected
  EXPECT_NEAR(l.stamp.logger_timestamp, 32.9068, 1e-9);
  EXPECT_EQ(l.stamp.host, "pippo");
  EXPECT_EQ(l.stamp.line, 175);
  EXPECT_EQ(log.odometry[0].stamp.line, 5);
}

TEST(CarmenReadTest, AcesExcerptUsesItsOwnSentinel) {
  const CarmenLog log = ReadCarmenLog(kTestData + "aces-head.log");
  ASSERT_EQ(log.lasers.size(), 2u);
  EXPECT_EQ(log.Param("simulator_num_readings"), "180");
  EXPECT_NEAR(log.lasers[0].scan.max_range, 50.0, 1e-6);
  int no_return = 0;
  for (float r : log.lasers[0].scan.ranges) no_return += r >= 50.0f;
  EXPECT_EQ(no_return, 16);
  EXPECT_NEAR(log.lasers[1].pose.theta, -1.00736, 1e-9);
}

TEST(CarmenReadTest, GzippedCsailExcerptDetectedByMagicBytes) {
  // Copy to a name without ".gz": detection must not rely on the extension.
  const fs::path p = TempPath("csail_no_extension.log");
  fs::copy_file(kTestData + "csail-corrected-head.log.gz", p, fs::copy_options::overwrite_existing);
  const CarmenLog log = ReadCarmenLog(p);
  fs::remove(p);
  ASSERT_EQ(log.lasers.size(), 2u);
  EXPECT_EQ(log.params.size(), 119u);
  EXPECT_EQ(log.odometry.size(), 66u);
  const CarmenLaser& l = log.lasers[0];
  ASSERT_EQ(l.scan.size(), 361u);
  // 361 beams: -90..+90 inclusive, 0.5 degree (the PARAM agrees).
  EXPECT_NEAR(l.scan.angle_increment, DegToRad(0.5), 1e-12);
  EXPECT_NEAR(l.scan.BeamAngle(360), kPi / 2, 1e-9);
  // PARAM robot_front_laser_max is 50 but the log's sentinel is 81.91.
  EXPECT_NEAR(l.scan.max_range, 81.91, 1e-5);
  EXPECT_FLOAT_EQ(l.scan.ranges[0], l.scan.max_range);
  EXPECT_NEAR(l.pose.x, 0.154, 1e-9);
}

TEST(CarmenReadTest, RawClfExcerpt) {
  const CarmenLog log = ReadCarmenLog(kTestData + "mit-csail-head.clf");
  ASSERT_EQ(log.lasers.size(), 2u);
  EXPECT_TRUE(log.odometry.empty());
  EXPECT_NEAR(log.lasers[0].odom.x, 576.536523, 1e-9);
  EXPECT_NEAR(log.lasers[0].odom.theta, -2.255213, 1e-9);
  EXPECT_NEAR(log.lasers[1].stamp.ipc_timestamp, 1134864630.105179, 1e-6);
}

TEST(CarmenReadTest, MaxLasersStopsEarly) {
  CarmenReadOptions o;
  o.max_lasers = 1;
  const CarmenLog log = ReadCarmenLog(kTestData + "intel-head.log", o);
  EXPECT_EQ(log.lasers.size(), 1u);
  EXPECT_TRUE(log.neff.empty());
}

// The full shipped logs (data/): the counts of their PROVENANCE notes.
TEST(CarmenReadTest, FullShippedLogsMatchTheirProvenance) {
  const CarmenLog intel = ReadCarmenLog(kDatasets + "intel-lab/intel-corrected.log.gz");
  EXPECT_EQ(intel.lasers.size(), 910u);
  EXPECT_EQ(intel.odometry.size(), 14541u);
  EXPECT_EQ(intel.neff.size(), 910u);
  EXPECT_EQ(intel.params.size(), 2u);
  EXPECT_EQ(intel.skipped_lines, 0);
  EXPECT_NEAR(intel.lasers[0].scan.max_range, 81.83, 1e-5);
  const CarmenLog aces = ReadCarmenLog(kDatasets + "aces/aces-corrected.log.gz");
  EXPECT_EQ(aces.lasers.size(), 440u);
  EXPECT_EQ(aces.odometry.size(), 7814u);
  EXPECT_NEAR(aces.lasers[0].scan.max_range, 50.0, 1e-6);
  const CarmenLog raw = ReadCarmenLog(kDatasets + "mit-csail/mit-csail.clf.gz");
  EXPECT_EQ(raw.lasers.size(), 1988u);
  EXPECT_EQ(raw.lasers[0].scan.size(), 361u);
  EXPECT_NEAR(raw.lasers[0].scan.max_range, 81.91, 1e-5);
  const CarmenLog corr = ReadCarmenLog(kDatasets + "mit-csail/csail-corrected.log.gz");
  EXPECT_EQ(corr.lasers.size(), 406u);
  EXPECT_EQ(corr.odometry.size(), 2394u);
  EXPECT_EQ(corr.params.size(), 119u);
}

TEST(CarmenParseTest, NewStyleMessagesCrlfCommentsAndTabs) {
  const std::string text =
      "# a comment\r\n"
      "\r\n"
      "PARAM robot_front_laser_max 8\r\n"
      "PARAM robot_frontlaser_offset 0.0 nohost 0\n"  // Intel/ACES layout
      "ROBOTLASER1 0 -1.5 3.0 1.5 5.0 0.01 0 3 1.0 6.0 2.0 0 "
      "1.1 2.0 0.5 1.0 2.0 0.5 0.3 0.1 0 0 0 10.5 host 10.6\r\n"
      "RAWLASER1\t0 -0.5 1.0 0.5 4.0 0.01 0 3 1.0 4.5 2.0 1 7 11.0 host 11.1\n"
      "TRUEPOS 1 2 0.5 1.1 2.1 0.6 12 host 12.1\n"
      "RLASER 3 1 2 3 0 0 0 0 0 0 13 host 13.1\n"
      "SYNC whatever\n"
      "NEFF 42.5\n";
  const CarmenLog log = ParseCarmenLog(text, "mem");
  ASSERT_EQ(log.lasers.size(), 3u);
  const CarmenLaser& r = log.lasers[0];
  EXPECT_EQ(r.kind, CarmenLaser::Kind::kRobotLaser1);
  EXPECT_DOUBLE_EQ(r.scan.angle_min, -1.5);
  EXPECT_DOUBLE_EQ(r.scan.angle_increment, 1.5);
  EXPECT_DOUBLE_EQ(r.scan.max_range, 5.0);
  EXPECT_FLOAT_EQ(r.scan.ranges[1], 5.0f);  // 6.0 beyond max: no return
  // Laser 0.1 m from the robot along the map x axis, robot heading 0.5 rad:
  // in the robot frame that is (0.1 cos 0.5, -0.1 sin 0.5).
  EXPECT_NEAR(r.mount.x, 0.1 * std::cos(0.5), 1e-12);
  EXPECT_NEAR(r.mount.y, -0.1 * std::sin(0.5), 1e-12);
  EXPECT_NEAR(r.pose.theta, 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(r.tv, 0.3);
  EXPECT_DOUBLE_EQ(r.stamp.logger_timestamp, 10.6);
  EXPECT_EQ(r.stamp.line, 5);
  ASSERT_EQ(log.params.size(), 2u);
  EXPECT_EQ(log.params[1].second, "0.0");
  const CarmenLaser& raw = log.lasers[1];
  EXPECT_EQ(raw.kind, CarmenLaser::Kind::kRawLaser1);
  ASSERT_EQ(raw.remissions.size(), 1u);
  EXPECT_FLOAT_EQ(raw.remissions[0], 7.0f);
  EXPECT_FALSE(raw.has_pose);
  const CarmenLaser& rear = log.lasers[2];
  EXPECT_EQ(rear.kind, CarmenLaser::Kind::kRlaser);
  EXPECT_DOUBLE_EQ(rear.mount.theta, kPi);
  EXPECT_DOUBLE_EQ(rear.scan.max_range, 8.0);              // from the PARAM
  EXPECT_NEAR(rear.scan.angle_increment, kPi / 2, 1e-12);  // 3 beams, inclusive
  ASSERT_EQ(log.true_poses.size(), 1u);
  EXPECT_DOUBLE_EQ(log.true_poses[0].odom_pose.y, 2.1);
  EXPECT_EQ(log.unknown_lines, 1);
  ASSERT_EQ(log.neff.size(), 1u);
}

TEST(CarmenParseTest, MalformedLinesNameFileAndLine) {
  const std::string good = "ODOM 1 2 3 0 0 0 1 h 1\n";
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"FLASER 3 1 2 0 0 0 0 0 0 1 h 1\n", "expected 14 fields"},
      {"FLASER x 1 2\n", "reading count"},
      {"ODOM 1 2 abc 0 0 0 1 h 1\n", "'abc' is not a number"},
      {"ODOM 1 2 nan 0 0 0 1 h 1\n", "not finite"},
      {"ODOM 1 2 3\n", "expected 10 fields"},
      {"FLASER 2 1 -2 0 0 0 0 0 0 1 h 1\n", "negative range"},
      {"ROBOTLASER1 0 0 1 0.5 -4 0.01 0 1 1.0 0\n", "maximum_range"},
      {"TRUEPOS 1 2 3 4 5 6 7 h\n", "expected 10 fields"},
  };
  for (const auto& [line, what] : bad) {
    try {
      ParseCarmenLog(good + line + good, "my.log");
      ADD_FAILURE() << "accepted: " << line;
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("my.log:2: "), std::string::npos) << msg;
      EXPECT_NE(msg.find(what), std::string::npos) << msg;
    }
  }
  CarmenReadOptions skip;
  skip.skip_bad_lines = true;
  const CarmenLog log =
      ParseCarmenLog(good + bad[0].first + good + bad[2].first + good, "my.log", skip);
  EXPECT_EQ(log.skipped_lines, 2);
  EXPECT_EQ(log.odometry.size(), 3u);
  EXPECT_NE(log.first_error.find("my.log:2:"), std::string::npos);
  EXPECT_THROW(ReadCarmenLog(TempPath("does_not_exist.log")), InputError);
}

TEST(CarmenParseTest, StrictLinesGeometryAndCountedWarnings) {
  const std::string good = "ODOM 1 2 3 0 0 0 5 h 5\n";
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"\x01\x1b[2J\x7f\n", "is not a CARMEN message"},
      {"flaser 3 1 1 1 0 0 0 0 0 0 1 h 1\n", "is not a CARMEN message"},
      // Field of view 0, above 2 pi, and 3 beams 0.5 rad apart in 3 rad.
      {"ROBOTLASER1 0 -1.5 0 1.5 5.0 0.01 0 3 1 1 1 0 0 0 0 0 0 0 0 0 0 0 0 1 h 1\n",
       "field_of_view 0 must be"},
      {"ROBOTLASER1 0 -1.5 7 1.5 5.0 0.01 0 3 1 1 1 0 0 0 0 0 0 0 0 0 0 0 0 1 h 1\n",
       "field_of_view 7 must be"},
      {"RAWLASER1 0 -1.5 3.0 0.5 5.0 0.01 0 3 1 1 1 0 1 h 1\n", "does not match 3 readings"},
  };
  for (const auto& [line, what] : bad) {
    try {
      ParseCarmenLog(good + line, "my.log");
      ADD_FAILURE() << "accepted: " << line;
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("my.log:2: "), std::string::npos) << msg;
      EXPECT_NE(msg.find(what), std::string::npos) << msg;
    }
  }
  // The message name is given once ("FLASER: expected ...").
  try {
    ParseCarmenLog("FLASER 3 1 2 0 0 0 0 0 0 1 h 1\n", "my.log");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "my.log:1: FLASER: expected 14 fields, found 13");
  }
  // Unknown messages and time going backwards are kept count of.
  const CarmenLog log = ParseCarmenLog(
      good + "SYNC 1\n" + "ODOM 1 2 3 0 0 0 4 h 4\n" + "GPSNMEA x\n" + good, "my.log");
  EXPECT_EQ(log.unknown_lines, 2);
  EXPECT_EQ(log.first_unknown, "SYNC");
  EXPECT_EQ(log.time_reversals, 1);
  EXPECT_EQ(log.first_time_reversal, "my.log:3: ODOM stamped before the previous one");
  const std::string w = CarmenWarnings(log);
  EXPECT_NE(w.find("skipped 2 unknown messages (first: SYNC)"), std::string::npos) << w;
  EXPECT_NE(w.find("1 message stamped before"), std::string::npos) << w;
  EXPECT_EQ(CarmenWarnings(ParseCarmenLog(good, "my.log")), "");
}

TEST(CarmenReadTest, StreamsLinesAndMatchesTheInMemoryParser) {
  // 20,000 comment lines around the messages, gzip-compressed: the reader
  // holds one line at a time and gives what the in-memory parser gives.
  std::string text;
  for (int i = 0; i < 10000; ++i) text += "# comment line " + std::to_string(i) + "\n";
  text += "PARAM robot_front_laser_max 8\nFLASER 3 1 2 3 0 0 0 0 0 0 1 h 1\r\n";
  for (int i = 0; i < 10000; ++i) text += "# more\n";
  text += "ODOM 1 2 3 0 0 0 2 h 2";  // no final newline
  const fs::path p = TempPath("stream.log.gz");
  WriteFileAtomic(p, GzipCompress(text));
  const CarmenLog a = ReadCarmenLog(p);
  const CarmenLog b = ParseCarmenLog(text, p.string());
  ASSERT_EQ(a.lasers.size(), 1u);
  EXPECT_EQ(a.lasers[0].stamp.line, 10002);
  EXPECT_EQ(a.lasers[0].scan.ranges, b.lasers[0].scan.ranges);
  ASSERT_EQ(a.odometry.size(), 1u);
  EXPECT_EQ(a.odometry[0].stamp.line, b.odometry[0].stamp.line);
  fs::remove(p);
  // A line longer than the cap is refused before it is held whole.
  const fs::path q = TempPath("long.log");
  WriteFileAtomic(q, "FLASER " + std::string(kMaxLogLineBytes, '1'));
  EXPECT_THROW(ReadCarmenLog(q), InputError);
  fs::remove(q);
}

TEST(CarmenReadTest, TruncatedGzipIsAnInputError) {
  const std::string gz = GzipCompress(std::string(5000, 'x') + "\n");
  const fs::path p = TempPath("truncated.gz");
  {
    std::ofstream f(p, std::ios::binary);
    f.write(gz.data(), static_cast<std::streamsize>(gz.size() / 2));
  }
  EXPECT_THROW(ReadCarmenLog(p), InputError);
  fs::remove(p);
}

TEST(FlaserGeometryTest, CountConventions) {
  double a0, inc;
  FlaserGeometry(180, 0, &a0, &inc);
  EXPECT_NEAR(inc, DegToRad(1.0), 1e-12);
  FlaserGeometry(181, 0, &a0, &inc);
  EXPECT_NEAR(a0 + 180 * inc, kPi / 2, 1e-12);
  FlaserGeometry(360, 0, &a0, &inc);
  EXPECT_NEAR(inc, DegToRad(0.5), 1e-12);
  FlaserGeometry(180, 0.5, &a0, &inc);
  EXPECT_NEAR(inc, DegToRad(0.5), 1e-12);
}

SimRun SmallRun(const std::string& preset, uint64_t seed) {
  WorldSpec spec = sim_testing::MakeArena(6.0, 5.0, true, false);
  spec.laser = LaserPreset(preset);
  return Drive(spec, "loop", 3.0, seed);
}

TEST(CarmenWriteTest, SimulatedRunRoundTripsThroughTheReader) {
  for (const std::string preset : {"sick", "360"}) {
    const SimRun run = SmallRun(preset, 4);
    const CarmenLog log = ParseCarmenLog(FormatCarmenLog(run), "sim");
    ASSERT_EQ(log.lasers.size(), run.steps.size()) << preset;
    ASSERT_EQ(log.odometry.size(), run.steps.size());
    ASSERT_EQ(log.true_poses.size(), run.steps.size());
    EXPECT_EQ(log.lasers[0].kind,
              preset == "sick" ? CarmenLaser::Kind::kFlaser : CarmenLaser::Kind::kRobotLaser1);
    for (size_t i = 0; i < run.steps.size(); ++i) {
      const RunStep& s = run.steps[i];
      const CarmenLaser& l = log.lasers[i];
      EXPECT_NEAR(log.true_poses[i].true_pose.x, s.true_pose.x, 1e-6);
      EXPECT_NEAR(log.true_poses[i].odom_pose.y, s.odom_pose.y, 1e-6);
      EXPECT_NEAR(log.odometry[i].pose.theta, s.odom_pose.theta, 1e-6);
      EXPECT_NEAR(log.odometry[i].tv, s.command.v, 1e-6);
      EXPECT_NEAR(l.odom.x, s.odom_pose.x, 1e-6);
      EXPECT_NEAR(l.stamp.logger_timestamp, s.time, 1e-6);
      ASSERT_EQ(l.scan.size(), s.ranges.size());
      EXPECT_NEAR(l.scan.max_range, run.laser.max_range, 1e-9);
      for (size_t b = 0; b < s.ranges.size(); ++b) {
        ASSERT_NEAR(l.scan.ranges[b], s.ranges[b], 5e-4 + 1e-6);
        ASSERT_NEAR(l.scan.BeamAngle(b), run.laser.BeamAngle(static_cast<int>(b)), 1e-6);
      }
    }
  }
}

TEST(CarmenWriteTest, SameSeedSameBytesAndGzipOutput) {
  const SimRun a = SmallRun("360", 9), b = SmallRun("360", 9), c = SmallRun("360", 10);
  EXPECT_EQ(FormatCarmenLog(a), FormatCarmenLog(b));
  EXPECT_NE(FormatCarmenLog(a), FormatCarmenLog(c));
  const fs::path p1 = TempPath("run1.log.gz"), p2 = TempPath("run2.log.gz");
  WriteCarmenLog(p1, a);
  WriteCarmenLog(p2, b);
  const std::string bytes1 = ReadFile(p1), bytes2 = ReadFile(p2);
  EXPECT_EQ(bytes1, bytes2);
  ASSERT_GE(bytes1.size(), 2u);
  EXPECT_EQ(static_cast<unsigned char>(bytes1[0]), 0x1f);
  EXPECT_EQ(static_cast<unsigned char>(bytes1[1]), 0x8b);
  EXPECT_EQ(ReadMaybeGzipped(p1), FormatCarmenLog(a));
  fs::remove(p1);
  fs::remove(p2);
}

}  // namespace
}  // namespace annloc::io
