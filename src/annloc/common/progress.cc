#include "annloc/common/progress.h"

#include <unistd.h>

namespace annloc {

bool IsTerminal(std::FILE* stream) { return isatty(fileno(stream)) == 1; }

Progress::Progress(std::string label, long total, std::FILE* stream)
    : label_(std::move(label)),
      total_(total),
      stream_(stream),
      enabled_(IsTerminal(stream)),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

Progress::~Progress() { Finish(); }

void Progress::Update(long done, const std::string& extra) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (drawn_ && done < total_ && now - last_ < std::chrono::milliseconds(200)) {
    return;
  }
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double rate = elapsed > 0 ? done / elapsed : 0.0;
  const double eta = rate > 0 ? (total_ - done) / rate : 0.0;
  const int eta_s = static_cast<int>(eta + 0.5);
  std::fprintf(stream_, "\r\033[K%s  %ld/%ld  %5.1f%%  %s  %.1f/s  ETA %d:%02d", label_.c_str(),
               done, total_, total_ > 0 ? 100.0 * done / total_ : 100.0, extra.c_str(), rate,
               eta_s / 60, eta_s % 60);
  std::fflush(stream_);
  drawn_ = true;
}

void Progress::Finish() {
  if (enabled_ && drawn_) {
    std::fprintf(stream_, "\r\033[K");
    std::fflush(stream_);
    drawn_ = false;
  }
}

}  // namespace annloc
