#ifndef ANNLOC_IO_PLOT_H_
#define ANNLOC_IO_PLOT_H_

// Figures through gnuplot. Every figure is written as three files beside each
// other: the data (<stem>.csv), the script (<stem>.gp, which reads the CSV by
// relative name) and the image (<stem>.png). A user can edit the script and
// re-run `gnuplot <stem>.gp` in that directory to re-style a figure.
//
// gnuplot is an optional tool: if it is not installed (or fails), the data and
// script are still written, a warning is printed, and FigureFiles::rendered is
// false. Figures never make an experiment fail.
//
// The gnuplot binary is looked up on PATH; the environment variable
// ANNLOC_GNUPLOT overrides it (a path; the empty string disables rendering).

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace annloc::io {

// What WriteFigure & co. produced.
struct FigureFiles {
  std::filesystem::path png;     // the image (exists only if rendered)
  std::filesystem::path script;  // <stem>.gp
  std::filesystem::path data;    // <stem>.csv
  bool rendered = false;         // true if png was written
  std::string message;           // why it was not rendered (empty if it was)
};

enum class SeriesStyle { kLines, kPoints, kLinesPoints, kSteps };

// One curve, from two columns of the figure's data (or of an external CSV).
struct Series {
  std::string x;      // column name for x
  std::string y;      // column name for y
  std::string title;  // legend entry; empty = not in the legend
  SeriesStyle style = SeriesStyle::kLines;
  // gnuplot colour, e.g. "#1f77b4" or "black"; empty = gnuplot's sequence.
  std::string color;
  // Optional external CSV (',' separated, one header line) to read the
  // columns from instead of the figure's own data; relative paths are taken
  // relative to the figure's directory.
  std::filesystem::path csv;
};

// Axis range; a NaN end means "automatic".
struct AxisRange {
  double min;
  double max;
};

// A background image in world coordinates (e.g. a map rendered by
// io/image.h), drawn below the series.
struct BackgroundImage {
  std::filesystem::path png;  // an existing PNG (absolute, or relative to the figure dir)
  double resolution = 0.05;   // metres per pixel, > 0
  double origin_x = 0.0;      // world x of the lower-left corner of the image (m)
  double origin_y = 0.0;      // world y of the lower-left corner of the image (m)
};

// An x-y figure: lines, points or steps from named data columns.
struct Figure {
  std::string title;
  std::string x_label;  // with units, e.g. "time (s)"
  std::string y_label;  // with units, e.g. "position error (m)"
  bool log_x = false;
  bool log_y = false;
  std::optional<AxisRange> x_range;
  std::optional<AxisRange> y_range;
  bool equal_axes = false;  // 1 m on x == 1 m on y (maps, trajectories)
  // gnuplot key placement ("top right", "bottom left outside", ...); "off"
  // hides the legend.
  std::string key = "top right";
  int width = 800;   // image size in pixels, [100, 10000]
  int height = 500;  // [100, 10000]
  // The figure's own data, written to <stem>.csv: one named column each
  // (names must not contain ',', '"' or line breaks). Columns may differ in
  // length; shorter ones are padded with NaN. NaN values leave a gap.
  std::vector<std::string> column_names;
  std::vector<std::vector<double>> columns;
  std::vector<Series> series;
  std::optional<BackgroundImage> background;
  // Raw gnuplot commands placed just before the plot command (escape hatch
  // for one-off styling, e.g. "set grid").
  std::vector<std::string> extra_commands;

  // Adds a data column; returns its name for use in a Series.
  const std::string& AddColumn(std::string name, std::vector<double> values);
};

// Writes <stem>.csv, <stem>.gp and, if gnuplot is available, 'png_path'
// (= <dir>/<stem>.png; its directory is created). Throws InputError if the
// data or script cannot be written, std::invalid_argument on a malformed
// Figure (unknown column, bad size); never because of gnuplot.
FigureFiles WriteFigure(const Figure& figure, const std::filesystem::path& png_path);

// A line plot of y-columns over one shared x-column: each entry of 'ys' is
// (legend title, values). Column names are derived from the titles.
Figure LinePlot(const std::string& title, const std::string& x_label, const std::string& y_label,
                const std::vector<double>& x,
                const std::vector<std::pair<std::string, std::vector<double>>>& ys,
                SeriesStyle style = SeriesStyle::kLines);

// Trajectories drawn over a map image in map coordinates (metres): each
// trajectory is (legend title, x values, y values).
struct Trajectory {
  std::string title;
  std::vector<double> x;
  std::vector<double> y;
  SeriesStyle style = SeriesStyle::kLines;
  std::string color;  // empty = automatic
};
Figure MapOverlay(const std::string& title, const BackgroundImage& map,
                  const std::vector<Trajectory>& trajectories);

// A matrix of values shown as coloured cells with the value printed in each
// cell, e.g. the training-method x activation-function grids. Row 0 is at
// the top. NaN cells are left blank and labelled "n/a".
struct HeatmapSpec {
  std::string title;
  std::string x_label;      // what the columns are, e.g. "activation"
  std::string y_label;      // what the rows are, e.g. "training method"
  std::string value_label;  // colour-bar label with units, e.g. "test MSE"
  std::vector<std::string> row_labels;
  std::vector<std::string> column_labels;
  std::vector<std::vector<double>> values;  // [row][column]
  // gnuplot sprintf format of the cell text, e.g. "%.3g", "%.0f".
  std::string value_format = "%.3g";
  enum class Best { kNone, kMin, kMax };
  Best best = Best::kMin;  // which cell to outline as the best one
  // (row, column) of the cells to outline instead of the one 'best' picks,
  // e.g. the best cell of each column; empty = use 'best'. Each index must
  // lie in the grid.
  std::vector<std::pair<int, int>> marked;
  bool log_color = false;  // logarithmic colour scale (values must be > 0)
  int width = 800;         // pixels, [100, 10000]
  int height = 600;
};
// Writes <stem>.csv (row, column, row_label, column_label, value), <stem>.gp
// and the PNG. Throws std::invalid_argument if 'values' is not
// row_labels.size() x column_labels.size().
FigureFiles WriteHeatmap(const HeatmapSpec& spec, const std::filesystem::path& png_path);

// A confusion matrix: counts[true class][predicted class], cells coloured by
// the row-normalised fraction and labelled with the counts.
HeatmapSpec ConfusionMatrix(const std::string& title, const std::vector<std::string>& labels,
                            const std::vector<std::vector<double>>& counts);

// Bars per category, one bar per group side by side (clustered), e.g. CPU
// time per update for each localization method.
struct BarChartSpec {
  std::string title;
  std::string x_label;
  std::string y_label;  // with units, e.g. "CPU per update (us)"
  std::vector<std::string> categories;
  // (legend title, one value per category); NaN = no bar.
  std::vector<std::pair<std::string, std::vector<double>>> groups;
  bool log_y = false;
  bool show_values = true;            // print each value above its bar
  std::string value_format = "%.3g";  // gnuplot sprintf format
  int width = 800;                    // pixels, [100, 10000]
  int height = 500;
};
FigureFiles WriteBarChart(const BarChartSpec& spec, const std::filesystem::path& png_path);

// The gnuplot binary that will be used ("" if none).
std::string GnuplotPath();

// Quotes 'text' as a gnuplot single-quoted string literal.
std::string GnuplotQuote(const std::string& text);

}  // namespace annloc::io

#endif  // ANNLOC_IO_PLOT_H_
