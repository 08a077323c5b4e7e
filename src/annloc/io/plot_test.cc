#include "annloc/io/plot.h"

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <string>

#include "annloc/io/atomic_file.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace annloc::io {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::StartsWith;

bool IsPng(const fs::path& p) {
  if (!fs::exists(p) || fs::file_size(p) < 100) return false;
  const std::string s = ReadFile(p);
  return s.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0;
}

// Restores ANNLOC_GNUPLOT when a test changes it.
class ScopedGnuplotEnv {
 public:
  explicit ScopedGnuplotEnv(const char* value) {
    if (const char* old = std::getenv("ANNLOC_GNUPLOT")) old_ = old;
    ::setenv("ANNLOC_GNUPLOT", value, 1);
  }
  ~ScopedGnuplotEnv() {
    if (old_) {
      ::setenv("ANNLOC_GNUPLOT", old_->c_str(), 1);
    } else {
      ::unsetenv("ANNLOC_GNUPLOT");
    }
  }

 private:
  std::optional<std::string> old_;
};

class PlotTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("annloc_plot_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    have_gnuplot_ = !GnuplotPath().empty();
  }
  void TearDown() override { fs::remove_all(dir_); }
  // No temporaries (".name.tmp...", ".gnuplot...log") are left behind.
  void ExpectNoTemporaries() {
    for (const auto& e : fs::directory_iterator(dir_)) {
      EXPECT_NE(e.path().filename().string()[0], '.') << e.path();
    }
  }
  fs::path dir_;
  bool have_gnuplot_ = false;
};

TEST(GnuplotQuoteTest, DoublesSingleQuotes) {
  EXPECT_EQ(GnuplotQuote("it's"), "'it''s'");
  EXPECT_EQ(GnuplotQuote("a\nb"), "'a b'");
}

TEST_F(PlotTest, LinePlotWritesDataScriptAndPng) {
  Figure f = LinePlot("Training error", "epoch", "MSE", {1, 2, 3, 4},
                      {{"train", {0.5, 0.25, 0.125, 0.0625}}, {"test", {0.6, 0.4, 0.3, 0.3}}});
  f.log_y = true;
  f.y_range = AxisRange{1e-3, std::nan("")};
  const FigureFiles out = WriteFigure(f, dir_ / "mse.png");
  EXPECT_EQ(out.data, dir_ / "mse.csv");
  EXPECT_EQ(out.script, dir_ / "mse.gp");
  EXPECT_EQ(ReadFile(out.data), "x,train,test\n1,0.5,0.6\n2,0.25,0.4\n3,0.125,0.3\n4,0.0625,0.3\n");
  const std::string gp = ReadFile(out.script);
  EXPECT_THAT(gp, HasSubstr("set title 'Training error'"));
  EXPECT_THAT(gp, HasSubstr("set xlabel 'epoch'"));
  EXPECT_THAT(gp, HasSubstr("set logscale y"));
  EXPECT_THAT(gp, HasSubstr("set yrange [0.001:*]"));
  EXPECT_THAT(gp, HasSubstr("'mse.csv' using \"x\":\"train\" with lines lw 2 title 'train'"));
  EXPECT_THAT(gp, HasSubstr("title 'test'"));
  if (!have_gnuplot_) GTEST_SKIP() << "gnuplot not installed";
  EXPECT_TRUE(out.rendered) << out.message;
  EXPECT_TRUE(out.message.empty());
  EXPECT_TRUE(IsPng(dir_ / "mse.png"));
  ExpectNoTemporaries();
}

TEST_F(PlotTest, ScriptReRunsStandaloneInItsDirectory) {
  if (!have_gnuplot_) GTEST_SKIP() << "gnuplot not installed";
  const FigureFiles out =
      WriteFigure(LinePlot("t", "x", "y", {0, 1}, {{"y", {0, 1}}}), dir_ / "a.png");
  ASSERT_TRUE(out.rendered) << out.message;
  fs::remove(dir_ / "a.png");
  const std::string cmd =
      "cd '" + dir_.string() + "' && '" + GnuplotPath() + "' a.gp >/dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_TRUE(IsPng(dir_ / "a.png"));
}

TEST_F(PlotTest, NaNDataIsWrittenAndPlotted) {
  Figure f;
  f.title = "gaps";
  f.AddColumn("t", {0, 1, 2, 3, 4});
  f.AddColumn("e", {1, std::nan(""), 3, std::numeric_limits<double>::infinity(), 5});
  f.AddColumn("short", {7});
  f.series.push_back({"t", "e", "error", SeriesStyle::kLinesPoints, "", {}});
  f.series.push_back({"t", "short", "", SeriesStyle::kSteps, "black", {}});
  const FigureFiles out = WriteFigure(f, dir_ / "nan.png");
  EXPECT_EQ(ReadFile(out.data), "t,e,short\n0,1,7\n1,NaN,NaN\n2,3,NaN\n3,inf,NaN\n4,5,NaN\n");
  EXPECT_THAT(ReadFile(out.script), HasSubstr("notitle"));
  if (!have_gnuplot_) GTEST_SKIP() << "gnuplot not installed";
  EXPECT_TRUE(out.rendered) << out.message;
  EXPECT_TRUE(IsPng(out.png));
}

TEST_F(PlotTest, AllNaNAndEmptyFiguresStillRender) {
  Figure f;
  f.AddColumn("x", {std::nan(""), std::nan("")});
  f.AddColumn("y", {std::nan(""), std::nan("")});
  f.series.push_back({"x", "y", "nothing", SeriesStyle::kLines, "", {}});
  const FigureFiles a = WriteFigure(f, dir_ / "allnan.png");
  const FigureFiles b = WriteFigure(Figure{}, dir_ / "empty.png");
  // With no valid point gnuplot cannot autoscale; the script fixes the
  // ranges and says "no data" instead.
  EXPECT_THAT(ReadFile(a.script), HasSubstr("no data"));
  EXPECT_THAT(ReadFile(b.script), HasSubstr("no data"));
  if (!have_gnuplot_) GTEST_SKIP() << "gnuplot not installed";
  EXPECT_TRUE(a.rendered) << a.message;
  EXPECT_TRUE(IsPng(a.png));
  EXPECT_TRUE(b.rendered) << b.message;
  ExpectNoTemporaries();
}

TEST_F(PlotTest, WithoutGnuplotDataAndScriptAreStillWritten) {
  ScopedGnuplotEnv env("");
  EXPECT_EQ(GnuplotPath(), "");
  const FigureFiles out =
      WriteFigure(LinePlot("t", "x", "y", {0, 1}, {{"y", {0, 1}}}), dir_ / "b.png");
  EXPECT_FALSE(out.rendered);
  EXPECT_THAT(out.message, HasSubstr("gnuplot not found"));
  EXPECT_TRUE(fs::exists(dir_ / "b.csv"));
  EXPECT_TRUE(fs::exists(dir_ / "b.gp"));
  EXPECT_FALSE(fs::exists(dir_ / "b.png"));
  HeatmapSpec h;
  h.row_labels = {"a"};
  h.column_labels = {"b"};
  h.values = {{1}};
  EXPECT_FALSE(WriteHeatmap(h, dir_ / "h.png").rendered);
  EXPECT_TRUE(fs::exists(dir_ / "h.gp"));
}

TEST_F(PlotTest, AFailingGnuplotIsReportedNotThrown) {
  ScopedGnuplotEnv env("/bin/false");
  const FigureFiles out =
      WriteFigure(LinePlot("t", "x", "y", {0, 1}, {{"y", {0, 1}}}), dir_ / "c.png");
  EXPECT_FALSE(out.rendered);
  EXPECT_THAT(out.message, StartsWith("gnuplot failed (status 1)"));
  EXPECT_FALSE(fs::exists(dir_ / "c.png"));
  ExpectNoTemporaries();
}

TEST_F(PlotTest, MalformedFigureIsAProgrammingError) {
  Figure f;
  f.AddColumn("x", {1});
  f.series.push_back({"x", "missing", "", SeriesStyle::kLines, "", {}});
  EXPECT_THROW(WriteFigure(f, dir_ / "d.png"), std::invalid_argument);
  Figure g;
  g.AddColumn("a,b", {1});
  EXPECT_THROW(WriteFigure(g, dir_ / "e.png"), std::invalid_argument);
  Figure h;
  h.width = 10;
  EXPECT_THROW(WriteFigure(h, dir_ / "f.png"), std::invalid_argument);
}

TEST_F(PlotTest, HeatmapMarksBestCellAndHandlesNaN) {
  HeatmapSpec h;
  h.title = "test MSE";
  h.row_labels = {"incremental", "batch", "rprop"};
  h.column_labels = {"sigmoid", "tanh's"};
  h.values = {{0.5, 0.2}, {std::nan(""), 0.9}, {0.1, 0.3}};
  h.value_label = "MSE";
  const FigureFiles out = WriteHeatmap(h, dir_ / "grid.png");
  const std::string csv = ReadFile(out.data);
  EXPECT_THAT(csv, StartsWith("row,column,row_label,column_label,value\n"));
  EXPECT_THAT(csv, HasSubstr("1,0,batch,sigmoid,NaN\n"));
  EXPECT_THAT(csv, HasSubstr("2,0,rprop,sigmoid,0.1\n"));
  const std::string gp = ReadFile(out.script);
  // Best (lowest) is rprop x sigmoid: column 0, row 2.
  EXPECT_THAT(gp, HasSubstr("set object 1 rectangle from -0.48,1.52 to 0.48,2.48"));
  EXPECT_THAT(gp, HasSubstr("set label 'n/a' at 0,1"));
  EXPECT_THAT(gp, HasSubstr("'tanh''s' 1"));
  EXPECT_THAT(gp, HasSubstr("set yrange [2.5:-0.5]"));
  h.best = HeatmapSpec::Best::kMax;
  const std::string gp_max = ReadFile(WriteHeatmap(h, dir_ / "grid_max.png").script);
  EXPECT_THAT(gp_max, HasSubstr("from 0.52,0.52 to 1.48,1.48"));  // 0.9 at (1, 1)
  if (!have_gnuplot_) GTEST_SKIP() << "gnuplot not installed";
  EXPECT_TRUE(out.rendered) << out.message;
  EXPECT_TRUE(IsPng(out.png));
}

TEST_F(PlotTest, HeatmapOutlinesTheMarkedCellsInsteadOfTheMinimum) {
  HeatmapSpec h;
  h.row_labels = {"a", "b"};
  h.column_labels = {"x", "y", "z"};
  h.values = {{0.1, 5, 6}, {0.2, 4, 7}};
  h.marked = {{1, 1}, {0, 2}};
  const std::string gp = ReadFile(WriteHeatmap(h, dir_ / "marked.png").script);
  EXPECT_THAT(gp, HasSubstr("set object 1 rectangle from 0.52,0.52 to 1.48,1.48"));
  EXPECT_THAT(gp, HasSubstr("set object 2 rectangle from 1.52,-0.48 to 2.48,0.48"));
  EXPECT_THAT(gp, Not(HasSubstr("from -0.48,-0.48")));  // the minimum 0.1 at (0, 0)
  EXPECT_THAT(gp, Not(HasSubstr("set object 3")));
  h.marked = {{2, 0}};
  EXPECT_THROW(WriteHeatmap(h, dir_ / "bad_mark.png"), std::invalid_argument);
  EXPECT_FALSE(fs::exists(dir_ / "bad_mark.csv"));
}

TEST_F(PlotTest, HeatmapRejectsWrongShape) {
  HeatmapSpec h;
  h.row_labels = {"a", "b"};
  h.column_labels = {"c"};
  h.values = {{1}};
  EXPECT_THROW(WriteHeatmap(h, dir_ / "x.png"), std::invalid_argument);
}

TEST_F(PlotTest, ConfusionMatrixIsRowNormalised) {
  const HeatmapSpec h = ConfusionMatrix("rooms", {"kitchen", "hall"}, {{3, 1}, {0, 0}});
  EXPECT_DOUBLE_EQ(h.values[0][0], 0.75);
  EXPECT_DOUBLE_EQ(h.values[0][1], 0.25);
  EXPECT_TRUE(std::isnan(h.values[1][0]));  // no samples of that class
  EXPECT_EQ(h.best, HeatmapSpec::Best::kNone);
  const FigureFiles out = WriteHeatmap(h, dir_ / "confusion.png");
  EXPECT_THAT(ReadFile(out.script), Not(HasSubstr("set object 1")));
  if (!have_gnuplot_) GTEST_SKIP() << "gnuplot not installed";
  EXPECT_TRUE(out.rendered) << out.message;
}

TEST_F(PlotTest, BarChartWritesCategoriesAndGroups) {
  BarChartSpec b;
  b.title = "CPU per update";
  b.y_label = "time (us)";
  b.categories = {"dead reckoning", "Markov", "MCL, 1000"};
  b.groups = {{"mean", {0.1, 900, 50}}, {"max", {0.3, std::nan(""), 80}}};
  b.log_y = true;
  const FigureFiles out = WriteBarChart(b, dir_ / "cpu.png");
  EXPECT_EQ(ReadFile(out.data),
            "category,mean,max\ndead reckoning,0.1,0.3\nMarkov,900,NaN\n\"MCL, 1000\",50,80\n");
  const std::string gp = ReadFile(out.script);
  EXPECT_THAT(gp, HasSubstr("with boxes title 'mean'"));
  EXPECT_THAT(gp, HasSubstr("(column(0) + -0.2):\"mean\""));
  EXPECT_THAT(gp, HasSubstr("(column(0) + 0.2):\"max\""));
  b.groups[1].second.pop_back();
  EXPECT_THROW(WriteBarChart(b, dir_ / "bad.png"), std::invalid_argument);
  if (!have_gnuplot_) GTEST_SKIP() << "gnuplot not installed";
  EXPECT_TRUE(out.rendered) << out.message;
  EXPECT_TRUE(IsPng(out.png));
}

TEST_F(PlotTest, MapOverlayUsesImageInMapCoordinates) {
  if (!have_gnuplot_) GTEST_SKIP() << "gnuplot not installed (needed for the map PNG)";
  // Any PNG serves as the map: render one first.
  Figure map_fig = LinePlot("map", "", "", {0, 1}, {{"m", {0, 1}}});
  map_fig.width = 200;
  map_fig.height = 100;
  ASSERT_TRUE(WriteFigure(map_fig, dir_ / "map.png").rendered);
  BackgroundImage map{"map.png", 0.05, -5.0, -2.5};
  const Figure f = MapOverlay("trajectories", map,
                              {{"true", {-4, 0, 4}, {-2, 0, 2}, SeriesStyle::kLines, "black"},
                               {"MCL", {-4, 0.1, 3.9}, {-2, 0.1, 2}, SeriesStyle::kPoints, ""}});
  const FigureFiles out = WriteFigure(f, dir_ / "overlay.png");
  const std::string gp = ReadFile(out.script);
  EXPECT_THAT(gp, HasSubstr("'map.png' binary filetype=png dx=0.05 dy=0.05 "
                            "origin=(-4.975,-2.475) with rgbimage"));
  EXPECT_THAT(gp, HasSubstr("set size ratio -1"));
  EXPECT_THAT(ReadFile(out.data), StartsWith("true_1_x,true_1_y,mcl_2_x,mcl_2_y\n"));
  EXPECT_TRUE(out.rendered) << out.message;
  EXPECT_TRUE(IsPng(out.png));
}

}  // namespace
}  // namespace annloc::io
