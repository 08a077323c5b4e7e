#ifndef ANNLOC_COMMON_LOG_H_
#define ANNLOC_COMMON_LOG_H_

// The one channel for diagnostics: every warning, note and debug line of the
// library and the tool goes through here, to standard error, one line each:
// "annloc: error: ...", "annloc: warning: ...", "annloc: ..." (notes: the
// seed, what was written), "annloc: debug: ...". Progress lines
// (common/progress.h) are drawn only on a terminal, so piped output holds
// just these lines.
//
//   log::Warningf("skipped %d bad lines in %s", n, path.c_str());
//   log::Info("training the sequence ensemble (3 x 128 regions)");
//
// Results (tables, JSON, paths of written files) are not diagnostics: they go
// to standard output and are not filtered.

#include <cstdio>
#include <string>
#include <string_view>

namespace annloc::log {

enum class Level {
  kError = 0,    // what made a command fail
  kWarning = 1,  // something was skipped or substituted; the result is still valid
  kInfo = 2,     // what long work is doing (shown on a terminal)
  kDebug = 3,    // details for diagnosing a run (--verbose)
};

// The most detailed level shown. Default kInfo; `annloc --quiet` sets
// kWarning, `--verbose` kDebug. Errors are always shown. Thread-safe.
void SetLevel(Level level);
Level GetLevel();
bool Enabled(Level level);

// Writes one line "annloc: [<level>: ]<message>" to 'stream' (standard error
// by default) when 'level' is enabled (notes carry no level word). Control characters in the
// message (anything below 0x20 but tab, and DEL) are written as \xHH, so bytes from a hostile file
// never reach the terminal raw. Lines from several threads never interleave.
void Write(Level level, std::string_view message, std::FILE* stream = stderr);

inline void Error(std::string_view message) { Write(Level::kError, message); }
inline void Warning(std::string_view message) { Write(Level::kWarning, message); }
inline void Info(std::string_view message) { Write(Level::kInfo, message); }
inline void Debug(std::string_view message) { Write(Level::kDebug, message); }

// printf-style forms of the above.
void Writef(Level level, const char* format, ...) __attribute__((format(printf, 2, 3)));
void Errorf(const char* format, ...) __attribute__((format(printf, 1, 2)));
void Warningf(const char* format, ...) __attribute__((format(printf, 1, 2)));
void Infof(const char* format, ...) __attribute__((format(printf, 1, 2)));
void Debugf(const char* format, ...) __attribute__((format(printf, 1, 2)));

// 'text' with control characters escaped as Write() does.
std::string Printable(std::string_view text);

}  // namespace annloc::log

#endif  // ANNLOC_COMMON_LOG_H_
