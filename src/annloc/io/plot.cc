#include "annloc/io/plot.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <locale>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include "annloc/common/log.h"
#include "annloc/io/atomic_file.h"
#include "annloc/io/output_guard.h"
#include "annloc/io/report.h"

extern char** environ;

namespace annloc::io {

namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string Num(double v) { return FormatNumber(v); }

void CheckSize(int w, int h, const std::string& what) {
  if (w < 100 || w > 10000 || h < 100 || h > 10000) {
    throw std::invalid_argument(what + ": image size must be in [100, 10000] pixels");
  }
}

void CheckColumnName(const std::string& name) {
  if (name.empty() || name.find_first_of(",\"\r\n") != std::string::npos) {
    throw std::invalid_argument("plot: invalid column name '" + name +
                                "' (empty, or contains ',', '\"' or a line break)");
  }
}

// A double-quoted gnuplot string for a column name in `using "name"`.
std::string ColumnRef(const std::string& name) { return "\"" + name + "\""; }

std::string SlugName(const std::string& title, std::size_t index) {
  std::string out;
  for (unsigned char c : title) {
    if (std::isalnum(c)) {
      out += static_cast<char>(std::tolower(c));
    } else if (!out.empty() && out.back() != '_') {
      out += '_';
    }
  }
  while (!out.empty() && out.back() == '_') out.pop_back();
  if (out.empty()) out = std::string("y") + std::to_string(index + 1);
  return out;
}

bool IsExecutable(const fs::path& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(p.c_str(), X_OK) == 0;
}

std::once_flag g_missing_warning;

void WarnOnceMissing() {
  std::call_once(g_missing_warning, [] {
    log::Warningf(
        "gnuplot not found; figures are written as data (.csv) + script (.gp) only, PNGs skipped");
  });
}

std::atomic<unsigned> g_counter{0};

// Runs 'exe args...' in 'cwd' with stdin from /dev/null and stdout+stderr
// captured into 'output'. Returns the exit status, or -1 if it could not run.
int RunCaptured(const std::string& exe, const std::vector<std::string>& args, const fs::path& cwd,
                std::string* output) {
  const fs::path log = fs::absolute(cwd) / (".gnuplot" + std::to_string(::getpid()) + "_" +
                                            std::to_string(g_counter.fetch_add(1)) + ".log");
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  const std::string dir = fs::absolute(cwd).string();
  posix_spawn_file_actions_addchdir_np(&actions, dir.c_str());
  std::vector<std::string> argv_s;
  argv_s.push_back(exe);
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, exe.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  int status = -1;
  if (rc == 0) {
    int ws = 0;
    while (::waitpid(pid, &ws, 0) < 0 && errno == EINTR) {
    }
    status = WIFEXITED(ws) ? WEXITSTATUS(ws) : 128 + (WIFSIGNALED(ws) ? WTERMSIG(ws) : 0);
  } else if (output) {
    *output = std::string("cannot run ") + exe + ": " + std::strerror(rc);
  }
  std::error_code ec;
  if (rc == 0 && output) {
    try {
      *output = ReadFile(log);
    } catch (const std::exception&) {
      output->clear();
    }
  }
  fs::remove(log, ec);
  return status;
}

bool HasPngMagic(const fs::path& p) {
  std::FILE* f = std::fopen(p.c_str(), "rb");
  if (!f) return false;
  unsigned char buf[8] = {};
  const std::size_t n = std::fread(buf, 1, 8, f);
  std::fclose(f);
  static constexpr unsigned char kMagic[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  return n == 8 && std::memcmp(buf, kMagic, 8) == 0;
}

std::string FirstLines(const std::string& text, int max_lines) {
  std::istringstream in(text);
  std::string line, out;
  int n = 0;
  while (n < max_lines && std::getline(in, line)) {
    if (line.find_first_not_of(" \t^") == std::string::npos) continue;
    if (!out.empty()) out += " | ";
    out += line;
    ++n;
  }
  return out;
}

// The script header shared by all figures.
std::string Preamble(const std::string& what, const std::string& png_name,
                     const std::string& csv_name, int width, int height) {
  std::ostringstream s;
  s.imbue(std::locale::classic());
  s << "# " << what << "\n"
    << "# Written by annloc. Data: " << csv_name
    << ". Re-style and re-run in this directory: gnuplot "
    << fs::path(png_name).replace_extension(".gp").string() << "\n"
    << "if (!exists(\"outfile\")) outfile = " << GnuplotQuote(png_name) << "\n"
    << "if (strstrt(GPVAL_TERMINALS, \"pngcairo\") > 0) {\n"
    << "  set terminal pngcairo noenhanced size " << width << "," << height << " font \"sans,10\"\n"
    << "} else {\n"
    << "  set terminal png noenhanced size " << width << "," << height << "\n"
    << "}\n"
    << "set output outfile\n"
    << "set datafile separator ','\n"
    << "set datafile columnheaders\n";
  return s.str();
}

std::string Title(const std::string& t) { return "set title " + GnuplotQuote(t) + "\n"; }

std::string Labels(const std::string& x, const std::string& y) {
  std::string s;
  if (!x.empty()) s += "set xlabel " + GnuplotQuote(x) + "\n";
  if (!y.empty()) s += "set ylabel " + GnuplotQuote(y) + "\n";
  return s;
}

std::string RangeText(const std::optional<AxisRange>& r) {
  if (!r) return "";
  const std::string lo = std::isfinite(r->min) ? Num(r->min) : "*";
  const std::string hi = std::isfinite(r->max) ? Num(r->max) : "*";
  return "[" + lo + ":" + hi + "]";
}

std::string StyleText(SeriesStyle style) {
  switch (style) {
    case SeriesStyle::kLines:
      return "lines lw 2";
    case SeriesStyle::kPoints:
      return "points pt 7 ps 0.6";
    case SeriesStyle::kLinesPoints:
      return "linespoints lw 2 pt 7 ps 0.6";
    case SeriesStyle::kSteps:
      return "steps lw 2";
  }
  return "lines";
}

// Writes the script and runs gnuplot on it. The PNG is produced under a
// temporary name and renamed into place only if it is a valid PNG.
FigureFiles Render(const fs::path& png_path, const std::string& script, FigureFiles files) {
  files.png = png_path;
  files.script = fs::path(png_path).replace_extension(".gp");
  WriteFileAtomic(files.script, script);
  const std::string gnuplot = GnuplotPath();
  if (gnuplot.empty()) {
    WarnOnceMissing();
    files.message = "gnuplot not found; PNG skipped";
    return files;
  }
  const fs::path dir = png_path.has_parent_path() ? png_path.parent_path() : fs::path(".");
  const std::string tmp_name = std::string(".") + png_path.filename().string() + ".tmp" +
                               std::to_string(::getpid()) + "_" +
                               std::to_string(g_counter.fetch_add(1));
  std::string output;
  const int status = RunCaptured(
      gnuplot, {"-e", "outfile=" + GnuplotQuote(tmp_name), files.script.filename().string()}, dir,
      &output);
  const fs::path tmp = dir / tmp_name;
  std::error_code ec;
  if (status == 0 && HasPngMagic(tmp) && fs::file_size(tmp, ec) > 0) {
    const bool replaces = fs::exists(png_path, ec);
    fs::rename(tmp, png_path, ec);
    if (!ec) {
      if (!replaces) NoteCreatedFile(png_path);  // a failed run removes it again
      files.rendered = true;
      return files;
    }
    output = "cannot rename into place: " + ec.message();
  }
  fs::remove(tmp, ec);
  files.message =
      "gnuplot failed (status " + std::to_string(status) + "): " + FirstLines(output, 3);
  log::Warningf("figure '%s' not rendered: %s", png_path.string().c_str(), files.message.c_str());
  return files;
}

// Viridis-like palette.
constexpr const char* kPalette =
    "set palette defined (0 '#440154', 1 '#3b528b', 2 '#21918c', 3 '#5ec962', "
    "4 '#fde725')\n";

std::size_t ColumnIndex(const Figure& fig, const std::string& name) {
  return static_cast<std::size_t>(
      std::find(fig.column_names.begin(), fig.column_names.end(), name) - fig.column_names.begin());
}

}  // namespace

std::string GnuplotQuote(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'') {
      out += "''";
    } else if (c == '\n' || c == '\r') {
      out += ' ';
    } else {
      out += c;
    }
  }
  out += '\'';
  return out;
}

std::string GnuplotPath() {
  if (const char* env = std::getenv("ANNLOC_GNUPLOT")) {
    const std::string p = env;
    if (p.empty()) return "";
    return IsExecutable(p) ? p : "";
  }
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/local/bin:/usr/bin:/bin";
  std::size_t start = 0;
  while (start <= dirs.size()) {
    const std::size_t end = std::min(dirs.find(':', start), dirs.size());
    const std::string d = dirs.substr(start, end - start);
    if (!d.empty()) {
      const fs::path candidate = fs::path(d) / "gnuplot";
      if (IsExecutable(candidate)) return candidate.string();
    }
    start = end + 1;
  }
  return "";
}

const std::string& Figure::AddColumn(std::string name, std::vector<double> values) {
  column_names.push_back(std::move(name));
  columns.push_back(std::move(values));
  return column_names.back();
}

FigureFiles WriteFigure(const Figure& fig, const fs::path& png_path) {
  CheckSize(fig.width, fig.height, "WriteFigure");
  if (fig.column_names.size() != fig.columns.size()) {
    throw std::invalid_argument("WriteFigure: column_names/columns size mismatch");
  }
  for (const auto& n : fig.column_names) CheckColumnName(n);
  auto has_column = [&](const std::string& n) {
    return std::find(fig.column_names.begin(), fig.column_names.end(), n) != fig.column_names.end();
  };
  for (const Series& s : fig.series) {
    CheckColumnName(s.x);
    CheckColumnName(s.y);
    if (s.csv.empty() && (!has_column(s.x) || !has_column(s.y))) {
      throw std::invalid_argument("WriteFigure: series '" + s.title +
                                  "' uses a column that is not in the data");
    }
  }
  if (fig.background && !(fig.background->resolution > 0)) {
    throw std::invalid_argument("WriteFigure: background resolution must be > 0");
  }
  FigureFiles files;
  files.data = fs::path(png_path).replace_extension(".csv");
  WriteCsvColumns(files.data, fig.column_names, fig.columns);

  const std::string csv_name = files.data.filename().string();
  std::ostringstream s;
  s.imbue(std::locale::classic());
  s << Preamble(fig.title.empty() ? "figure" : fig.title, png_path.filename().string(), csv_name,
                fig.width, fig.height)
    << Title(fig.title) << Labels(fig.x_label, fig.y_label);
  if (fig.log_x) s << "set logscale x\n";
  if (fig.log_y) s << "set logscale y\n";
  if (fig.x_range) s << "set xrange " << RangeText(fig.x_range) << "\n";
  if (fig.y_range) s << "set yrange " << RangeText(fig.y_range) << "\n";
  if (fig.equal_axes || fig.background) s << "set size ratio -1\n";
  // gnuplot cannot autoscale an axis without a single valid point: fix the
  // range and say so (external CSVs and background images are trusted).
  bool external = fig.background.has_value();
  for (const Series& se : fig.series) external = external || !se.csv.empty();
  if (!external) {
    bool finite_x = false, finite_y = false;
    for (const Series& se : fig.series) {
      const auto& xs = fig.columns[ColumnIndex(fig, se.x)];
      const auto& ys = fig.columns[ColumnIndex(fig, se.y)];
      for (std::size_t i = 0; i < std::min(xs.size(), ys.size()); ++i) {
        if (std::isfinite(xs[i]) && std::isfinite(ys[i])) {
          finite_x = finite_y = true;
          break;
        }
      }
    }
    if (!finite_x || !finite_y) {
      s << "set label 'no data' at graph 0.5,0.5 center\n";
      if (!fig.x_range) s << (fig.log_x ? "set xrange [1:10]\n" : "set xrange [0:1]\n");
      if (!fig.y_range) s << (fig.log_y ? "set yrange [1:10]\n" : "set yrange [0:1]\n");
    }
  }
  if (fig.key == "off") {
    s << "unset key\n";
  } else {
    s << "set key " << fig.key << " noenhanced\n";
  }
  s << "set grid lc rgb '#dddddd'\n";
  for (const auto& c : fig.extra_commands) s << c << "\n";
  std::vector<std::string> items;
  if (fig.background) {
    const BackgroundImage& b = *fig.background;
    // gnuplot's origin is the centre of the lower-left pixel.
    items.push_back(GnuplotQuote(b.png.string()) + " binary filetype=png dx=" + Num(b.resolution) +
                    " dy=" + Num(b.resolution) + " origin=(" + Num(b.origin_x + b.resolution / 2) +
                    "," + Num(b.origin_y + b.resolution / 2) + ") with rgbimage notitle");
  }
  for (const Series& se : fig.series) {
    const std::string file = se.csv.empty() ? csv_name : se.csv.string();
    std::string item = GnuplotQuote(file) + " using " + ColumnRef(se.x) + ":" + ColumnRef(se.y) +
                       " with " + StyleText(se.style);
    if (!se.color.empty()) item += " lc rgb " + GnuplotQuote(se.color);
    item += se.title.empty() ? std::string(" notitle")
                             : std::string(" title ") + GnuplotQuote(se.title);
    items.push_back(item);
  }
  if (items.empty()) {
    // Nothing to draw: an empty frame (gnuplot needs a plot command).
    items.push_back("NaN notitle");
  }
  s << "plot ";
  for (std::size_t i = 0; i < items.size(); ++i) {
    s << (i ? ", \\\n     " : "") << items[i];
  }
  s << "\n";
  return Render(png_path, s.str(), files);
}

Figure LinePlot(const std::string& title, const std::string& x_label, const std::string& y_label,
                const std::vector<double>& x,
                const std::vector<std::pair<std::string, std::vector<double>>>& ys,
                SeriesStyle style) {
  Figure f;
  f.title = title;
  f.x_label = x_label;
  f.y_label = y_label;
  f.AddColumn("x", x);
  for (std::size_t i = 0; i < ys.size(); ++i) {
    std::string name = SlugName(ys[i].first, i);
    while (std::find(f.column_names.begin(), f.column_names.end(), name) != f.column_names.end()) {
      name += '_';
      name += std::to_string(i + 1);
    }
    f.AddColumn(name, ys[i].second);
    Series s;
    s.x = "x";
    s.y = name;
    s.title = ys[i].first;
    s.style = style;
    f.series.push_back(s);
  }
  return f;
}

Figure MapOverlay(const std::string& title, const BackgroundImage& map,
                  const std::vector<Trajectory>& trajectories) {
  Figure f;
  f.title = title;
  f.x_label = "x (m)";
  f.y_label = "y (m)";
  f.equal_axes = true;
  f.background = map;
  f.key = "outside right top";
  for (std::size_t i = 0; i < trajectories.size(); ++i) {
    const Trajectory& t = trajectories[i];
    const std::string base = SlugName(t.title, i) + "_" + std::to_string(i + 1);
    f.AddColumn(base + "_x", t.x);
    f.AddColumn(base + "_y", t.y);
    Series s;
    s.x = base + "_x";
    s.y = base + "_y";
    s.title = t.title;
    s.style = t.style;
    s.color = t.color;
    f.series.push_back(s);
  }
  return f;
}

FigureFiles WriteHeatmap(const HeatmapSpec& spec, const fs::path& png_path) {
  CheckSize(spec.width, spec.height, "WriteHeatmap");
  const std::size_t rows = spec.row_labels.size(), cols = spec.column_labels.size();
  if (spec.values.size() != rows) {
    throw std::invalid_argument("WriteHeatmap: values has " + std::to_string(spec.values.size()) +
                                " rows, expected " + std::to_string(rows));
  }
  for (const auto& r : spec.values) {
    if (r.size() != cols) {
      throw std::invalid_argument("WriteHeatmap: a row of values does not have " +
                                  std::to_string(cols) + " columns");
    }
  }
  for (const auto& [r, c] : spec.marked) {
    if (r < 0 || c < 0 || static_cast<std::size_t>(r) >= rows ||
        static_cast<std::size_t>(c) >= cols) {
      throw std::invalid_argument("WriteHeatmap: marked cell (" + std::to_string(r) + ", " +
                                  std::to_string(c) + ") is outside the grid");
    }
  }
  FigureFiles files;
  files.data = fs::path(png_path).replace_extension(".csv");
  CsvWriter csv(files.data, {"row", "column", "row_label", "column_label", "value"});
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  int best_r = -1, best_c = -1;
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < cols; ++c) {
      const double v = spec.values[r][c];
      csv.AddRow({static_cast<double>(r), static_cast<double>(c), spec.row_labels[r],
                  spec.column_labels[c], v});
      if (!std::isfinite(v) || (spec.log_color && v <= 0)) continue;
      const bool better =
          best_r < 0 || (spec.best == HeatmapSpec::Best::kMin && v < spec.values[best_r][best_c]) ||
          (spec.best == HeatmapSpec::Best::kMax && v > spec.values[best_r][best_c]);
      if (better) {
        best_r = static_cast<int>(r);
        best_c = static_cast<int>(c);
      }
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  csv.Commit();

  std::ostringstream s;
  s.imbue(std::locale::classic());
  const std::string csv_name = files.data.filename().string();
  s << Preamble(spec.title.empty() ? "heatmap" : spec.title, png_path.filename().string(), csv_name,
                spec.width, spec.height)
    << Title(spec.title) << Labels(spec.x_label, spec.y_label);
  if (!spec.value_label.empty()) s << "set cblabel " << GnuplotQuote(spec.value_label) << "\n";
  s << kPalette << "unset key\nset tics nomirror out\n";
  if (spec.log_color) s << "set logscale cb\n";
  if (lo <= hi && lo == hi) {
    s << "set cbrange [" << Num(lo - 0.5 * std::max(1.0, std::abs(lo))) << ":"
      << Num(hi + 0.5 * std::max(1.0, std::abs(hi))) << "]\n";
  }
  s << "set xrange [-0.5:" << Num(cols - 0.5) << "]\n"
    << "set yrange [" << Num(rows - 0.5) << ":-0.5]\n";  // row 0 at the top
  s << "set xtics (";
  for (std::size_t c = 0; c < cols; ++c) {
    s << (c ? ", " : "") << GnuplotQuote(spec.column_labels[c]) << " " << c;
  }
  s << ")" << (cols > 4 ? " rotate by -30 left" : "") << "\nset ytics (";
  for (std::size_t r = 0; r < rows; ++r) {
    s << (r ? ", " : "") << GnuplotQuote(spec.row_labels[r]) << " " << r;
  }
  s << ")\n";
  // Cells without a value.
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < cols; ++c) {
      if (!std::isfinite(spec.values[r][c])) {
        s << "set label 'n/a' at " << c << "," << r << " center front tc rgb '#777777'\n";
      }
    }
  }
  if (!spec.marked.empty()) {
    s << "# the marked cells\n";
    int object = 1;
    for (const auto& [r, c] : spec.marked) {
      s << "set object " << object++ << " rectangle from " << Num(c - 0.48) << "," << Num(r - 0.48)
        << " to " << Num(c + 0.48) << "," << Num(r + 0.48)
        << " front fillstyle empty border lc rgb '#e41a1c' lw 4\n";
    }
  } else if (best_r >= 0 && spec.best != HeatmapSpec::Best::kNone) {
    s << "# the best cell (" << (spec.best == HeatmapSpec::Best::kMin ? "lowest" : "highest")
      << " value)\n"
      << "set object 1 rectangle from " << Num(best_c - 0.48) << "," << Num(best_r - 0.48) << " to "
      << Num(best_c + 0.48) << "," << Num(best_r + 0.48)
      << " front fillstyle empty border lc rgb '#e41a1c' lw 4\n";
  }
  // Light text on dark cells, dark text on light cells.
  double mid = 0.5 * (lo + hi);
  if (spec.log_color && lo > 0) mid = std::sqrt(lo * hi);
  const std::string fmt = GnuplotQuote(spec.value_format);
  s << "mid = " << (lo <= hi ? Num(mid) : "0") << "\n"
    << "plot " << GnuplotQuote(csv_name)
    << " using \"column\":\"row\":(0.5):(0.5):\"value\" with boxxyerror fillstyle solid 1.0 "
       "noborder linecolor palette, \\\n"
    << "     '' using \"column\":\"row\":(column(\"value\") < mid ? sprintf(" << fmt
    << ", column(\"value\")) : \"\") with labels tc rgb 'white', \\\n"
    << "     '' using \"column\":\"row\":(column(\"value\") >= mid ? sprintf(" << fmt
    << ", column(\"value\")) : \"\") with labels tc rgb 'black'\n";
  return Render(png_path, s.str(), files);
}

HeatmapSpec ConfusionMatrix(const std::string& title, const std::vector<std::string>& labels,
                            const std::vector<std::vector<double>>& counts) {
  HeatmapSpec h;
  h.title = title;
  h.x_label = "predicted";
  h.y_label = "true";
  h.value_label = "fraction of the true class";
  h.row_labels = labels;
  h.column_labels = labels;
  h.best = HeatmapSpec::Best::kNone;
  h.value_format = "%.2f";
  h.values.resize(counts.size());
  for (std::size_t r = 0; r < counts.size(); ++r) {
    double total = 0;
    for (double v : counts[r]) total += v;
    for (double v : counts[r]) h.values[r].push_back(total > 0 ? v / total : kNaN);
  }
  return h;
}

FigureFiles WriteBarChart(const BarChartSpec& spec, const fs::path& png_path) {
  CheckSize(spec.width, spec.height, "WriteBarChart");
  const std::size_t n = spec.categories.size(), g = spec.groups.size();
  std::vector<std::string> header = {"category"};
  for (std::size_t j = 0; j < g; ++j) {
    if (spec.groups[j].second.size() != n) {
      throw std::invalid_argument("WriteBarChart: group '" + spec.groups[j].first +
                                  "' does not have one value per category");
    }
    std::string name = SlugName(spec.groups[j].first, j);
    while (std::find(header.begin(), header.end(), name) != header.end()) {
      name += '_';
      name += std::to_string(j + 1);
    }
    header.push_back(name);
  }
  FigureFiles files;
  files.data = fs::path(png_path).replace_extension(".csv");
  CsvWriter csv(files.data, header);
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<CsvCell> row = {spec.categories[i]};
    for (std::size_t j = 0; j < g; ++j) row.push_back(spec.groups[j].second[i]);
    csv.AddRow(row);
  }
  csv.Commit();

  std::ostringstream s;
  s.imbue(std::locale::classic());
  const std::string csv_name = files.data.filename().string();
  s << Preamble(spec.title.empty() ? "bar chart" : spec.title, png_path.filename().string(),
                csv_name, spec.width, spec.height)
    << Title(spec.title) << Labels(spec.x_label, spec.y_label);
  const double width = 0.8 / std::max<std::size_t>(g, 1);
  s << "set style fill solid 0.85 border -1\n"
    << "set boxwidth " << Num(width) << " absolute\n"
    << "set xrange [-0.6:" << Num(n - 0.4) << "]\n"
    << "set grid ytics lc rgb '#dddddd'\n"
    << "set key " << (g > 1 ? "top left" : "off") << " noenhanced\n";
  if (g <= 1) s << "unset key\n";
  if (spec.log_y) {
    // Bars start at the bottom of the axis: leave room below the smallest.
    double lo = std::numeric_limits<double>::infinity(), hi = 0;
    for (const auto& grp : spec.groups) {
      for (double v : grp.second) {
        if (std::isfinite(v) && v > 0) {
          lo = std::min(lo, v);
          hi = std::max(hi, v);
        }
      }
    }
    s << "set logscale y\n";
    if (hi > 0) s << "set yrange [" << Num(lo / 4) << ":" << Num(hi * 4) << "]\n";
  } else {
    s << "set yrange [0:*]\nset offsets 0, 0, graph 0.08, 0\n";
  }
  s << "set xtics (";
  for (std::size_t i = 0; i < n; ++i) {
    s << (i ? ", " : "") << GnuplotQuote(spec.categories[i]) << " " << i;
  }
  s << ")" << (n > 5 ? " rotate by -30 left" : "") << "\n";
  std::vector<std::string> items;
  const std::string fmt = GnuplotQuote(spec.value_format);
  for (std::size_t j = 0; j < g; ++j) {
    const double offset = (static_cast<double>(j) - 0.5 * (g - 1)) * width;
    const std::string x = "(column(0) + " + Num(offset) + ")";
    const std::string col = ColumnRef(header[j + 1]);
    items.push_back(GnuplotQuote(j == 0 ? csv_name : "") + " using " + x + ":" + col +
                    " with boxes title " + GnuplotQuote(spec.groups[j].first));
    if (spec.show_values) {
      items.push_back("'' using " + x + ":" + col + ":(sprintf(" + fmt + ", column(" + col +
                      "))) with labels offset 0,0.7 notitle");
    }
  }
  if (items.empty()) items.push_back("NaN notitle");
  s << "plot ";
  for (std::size_t i = 0; i < items.size(); ++i) {
    s << (i ? ", \\\n     " : "") << items[i];
  }
  s << "\n";
  return Render(png_path, s.str(), files);
}

}  // namespace annloc::io
