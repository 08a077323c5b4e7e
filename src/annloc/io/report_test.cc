#include "annloc/io/report.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "annloc/common/error.h"
#include "annloc/io/atomic_file.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace annloc::io {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

class ReportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("annloc_report_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST(FormatNumberTest, ShortestRoundTripAndSpecialValues) {
  EXPECT_EQ(FormatNumber(0.1), "0.1");
  EXPECT_EQ(FormatNumber(3.0), "3");
  EXPECT_EQ(FormatNumber(-2.5), "-2.5");
  EXPECT_EQ(FormatNumber(1e-8), "1e-08");
  EXPECT_EQ(FormatNumber(std::nan("")), "NaN");
  EXPECT_EQ(FormatNumber(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(FormatNumber(-std::numeric_limits<double>::infinity()), "-inf");
  const double x = 0.1 + 0.2;
  EXPECT_EQ(std::stod(FormatNumber(x)), x);
}

TEST(CsvFieldTest, QuotesOnlyWhenNeeded) {
  EXPECT_EQ(CsvField("plain"), "plain");
  EXPECT_EQ(CsvField("a,b"), "\"a,b\"");
  EXPECT_EQ(CsvField("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(CsvField("two\nlines"), "\"two\nlines\"");
}

TEST_F(ReportTest, CsvWriterWritesHeaderAndRowsAtomically) {
  const fs::path p = dir_ / "t.csv";
  CsvWriter w(p, {"name", "value"});
  w.AddRow({"a,b", 0.5});
  w.AddRow({CsvCell("nan"), CsvCell(std::nan(""))});
  EXPECT_FALSE(fs::exists(p));  // nothing before Commit()
  EXPECT_EQ(w.rows(), 2u);
  w.Commit();
  EXPECT_EQ(ReadFile(p), "name,value\n\"a,b\",0.5\nnan,NaN\n");
  EXPECT_THROW(w.AddRow(std::vector<double>{1.0}), std::invalid_argument);
}

TEST_F(ReportTest, CsvColumnsArePaddedWithNaN) {
  const fs::path p = dir_ / "c.csv";
  WriteCsvColumns(p, {"x", "y"}, {{1, 2, 3}, {10}});
  EXPECT_EQ(ReadFile(p), "x,y\n1,10\n2,NaN\n3,NaN\n");
}

TEST_F(ReportTest, JsonNonFiniteBecomesNullAndIsFlagged) {
  nlohmann::json j;
  j["ok"] = 1.5;
  j["bad"] = std::nan("");
  j["list"] = {1.0, std::numeric_limits<double>::infinity()};
  j["nested"]["a/b"] = -std::numeric_limits<double>::infinity();
  const fs::path p = dir_ / "m.json";
  const auto flagged = WriteJsonFile(p, j);
  EXPECT_THAT(flagged, ::testing::UnorderedElementsAre("/bad", "/list/1", "/nested/a~1b"));
  const std::string text = ReadFile(p);
  EXPECT_THAT(text, HasSubstr("\n  \"ok\": 1.5"));  // pretty-printed
  EXPECT_EQ(text.back(), '\n');
  const nlohmann::json back = ReadJsonFile(p);
  EXPECT_TRUE(back["bad"].is_null());
  EXPECT_TRUE(back["list"][1].is_null());
  EXPECT_DOUBLE_EQ(back["ok"].get<double>(), 1.5);
  EXPECT_EQ(back["non_finite"].size(), 3u);
}

TEST_F(ReportTest, JsonWithoutNonFiniteHasNoFlag) {
  const fs::path p = dir_ / "m.json";
  EXPECT_TRUE(WriteJsonFile(p, {{"a", 1}}).empty());
  EXPECT_FALSE(ReadJsonFile(p).contains("non_finite"));
}

TEST_F(ReportTest, ReadJsonFileNamesFileOnParseError) {
  const fs::path p = dir_ / "broken.json";
  WriteFileAtomic(p, "{\"a\": }");
  try {
    ReadJsonFile(p);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("broken.json"));
    EXPECT_THAT(e.what(), HasSubstr("byte"));
  }
}

TEST(HtmlEscapeTest, EscapesSpecialCharacters) {
  EXPECT_EQ(HtmlEscape("<a href=\"x\">Tom & Jerry's</a>"),
            "&lt;a href=&quot;x&quot;&gt;Tom &amp; Jerry&#39;s&lt;/a&gt;");
}

TEST(MarkdownTableTest, PadsColumnsAndRightAlignsNumbers) {
  ReportTable t;
  t.header = {"method", "error (m)"};
  t.rows = {{"MCL", "0.12"}, {"dead reckoning", "3.5"}, {"a|b", ""}};
  const std::string md = MarkdownTable(t);
  EXPECT_EQ(md,
            "| method         | error (m) |\n"
            "| -------------- | --------: |\n"
            "| MCL            |      0.12 |\n"
            "| dead reckoning |       3.5 |\n"
            "| a\\|b           |           |\n");
}

TEST(MarkdownTableTest, TargetAndMetColumns) {
  ReportTable t;
  t.caption = "Targets";
  t.header = {"metric", "value"};
  t.rows = {{"median", "0.3"}, {"p95", "2"}, {"max", "NaN"}};
  t.targets = {"<= 0.5", "<= 1", "<= 5"};
  t.met = {true, false, std::nullopt};
  const std::string md = MarkdownTable(t);
  EXPECT_THAT(md, HasSubstr("**Targets**"));
  EXPECT_THAT(md, HasSubstr("| metric | value | target | met |"));
  EXPECT_THAT(md, HasSubstr("| median |   0.3 | <= 0.5 | yes |"));
  EXPECT_THAT(md, HasSubstr("| p95    |     2 | <= 1   | NO  |"));
  EXPECT_THAT(md, HasSubstr("| max    |   NaN | <= 5   | n/a |"));
  t.met.pop_back();
  EXPECT_THROW(MarkdownTable(t), std::invalid_argument);
}

TEST_F(ReportTest, RendersMarkdownAndHtml) {
  fs::create_directories(dir_ / "exp");
  WriteFileAtomic(dir_ / "exp" / "fig 1.png", "not really a png");
  Report r("Results <draft>");
  r.Section("Rotation & heading");
  r.Paragraph("Error is < 5 degrees.");
  r.List({"seed 1", "quick"});
  r.Code("epochs: 200\n");
  ReportTable t;
  t.header = {"k", "v"};
  t.rows = {{"a", "1"}};
  t.met = {true};
  r.Table(t);
  r.Figure(dir_ / "exp" / "fig 1.png", "Figure 1: heading error.");
  r.KeyValues({{"seed", "1"}});
  r.Write(dir_ / "report");

  const std::string md = ReadFile(dir_ / "report" / "report.md");
  EXPECT_THAT(md, HasSubstr("# Results <draft>\n"));
  EXPECT_THAT(md, HasSubstr("## Rotation & heading\n"));
  EXPECT_THAT(md, HasSubstr("- seed 1\n- quick\n"));
  EXPECT_THAT(md, HasSubstr("```\nepochs: 200\n```\n"));
  EXPECT_THAT(md, HasSubstr("![Figure 1: heading error.](../exp/fig%201.png)"));
  EXPECT_THAT(md, HasSubstr("| a   |   1 | yes |"));

  const std::string html = ReadFile(dir_ / "report" / "index.html");
  EXPECT_THAT(html, HasSubstr("<!DOCTYPE html>"));
  EXPECT_THAT(html, HasSubstr("<style>"));  // self-contained CSS
  EXPECT_THAT(html, Not(HasSubstr("<script")));
  EXPECT_THAT(html, HasSubstr("<title>Results &lt;draft&gt;</title>"));
  EXPECT_THAT(html, HasSubstr("<h2 id=\"rotation-heading\">Rotation &amp; heading</h2>"));
  EXPECT_THAT(html, HasSubstr("<p>Error is &lt; 5 degrees.</p>"));
  EXPECT_THAT(html, HasSubstr("<img src=\"../exp/fig%201.png\""));
  EXPECT_THAT(html, HasSubstr("<figcaption>Figure 1: heading error.</figcaption>"));
  EXPECT_THAT(html, HasSubstr("<td class=\"num\">1</td><td class=\"met-yes\">yes</td>"));
  EXPECT_THAT(html, HasSubstr("<pre>epochs: 200\n</pre>"));
}

TEST_F(ReportTest, DuplicateSectionTitlesGetUniqueIds) {
  Report r("t");
  r.Section("Results");
  r.Section("Results");
  const std::string html = r.RenderHtml(dir_);
  EXPECT_THAT(html, HasSubstr("id=\"results\""));
  EXPECT_THAT(html, HasSubstr("id=\"results-2\""));
}

}  // namespace
}  // namespace annloc::io
