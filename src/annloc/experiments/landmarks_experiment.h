#ifndef ANNLOC_EXPERIMENTS_LANDMARKS_EXPERIMENT_H_
#define ANNLOC_EXPERIMENTS_LANDMARKS_EXPERIMENT_H_
// The `landmarks` experiment (Swords 2012, sections 3.5 and 4.2, Figs
// 4.18-4.21): room recognition from one scan in the `rooms` world, and the
// shared training of the room classifier that `spiral` and `pathfinding`
// use as well.
//
// Config keys (defaults; quick-mode defaults in brackets):
//   per_room: 1000 [300]      training points per room (rooms pattern), >= 1
//   headings: 1               headings per training point, >= 1 (1: random)
//   test_per_room: 200 [60]   held-out points per room (fresh random poses)
//   test_headings: 2
//   door_samples: 400 [100]   held-out poses in door zones, >= 1
//   compare_sigmoid: true     also train the thesis' sigmoid-per-room net
//   compare_inputs: true      also train on the other inputs (fourier,
//                             ranges), reported under metrics.inputs
//   live_duration_s: 150 [90] live drive through all rooms (s, > 0)
//   classifier: {output: softmax, features: shape, fourier_terms: 16,
//                unknown_threshold: 0.8, hidden: [32], epochs: 300 [150],
//                algorithm: rprop, keep_best: false, ...}  (ReadScanNetOptions)
#include <cstdint>
#include <vector>

#include "annloc/experiments/config.h"
#include "annloc/io/report.h"
#include "annloc/learned/room_search.h"
namespace annloc {
// Reads per_room, headings, test_per_room, test_headings and the
// 'classifier' section from 'cfg' (quick-mode defaults when 'quick').
RoomTrainingSettings ReadRoomTrainingSettings(ConfigReader& cfg, bool quick, uint64_t seed,
                                              int threads);
// A report table with a caption and a header (rows added later).
inline io::ReportTable MakeTable(std::string caption, std::vector<std::string> header) {
  io::ReportTable t;
  t.caption = std::move(caption);
  t.header = std::move(header);
  return t;
}
void RegisterLandmarks();  // landmarks, spiral, pathfinding
}  // namespace annloc
#endif  // ANNLOC_EXPERIMENTS_LANDMARKS_EXPERIMENT_H_
