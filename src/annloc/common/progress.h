#ifndef ANNLOC_COMMON_PROGRESS_H_
#define ANNLOC_COMMON_PROGRESS_H_

#include <chrono>
#include <cstdio>
#include <string>

namespace annloc {

// A one-line progress display for long work (training epochs, collection,
// experiment grids): "label  123/1000  12.3%  <extra>  45.6/s  ETA 0:12".
// It redraws in place at most every 'min_interval' and only when 'stream' is
// a terminal; when output is piped it prints nothing, so logs stay clean.
class Progress {
 public:
  Progress(std::string label, long total, std::FILE* stream = stderr);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  // Reports that 'done' of 'total' units are finished; 'extra' is shown as is
  // (e.g. "MSE 0.0012 test 0.0015").
  void Update(long done, const std::string& extra = "");
  // Clears the line (if one was drawn).
  void Finish();

  bool enabled() const { return enabled_; }

 private:
  std::string label_;
  long total_;
  std::FILE* stream_;
  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_;
};

// True when 'stream' is attached to a terminal.
bool IsTerminal(std::FILE* stream);

}  // namespace annloc

#endif  // ANNLOC_COMMON_PROGRESS_H_
