#include "annloc/io/map_server.h"

#include <stb/stb_image_write.h>
#include <unistd.h>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/io/atomic_file.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace annloc::io {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class MapServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("annloc_map_server_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  std::string Write(const std::string& name, const std::string& content) const {
    WriteFileAtomic(Path(name), content);
    return Path(name);
  }
  // A 3 x 2 binary PGM: top row 0 100 205, bottom row 254 255 180.
  std::string WriteSmallPgm(const std::string& name) const {
    std::string pgm = "P5\n# comment\n3 2\n255\n";
    for (int v : {0, 100, 205, 254, 255, 180}) pgm.push_back(static_cast<char>(v));
    return Write(name, pgm);
  }

  fs::path dir_;
};

// stb_image_write to a file through io (the library is built without stdio).
bool WritePngFile(const std::string& path, int w, int h, int comp, const uint8_t* data,
                  int stride) {
  std::string png;
  const int ok = stbi_write_png_to_func(
      [](void* ctx, void* bytes, int size) {
        static_cast<std::string*>(ctx)->append(static_cast<const char*>(bytes),
                                               static_cast<size_t>(size));
      },
      &png, w, h, comp, data, stride);
  if (ok) WriteFileAtomic(path, png);
  return ok != 0;
}

std::string InputErrorMessage(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

TEST_F(MapServerTest, TrinaryFollowsMapServerThresholds) {
  WriteSmallPgm("m.pgm");
  const std::string yaml = Write("m.yaml",
                                 "image: m.pgm\nresolution: 0.1\norigin: [1.0, 2.0, 0.0]\n"
                                 "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n");
  const OccupancyGrid g = LoadMapServer(yaml);
  ASSERT_EQ(g.width(), 3);
  ASSERT_EQ(g.height(), 2);
  EXPECT_DOUBLE_EQ(g.resolution(), 0.1);
  EXPECT_DOUBLE_EQ(g.origin().x, 1.0);
  // Image row 0 (top) is grid row y = 1. p = (255 - v) / 255.
  EXPECT_EQ(g.state(0, 1), CellState::kOccupied);  // v=0: p=1
  EXPECT_EQ(g.state(1, 1), CellState::kUnknown);   // v=100: p=0.61
  EXPECT_EQ(g.state(2, 1), CellState::kUnknown);   // v=205: p=0.196078 > 0.196
  EXPECT_EQ(g.state(0, 0), CellState::kFree);      // v=254
  EXPECT_EQ(g.state(1, 0), CellState::kFree);      // v=255
  EXPECT_EQ(g.state(2, 0), CellState::kUnknown);   // v=180: p=0.29
  EXPECT_EQ(g.value({0, 1}), 100);
  EXPECT_EQ(g.value({1, 1}), -1);
  EXPECT_EQ(g.value({0, 0}), 0);
}

TEST_F(MapServerTest, NegateInvertsAndScaleKeepsIntermediateValues) {
  WriteSmallPgm("m.pgm");
  const OccupancyGrid neg =
      LoadMapServer(Write("n.yaml", "image: m.pgm\nresolution: 0.1\nnegate: 1\n"));
  EXPECT_EQ(neg.state(0, 1), CellState::kFree);      // v=0 -> 255
  EXPECT_EQ(neg.state(1, 0), CellState::kOccupied);  // v=255 -> 0
  EXPECT_EQ(neg.state(1, 1), CellState::kUnknown);   // 155: p=0.39

  const OccupancyGrid scale =
      LoadMapServer(Write("s.yaml", "image: m.pgm\nresolution: 0.1\nmode: scale\n"));
  EXPECT_EQ(scale.state(0, 1), CellState::kOccupied);
  // v=100: p = 155/255; value = 1 + 98 * (p - 0.196) / (0.65 - 0.196).
  const double p = 155.0 / 255.0;
  EXPECT_EQ(scale.value({1, 1}), static_cast<int8_t>(1 + 98 * (p - 0.196) / (0.65 - 0.196)));
  EXPECT_EQ(scale.state(1, 1), CellState::kUnknown);
  EXPECT_EQ(scale.value({1, 0}), 0);

  const OccupancyGrid raw =
      LoadMapServer(Write("r.yaml", "image: m.pgm\nresolution: 0.1\nmode: raw\n"));
  EXPECT_EQ(raw.value({0, 1}), 0);    // pixel 0
  EXPECT_EQ(raw.value({1, 1}), 100);  // pixel 100
  EXPECT_EQ(raw.value({1, 0}), -1);   // pixel 255 wraps to -1 as in map_server
  EXPECT_EQ(raw.state(0, 1), CellState::kFree);
  EXPECT_EQ(raw.state(1, 1), CellState::kOccupied);
  EXPECT_EQ(raw.state(1, 0), CellState::kUnknown);
}

TEST_F(MapServerTest, AsciiAnd16BitPgmAndPngGiveTheSameGrid) {
  WriteSmallPgm("m.pgm");
  Write("a.pgm", "P2\n3 2\n255\n0 100 205\n254 255 180\n");
  std::string p16 = "P5\n3 2\n65535\n";
  for (int v : {0, 100, 205, 254, 255, 180}) {
    const int w = v * 257;  // Exact 8 -> 16 bit scaling.
    p16.push_back(static_cast<char>(w >> 8));
    p16.push_back(static_cast<char>(w & 0xff));
  }
  Write("b.pgm", p16);
  const uint8_t gray[] = {0, 100, 205, 254, 255, 180};
  ASSERT_TRUE(WritePngFile(Path("c.png").c_str(), 3, 2, 1, gray, 3));
  // RGB PNG with equal channels averages to the same gray.
  uint8_t rgb[18];
  for (int i = 0; i < 6; ++i) rgb[3 * i] = rgb[3 * i + 1] = rgb[3 * i + 2] = gray[i];
  ASSERT_TRUE(WritePngFile(Path("d.png").c_str(), 3, 2, 3, rgb, 9));
  const std::string meta = "\nresolution: 0.25\norigin: [-1, -2, 0.5]\nmode: scale\n";
  const OccupancyGrid ref = LoadMapServer(Write("m.yaml", "image: m.pgm" + meta));
  for (const char* image : {"a.pgm", "b.pgm", "c.png", "d.png"}) {
    const OccupancyGrid g = LoadMapServer(Write("x.yaml", std::string("image: ") + image + meta));
    EXPECT_EQ(g.states(), ref.states()) << image;
    EXPECT_EQ(g.values(), ref.values()) << image;
    EXPECT_DOUBLE_EQ(g.origin().theta, 0.5) << image;
  }
}

TEST_F(MapServerTest, PngAlphaMakesTransparentPixelsUnknownInScaleMode) {
  // Gray 150 (between thresholds): opaque keeps a scale value, transparent
  // reads unknown (-1), as map_server does.
  const uint8_t ga[] = {150, 255, 150, 0};
  ASSERT_TRUE(WritePngFile(Path("a.png").c_str(), 2, 1, 2, ga, 4));
  const OccupancyGrid g =
      LoadMapServer(Write("a.yaml", "image: a.png\nresolution: 1\nmode: scale\n"));
  EXPECT_GT(g.value({0, 0}), 0);
  EXPECT_EQ(g.value({1, 0}), -1);
}

TEST_F(MapServerTest, OriginWithRotationPlacesCells) {
  // Two columns: left occupied, right free; grid rotated by +90 degrees.
  Write("r.pgm", "P2\n2 1\n255\n0 254\n");
  const OccupancyGrid g = LoadMapServer(
      Write("r.yaml", "image: r.pgm\nresolution: 1.0\norigin: [5.0, 0.0, 1.5707963267948966]\n"));
  // Grid x runs along map +y from (5, 0): cell (0,0) centre at (4.5, 0.5).
  EXPECT_TRUE(g.IsOccupied(g.WorldToCell({4.5, 0.5})));
  EXPECT_TRUE(g.IsFree(g.WorldToCell({4.5, 1.5})));
}

TEST_F(MapServerTest, WriteThenLoadIsExact) {
  OccupancyGrid g(37, 23, 0.05, {-3.25, 1.125, 0.3});
  for (int y = 0; y < 23; ++y) {
    for (int x = 0; x < 37; ++x) {
      const int k = (x * 7 + y * 3) % 5;
      g.Set({x, y}, k == 0   ? CellState::kOccupied
                    : k == 1 ? CellState::kUnknown
                             : CellState::kFree);
    }
  }
  const std::string yaml = Path("out/map.yaml");
  WriteMapServer(yaml, g);
  EXPECT_TRUE(fs::exists(Path("out/map.pgm")));
  const OccupancyGrid back = LoadMapServer(yaml);
  EXPECT_EQ(back.width(), g.width());
  EXPECT_EQ(back.height(), g.height());
  EXPECT_EQ(back.states(), g.states());
  EXPECT_EQ(back.values(), g.values());
  EXPECT_EQ(back.resolution(), g.resolution());
  EXPECT_EQ(back.origin().x, g.origin().x);
  EXPECT_EQ(back.origin().y, g.origin().y);
  EXPECT_EQ(back.origin().theta, g.origin().theta);
}

TEST_F(MapServerTest, ErrorsNameFileLineAndKey) {
  WriteSmallPgm("m.pgm");
  const std::string missing = Path("nope.yaml");
  EXPECT_THAT(InputErrorMessage([&] { LoadMapServer(missing); }), HasSubstr("nope.yaml"));

  const std::string no_image = Write("a.yaml", "image: gone.pgm\nresolution: 0.1\n");
  EXPECT_THAT(InputErrorMessage([&] { LoadMapServer(no_image); }), HasSubstr("gone.pgm"));

  Write("junk.pgm", "this is not an image");
  const std::string junk = Write("b.yaml", "image: junk.pgm\nresolution: 0.1\n");
  EXPECT_THAT(InputErrorMessage([&] { LoadMapServer(junk); }),
              HasSubstr("junk.pgm: not a readable image"));

  const std::string zero = Write("c.yaml", "image: m.pgm\nresolution: 0\n");
  EXPECT_THAT(InputErrorMessage([&] { LoadMapServer(zero); }),
              HasSubstr("c.yaml:2: 'resolution' must be > 0"));
  const std::string negative = Write("d.yaml", "image: m.pgm\nresolution: -0.1\n");
  EXPECT_THAT(InputErrorMessage([&] { LoadMapServer(negative); }),
              HasSubstr("d.yaml:2: 'resolution'"));

  const std::string unknown = Write("e.yaml", "image: m.pgm\nresolution: 0.1\ncolour: red\n");
  EXPECT_THAT(InputErrorMessage([&] { LoadMapServer(unknown); }),
              HasSubstr("e.yaml:3: unknown key 'colour'"));

  const std::string bad_type = Write("f.yaml", "image: m.pgm\nresolution: fine\n");
  EXPECT_THAT(InputErrorMessage([&] { LoadMapServer(bad_type); }),
              HasSubstr("f.yaml:2: 'resolution' must be a number"));
  const std::string bad_origin = Write("g.yaml", "image: m.pgm\nresolution: 1\norigin: [1, 2]\n");
  EXPECT_THAT(InputErrorMessage([&] { LoadMapServer(bad_origin); }),
              HasSubstr("g.yaml:3: 'origin' must be [x, y, yaw]"));
  const std::string bad_mode = Write("h.yaml", "image: m.pgm\nresolution: 1\nmode: fuzzy\n");
  EXPECT_THAT(InputErrorMessage([&] { LoadMapServer(bad_mode); }), HasSubstr("h.yaml:3: 'mode'"));
  const std::string no_res = Write("i.yaml", "image: m.pgm\n");
  EXPECT_THAT(InputErrorMessage([&] { LoadMapServer(no_res); }),
              HasSubstr("missing key 'resolution'"));
  const std::string bad_yaml = Write("j.yaml", "image: [m.pgm\nresolution: 1\n");
  EXPECT_THAT(InputErrorMessage([&] { LoadMapServer(bad_yaml); }), HasSubstr("j.yaml:"));

  Write("t.pgm", "P5\n4 4\n255\nab");
  const std::string truncated = Write("k.yaml", "image: t.pgm\nresolution: 1\n");
  EXPECT_THAT(InputErrorMessage([&] { LoadMapServer(truncated); }), HasSubstr("truncated PGM"));
}

}  // namespace
}  // namespace annloc::io
