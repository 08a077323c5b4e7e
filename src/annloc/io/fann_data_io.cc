#include "annloc/io/fann_data_io.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <string_view>
#include <type_traits>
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
  Tokens(std::string_view text, std::string origin)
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

// Clinger's fast path (W. D. Clinger, "How to read floating point numbers
// accurately", PLDI 1990) for the common token [-]digits[.digits]: when the
// digits as an integer m and the power 10^e are both exact in T, m / 10^e
// rounded once by the division is the correctly rounded value, the same
// as from_chars (and fscanf) give. False when the token is not of that
// form or too long: the caller then uses from_chars.
template <typename T>
bool ParseShortDecimal(std::string_view tok, T& v) {
  // Largest exact integer mantissa and power of ten of T.
  constexpr uint64_t kMaxMantissa = std::is_same_v<T, float> ? (1u << 24) : (uint64_t{1} << 53);
  constexpr int kMaxPower = std::is_same_v<T, float> ? 10 : 22;
  static constexpr T kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                 1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
  const char* p = tok.data();
  const char* const end = p + tok.size();
  const bool negative = p < end && *p == '-';
  p += negative;
  uint64_t m = 0;
  int digits = 0, fraction = -1;
  for (; p < end; ++p) {
    const unsigned d = static_cast<unsigned>(*p - '0');
    if (d < 10) {
      if (++digits > 18) return false;
      m = m * 10 + d;
      fraction += fraction >= 0;
    } else if (*p == '.' && fraction < 0) {
      fraction = 0;
    } else {
      return false;
    }
  }
  if (digits == 0 || m > kMaxMantissa || fraction > kMaxPower) return false;
  const T x = static_cast<T>(m) / kPow10[fraction < 0 ? 0 : fraction];
  v = negative ? -x : x;
  return true;
}

// Parsed directly in T (float like libfann's fscanf, double like
// libdoublefann's). False if 'tok' is not a finite number.
template <typename T>
bool ParseNumber(std::string_view tok, T& v) {
  if (ParseShortDecimal(tok, v)) return true;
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

namespace {

template <typename T>
nn::BasicTrainData<T> ParseText(std::string_view text, const std::string& origin) {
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

}  // namespace

template <typename T>
nn::BasicTrainData<T> ParseFannData(const std::string& text, const std::string& origin) {
  return ParseText<T>(text, origin);
}

namespace {

// A regular file mapped read-only (its pages straight from the page cache:
// no zero-filled buffer, no copy); empty data() if it cannot be mapped.
class MappedFile {
 public:
  explicit MappedFile(const std::filesystem::path& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return;
    struct stat st {};
    if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0) {
      void* p = ::mmap(nullptr, static_cast<size_t>(st.st_size), PROT_READ,
                       MAP_PRIVATE | MAP_POPULATE, fd, 0);
      if (p != MAP_FAILED) {
        data_ = static_cast<const char*>(p);
        size_ = static_cast<size_t>(st.st_size);
      }
    }
    ::close(fd);
  }
  ~MappedFile() {
    if (data_) ::munmap(const_cast<char*>(data_), size_);
  }
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  std::string_view view() const { return {data_, size_}; }
  bool ok() const { return data_ != nullptr; }

 private:
  const char* data_ = nullptr;
  size_t size_ = 0;
};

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
  const MappedFile mapped(path);
  if (mapped.ok()) return ParseText<T>(mapped.view(), path.string());
  return ParseText<T>(ReadWhole(path), path.string());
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
