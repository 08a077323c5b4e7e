#include "annloc/io/run_view.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "annloc/common/error.h"
#include "annloc/io/atomic_file.h"
#include "annloc/io/report.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace annloc::io {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

class RunViewTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("annloc_run_view_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    world_.name = "box";
    world_.grid = OccupancyGrid(40, 20, 0.1, {-1.0, -0.5, 0.0});
  }
  void TearDown() override { fs::remove_all(dir_); }

  ViewHeader Header() const {
    ViewHeader h;
    h.title = "mcl </script> test";
    ViewAgent a;
    a.methods = {"mcl"};
    LaserOptions l;
    l.beams = 4;
    a.laser = l;
    h.agents = {a};
    return h;
  }
  static ViewFrame Frame(size_t i) {
    ViewFrame f;
    f.time = 0.5 * i;
    f.index = i;
    ViewAgentFrame a;
    a.truth = Pose2D{0.1 * i, 0.2, 0.0};
    a.odometry = Pose2D{0.1 * i, 0.25, 0.01};
    a.ranges = {1.0f, 1.5f, 2.0f, 2.5f};
    ViewEstimate e;
    e.valid = true;
    e.pose = Pose2D{0.1 * i + 0.05, 0.2, 0.0};
    e.confidence = 0.75;
    for (int k = 0; k < 500; ++k) e.particles.push_back({0.001 * k, 0.0, 0.0});
    e.candidates = {{Pose2D{1, 1, 0}, 0.9}, {Pose2D{2, 1, 0}, 0.1}};
    a.estimates = {e};
    f.agents = {a};
    return f;
  }

  fs::path dir_;
  World world_;
};

TEST(Base64Test, Rfc4648Vectors) {
  EXPECT_EQ(Base64(""), "");
  EXPECT_EQ(Base64("f"), "Zg==");
  EXPECT_EQ(Base64("fo"), "Zm8=");
  EXPECT_EQ(Base64("foo"), "Zm9v");
  EXPECT_EQ(Base64("foob"), "Zm9vYg==");
  EXPECT_EQ(Base64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(Base64("foobar"), "Zm9vYmFy");
  EXPECT_EQ(Base64(std::string("\xff\x00\x10", 3)), "/wAQ");
}

TEST_F(RunViewTest, KeepsAtMostMaxFramesWithTheLast) {
  RunViewOptions o;
  o.max_frames = 10;
  o.max_particles = 50;
  ViewRecorder rec(dir_, "view", Header(), world_, 95, o);
  size_t kept = 0;
  size_t last = 0;
  for (size_t i = 0; i < 95; ++i) {
    if (!rec.Wants(i)) continue;
    rec.Add(Frame(i));
    ++kept;
    last = i;
  }
  EXPECT_LE(kept, 10u);
  EXPECT_GE(kept, 9u);  // ceil(95 / 11) = 9 strided ones, then the last
  EXPECT_EQ(last, 94u);
  const fs::path page = rec.Finish();
  EXPECT_EQ(page, dir_ / "view.html");
  ASSERT_TRUE(fs::exists(dir_ / "view_frames.jsonl"));
  ASSERT_TRUE(fs::exists(dir_ / "view_map.png"));

  // Line 1 the header, then one frame per kept record; particles sampled.
  std::ifstream in(dir_ / "view_frames.jsonl");
  std::string line;
  std::getline(in, line);
  const nlohmann::json h = nlohmann::json::parse(line);
  EXPECT_EQ(h["format"], "annloc-view");
  EXPECT_EQ(h["records"], 95);
  EXPECT_EQ(h["map"]["width"], 40);
  EXPECT_EQ(h["agents"][0]["laser"]["beams"], 4);
  std::getline(in, line);
  const nlohmann::json f = nlohmann::json::parse(line);
  EXPECT_EQ(f["agents"][0]["est"][0]["particles"].size(), 3u * 50u);
  EXPECT_EQ(f["agents"][0]["est"][0]["cand"][0][3], 0.9);
  EXPECT_EQ(f["agents"][0]["scan"].size(), 4u);

  // The page: self-contained, the data and the map inlined, no network
  // address, and a title that cannot close the script.
  const std::string html = ReadFile(page);
  EXPECT_THAT(html, HasSubstr("data:image/png;base64,iVBORw0KGgo"));
  EXPECT_THAT(html, Not(HasSubstr("/*ANNLOC_VIEW_DATA*/null")));
  EXPECT_THAT(html, Not(HasSubstr("http://")));
  EXPECT_THAT(html, Not(HasSubstr("https://")));
  EXPECT_THAT(html, HasSubstr("<title>mcl &lt;/script&gt; test</title>"));
  EXPECT_EQ(html.find("</script> test"), std::string::npos);

  // Rebuilding with a smaller cap thins the frames evenly.
  RunViewOptions small;
  small.max_frames = 3;
  const fs::path p2 = WriteRunView(dir_, dir_ / "small.html", "view", small);
  const std::string h2 = ReadFile(p2);
  EXPECT_NE(h2.find("\"i\":0,"), std::string::npos);
  EXPECT_NE(h2.find("\"i\":94,"), std::string::npos);
}

TEST_F(RunViewTest, RefusesARunWithoutItsFiles) {
  try {
    WriteRunView(dir_);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("view_frames.jsonl"));
  }
  EXPECT_FALSE(fs::exists(dir_ / "view.html"));
}

TEST_F(RunViewTest, NamesTheLineOfAMalformedFrame) {
  {
    ViewRecorder rec(dir_, "view", Header(), world_, 2);
    rec.Add(Frame(0));
    rec.Add(Frame(1));
    rec.Finish();
  }
  std::string text = ReadFile(dir_ / "view_frames.jsonl");
  text += "{\"t\": 3, \"agents\": []}\n";
  WriteFileAtomic(dir_ / "view_frames.jsonl", text);
  fs::remove(dir_ / "view.html");
  try {
    WriteRunView(dir_);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("view_frames.jsonl:4: frame needs 1 agent entries"));
  }
  EXPECT_FALSE(fs::exists(dir_ / "view.html"));
  WriteFileAtomic(dir_ / "view_frames.jsonl", "{\"format\": \"other\"}\n");
  EXPECT_THROW(WriteRunView(dir_), InputError);
}

TEST_F(RunViewTest, TheReportLinksTheViewsOfARunDirectory) {
  EXPECT_TRUE(FindRunViews(dir_).empty());
  for (const std::string stem : {"view", "live_view"}) {
    ViewRecorder rec(dir_, stem, Header(), world_, 1);
    rec.Add(Frame(0));
    rec.Finish();
  }
  WriteFileAtomic(dir_ / "other.html", "<p>not a view</p>");
  const std::vector<fs::path> views = FindRunViews(dir_);
  ASSERT_EQ(views.size(), 2u);
  EXPECT_EQ(views[0], dir_ / "live_view.html");
  EXPECT_EQ(views[1], dir_ / "view.html");

  Report r("runs");
  r.Link(views[1], "Replay page <view>");
  EXPECT_THAT(r.RenderHtml(dir_.parent_path()),
              HasSubstr("<a href=\"" + dir_.filename().string() +
                        "/view.html\">Replay page &lt;view&gt;</a>"));
  EXPECT_THAT(r.RenderMarkdown(dir_), HasSubstr("](view.html)"));
}

}  // namespace
}  // namespace annloc::io
