#include "annloc/common/log.h"

#include <atomic>
#include <mutex>

#include "annloc/common/progress.h"

namespace annloc::log {
namespace {

std::atomic<int>& LevelStore() {
  static std::atomic<int> level{static_cast<int>(IsTerminal(stderr) ? Level::kInfo
                                                                    : Level::kWarning)};
  return level;
}

std::mutex& WriteMutex() {
  static std::mutex m;
  return m;
}

const char* Name(Level level) {
  switch (level) {
    case Level::kError:
      return "error";
    case Level::kWarning:
      return "warning";
    case Level::kInfo:
      return "note";
    case Level::kDebug:
      return "debug";
  }
  return "?";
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
  if (!Enabled(level)) return;
  const std::string line = std::string("annloc: ") + Name(level) + ": " + Printable(message) + "\n";
  const std::lock_guard<std::mutex> lock(WriteMutex());
  std::fwrite(line.data(), 1, line.size(), stream);
  std::fflush(stream);
}

}  // namespace annloc::log
