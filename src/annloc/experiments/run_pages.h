#ifndef ANNLOC_EXPERIMENTS_RUN_PAGES_H_
#define ANNLOC_EXPERIMENTS_RUN_PAGES_H_

// The replay page of several methods run over the same records: one robot,
// its truth, odometry and scan, and one estimate per method (pose,
// confidence, sampled particles, the source's candidates) at every kept
// frame (io/run_view.h). The `compare` experiment writes one per world and
// scenario, the real-data experiment one per building.
//
//   MethodsView view(records, {"mcl", "hybrid"});
//   RunLocalizer(*mcl, records, view.Observer(0));             // any thread
//   RunLocalizer(*hybrid, records, view.Observer(1, &source)); // any thread
//   fs::path page = view.Write(out_dir, "rooms_global_view", "rooms, global",
//                              world, laser);
//
// Each method's observer writes only its own slots, so the methods may run
// on different threads at once; Write must come after every run ended.
// 'records' (and every source) must outlive the observers.

#include <cstddef>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "annloc/experiments/localize_run.h"
#include "annloc/geometry/pose2d.h"
#include "annloc/io/run_view.h"
#include "annloc/localization/localizer.h"
#include "annloc/sensor/laser.h"
#include "annloc/world/world.h"

namespace annloc {

class MethodsView {
 public:
  // Throws InputError for invalid options or an empty method list.
  MethodsView(const std::vector<LocalizeRecord>& records, std::vector<std::string> methods,
              const io::RunViewOptions& options = {});

  // The observer of method 'method' (an index into the constructor's list):
  // at each kept record it keeps the estimate, up to options.max_particles
  // particles and, with a source, up to options.max_candidates candidates
  // for the record's scan. Methods never observed stay "no estimate".
  LocalizeObserver Observer(size_t method, PoseMeasurementSource* source = nullptr);

  // Writes <dir>/<stem>_frames.jsonl, <stem>_map.png and <stem>.html;
  // returns the page's path. 'info' is shown under the title.
  std::filesystem::path Write(const std::filesystem::path& dir, const std::string& stem,
                              const std::string& title, const World& world,
                              const LaserOptions& laser,
                              std::vector<std::pair<std::string, std::string>> info = {}) const;

  // The record indices kept for the page, ascending (every stride-th record
  // and the last).
  const std::vector<size_t>& kept() const { return kept_; }

 private:
  const std::vector<LocalizeRecord>& records_;
  std::vector<std::string> methods_;
  io::RunViewOptions options_;
  size_t stride_ = 1;
  std::vector<size_t> kept_;
  std::vector<std::vector<io::ViewEstimate>> estimates_;  // [method][kept frame]
};

}  // namespace annloc

#endif  // ANNLOC_EXPERIMENTS_RUN_PAGES_H_
