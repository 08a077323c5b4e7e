#ifndef ANNLOC_IO_REPORT_H_
#define ANNLOC_IO_REPORT_H_

// Experiment outputs other than figures: metrics JSON, CSV tables, and the
// Markdown + HTML reports. Everything is written with AtomicFile (temporary +
// rename), so a failed run leaves no partial file.

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "nlohmann/json.hpp"

namespace annloc::io {

class AtomicFile;

// ---------------------------------------------------------------------------
// JSON

// Returns a copy of 'value' in which every non-finite number (NaN, +-inf) is
// replaced by null. The JSON pointers of the replaced values ("/a/0/b") are
// appended to 'non_finite' when it is not null.
nlohmann::json ReplaceNonFinite(const nlohmann::json& value, std::vector<std::string>* non_finite);

// Writes 'value' to 'path' atomically, pretty-printed (2-space indent, one
// trailing newline). Non-finite numbers are written as null; if there were
// any and 'value' is an object, the key "non_finite" lists their JSON pointers
// (so a NaN metric is visible, not silently dropped). Returns those pointers.
// Throws InputError naming the file if it cannot be written.
std::vector<std::string> WriteJsonFile(const std::filesystem::path& path,
                                       const nlohmann::json& value);

// Reads a JSON file; throws InputError "file: byte N: what" on a parse error.
nlohmann::json ReadJsonFile(const std::filesystem::path& path);

// ---------------------------------------------------------------------------
// CSV

// Formats a double for text output, locale-independently, with the shortest
// representation that reads back to the same value ("0.1", "1e-08", "3").
// NaN -> "NaN", +-inf -> "inf" / "-inf" (gnuplot, numpy and pandas read all
// three).
std::string FormatNumber(double value);

// One CSV cell: a number (formatted with FormatNumber) or text (quoted per
// RFC 4180 when it contains ',', '"', CR or LF).
struct CsvCell {
  CsvCell(double v) : is_number(true), number(v) {}  // NOLINT: implicit
  CsvCell(int v) : is_number(true), number(v) {}     // NOLINT: implicit
  CsvCell(std::string s) : text(std::move(s)) {}     // NOLINT: implicit
  CsvCell(const char* s) : text(s) {}                // NOLINT: implicit
  bool is_number = false;
  double number = 0.0;
  std::string text;
};

// Writes a CSV file (',' separator, '\n' line ends, one header line) all or
// nothing: rows are buffered and the file appears only on Commit().
// Contract: every row has exactly header.size() cells (std::invalid_argument
// otherwise: a programming error, not bad input).
class CsvWriter {
 public:
  CsvWriter(std::filesystem::path path, std::vector<std::string> header);

  void AddRow(const std::vector<CsvCell>& cells);
  // Convenience for all-numeric rows.
  void AddRow(const std::vector<double>& values);
  // Writes the file atomically; throws InputError naming it on failure.
  void Commit();

  const std::filesystem::path& path() const { return path_; }
  std::size_t rows() const { return rows_; }

 private:
  std::filesystem::path path_;
  std::size_t columns_;
  std::size_t rows_ = 0;
  std::string text_;
};

// A CsvWriter whose rows go to the file as they are added (through an
// AtomicFile: nothing appears under the final name before Commit, and an
// uncommitted writer leaves nothing), so its memory does not grow with the
// row count. The same bytes as CsvWriter for the same header and rows.
class CsvStreamWriter {
 public:
  CsvStreamWriter(std::filesystem::path path, const std::vector<std::string>& header);
  ~CsvStreamWriter();
  CsvStreamWriter(const CsvStreamWriter&) = delete;
  CsvStreamWriter& operator=(const CsvStreamWriter&) = delete;

  void AddRow(const std::vector<double>& values);
  // Renames the file into place; throws InputError naming it on failure.
  void Commit();

  std::size_t rows() const { return rows_; }

 private:
  std::unique_ptr<AtomicFile> file_;
  std::size_t columns_;
  std::size_t rows_ = 0;
  std::string line_;
};

// Writes numeric columns of equal or different lengths as one CSV (shorter
// columns are padded with NaN). Contract: names.size() == columns.size().
void WriteCsvColumns(const std::filesystem::path& path, const std::vector<std::string>& names,
                     const std::vector<std::vector<double>>& columns);

// Quotes one CSV field if needed (RFC 4180).
std::string CsvField(const std::string& text);

// ---------------------------------------------------------------------------
// Reports

// A table for a report. Cells are text (format numbers with FormatNumber or
// your own precision). Numeric columns (every non-empty cell parses as a
// number) are right-aligned, others left-aligned.
struct ReportTable {
  std::string caption;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  // Optional "target" and "met" columns, appended after the others when
  // non-empty. Contract: each is empty or has rows.size() entries. A met
  // entry of nullopt is rendered as "n/a" (target not evaluable, e.g. the
  // metric is missing or NaN).
  std::vector<std::string> targets;
  std::vector<std::optional<bool>> met;
};

// A report document built from blocks and rendered both as Markdown
// (report.md) and as one self-contained HTML page (index.html: inline CSS,
// no scripts, images linked by relative path).
//
//   Report r("annloc reproduction");
//   r.Section("Rotation");
//   r.Paragraph("Heading from a single scan.");
//   r.Figure("/out/rotation/error.png", "Figure 1: heading error vs epoch.");
//   r.Table(table);
//   r.Write("/out/report");   // report.md + index.html
class Report {
 public:
  explicit Report(std::string title);

  // A level-2 heading (level-3 for Subsection). Sections get HTML ids
  // derived from their text, for links.
  void Section(const std::string& title);
  void Subsection(const std::string& title);
  // Plain text (escaped in HTML; Markdown gets it as is).
  void Paragraph(const std::string& text);
  // A bulleted list of plain-text items.
  void List(const std::vector<std::string>& items);
  // Preformatted text, e.g. a YAML config or a command line.
  void Code(const std::string& text);
  void Table(const ReportTable& table);
  // An image. 'path' is absolute or relative to the current directory; the
  // rendered link is relative to the directory the report is written to.
  void Figure(const std::filesystem::path& path, const std::string& caption);
  // A link to a file (e.g. a run's replay page), relative like Figure's.
  void Link(const std::filesystem::path& path, const std::string& text);
  // A two-column "name: value" table without header, e.g. seeds.
  void KeyValues(const std::vector<std::pair<std::string, std::string>>& kv);

  // Renders for a report written into 'report_dir' (used to make image
  // paths relative).
  std::string RenderMarkdown(const std::filesystem::path& report_dir) const;
  std::string RenderHtml(const std::filesystem::path& report_dir) const;

  // Writes report_dir/<md_name> and report_dir/<html_name> atomically
  // (creating report_dir). Empty names skip that format.
  void Write(const std::filesystem::path& report_dir, const std::string& md_name = "report.md",
             const std::string& html_name = "index.html") const;

  const std::string& title() const { return title_; }

 private:
  enum class Kind {
    kSection,
    kSubsection,
    kParagraph,
    kList,
    kCode,
    kTable,
    kFigure,
    kKeyValues,
    kLink
  };
  struct Block {
    Kind kind;
    std::string text;
    std::vector<std::string> items;
    ReportTable table;
    std::filesystem::path path;
  };
  std::string title_;
  std::vector<Block> blocks_;
};

// Escapes &, <, >, " and ' for HTML text and attribute values.
std::string HtmlEscape(const std::string& text);

// Renders a table as aligned Markdown (cells padded to the column width,
// '|' escaped, alignment row "---" / "--:").
std::string MarkdownTable(const ReportTable& table);

}  // namespace annloc::io

#endif  // ANNLOC_IO_REPORT_H_
