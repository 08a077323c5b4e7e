#include "annloc/io/fann_data_io.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <string_view>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/io/atomic_file.h"

namespace annloc::io {
namespace {

// Whitespace tokenizer over the text that counts lines ('\r' is
// whitespace). Next() builds no strings: the error messages are made only
// when a check fails.
class Tokens {
 public:
  Tokens(const std::string& text, std::string origin)
      : p_(text.data()), end_(text.data() + text.size()), origin_(std::move(origin)) {}
  // False at the end of the text.
  bool Next(std::string_view& tok) {
    while (p_ < end_ && IsSpace(*p_)) {
      line_ += *p_ == '\n';
      ++p_;
    }
    if (p_ >= end_) return false;
    token_line_ = line_;
    const char* start = p_;
    while (p_ < end_ && !IsSpace(*p_)) ++p_;
    tok = std::string_view(start, static_cast<size_t>(p_ - start));
    return true;
  }
  // Line of the last token read (the last line with content at the end).
  std::string Where() const { return origin_ + ":" + std::to_string(token_line_) + ": "; }

 private:
  static bool IsSpace(char c) { return c == ' ' || (c >= '\t' && c <= '\r'); }
  const char* p_;
  const char* end_;
  std::string origin_;
  int line_ = 1;
  int token_line_ = 1;
};

// Parsed directly in T (float like libfann's fscanf, double like
// libdoublefann's). False if 'tok' is not a finite number.
template <typename T>
bool ParseNumber(std::string_view tok, T& v) {
  if (!tok.empty() && tok[0] == '+') tok.remove_prefix(1);
  const auto r = std::from_chars(tok.data(), tok.data() + tok.size(), v);
  return r.ec == std::errc() && r.ptr == tok.data() + tok.size() && std::isfinite(v);
}

template <typename T>
[[noreturn]] void ThrowNotNumber(std::string_view tok, const std::string& where) {
  T v = 0;
  if (!tok.empty() && tok[0] == '+') tok.remove_prefix(1);
  const auto r = std::from_chars(tok.data(), tok.data() + tok.size(), v);
  if (r.ec == std::errc() && r.ptr == tok.data() + tok.size()) {
    throw InputError(where + "value " + std::string(tok.substr(0, 40)) + " is not finite");
  }
  throw InputError(where + "'" + std::string(tok.substr(0, 40)) + "' is not a number");
}

long ParseCount(std::string_view tok, const std::string& where, long max) {
  long v = 0;
  const auto r = std::from_chars(tok.data(), tok.data() + tok.size(), v);
  Require(r.ec == std::errc() && r.ptr == tok.data() + tok.size() && v >= 0 && v <= max,
          where + "'" + std::string(tok.substr(0, 40)) + "' is not a count in [0, " +
              std::to_string(max) + "]");
  return v;
}

void AppendValue(std::string& s, double d) {
  char buf[64];
  const double r = std::floor(d + 0.5);
  if (std::fabs(d) < 2e9 &&
      static_cast<int64_t>(r) * 1000000 == static_cast<int64_t>(std::floor(d * 1000000.0 + 0.5))) {
    auto res = std::to_chars(buf, buf + sizeof buf, static_cast<int64_t>(r));
    s.append(buf, res.ptr);
  } else {
    auto res = std::to_chars(buf, buf + sizeof buf, d, std::chars_format::fixed, 6);
    s.append(buf, res.ptr);
  }
  s.push_back(' ');
}

}  // namespace

template <typename T>
nn::BasicTrainData<T> ParseFannData(const std::string& text, const std::string& origin) {
  Tokens t(text, origin);
  std::string_view tok;
  long counts[3];
  const char* names[3] = {"number of pairs", "number of inputs", "number of outputs"};
  for (int i = 0; i < 3; ++i) {
    const bool more = t.Next(tok);
    Require(more, t.Where() + "missing " + names[i] + " in the header");
    counts[i] = ParseCount(tok, t.Where(), i == 0 ? 100000000L : 1000000L);
  }
  Require(counts[1] > 0 && counts[2] > 0, t.Where() + "inputs and outputs must be > 0");
  Require(counts[0] * (counts[1] + counts[2]) <= 2000000000L, t.Where() + "data set too large");
  nn::BasicTrainData<T> d;
  d.num_inputs = static_cast<int>(counts[1]);
  d.num_outputs = static_cast<int>(counts[2]);
  // Sized by the header only as far as the text could hold (a value takes
  // at least two bytes), so a hostile header allocates no more than the
  // file's size; the rest grows as values are read.
  const size_t cap = text.size() / 2 + 1;
  d.inputs.reserve(std::min<size_t>(counts[0] * counts[1], cap));
  d.outputs.reserve(std::min<size_t>(counts[0] * counts[2], cap));
  for (long i = 0; i < counts[0]; ++i) {
    for (int k = 0; k < 2; ++k) {
      const long n = k == 0 ? counts[1] : counts[2];
      std::vector<T>& dst = k == 0 ? d.inputs : d.outputs;
      for (long j = 0; j < n; ++j) {
        if (!t.Next(tok)) {
          throw InputError(t.Where() + "file ends in pair " + std::to_string(i + 1) + " of " +
                           std::to_string(counts[0]) + " (truncated?)");
        }
        T v = 0;
        if (!ParseNumber(tok, v)) ThrowNotNumber<T>(tok, t.Where());
        dst.push_back(v);
      }
    }
  }
  // Read before Where(): argument evaluation order is unspecified.
  const bool extra = t.Next(tok);
  Require(!extra, t.Where() + "more values than the header declares");
  return d;
}

namespace {

// The whole file in one read into a string of its size (a stream copy
// grows its buffer by doubling and copies it once more: for a 6 MB file that
// cost more than parsing it).
std::string ReadWhole(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  std::error_code ec;
  if (!in || std::filesystem::is_directory(path, ec)) {
    throw InputError("cannot read '" + path.string() + "'");
  }
  const std::streamoff size = in.tellg();
  if (size < 0) return ReadFile(path);  // not seekable (a pipe)
  std::string text(static_cast<size_t>(size), '\0');
  in.seekg(0);
  if (!in.read(text.data(), size)) throw InputError("cannot read '" + path.string() + "'");
  return text;
}

}  // namespace

template <typename T>
nn::BasicTrainData<T> ReadFannData(const std::filesystem::path& path) {
  return ParseFannData<T>(ReadWhole(path), path.string());
}

template <typename T>
std::string FormatFannData(const nn::BasicTrainData<T>& data) {
  std::string s = std::to_string(data.size()) + " " + std::to_string(data.num_inputs) + " " +
                  std::to_string(data.num_outputs) + "\n";
  for (size_t i = 0; i < data.size(); ++i) {
    for (T v : data.input(i)) AppendValue(s, v);
    s.push_back('\n');
    for (T v : data.output(i)) AppendValue(s, v);
    s.push_back('\n');
  }
  return s;
}

template <typename T>
void WriteFannData(const std::filesystem::path& path, const nn::BasicTrainData<T>& data) {
  WriteFileAtomic(path, FormatFannData(data));
}

template nn::TrainData ParseFannData<float>(const std::string&, const std::string&);
template nn::TrainDataD ParseFannData<double>(const std::string&, const std::string&);
template nn::TrainData ReadFannData<float>(const std::filesystem::path&);
template nn::TrainDataD ReadFannData<double>(const std::filesystem::path&);
template std::string FormatFannData(const nn::TrainData&);
template std::string FormatFannData(const nn::TrainDataD&);
template void WriteFannData(const std::filesystem::path&, const nn::TrainData&);
template void WriteFannData(const std::filesystem::path&, const nn::TrainDataD&);

}  // namespace annloc::io
