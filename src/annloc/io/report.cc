#include "annloc/io/report.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "annloc/common/error.h"
#include "annloc/io/atomic_file.h"

namespace annloc::io {

namespace fs = std::filesystem;
using nlohmann::json;

// ---------------------------------------------------------------------------
// JSON

namespace {

std::string EscapePointerToken(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

void ReplaceNonFiniteRec(json& v, const std::string& pointer,
                         std::vector<std::string>* non_finite) {
  if (v.is_number_float()) {
    if (!std::isfinite(v.get<double>())) {
      if (non_finite) non_finite->push_back(pointer.empty() ? "/" : pointer);
      v = nullptr;
    }
  } else if (v.is_object()) {
    for (auto it = v.begin(); it != v.end(); ++it) {
      ReplaceNonFiniteRec(it.value(), pointer + "/" + EscapePointerToken(it.key()), non_finite);
    }
  } else if (v.is_array()) {
    for (std::size_t i = 0; i < v.size(); ++i) {
      ReplaceNonFiniteRec(v[i], pointer + "/" + std::to_string(i), non_finite);
    }
  }
}

}  // namespace

json ReplaceNonFinite(const json& value, std::vector<std::string>* non_finite) {
  json copy = value;
  ReplaceNonFiniteRec(copy, "", non_finite);
  return copy;
}

std::vector<std::string> WriteJsonFile(const fs::path& path, const json& value) {
  std::vector<std::string> non_finite;
  json clean = ReplaceNonFinite(value, &non_finite);
  if (!non_finite.empty() && clean.is_object()) clean["non_finite"] = non_finite;
  WriteFileAtomic(path, clean.dump(2) + "\n");
  return non_finite;
}

json ReadJsonFile(const fs::path& path) {
  const std::string text = ReadFile(path);
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError(path.string() + ": byte " + std::to_string(e.byte) + ": invalid JSON");
  } catch (const json::exception& e) {
    // A number out of double's range, for instance.
    throw InputError(path.string() + ": invalid JSON: " + e.what());
  }
}

// ---------------------------------------------------------------------------
// CSV

std::string FormatNumber(double value) {
  if (std::isnan(value)) return "NaN";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof(buf), value);
  return std::string(buf, res.ptr);
}

std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

namespace {

void AppendCsvHeader(const std::vector<std::string>& header, std::string* text) {
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (i) *text += ',';
    *text += CsvField(header[i]);
  }
  *text += '\n';
}

void AppendCsvRow(const fs::path& path, std::size_t columns, const std::vector<CsvCell>& cells,
                  std::string* text) {
  if (cells.size() != columns) {
    throw std::invalid_argument("CsvWriter(" + path.string() + "): row has " +
                                std::to_string(cells.size()) + " cells, header " +
                                std::to_string(columns));
  }
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (i) *text += ',';
    *text += cells[i].is_number ? FormatNumber(cells[i].number) : CsvField(cells[i].text);
  }
  *text += '\n';
}

}  // namespace

CsvWriter::CsvWriter(fs::path path, std::vector<std::string> header)
    : path_(std::move(path)), columns_(header.size()) {
  AppendCsvHeader(header, &text_);
}

void CsvWriter::AddRow(const std::vector<CsvCell>& cells) {
  AppendCsvRow(path_, columns_, cells, &text_);
  ++rows_;
}

void CsvWriter::AddRow(const std::vector<double>& values) {
  std::vector<CsvCell> cells(values.begin(), values.end());
  AddRow(cells);
}

void CsvWriter::Commit() { WriteFileAtomic(path_, text_); }

CsvStreamWriter::CsvStreamWriter(fs::path path, const std::vector<std::string>& header)
    : file_(std::make_unique<AtomicFile>(std::move(path))), columns_(header.size()) {
  AppendCsvHeader(header, &line_);
  file_->stream() << line_;
}

CsvStreamWriter::~CsvStreamWriter() = default;

void CsvStreamWriter::AddRow(const std::vector<double>& values) {
  line_.clear();
  AppendCsvRow(file_->path(), columns_, std::vector<CsvCell>(values.begin(), values.end()), &line_);
  file_->stream() << line_;
  ++rows_;
}

void CsvStreamWriter::Commit() { file_->Commit(); }

void WriteCsvColumns(const fs::path& path, const std::vector<std::string>& names,
                     const std::vector<std::vector<double>>& columns) {
  if (names.size() != columns.size()) {
    throw std::invalid_argument("WriteCsvColumns: names/columns size mismatch");
  }
  std::size_t n = 0;
  for (const auto& c : columns) n = std::max(n, c.size());
  CsvWriter w(path, names);
  std::vector<double> row(columns.size());
  for (std::size_t r = 0; r < n; ++r) {
    for (std::size_t c = 0; c < columns.size(); ++c) {
      row[c] = r < columns[c].size() ? columns[c][r] : std::nan("");
    }
    w.AddRow(row);
  }
  w.Commit();
}

// ---------------------------------------------------------------------------
// Reports

namespace {

bool IsNumericCell(const std::string& s) {
  if (s.empty()) return false;
  if (s == "NaN" || s == "nan" || s == "inf" || s == "-inf") return true;
  const char* begin = s.data();
  if (*begin == '+') ++begin;
  double v = 0;
  const auto res = std::from_chars(begin, s.data() + s.size(), v);
  return res.ec == std::errc() && res.ptr == s.data() + s.size();
}

// Full header (with target/met) and full rows (as text).
struct FlatTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<bool> right;  // per column
  int met_column = -1;      // index of the met column, -1 if none
};

std::string MetText(const std::optional<bool>& m) {
  if (!m) return "n/a";
  return *m ? "yes" : "NO";
}

FlatTable Flatten(const ReportTable& t) {
  if (!t.targets.empty() && t.targets.size() != t.rows.size()) {
    throw std::invalid_argument("ReportTable: targets.size() != rows.size()");
  }
  if (!t.met.empty() && t.met.size() != t.rows.size()) {
    throw std::invalid_argument("ReportTable: met.size() != rows.size()");
  }
  FlatTable f;
  f.header = t.header;
  std::size_t cols = t.header.size();
  for (const auto& r : t.rows) cols = std::max(cols, r.size());
  f.header.resize(cols);
  if (!t.targets.empty()) f.header.push_back("target");
  if (!t.met.empty()) {
    f.met_column = static_cast<int>(f.header.size());
    f.header.push_back("met");
  }
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    std::vector<std::string> row = t.rows[i];
    row.resize(cols);
    if (!t.targets.empty()) row.push_back(t.targets[i]);
    if (!t.met.empty()) row.push_back(MetText(t.met[i]));
    f.rows.push_back(std::move(row));
  }
  f.right.assign(f.header.size(), false);
  for (std::size_t c = 0; c < cols; ++c) {
    bool any = false, all = true;
    for (const auto& r : f.rows) {
      if (r[c].empty()) continue;
      any = true;
      all = all && IsNumericCell(r[c]);
    }
    f.right[c] = any && all;
  }
  return f;
}

std::string MdEscapeCell(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|') {
      out += "\\|";
    } else if (c == '\n' || c == '\r') {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out;
}

// Display width in code points (UTF-8 continuation bytes do not count).
std::size_t DisplayWidth(const std::string& s) {
  std::size_t n = 0;
  for (unsigned char c : s) {
    if ((c & 0xC0) != 0x80) ++n;
  }
  return n;
}

std::string Pad(const std::string& s, std::size_t width, bool right) {
  const std::size_t w = DisplayWidth(s);
  if (w >= width) return s;
  const std::string fill(width - w, ' ');
  return right ? fill + s : s + fill;
}

std::string Slug(const std::string& text) {
  std::string out;
  for (unsigned char c : text) {
    if (std::isalnum(c)) {
      out += static_cast<char>(std::tolower(c));
    } else if (!out.empty() && out.back() != '-') {
      out += '-';
    }
  }
  while (!out.empty() && out.back() == '-') out.pop_back();
  return out.empty() ? "section" : out;
}

std::string RelativeLink(const fs::path& target, const fs::path& report_dir) {
  const fs::path abs = fs::absolute(target).lexically_normal();
  const fs::path base = fs::absolute(report_dir).lexically_normal();
  fs::path rel = abs.lexically_relative(base);
  if (rel.empty()) rel = abs;
  std::string s = rel.generic_string();
  std::string out;
  for (char c : s) {
    if (c == ' ') {
      out += "%20";
    } else {
      out += c;
    }
  }
  return out;
}

constexpr const char* kCss = R"css(
body { font-family: -apple-system, "Segoe UI", Helvetica, Arial, sans-serif;
       max-width: 1000px; margin: 2em auto; padding: 0 1em; color: #222;
       line-height: 1.45; }
h1 { border-bottom: 2px solid #444; padding-bottom: .2em; }
h2 { border-bottom: 1px solid #bbb; padding-bottom: .1em; margin-top: 2em; }
table { border-collapse: collapse; margin: 1em 0; font-size: 90%; }
caption { caption-side: top; text-align: left; font-weight: bold;
          padding-bottom: .3em; }
th, td { border: 1px solid #ccc; padding: .25em .6em; }
th { background: #f0f0f0; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
td.met-yes { background: #dff0d8; }
td.met-no { background: #f2dede; font-weight: bold; }
td.met-na { background: #f5f5f5; color: #777; }
figure { margin: 1.5em 0; }
figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: 90%; color: #444; margin-top: .3em; }
pre { background: #f7f7f7; border: 1px solid #ddd; padding: .6em;
      overflow-x: auto; font-size: 85%; }
)css";

}  // namespace

std::string HtmlEscape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string MarkdownTable(const ReportTable& table) {
  const FlatTable f = Flatten(table);
  const std::size_t cols = f.header.size();
  if (cols == 0) return "";
  std::vector<std::size_t> width(cols, 3);
  std::vector<std::string> header(cols);
  std::vector<std::vector<std::string>> rows;
  for (std::size_t c = 0; c < cols; ++c) {
    header[c] = MdEscapeCell(f.header[c]);
    width[c] = std::max(width[c], DisplayWidth(header[c]));
  }
  for (const auto& r : f.rows) {
    std::vector<std::string> row(cols);
    for (std::size_t c = 0; c < cols; ++c) {
      row[c] = MdEscapeCell(r[c]);
      width[c] = std::max(width[c], DisplayWidth(row[c]));
    }
    rows.push_back(std::move(row));
  }
  std::ostringstream out;
  if (!table.caption.empty()) out << "**" << table.caption << "**\n\n";
  auto line = [&](const std::vector<std::string>& cells) {
    out << '|';
    for (std::size_t c = 0; c < cols; ++c) {
      out << ' ' << Pad(cells[c], width[c], f.right[c]) << " |";
    }
    out << '\n';
  };
  line(header);
  out << '|';
  for (std::size_t c = 0; c < cols; ++c) {
    out << ' ' << (f.right[c] ? std::string(width[c] - 1, '-') + ":" : std::string(width[c], '-'))
        << " |";
  }
  out << '\n';
  for (const auto& r : rows) line(r);
  return out.str();
}

Report::Report(std::string title) : title_(std::move(title)) {}

void Report::Section(const std::string& title) {
  blocks_.push_back({Kind::kSection, title, {}, {}, {}});
}
void Report::Subsection(const std::string& title) {
  blocks_.push_back({Kind::kSubsection, title, {}, {}, {}});
}
void Report::Paragraph(const std::string& text) {
  blocks_.push_back({Kind::kParagraph, text, {}, {}, {}});
}
void Report::List(const std::vector<std::string>& items) {
  blocks_.push_back({Kind::kList, {}, items, {}, {}});
}
void Report::Code(const std::string& text) { blocks_.push_back({Kind::kCode, text, {}, {}, {}}); }
void Report::Table(const ReportTable& table) {
  Flatten(table);  // checks the contract now, not at render time
  blocks_.push_back({Kind::kTable, {}, {}, table, {}});
}
void Report::Figure(const fs::path& path, const std::string& caption) {
  blocks_.push_back({Kind::kFigure, caption, {}, {}, path});
}
void Report::Link(const fs::path& path, const std::string& text) {
  blocks_.push_back({Kind::kLink, text, {}, {}, path});
}
void Report::KeyValues(const std::vector<std::pair<std::string, std::string>>& kv) {
  ReportTable t;
  t.header = {"name", "value"};
  for (const auto& [k, v] : kv) t.rows.push_back({k, v});
  blocks_.push_back({Kind::kKeyValues, {}, {}, t, {}});
}

std::string Report::RenderMarkdown(const fs::path& report_dir) const {
  std::ostringstream out;
  out << "# " << title_ << "\n\n";
  for (const Block& b : blocks_) {
    switch (b.kind) {
      case Kind::kSection:
        out << "## " << b.text << "\n\n";
        break;
      case Kind::kSubsection:
        out << "### " << b.text << "\n\n";
        break;
      case Kind::kParagraph:
        out << b.text << "\n\n";
        break;
      case Kind::kList:
        for (const auto& item : b.items) out << "- " << item << "\n";
        out << "\n";
        break;
      case Kind::kCode: {
        std::string text = b.text;
        if (!text.empty() && text.back() != '\n') text += '\n';
        out << "```\n" << text << "```\n\n";
        break;
      }
      case Kind::kTable:
      case Kind::kKeyValues:
        out << MarkdownTable(b.table) << "\n";
        break;
      case Kind::kFigure:
        out << "![" << MdEscapeCell(b.text) << "](" << RelativeLink(b.path, report_dir) << ")\n\n*"
            << b.text << "*\n\n";
        break;
      case Kind::kLink:
        out << "[" << MdEscapeCell(b.text) << "](" << RelativeLink(b.path, report_dir) << ")\n\n";
        break;
    }
  }
  return out.str();
}

std::string Report::RenderHtml(const fs::path& report_dir) const {
  std::ostringstream out;
  out << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
      << "<title>" << HtmlEscape(title_) << "</title>\n<style>" << kCss
      << "</style>\n</head>\n<body>\n<h1>" << HtmlEscape(title_) << "</h1>\n";
  std::vector<std::string> used_ids;
  auto unique_id = [&](const std::string& text) {
    std::string id = Slug(text), base = id;
    for (int k = 2; std::find(used_ids.begin(), used_ids.end(), id) != used_ids.end(); ++k) {
      id = base + "-" + std::to_string(k);
    }
    used_ids.push_back(id);
    return id;
  };
  for (const Block& b : blocks_) {
    switch (b.kind) {
      case Kind::kSection:
        out << "<h2 id=\"" << unique_id(b.text) << "\">" << HtmlEscape(b.text) << "</h2>\n";
        break;
      case Kind::kSubsection:
        out << "<h3 id=\"" << unique_id(b.text) << "\">" << HtmlEscape(b.text) << "</h3>\n";
        break;
      case Kind::kParagraph:
        out << "<p>" << HtmlEscape(b.text) << "</p>\n";
        break;
      case Kind::kList:
        out << "<ul>\n";
        for (const auto& item : b.items) out << "<li>" << HtmlEscape(item) << "</li>\n";
        out << "</ul>\n";
        break;
      case Kind::kCode:
        out << "<pre>" << HtmlEscape(b.text) << "</pre>\n";
        break;
      case Kind::kTable:
      case Kind::kKeyValues: {
        const FlatTable f = Flatten(b.table);
        out << "<table>\n";
        if (!b.table.caption.empty()) {
          out << "<caption>" << HtmlEscape(b.table.caption) << "</caption>\n";
        }
        if (b.kind == Kind::kTable) {
          out << "<thead><tr>";
          for (const auto& h : f.header) out << "<th>" << HtmlEscape(h) << "</th>";
          out << "</tr></thead>\n";
        }
        out << "<tbody>\n";
        for (const auto& r : f.rows) {
          out << "<tr>";
          for (std::size_t c = 0; c < r.size(); ++c) {
            std::string cls;
            if (static_cast<int>(c) == f.met_column) {
              cls = r[c] == "yes" ? "met-yes" : r[c] == "NO" ? "met-no" : "met-na";
            } else if (f.right[c]) {
              cls = "num";
            }
            out << (cls.empty() ? "<td>" : "<td class=\"" + cls + "\">") << HtmlEscape(r[c])
                << "</td>";
          }
          out << "</tr>\n";
        }
        out << "</tbody>\n</table>\n";
        break;
      }
      case Kind::kFigure:
        out << "<figure>\n<img src=\"" << HtmlEscape(RelativeLink(b.path, report_dir))
            << "\" alt=\"" << HtmlEscape(b.text) << "\">\n<figcaption>" << HtmlEscape(b.text)
            << "</figcaption>\n</figure>\n";
        break;
      case Kind::kLink:
        out << "<p><a href=\"" << HtmlEscape(RelativeLink(b.path, report_dir)) << "\">"
            << HtmlEscape(b.text) << "</a></p>\n";
        break;
    }
  }
  out << "</body>\n</html>\n";
  return out.str();
}

void Report::Write(const fs::path& report_dir, const std::string& md_name,
                   const std::string& html_name) const {
  EnsureDirectory(report_dir);
  // Render both first so that a rendering error leaves neither file.
  const std::string md = md_name.empty() ? "" : RenderMarkdown(report_dir);
  const std::string html = html_name.empty() ? "" : RenderHtml(report_dir);
  if (!md_name.empty()) WriteFileAtomic(report_dir / md_name, md);
  if (!html_name.empty()) WriteFileAtomic(report_dir / html_name, html);
}

}  // namespace annloc::io
