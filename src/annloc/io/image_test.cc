#include "annloc/io/image.h"

#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <string>

#include "annloc/common/error.h"
#include "annloc/io/atomic_file.h"
#include "annloc/io/carmen.h"
#include "annloc/sim/simulator.h"
#include "annloc/sim/test_worlds.h"
#include "gtest/gtest.h"

namespace annloc::io {
namespace {

namespace fs = std::filesystem;

class ImageTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("annloc_image_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

// A 10 x 6 world at 1 m: walls on the border, one unknown cell, one room.
World SmallWorld() {
  World w;
  w.name = "small";
  w.grid = OccupancyGrid(10, 6, 1.0);
  for (int x = 0; x < 10; ++x) {
    w.grid.Set({x, 0}, CellState::kOccupied);
    w.grid.Set({x, 5}, CellState::kOccupied);
  }
  w.grid.Set({7, 2}, CellState::kUnknown);
  return w;
}

TEST_F(ImageTest, PngRoundTripKeepsPixels) {
  RgbImage img(7, 5, kWhite);
  img.Set(0, 0, {1, 2, 3});
  img.Set(6, 4, {250, 100, 7});
  img.Set(99, 99, kBlack);  // Clipped, no effect.
  WritePng(Path("a.png"), img);
  const RawImage back = ReadImage(Path("a.png"));
  ASSERT_EQ(back.width, 7);
  ASSERT_EQ(back.height, 5);
  ASSERT_EQ(back.channels, 3);
  EXPECT_EQ(back.Sample(0, 0, 0), 1);
  EXPECT_EQ(back.Sample(0, 0, 2), 3);
  EXPECT_EQ(back.Sample(6, 4, 1), 100);
  EXPECT_EQ(back.Sample(3, 3, 0), 255);
}

TEST_F(ImageTest, PgmWriteAndReadBothEncodings) {
  const std::vector<uint8_t> px = {0, 10, 20, 30, 40, 255};
  WritePgm(Path("a.pgm"), 3, 2, px);
  const RawImage a = ReadImage(Path("a.pgm"));
  ASSERT_EQ(a.width, 3);
  ASSERT_EQ(a.height, 2);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(a.samples[i], px[i]);
  const RawImage b = DecodeImage("P2 # ascii\n3 2 # size\n1000\n0 1 2\n3 4 1000\n", "b");
  EXPECT_EQ(b.max_value, 1000);
  EXPECT_EQ(b.samples[5], 1000);
  EXPECT_THROW(DecodeImage("P2\n3 2\n255\n0 1 2 3 4 300\n", "c"), InputError);
  EXPECT_THROW(DecodeImage("P5\n0 2\n255\n", "d"), InputError);
  EXPECT_THROW(DecodeImage("GIF89a....", "e"), InputError);
  EXPECT_THROW(ReadImage(Path("missing.png")), InputError);
}

// The message of DecodeImage's InputError for 'bytes' ("" if none).
std::string DecodeError(const std::string& bytes) {
  try {
    DecodeImage(bytes, "m.pgm");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ImageLimitsTest, DeclaredSizesAreCheckedBeforeAllocation) {
  // 10^6 x 10^6 pixels declared, 50 KB there: refused from the header.
  const std::string body(50000, '\xfe');
  EXPECT_NE(DecodeError("P5\n1000000 1000000\n255\n" + body).find("truncated PGM raster"),
            std::string::npos);
  EXPECT_NE(DecodeError("P2\n1000 1000\n255\n1 2 3\n").find("truncated PGM raster"),
            std::string::npos);
  // A raster that fits the file but not the memory limit.
  EXPECT_NE(DecodeError("P5\n40000 40000\n255\n" + std::string(40000u * 40000u + 1, '\0'))
                .find("above the limit"),
            std::string::npos);
  // Bytes after the raster.
  EXPECT_NE(DecodeError("P5\n2 2\n255\n\x01\x02\x03\x04\x05").find("1 unexpected bytes after"),
            std::string::npos);
  EXPECT_NE(DecodeError("P2\n2 1\n255\n1 2 3\n").find("unexpected data after"), std::string::npos);
  EXPECT_EQ(DecodeError("P2\n2 1\n255\n1 2 # end\n\n"), "");
  EXPECT_EQ(DecodeError("P5\n2 2\n255\n\x01\x02\x03\x04"), "");
}

TEST(ImageLimitsTest, PngHeaderSizeIsCheckedBeforeDecoding) {
  // IHDR of 1,000,000 x 1,000,000 gray pixels (CRC of the chunk included).
  std::string png("\x89PNG\r\n\x1a\n", 8);
  const std::string ihdr("\x00\x00\x00\x0dIHDR\x00\x0f\x42\x40\x00\x0f\x42\x40\x08\x00\x00\x00\x00",
                         21);
  png += ihdr;
  const uint32_t crc = static_cast<uint32_t>(::crc32(
      0, reinterpret_cast<const Bytef*>(ihdr.data() + 4), static_cast<uInt>(ihdr.size() - 4)));
  for (int k = 3; k >= 0; --k) png += static_cast<char>(crc >> (8 * k) & 0xff);
  png += std::string("\x00\x00\x00\x00IEND\xae\x42\x60\x82", 12);
  const std::string e = DecodeError(png);
  EXPECT_NE(e.find("a 1000000 x 1000000 image needs about"), std::string::npos) << e;
}

TEST_F(ImageTest, RenderColoursCellsTopRowFirst) {
  World w = SmallWorld();
  RenderOptions o;
  o.scale = 3;
  o.label_rooms = false;
  const RgbImage img = RenderWorld(w, o);
  ASSERT_EQ(img.width(), 30);
  ASSERT_EQ(img.height(), 18);
  // Grid row 5 (top wall) is image rows 0..2; row 0 (bottom wall) is 15..17.
  EXPECT_EQ(img.At(4, 1), kBlack);
  EXPECT_EQ(img.At(4, 16), kBlack);
  EXPECT_EQ(img.At(4, 7), kWhite);
  // Cell (7, 2): image columns 21..23, rows (5-2)*3 = 9..11.
  EXPECT_EQ(img.At(22, 10), kUnknownGrey);
}

TEST_F(ImageTest, RenderItemsRoomsTrajectoriesAndPoints) {
  World w = SmallWorld();
  Item box;
  box.pose = {2.5, 2.5, 0};
  box.size = {1.0, 1.0};
  w.items.push_back(box);
  w.grid = DrawItems(w.grid, w.items);
  w.rooms.push_back({"r", Polygon{{{5, 1}, {9, 1}, {9, 4}, {5, 4}}}, false});
  RenderOptions o;
  o.scale = 4;
  o.trajectories.push_back({{{0.5, 2.5}, {4.5, 2.5}}, kEstimateColor, "est"});
  o.points.push_back({8.5, 3.5});
  const RgbImage img = RenderWorld(w, o);
  // Item cell (2, 2): tinted, not black. Image rows (5-2)*4 = 12..15.
  EXPECT_EQ(img.At(2 * 4 + 1, 12 + 1), o.item_color);
  // Free cell inside the room: tinted, neither white nor black.
  const Rgb room_px = img.At(6 * 4 + 1, (5 - 2) * 4 + 1);
  EXPECT_NE(room_px, kWhite);
  EXPECT_NE(room_px, kBlack);
  // The trajectory crosses y = 2.5 m -> image row (6 - 2.5) * 4 = 14.
  EXPECT_EQ(img.At(4, 14), kEstimateColor);
  // The point at (8.5, 3.5) -> pixel (34, 10).
  EXPECT_EQ(img.At(34, 10), o.point_color);
  RenderOptions bad;
  bad.scale = 0;
  EXPECT_THROW(RenderWorld(w, bad), InputError);
}

TEST_F(ImageTest, DriveLogRendersTruthWhereTheRobotDroveAndALegend) {
  // A simulated run written as CARMEN text, parsed back and drawn: the
  // pixel under every true pose is the truth colour (truth is drawn last),
  // the drifting odometry shows in its own colour, and the legend names both.
  const WorldSpec spec = sim_testing::MakeArena(10.0, 8.0, true, false);
  const SimRun run = Drive(spec, "loop", 40.0, 3);
  ASSERT_GT(run.steps.size(), 100u);
  const CarmenLog log = ParseCarmenLog(FormatCarmenLog(run), "run.log");
  const std::vector<Polyline> lines = CarmenTrajectories(log);
  ASSERT_EQ(lines.size(), 2u);  // Simulated logs: laser poses == odometry.
  EXPECT_EQ(lines[0].label, "odometry");
  EXPECT_EQ(lines[0].color, kOdometryColor);
  EXPECT_EQ(lines[1].label, "truth");
  EXPECT_EQ(lines[1].color, kTruthColor);
  ASSERT_EQ(lines[1].points.size(), run.steps.size());
  RenderOptions o;
  o.scale = 2;
  o.trajectories = lines;
  o.draw_legend = true;
  const RgbImage img = RenderWorld(spec.world, o);
  const OccupancyGrid& g = spec.world.grid;
  int truth = 0, checked = 0;
  for (const RunStep& s : run.steps) {
    const Eigen::Vector2d c = g.MapToGrid(s.true_pose.translation()) / g.resolution();
    const int x = static_cast<int>(std::floor(c.x() * o.scale));
    const int y = static_cast<int>(std::floor((g.height() - c.y()) * o.scale));
    if (x < 80 && y < 40) continue;  // Under the legend box.
    ++checked;
    truth += img.At(x, y) == kTruthColor;
  }
  EXPECT_GT(checked, 100);
  EXPECT_EQ(truth, checked);
  int odometry = 0;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) odometry += img.At(x, y) == kOdometryColor;
  EXPECT_GT(odometry, 20);
  // Legend: a black-bordered box at the top-left with both swatches.
  EXPECT_EQ(img.At(0, 0), kBlack);
  int swatch_truth = 0, swatch_odom = 0;
  for (int y = 0; y < 30; ++y) {
    for (int x = 0; x < 20; ++x) {
      swatch_truth += img.At(x, y) == kTruthColor;
      swatch_odom += img.At(x, y) == kOdometryColor;
    }
  }
  EXPECT_GT(swatch_truth, 10);
  EXPECT_GT(swatch_odom, 10);
}

TEST_F(ImageTest, CorrectedLogDrawsLaserPosesBesideOdometry) {
  // Real-log style: no ODOM or TRUEPOS, FLASER pose (corrected) != odometry.
  const std::string text =
      "FLASER 3 1.0 1.0 1.0 1.0 1.0 0.0 1.5 1.0 0.0 0 host 0\n"
      "FLASER 3 1.0 1.0 1.0 2.0 1.0 0.0 2.0 1.2 0.0 1 host 1\n";
  const std::vector<Polyline> lines = CarmenTrajectories(ParseCarmenLog(text, "real.log"));
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0].label, "odometry");
  EXPECT_DOUBLE_EQ(lines[0].points[0].x(), 1.5);
  EXPECT_EQ(lines[1].label, "laser pose");
  EXPECT_DOUBLE_EQ(lines[1].points[1].x(), 2.0);
  EXPECT_DOUBLE_EQ(lines[1].points[1].y(), 1.0);
}

// Distance from 'p' to the segment [a, b].
double SegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                       const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = b - a;
  const double t = d.squaredNorm() > 0 ? std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0;
  return (a + t * d - p).norm();
}

TEST(DrawTest, LineCoversThePixelsWhoseCentreIsWithinHalfItsWidth) {
  // Analytic coverage: a pixel is coloured iff its centre (x + 0.5, y + 0.5)
  // lies within width / 2 of the segment (round caps). Pixels within 0.15 px
  // of that boundary are not checked (Cairo flattens caps to 0.1 px).
  const std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> segments = {
      {{3.5, 4.5}, {40.5, 4.5}},    // horizontal, through pixel centres
      {{5.5, 5.5}, {30.5, 30.5}},   // 45 degrees
      {{2.2, 30.7}, {45.9, 11.3}},  // arbitrary slope and end points
      {{20.0, 2.0}, {23.0, 44.0}},  // steep
  };
  for (const int width : {1, 2, 3, 5}) {
    for (const auto& [a, b] : segments) {
      RgbImage img(50, 50, kWhite);
      DrawPolyline(&img, {a, b}, false, kEstimateColor, width);
      int inside = 0, checked = 0;
      for (int y = 0; y < 50; ++y) {
        for (int x = 0; x < 50; ++x) {
          const double d = SegmentDistance({x + 0.5, y + 0.5}, a, b);
          const Rgb px = img.At(x, y);
          // Nothing but the two colours: lines are not antialiased.
          ASSERT_TRUE(px == kWhite || px == kEstimateColor) << x << "," << y;
          if (std::abs(d - width / 2.0) < 0.15) continue;
          ++checked;
          const bool expect = d < width / 2.0;
          inside += expect;
          EXPECT_EQ(px == kEstimateColor, expect)
              << "width " << width << " pixel " << x << "," << y << " at " << d << " px";
        }
      }
      EXPECT_GT(inside, 20);
      EXPECT_GT(checked, 2000);
    }
  }
}

TEST(DrawTest, ClosedPolylineAndBrokenAtNonFinitePoints) {
  RgbImage img(20, 20, kWhite);
  const double nan = std::nan("");
  // A closed square outline, then a polyline broken by a NaN point.
  DrawPolyline(&img, {{2.5, 2.5}, {8.5, 2.5}, {8.5, 8.5}, {2.5, 8.5}}, true, kBlack, 1);
  EXPECT_EQ(img.At(2, 5), kBlack);  // The closing edge.
  EXPECT_EQ(img.At(5, 5), kWhite);  // Inside is not filled.
  DrawPolyline(&img, {{12.5, 12.5}, {18.5, 12.5}, {nan, 0}, {12.5, 17.5}, {18.5, 17.5}}, false,
               kTruthColor, 1);
  EXPECT_EQ(img.At(15, 12), kTruthColor);
  EXPECT_EQ(img.At(15, 17), kTruthColor);
  EXPECT_EQ(img.At(15, 15), kWhite);  // No segment through the NaN.
  EXPECT_THROW(DrawPolyline(&img, {{1, 1}}, false, kBlack, 0), InputError);
}

// The bounding box of the pixels that are not 'background' (x0, y0, x1, y1
// inclusive); x0 > x1 when there are none.
std::array<int, 4> InkBox(const RgbImage& img, Rgb background) {
  std::array<int, 4> box{img.width(), img.height(), -1, -1};
  for (int y = 0; y < img.height(); ++y) {
    for (int x = 0; x < img.width(); ++x) {
      if (img.At(x, y) == background) continue;
      box = {std::min(box[0], x), std::min(box[1], y), std::max(box[2], x), std::max(box[3], y)};
    }
  }
  return box;
}

TEST(DrawTest, TextInksInsideItsBoxWithTheShapeOfTheLetter) {
  const double font_px = 40;
  const TextBox h = MeasureText("H", font_px);
  // Advances add up and scale with the font size.
  EXPECT_NEAR(MeasureText("HH", font_px).width, 2 * h.width, 1e-6);
  EXPECT_NEAR(MeasureText("H", 2 * font_px).width, 2 * h.width, 1e-6);
  EXPECT_GT(h.width, 0.5 * font_px);
  EXPECT_LT(h.width, font_px);
  EXPECT_GT(h.height, font_px);
  EXPECT_LT(h.height, 1.5 * font_px);

  RgbImage img(80, 70, kWhite);
  const double x = 10, y = 8;
  DrawText(&img, x, y, "H", kBlack, font_px);
  const std::array<int, 4> ink = InkBox(img, kWhite);
  // All ink inside the text box.
  ASSERT_LE(ink[0], ink[2]);
  EXPECT_GE(ink[0], x);
  EXPECT_GE(ink[1], y);
  EXPECT_LE(ink[2], x + h.width);
  EXPECT_LE(ink[3], y + h.height);
  // An H about 70 % of the em tall (DejaVu's cap height is 0.73 em).
  EXPECT_NEAR(ink[3] - ink[1] + 1, 0.73 * font_px, 3);
  // Its shape: two dark stems, a bar across the middle, open at top and bottom.
  auto dark = [&](int px, int py) { return img.At(px, py).r < 100; };
  const int mid_x = (ink[0] + ink[2]) / 2, mid_y = (ink[1] + ink[3]) / 2;
  for (int py = ink[1] + 1; py < ink[3]; ++py) {
    EXPECT_TRUE(dark(ink[0] + 2, py)) << py;
    EXPECT_TRUE(dark(ink[2] - 2, py)) << py;
  }
  EXPECT_FALSE(dark(mid_x, ink[1] + 2));
  EXPECT_FALSE(dark(mid_x, ink[3] - 2));
  int bar = 0, bar_near_middle = 0;
  for (int py = ink[1]; py <= ink[3]; ++py) {
    bar += dark(mid_x, py);
    bar_near_middle += dark(mid_x, py) && std::abs(py - mid_y) <= 4;
  }
  EXPECT_GE(bar, 2);
  EXPECT_LT(bar, 8);
  EXPECT_EQ(bar_near_middle, bar);
  // Bytes outside printable ASCII are drawn as '?', not dropped.
  EXPECT_NEAR(MeasureText("a\x01\xff", 20).width, MeasureText("a??", 20).width, 1e-9);
}

TEST_F(ImageTest, RoomLabelIsCentredOnTheRoomAndPngBytesRepeat) {
  World w = SmallWorld();
  w.rooms.push_back({"lab", Polygon{{{1, 1}, {9, 1}, {9, 5}, {1, 5}}}, false});
  RenderOptions o;
  o.scale = 8;
  o.draw_rooms = true;
  RenderOptions plain = o;
  plain.label_rooms = false;
  const RgbImage with = RenderWorld(w, o), without = RenderWorld(w, plain);
  // The pixels the label changed: around the centroid (5, 3) m -> (40, 24) px.
  std::array<int, 4> box{with.width(), with.height(), -1, -1};
  for (int y = 0; y < with.height(); ++y) {
    for (int x = 0; x < with.width(); ++x) {
      if (with.At(x, y) == without.At(x, y)) continue;
      box = {std::min(box[0], x), std::min(box[1], y), std::max(box[2], x), std::max(box[3], y)};
    }
  }
  ASSERT_LE(box[0], box[2]) << "no label drawn";
  const TextBox text = MeasureText("lab", 40);
  EXPECT_NEAR((box[0] + box[2] + 1) / 2.0, 40, 3);
  EXPECT_NEAR((box[1] + box[3] + 1) / 2.0, 24, 6);
  EXPECT_LE(box[2] - box[0] + 1, text.width + 1);
  EXPECT_GT(box[2] - box[0] + 1, text.width / 2);
  // Same world, same PNG bytes.
  WritePng(Path("a.png"), with);
  WritePng(Path("b.png"), RenderWorld(w, o));
  EXPECT_EQ(ReadFile(Path("a.png")), ReadFile(Path("b.png")));
}

TEST(DrawTest, ImagesTooLargeToDrawOnAreRefused) {
  World w;
  w.grid = OccupancyGrid(2100, 10, 1.0);
  RenderOptions o;
  o.scale = 16;  // 33600 px wide
  EXPECT_THROW(RenderWorld(w, o), InputError);
}

}  // namespace
}  // namespace annloc::io
