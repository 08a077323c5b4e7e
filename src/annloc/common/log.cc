#include "annloc/common/log.h"

#include <atomic>
#include <cstdarg>
#include <mutex>
#include <vector>

namespace annloc::log {
namespace {

std::atomic<int>& LevelStore() {
  static std::atomic<int> level{static_cast<int>(Level::kInfo)};
  return level;
}

std::mutex& WriteMutex() {
  static std::mutex m;
  return m;
}

const char* Prefix(Level level) {
  switch (level) {
    case Level::kError:
      return "annloc: error: ";
    case Level::kWarning:
      return "annloc: warning: ";
    case Level::kInfo:
      return "annloc: ";
    case Level::kDebug:
      return "annloc: debug: ";
  }
  return "annloc: ";
}

}  // namespace

void SetLevel(Level level) { LevelStore().store(static_cast<int>(level)); }
Level GetLevel() { return static_cast<Level>(LevelStore().load()); }
bool Enabled(Level level) { return static_cast<int>(level) <= LevelStore().load(); }

std::string Printable(std::string_view text) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(text.size());
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if ((c < 0x20 && c != '\t') || c == 0x7f) {
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 15];
    } else {
      out += ch;
    }
  }
  return out;
}

void Write(Level level, std::string_view message, std::FILE* stream) {
  if (level != Level::kError && !Enabled(level)) return;
  const std::string line = Prefix(level) + Printable(message) + "\n";
  const std::lock_guard<std::mutex> lock(WriteMutex());
  std::fwrite(line.data(), 1, line.size(), stream);
  std::fflush(stream);
}

namespace {

void VWritef(Level level, const char* format, va_list args)
    __attribute__((format(printf, 2, 0)));

void VWritef(Level level, const char* format, va_list args) {
  if (level != Level::kError && !Enabled(level)) return;
  va_list copy;
  va_copy(copy, args);
  const int n = std::vsnprintf(nullptr, 0, format, copy);
  va_end(copy);
  if (n < 0) return;
  std::vector<char> buf(static_cast<size_t>(n) + 1);
  std::vsnprintf(buf.data(), buf.size(), format, args);
  Write(level, std::string_view(buf.data(), static_cast<size_t>(n)), stderr);
}

}  // namespace

void Writef(Level level, const char* format, ...) {
  va_list args;
  va_start(args, format);
  VWritef(level, format, args);
  va_end(args);
}

#define ANNLOC_LOG_PRINTF(name, level)   \
  void name(const char* format, ...) {   \
    va_list args;                        \
    va_start(args, format);              \
    VWritef(level, format, args);        \
    va_end(args);                        \
  }
ANNLOC_LOG_PRINTF(Errorf, Level::kError)
ANNLOC_LOG_PRINTF(Warningf, Level::kWarning)
ANNLOC_LOG_PRINTF(Infof, Level::kInfo)
ANNLOC_LOG_PRINTF(Debugf, Level::kDebug)
#undef ANNLOC_LOG_PRINTF

}  // namespace annloc::log
