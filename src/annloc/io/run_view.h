#ifndef ANNLOC_IO_RUN_VIEW_H_
#define ANNLOC_IO_RUN_VIEW_H_

// The replay page of a run: one self-contained HTML file (inline script and
// style, the map as a PNG data URI, no network access) that draws the map,
// the truth, odometry and each method's estimate as trails and, at the
// chosen time, the robot with its laser beams cast from the estimated pose,
// the sampled particle cloud and the network's candidate poses with their
// scores; a time slider (play/pause, speed) linked to error-over-time and
// confidence plots; layer toggles, zoom and pan, a legend.
//
// A run records its frames while it goes (ViewRecorder: one JSON line per
// kept frame, so memory does not grow with the run) and writes the page at
// the end; `annloc view RUN_DIR` rebuilds the page from the same files:
//
//   io::ViewRecorder view(out_dir, "view", header, world, records.size());
//   for (size_t i = 0; i < n; ++i)
//     if (view.Wants(i)) view.Add(frame_i);
//   fs::path page = view.Finish();   // out_dir/view.html
//
// Files of a view with stem S in a run directory D:
//   D/S_frames.jsonl  line 1: the header (ViewHeaderJson), then one frame
//                     per line (ViewFrameJson);
//   D/S_map.png       the map as drawn under the trails;
//   D/S.html          the page (WriteRunView).
//
// Several agents: the header lists agents (robots, or people with only a
// truth) and every frame carries one entry per agent, in header order, so a
// run with several robots or moving people uses the same page.

#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "annloc/geometry/pose2d.h"
#include "annloc/io/atomic_file.h"
#include "annloc/localization/localizer.h"
#include "annloc/sensor/laser.h"
#include "annloc/world/world.h"
#include "nlohmann/json.hpp"

namespace annloc::io {

struct RunViewOptions {
  // Frames kept for the page, [2, 100000]: a run with more records keeps
  // every ceil(records / max_frames)-th one (and the last). 1500 frames of
  // a 361-beam scan with 200 particles make about 8 MB.
  int max_frames = 1500;
  // Particles drawn per estimate and frame, [0, 10000] (evenly spaced
  // indices of the filter's set).
  int max_particles = 200;
  // Network candidates kept per estimate and frame, [0, 100].
  int max_candidates = 8;
  // Page size budget (bytes, >= 1e4): WriteRunView thins the frames further
  // (evenly) until the frames, the map and the page source fit. 9.5 MB keeps
  // any run's page under 10 MB.
  size_t max_bytes = 9500000;
  // Pixels per map cell of the embedded map: the largest scale in [1, 8]
  // that keeps the longer side at or below this many pixels (>= 64).
  int map_pixels = 1600;

  // Throws InputError naming the bad field ("view: 'max_frames' ...").
  void Validate() const;
};

// Every how many records a run keeps a frame for its page: the smallest
// stride that keeps at most options.max_frames frames (every stride-th
// record and the last), >= 1.
size_t ViewStride(size_t records, const RunViewOptions& options);

// One agent of a run: a robot with a laser and estimates, or a person (or
// another robot) seen only through its truth.
struct ViewAgent {
  std::string id = "robot";          // [A-Za-z0-9_-]+, unique in the run
  std::string kind = "robot";        // "robot" or "person"
  std::vector<std::string> methods;  // estimate names, in frame order
  // The laser whose ranges the frames carry (beams == 0: no scan).
  std::optional<LaserOptions> laser;
};

struct ViewHeader {
  std::string title;  // shown on the page, e.g. "mcl global on rooms"
  std::vector<ViewAgent> agents;
  // Free-form key/values shown under the title (method, seed, ...).
  std::vector<std::pair<std::string, std::string>> info;
};

// One estimate of one agent at one frame.
struct ViewEstimate {
  bool valid = false;
  Pose2D pose;              // map frame (m, rad)
  double confidence = 0.0;  // [0, 1]
  std::vector<Pose2D> particles;
  // Candidate poses and their scores ([0, 1]), best first.
  std::vector<std::pair<Pose2D, double>> candidates;
};

struct ViewAgentFrame {
  std::optional<Pose2D> truth;          // map frame
  std::optional<Pose2D> odometry;       // map frame (dead reckoning from a known start)
  std::vector<float> ranges;            // the scan (m), empty when the agent has no laser
  std::vector<ViewEstimate> estimates;  // one per ViewAgent::methods entry
};

struct ViewFrame {
  double time = 0.0;                   // s
  size_t index = 0;                    // record index in the run
  std::vector<ViewAgentFrame> agents;  // one per ViewHeader::agents entry
};

nlohmann::json ViewHeaderJson(const ViewHeader& header, const World& world,
                              const RunViewOptions& options, size_t records, size_t stride);
// Numbers are rounded to what the page draws: positions to 1 mm, angles to
// 1 mrad, ranges to 1 cm, scores to 1e-4.
nlohmann::json ViewFrameJson(const ViewFrame& frame);

// At most 'max' of the localizer's particles (MCL and the hybrid; empty for
// the others), evenly spaced over the set.
std::vector<Pose2D> SampleParticles(const Localizer& localizer, int max);

// The source's candidates for 'scan' (PoseMeasurementSource::Hypotheses),
// at most 'max', as (pose, confidence).
std::vector<std::pair<Pose2D, double>> Candidates(PoseMeasurementSource& source,
                                                  const LaserScan& scan, int max);

// The recording side: writes the map and streams the kept frames to
// D/S_frames.jsonl (atomically: the file appears at Finish()).
class ViewRecorder {
 public:
  ViewRecorder(const std::filesystem::path& dir, const std::string& stem, const ViewHeader& header,
               const World& world, size_t records, const RunViewOptions& options = {});

  // Whether record 'index' is kept: every stride-th and the last.
  bool Wants(size_t index) const;
  // Contract: frame.agents.size() == the header's agent count.
  void Add(const ViewFrame& frame);
  // Commits the frames and writes the page; returns the page's path.
  std::filesystem::path Finish();

  size_t stride() const { return stride_; }
  const std::filesystem::path& page() const { return page_; }

 private:
  std::filesystem::path dir_, page_;
  std::string stem_;
  RunViewOptions options_;
  size_t agents_ = 0;
  size_t records_ = 0;
  size_t stride_ = 1;
  std::unique_ptr<AtomicFile> frames_;
};

// The page template (run_view.html.in), with the placeholders
// "/*ANNLOC_VIEW_DATA*/null" (the run's JSON) and "ANNLOC_VIEW_TITLE".
const char* RunViewTemplate();

// Reads D/S_frames.jsonl and D/S_map.png and writes the page to 'page'
// (default D/S.html) atomically; returns its path. Frames beyond
// options.max_frames or options.max_bytes are thinned evenly. InputError naming the missing
// file, or "file:line: ..." for a malformed header or frame.
std::filesystem::path WriteRunView(const std::filesystem::path& dir,
                                   const std::filesystem::path& page = {},
                                   const std::string& stem = "view",
                                   const RunViewOptions& options = {});

// The replay pages in 'dir' (each <stem>.html beside its
// <stem>_frames.jsonl), sorted by name; empty when there is none.
std::vector<std::filesystem::path> FindRunViews(const std::filesystem::path& dir);

// Standard base64 (RFC 4648, with '=' padding).
std::string Base64(const std::string& bytes);

}  // namespace annloc::io

#endif  // ANNLOC_IO_RUN_VIEW_H_
