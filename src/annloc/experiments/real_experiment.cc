#include "annloc/experiments/real_experiment.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/common/log.h"
#include "annloc/common/parallel.h"
#include "annloc/common/progress.h"
#include "annloc/common/random.h"
#include "annloc/experiments/experiment.h"
#include "annloc/experiments/grid_experiment.h"
#include "annloc/experiments/learned_config.h"
#include "annloc/experiments/localize_run.h"
#include "annloc/io/carmen.h"
#include "annloc/io/csail_pairing.h"
#include "annloc/io/datasets.h"
#include "annloc/io/image.h"
#include "annloc/io/map_server.h"
#include "annloc/io/plot.h"
#include "annloc/io/posed_scans.h"
#include "annloc/learned/building.h"
#include "annloc/learned/known_pose_mapper.h"
#include "annloc/learned/metrics.h"
#include "annloc/learned/range_profile_nets.h"
#include "annloc/learned/scan_net.h"
#include "annloc/learned/sequence_vote.h"
#include "annloc/localization/factory.h"
#include "annloc/localization/hybrid.h"
#include "annloc/sensor/ray_caster.h"
#include "annloc/sim/dataset.h"
#include "annloc/sim/world_spec.h"
#include "annloc/source_dir.h"
#include "annloc/world/distance_map.h"

namespace annloc {

SegmentSplitResult SegmentSplit(size_t n, int segments, int every, int offset) {
  Require(segments >= 1 && static_cast<size_t>(segments) <= n,
          "SegmentSplit: need 1 <= segments <= n");
  Require(every >= 2 && offset >= 0 && offset < every, "SegmentSplit: bad every/offset");
  SegmentSplitResult r;
  for (size_t i = 0; i < n; ++i) {
    const int seg = static_cast<int>(i * static_cast<size_t>(segments) / n);
    (seg % every == offset ? r.test : r.train).push_back(i);
  }
  return r;
}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// 'scan' with max_range lowered to 'max_range' (m): readings at or beyond
// it become no returns (== max_range).
LaserScan ClipScan(const LaserScan& scan, double max_range) {
  LaserScan out = scan;
  out.max_range = std::min(scan.max_range, max_range);
  const float m = static_cast<float>(out.max_range);
  for (float& r : out.ranges) r = std::min(r, m);
  return out;
}

// Where a building's logs are: a corrected CARMEN log (scans at reference
// poses) and, optionally, a raw log with its own odometry and the pairing of
// its scans with the corrected log's (io/csail_pairing.h).
struct BuildingSource {
  std::string name;  // metrics key: the shipped name, else the log's stem
  std::filesystem::path log;
  std::filesystem::path raw, pairing;  // both or neither
  uint64_t seed_index = 0;             // seeds follow the building
};

// A log file's stem without a compression suffix ("a/b.log.gz" -> "b").
std::string LogStem(const std::filesystem::path& p) {
  std::filesystem::path q = p.filename();
  if (q.extension() == ".gz") q = q.stem();
  return q.stem().string();
}

struct Building {
  std::string name;              // BuildingSource::name
  std::vector<PosedScan> scans;  // at the GMapping-corrected reference poses
  // MIT CSAIL: the raw odometry of each scan (same order), the raw scans.
  std::vector<Pose2D> raw_odometry;
  std::vector<LaserScan> raw_scans;
  std::vector<double> times;  // s, logger time of each scan (same order)
  // MIT CSAIL: every raw scan from the first to the last paired one (about
  // 0.2 s apart), with its raw odometry, logger time (s) and, for the paired
  // scans only, the corrected reference pose.
  std::vector<LaserScan> all_raw_scans;
  std::vector<Pose2D> all_raw_odometry;
  std::vector<double> all_raw_times;
  std::vector<std::optional<Pose2D>> all_raw_truth;
  int all_raw_first = 0;  // the raw log's index of all_raw_scans[0]
  std::string raw_name;   // the raw log's file name (for messages)
  // Malformed lines of the corrected log skipped by the reader, and the
  // first error among them.
  int skipped_lines = 0;
  std::string first_error;
};

// The shipped buildings, in seed order.
const std::vector<std::string>& ShippedBuildings() {
  static const std::vector<std::string> kNames = {"intel-lab", "aces", "mit-csail"};
  return kNames;
}

// A shipped building's files in the datasets folder 'root'.
BuildingSource ShippedBuilding(const std::filesystem::path& root, const std::string& name) {
  BuildingSource s;
  s.name = name;
  const std::filesystem::path dir = root / name;
  const auto& all = ShippedBuildings();
  s.seed_index = static_cast<uint64_t>(std::find(all.begin(), all.end(), name) - all.begin());
  if (name == "intel-lab") {
    s.log = dir / "intel-corrected.log.gz";
  } else if (name == "aces") {
    s.log = dir / "aces-corrected.log.gz";
  } else {
    s.log = dir / "csail-corrected.log.gz";
    s.raw = dir / "mit-csail.clf.gz";
    s.pairing = dir / "csail-corrected-to-raw.txt";
  }
  return s;
}

Building LoadBuilding(const BuildingSource& source, size_t max_scans) {
  Building b;
  b.name = source.name;
  const std::filesystem::path& log_path = source.log;
  io::CarmenReadOptions ro;
  ro.max_lasers = max_scans;
  // Skip (and report) malformed lines: the Intel log has 5-field PARAM lines
  // ("PARAM robot_frontlaser_offset 0.0 nohost 0") that the reader rejects.
  ro.skip_bad_lines = true;
  const io::CarmenLog log = io::ReadCarmenLog(log_path, ro);
  b.skipped_lines = log.skipped_lines;
  b.first_error = log.first_error;
  b.scans = io::PosedScansFromCarmen(log, log_path.string(), io::MapPoseSource::kLaserPose);
  for (const PosedScan& s : b.scans) b.times.push_back(s.time);
  if (source.raw.empty()) return b;
  // Raw odometry and raw scans through the pairing (corrected scan k <->
  // raw FLASER raw_index, identical ranges).
  const std::filesystem::path& pair_path = source.pairing;
  std::vector<io::CsailPair> pairs = io::ReadCsailPairing(pair_path);
  while (!pairs.empty() && static_cast<size_t>(pairs.back().corrected_index) >= b.scans.size()) {
    pairs.pop_back();
  }
  if (pairs.size() < 2) throw InputError(pair_path.string() + ": fewer than 2 usable pairs");
  io::CarmenReadOptions raw_ro;
  raw_ro.max_lasers = static_cast<size_t>(pairs.back().raw_index) + 1;
  const std::filesystem::path& raw_path = source.raw;
  b.raw_name = raw_path.filename().string();
  const io::CarmenLog raw = io::ReadCarmenLog(raw_path, raw_ro);
  if (raw.lasers.size() < raw_ro.max_lasers) {
    throw InputError(raw_path.string() + ": has " + std::to_string(raw.lasers.size()) +
                     " scans, the pairing needs " + std::to_string(raw_ro.max_lasers));
  }
  std::vector<PosedScan> paired;
  b.times.clear();
  for (const io::CsailPair& p : pairs) {
    PosedScan s = b.scans[static_cast<size_t>(p.corrected_index)];
    s.robot_pose = p.corrected;
    paired.push_back(std::move(s));
    const io::CarmenLaser& l = raw.lasers[static_cast<size_t>(p.raw_index)];
    b.raw_scans.push_back(l.scan);
    b.raw_odometry.push_back(l.odom);
    b.times.push_back(p.logger_time);
  }
  b.scans = std::move(paired);
  size_t next_pair = 0;
  b.all_raw_first = pairs.front().raw_index;
  for (int ri = pairs.front().raw_index; ri <= pairs.back().raw_index; ++ri) {
    const io::CarmenLaser& l = raw.lasers[static_cast<size_t>(ri)];
    b.all_raw_scans.push_back(l.scan);
    b.all_raw_odometry.push_back(l.odom);
    b.all_raw_times.push_back(l.stamp.logger_timestamp);
    if (next_pair < pairs.size() && pairs[next_pair].raw_index == ri) {
      b.all_raw_truth.push_back(b.scans[next_pair].robot_pose);
      ++next_pair;
    } else {
      b.all_raw_truth.push_back(std::nullopt);
    }
  }
  return b;
}

// A dataset of real scans at their reference poses.
Dataset RealDataset(const Building& b, const LaserOptions& net_laser, const OccupancyGrid& grid) {
  Dataset d;
  d.meta.world_source = b.name;
  d.meta.laser = net_laser;
  d.meta.spec.pattern = "poses";
  d.meta.world_min = grid.MinCorner();
  d.meta.world_max = grid.MaxCorner();
  for (const PosedScan& s : b.scans) {
    Sample smp;
    smp.pose = s.robot_pose;
    smp.ranges = s.scan.ranges;
    d.samples.push_back(std::move(smp));
  }
  return d;
}

double Median(std::vector<double> v) { return v.empty() ? kNaN : Summarize(std::move(v)).median; }

// Dead reckoning against the responsible networks segment by segment (the
// segments of SegmentSplit), at every scan the networks never trained on:
// the whole log when they are sim-trained. 'ann_err' and 'best_err' are per
// scan of 'b', NaN where not evaluated (see resp_all_err); 'sim_err' is the
// ensemble's error on a scan simulated in the built map at the same pose
// (NaN where not evaluated): where it beats dead reckoning and the real
// scan does not, the loss is the real scans' (clutter, people, glass), not
// the place's. 'seq_err': the SequenceVote's error (NaN where not
// evaluated), the ensemble with a speed bound over the scan sequence;
// 'seq_best_err' the best answer of the networks it chose among (its own
// ensemble's, sequence_regions).
// Writes bm["segments"], the counts, a table (csail_segments.csv) and the
// figure csail_ann_vs_dr.png.
void SegmentComparison(const Building& b, const std::vector<Pose2D>& dr_pose,
                       const std::vector<double>& ann_err, const std::vector<double>& best_err,
                       const std::vector<double>& sim_err, const std::vector<double>& seq_err,
                       const std::vector<double>& seq_best_err, int segments, int holdout_every,
                       int holdout_offset, const ExperimentContext& ctx, nlohmann::json& bm,
                       ExperimentResult& r) {
  const size_t n = b.scans.size();
  std::vector<double> dr_err(n), time(n);
  for (size_t i = 0; i < n; ++i) {
    dr_err[i] = Distance(dr_pose[i], b.scans[i].robot_pose);
    time[i] = b.times[i] - b.times.front();
  }
  io::ReportTable table;
  table.caption = b.name +
                  ": dead reckoning against the ANN (ann_responsible) segment by segment, median "
                  "position error (m) at the scans the networks never trained on; 'best answer' "
                  "is the least error of any of its networks' answers at each scan (a bound on "
                  "any choice among them); 'ANN, simulated scans' is the ANN on scans simulated "
                  "in the built map at the same poses; 'ANN, sequence' chooses along the scan "
                  "sequence (SequenceVote: a speed bound, no odometry, no map; on CSAIL over "
                  "every raw scan, sequence_all_scans) among the answers "
                  "of its ensemble (sequence_regions regions), refined on and scored by the "
                  "range-profile networks' check of the scan (sequence_check); 'sequence nets' "
                  "best' is the ensemble's best raw answer";
  table.header = {"segment",        "time (s)",
                  "held out",       "scans",
                  "dead reckoning", "ANN",
                  "best answer",    "ANN, simulated scans",
                  "ANN, sequence",  "sequence nets' best",
                  "ANN beats DR",   "sequence beats DR"};
  nlohmann::json rows = nlohmann::json::array();
  int compared = 0, won = 0, held_compared = 0, held_won = 0, seq_won = 0, seq_compared = 0;
  for (int seg = 0; seg < segments; ++seg) {
    std::vector<double> d, a, best, sim, seq, seq_best;
    double t0 = kNaN, t1 = kNaN;
    for (size_t i = 0; i < n; ++i) {
      if (static_cast<int>(i * static_cast<size_t>(segments) / n) != seg) continue;
      if (std::isnan(t0)) t0 = time[i];
      t1 = time[i];
      if (std::isnan(ann_err[i])) continue;
      d.push_back(dr_err[i]);
      a.push_back(ann_err[i]);
      best.push_back(best_err[i]);
      if (!std::isnan(sim_err[i])) sim.push_back(sim_err[i]);
      if (!std::isnan(seq_err[i])) seq.push_back(seq_err[i]);
      if (!std::isnan(seq_best_err[i])) seq_best.push_back(seq_best_err[i]);
    }
    if (a.empty()) continue;
    const bool held_out = seg % holdout_every == holdout_offset;
    const bool wins = Median(a) < Median(d);
    const bool seq_wins = !seq.empty() && Median(seq) < Median(d);
    ++compared;
    won += wins;
    seq_won += seq_wins;
    seq_compared += !seq.empty();
    held_compared += held_out;
    held_won += held_out && wins;
    rows.push_back(
        {{"segment", seg},
         {"time_s", {t0, t1}},
         {"held_out", held_out},
         {"scans", a.size()},
         {"dead_reckoning_median_m", Median(d)},
         {"ann_responsible_median_m", Median(a)},
         {"best_answer_median_m", Median(best)},
         {"ann_responsible_sim_scans_median_m",
          sim.empty() ? nlohmann::json(nullptr) : nlohmann::json(Median(sim))},
         {"ann_sequence_median_m",
          seq.empty() ? nlohmann::json(nullptr) : nlohmann::json(Median(seq))},
         {"sequence_best_answer_median_m",
          seq_best.empty() ? nlohmann::json(nullptr) : nlohmann::json(Median(seq_best))}});
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.0f-%.0f", t0, t1);
    const auto m = [](double v) {
      char out[32];
      std::snprintf(out, sizeof out, "%.2f", v);
      return std::string(out);
    };
    table.rows.push_back(
        {std::to_string(seg), buf, held_out ? "yes" : "no", std::to_string(a.size()), m(Median(d)),
         m(Median(a)), m(Median(best)), sim.empty() ? std::string("n/a") : m(Median(sim)),
         seq.empty() ? std::string("n/a") : m(Median(seq)),
         seq_best.empty() ? std::string("n/a") : m(Median(seq_best)), wins ? "yes" : "no",
         seq.empty() ? std::string("n/a") : (seq_wins ? "yes" : "no")});
  }
  // out_of_reach: segments lost even by the best answer (no choice among
  // the networks' answers could beat dead reckoning there). real_gap:
  // segments lost on the real scans but won on simulated ones at the same
  // poses (there the sim-to-real gap loses, not the place).
  // seq_out_of_reach: the same for the sequence vote's own ensemble.
  std::string out_of_reach, seq_out_of_reach, real_gap;
  int seq_unreachable = 0;
  const auto append = [](std::string& list, const nlohmann::json& row) {
    list += (list.empty() ? "" : ", ") + std::to_string(row["segment"].get<int>());
  };
  for (const nlohmann::json& row : rows) {
    const nlohmann::json& sim_med = row["ann_responsible_sim_scans_median_m"];
    const double dr_med = row["dead_reckoning_median_m"].get<double>();
    if (!sim_med.is_null() && sim_med.get<double>() < dr_med &&
        row["ann_responsible_median_m"].get<double>() >= dr_med) {
      append(real_gap, row);
    }
    if (row["best_answer_median_m"].get<double>() >= dr_med) append(out_of_reach, row);
    const nlohmann::json& seq_best_med = row["sequence_best_answer_median_m"];
    if (!seq_best_med.is_null() && seq_best_med.get<double>() >= dr_med) {
      append(seq_out_of_reach, row);
      ++seq_unreachable;
    }
  }
  r.notes.push_back(
      b.name + ", segment by segment (csail_segments.csv): the ANN beats dead reckoning in " +
      std::to_string(won) + " of " + std::to_string(compared) + " segments" +
      (out_of_reach.empty()
           ? "."
           : "; in segment(s) " + out_of_reach +
                 " dead reckoning's median is below even the best answer of the networks (the "
                 "least error of any of them at each scan), so no choice among their answers "
                 "could win there.") +
      (real_gap.empty()
           ? ""
           : " In segment(s) " + real_gap +
                 " the ANN beats dead reckoning on scans simulated in the built map at the same "
                 "poses but not on the real ones: there the real scans (clutter, people, glass "
                 "the map does not hold) lose it, not the place.") +
      (seq_out_of_reach.empty()
           ? ""
           : " The sequence vote's networks' best answer loses to dead reckoning in segment(s) " +
                 seq_out_of_reach +
                 ": no choice among their raw answers, per scan or along the sequence, could win "
                 "there; only the refinement on the check (sequence_check) moves answers beyond "
                 "them."));
  bm["segments"] = rows;
  bm["ann_responsible_segments_beating_dr"] = won;
  bm["ann_responsible_segments_losing_to_dr"] = compared - won;
  bm["ann_sequence_segments_beating_dr"] = seq_won;
  bm["ann_sequence_segments_losing_to_dr"] = seq_compared - seq_won;
  // Of those, the ones its networks' best raw answer loses too (a bound on
  // any choice among the raw answers; the check's refinement can beat it).
  bm["ann_sequence_segments_out_of_reach"] = seq_unreachable;
  bm["segments_compared"] = compared;
  bm["held_out_segments_beating_dr"] = held_won;
  bm["held_out_segments_compared"] = held_compared;
  io::CsvWriter csv(ctx.Path("csail_segments.csv"), table.header);
  for (const auto& row : table.rows) csv.AddRow(std::vector<io::CsvCell>(row.begin(), row.end()));
  csv.Commit();
  r.tables.push_back({table, csv.path().filename()});
  // Error along the log: dead reckoning grows, the networks' error does not.
  io::Figure fig;
  fig.title = b.name + ": dead reckoning and the ANN along the log";
  fig.x_label = "time since the first scan (s)";
  fig.y_label = "position error (m)";
  fig.log_y = true;
  fig.key = "bottom right";
  fig.width = 1000;
  const std::string tcol = fig.AddColumn("time_s", time);
  const auto floor_err = [](std::vector<double> e) {
    for (double& v : e) v = std::isnan(v) ? kNaN : std::max(v, 1e-3);
    return e;
  };
  for (const auto& [key, title, values] :
       {std::tuple<std::string, std::string, const std::vector<double>*>{"dead_reckoning",
                                                                         "dead reckoning", &dr_err},
        {"ann_responsible", "ANN (ensemble of responsible networks)", &ann_err},
        {"best_answer", "best answer of its networks", &best_err},
        {"ann_sim_scans", "ANN on scans simulated at the same poses", &sim_err},
        {"ann_sequence", "ANN, sequence vote (speed bound, no odometry)", &seq_err},
        {"sequence_best_answer", "best answer of the sequence vote's networks", &seq_best_err}}) {
    const bool points =
        key == "best_answer" || key == "ann_sim_scans" || key == "sequence_best_answer";
    if ((key == "ann_sim_scans" || key == "ann_sequence" || key == "sequence_best_answer") &&
        std::all_of(values->begin(), values->end(), [](double v) { return std::isnan(v); })) {
      continue;
    }
    // sequence_regions 0: the vote chose among the responsible networks,
    // whose best answer is already plotted.
    if (key == "sequence_best_answer" &&
        std::equal(values->begin(), values->end(), best_err.begin(), best_err.end(),
                   [](double u, double v) { return u == v || (std::isnan(u) && std::isnan(v)); })) {
      continue;
    }
    io::Series series;
    series.x = tcol;
    series.y = fig.AddColumn(key, floor_err(*values));
    series.title = title;
    if (points) series.style = io::SeriesStyle::kPoints;
    fig.series.push_back(series);
  }
  r.figures.push_back(FigureRef::From(
      io::WriteFigure(fig, ctx.Path("csail_ann_vs_dr.png")),
      b.name +
          ": position error (m, log scale) along the log of dead reckoning and of the ANN "
          "at every scan its networks never trained on, with the best of its networks' "
          "answers and of the sequence vote's (points); ANN beats DR in " +
          std::to_string(won) + " of " + std::to_string(compared) + " segments"));
}

// How much a hybrid used its network: measurements read (valid
// candidates), updates that injected proposals, particles injected,
// candidates proposed, settling and waking.
nlohmann::json NetworkUseJson(const HybridStats& hs) {
  return {{"measurements", hs.measurements},
          {"injections", hs.injections},
          {"injected_particles", hs.injected_particles},
          {"candidates_proposed", hs.hypotheses},
          {"settled_after_updates", hs.settled_after_updates},
          {"wakes", hs.wakes},
          {"min_settled_likelihood_ratio", hs.min_settled_likelihood_ratio}};
}

struct AnnEval {
  std::vector<double> position_m, heading_deg;
  std::vector<Pose2D> estimates;  // per test sample
};

AnnEval EvaluateNet(const nn::Network& net, const ScanNetCodec& codec, const Dataset& data,
                    const std::vector<size_t>& idx) {
  AnnEval e;
  for (size_t i : idx) {
    const ScanNetOutput o = codec.Predict(net, data.samples[i].ranges);
    const Pose2D est{o.x.value_or(kNaN), o.y.value_or(kNaN), o.theta.value_or(kNaN)};
    const Pose2D& t = data.samples[i].pose;
    e.estimates.push_back(est);
    e.position_m.push_back(std::hypot(est.x - t.x, est.y - t.y));
    e.heading_deg.push_back(HeadingErrorDeg(est.theta, t.theta));
  }
  return e;
}

nlohmann::json ErrJson(const AnnEval& e) {
  return {{"position_error_m", ToJson(Summarize(e.position_m))},
          {"heading_error_deg", ToJson(Summarize(e.heading_deg))}};
}

// Sorted values and their empirical CDF.
std::pair<std::vector<double>, std::vector<double>> Cdf(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  std::vector<double> f(v.size());
  for (size_t i = 0; i < v.size(); ++i) f[i] = static_cast<double>(i + 1) / v.size();
  return {v, f};
}

ExperimentResult RunReal(const ExperimentContext& ctx) {
  const auto t_start = std::chrono::steady_clock::now();
  ConfigReader cfg = ctx.Config();
  const std::string datasets_dir = cfg.Get("datasets_dir", "");
  // Comma-separated: shipped names (all, intel-lab, aces, mit-csail) or
  // corrected CARMEN logs (a building per file, named by its stem).
  const std::string dataset =
      cfg.Get("dataset", ctx.quick ? std::string("mit-csail") : std::string("all"));
  // A raw log with its own odometry and the pairing of its scans with the
  // corrected log's (both or neither; with a single 'dataset' log).
  const std::string raw_log = cfg.Get("raw_log", "");
  const std::string pairing = cfg.Get("pairing", "");
  const int max_scans = cfg.Get("max_scans", ctx.quick ? 120 : 0, 0, 10000000);
  const double resolution = cfg.Get("resolution", ctx.quick ? 0.1 : 0.05, 0.01, 1.0);
  const double map_max_range = cfg.Get("map_max_range", 20.0, 1.0, 200.0);
  const int segments = cfg.Get("segments", 10, 2, 1000);
  const int holdout_every = cfg.Get("holdout_every", 5, 2, 1000);
  const int holdout_offset = cfg.Get("holdout_offset", 2, 0, 999);
  const double net_max_range = cfg.Get("net_max_range", 20.0, 1.0, 200.0);
  const double sim_noise = cfg.Get("sim_noise_stddev", 0.03, 0.0, 1.0);
  const int sim_repeats = cfg.Get("sim_repeats", 3, 1, 100);
  const double sim_jitter = cfg.Get("sim_jitter_m", 0.1, 0.0, 2.0);
  // Extra simulated training poses drawn uniformly over the built map's free
  // cells with uniform headings (0: none, only the jittered training poses).
  const int sim_free_poses = cfg.Get("sim_free_poses", 0, 0, 10000000);
  // Least distance (m) from a free pose to an occupied or unknown cell of
  // the built map: keeps the poses where a robot can stand, not in the
  // specks of free space seen through doors and windows.
  const double sim_clearance = cfg.Get("sim_clearance_m", 0.3, 0.0, 5.0);
  // Responsible-region networks, the ANN that is scored against dead
  // reckoning: trained on "sim" (default: 'responsible_poses' scans
  // simulated at free-space poses of the built map), or "real" (the real
  // training scans); "off": not run.
  const std::string responsible_train =
      cfg.GetChoice("responsible_train", "sim", {"off", "real", "sim"});
  // Simulated poses drawn uniformly over the built map's free cells (with
  // sim_clearance_m) with uniform headings, for the sim-trained responsible
  // networks only.
  const int responsible_poses = cfg.Get("responsible_poses", ctx.quick ? 1500 : 30000, 1, 10000000);
  // The buildings they run on ("all", "auto" or comma-separated names or
  // logs). auto: the buildings with raw odometry to compare against
  // (mit-csail, a log given with raw_log) and every log given by its path.
  const std::string responsible_buildings = cfg.Get("responsible_buildings", "auto");
  // Probability of a random no-return per beam in their simulated scans
  // ([0, 1]). 0, not the log's no-return fraction: real no-returns are far
  // or glass-facing beams, not random ones, and random gaps break the walls
  // the wall direction is taken from.
  const double responsible_dropout = cfg.Get("responsible_dropout", 0.0, 0.0, 1.0);
  // Members of the ensemble (EstimateByEnsemble), [1, 16]: networks trained
  // with different seeds, so on different region splits, on the same scans.
  const int responsible_ensemble = cfg.Get("responsible_ensemble", ctx.quick ? 1 : 3, 1, 16);
  // The ensemble over the scan sequence (sequence_vote.h), scored beside it.
  SequenceVoteOptions seq_opt;
  seq_opt.max_speed_mps = cfg.Get("sequence_max_speed_mps", seq_opt.max_speed_mps, 1e-3, 100.0);
  seq_opt.slack_m = cfg.Get("sequence_slack_m", seq_opt.slack_m, 0.0, 100.0);
  // On a building with a raw log: the vote reads every raw scan from the
  // first to the last paired one (about 0.2 s apart, as the localizers do
  // with all_scans) and is scored at the paired ones; false: the paired
  // scans alone (about 1 s apart). Five scans a second pile up a wrong
  // place's evidence five times as fast, so the jump cost's default goes
  // from 0.5 to 1.5 per metre with it.
  const bool sequence_all_scans = cfg.Get("sequence_all_scans", true);
  seq_opt.jump_cost_per_m =
      cfg.Get("sequence_jump_cost_per_m", sequence_all_scans ? 1.5 : 0.5, 0.0, 100.0);
  seq_opt.memory = cfg.Get("sequence_memory", seq_opt.memory, 0.0, 1.0);
  seq_opt.per_member = cfg.Get("sequence_per_member", seq_opt.per_member, 1, 256);
  // Regions of the sequence vote's own ensemble (as many members, same
  // scans and options otherwise; 0: it votes among the responsible
  // networks above). Finer regions give finer answers to choose from, which
  // a choice along the sequence can use and a per-scan choice cannot.
  const int sequence_regions = cfg.Get("sequence_regions", ctx.quick ? 8 : 128, 0, 1024);
  // The sequence vote's check of its candidates (sequence_vote.h
  // CandidateCheck): "nets", range-profile networks (range_profile_nets.h)
  // trained on ray casts at sequence_check_positions free-space positions
  // of the built map; "map", the built map's own ray casts (a map at run
  // time: the bound of the check, not the ANN alone); "off". Either scores
  // the fraction of a scan's returns (every sequence_check_stride-th beam)
  // within sequence_check_tolerance_m of the predicted range; each
  // candidate is refined on it (sequence_refine_*) and the sequence_carry
  // best carried to the next scan.
  const std::string sequence_check =
      cfg.GetChoice("sequence_check", "nets", {"off", "nets", "map"});
  seq_opt.check_weight = cfg.Get("sequence_check_weight", 20.0, 0.0, 1000.0);
  seq_opt.refine_evaluations = cfg.Get("sequence_refine_evaluations", 48, 0, 100000);
  seq_opt.refine_step_m = cfg.Get("sequence_refine_step_m", seq_opt.refine_step_m, 1e-3, 10.0);
  seq_opt.refine_step_rad = cfg.Get("sequence_refine_step_rad", seq_opt.refine_step_rad, 1e-4, kPi);
  seq_opt.carry = cfg.Get("sequence_carry", sequence_check == "off" ? 0 : 8, 0, 100000);
  const double check_tolerance = cfg.Get("sequence_check_tolerance_m", 0.3, 0.01, 10.0);
  const int check_stride = cfg.Get("sequence_check_stride", 4, 1, 1000);
  const int profile_positions =
      cfg.Get("sequence_check_positions", ctx.quick ? 3000 : 100000, 1, 10000000);
  RangeProfileNetsOptions profile_opt;
  profile_opt.split.regions =
      cfg.Get("sequence_check_regions", ctx.quick ? 8 : 128, 1, kMaxRegions);
  profile_opt.bearings = cfg.Get("sequence_check_bearings", 72, 4, 3600);
  profile_opt.net.trainer.max_epochs =
      cfg.Get("sequence_check_epochs", ctx.quick ? 20 : 200, 1, 100000);
  {
    const int hidden = cfg.Get("sequence_check_hidden", ctx.quick ? 16 : 64, 1, 10000);
    profile_opt.net.hidden = {hidden, hidden};
  }
  // Their options: the 'responsible' section takes grid's keys (regions,
  // hidden, epochs, features, classifier_hidden, classifier_algorithm, ...;
  // see ReadNetsOptions). Defaults: 8 regions; wall-aligned features
  // (scan_net.h kWallAligned, for a laser of less than 360 degrees);
  // mini-batch Adam for the classifier and the region networks.
  ResponsibleNetsOptions resp_opt;
  {
    LaserOptions partial;
    partial.fov = kPi;
    ResponsibleNetsOptions d = DefaultGridNets(partial, ctx.quick, ctx.quick ? 4 : 8);
    d.features = ScanFeatures::kWallAligned;
    // Not standardised (the rarely seen bins at the window's edges would
    // get inverse deviations in the hundreds and dominate), FANN's uniform
    // +-0.1 initial weights, softmax steepness 1.
    d.standardize = false;
    d.classifier.hidden = {ctx.quick ? 32 : 256};
    d.region_net.hidden = {ctx.quick ? 16 : 64};
    d.classifier.init = d.region_net.init = nn::WeightInit::kUniform;
    d.classifier.output_steepness = 1.0f;
    for (nn::TrainerOptions* t : {&d.classifier.trainer, &d.region_net.trainer}) {
      t->algorithm = nn::Algorithm::kAdam;
      t->batch_size = 256;
      t->adam_learning_rate = 0.003f;
      t->max_epochs = ctx.quick ? 20 : 100;
    }
    resp_opt = ReadNetsOptions(cfg.Section("responsible"), d);
  }
  ScanNetOptions net_defaults;
  net_defaults.hidden = {40};
  net_defaults.trainer.max_epochs = ctx.quick ? 40 : 250;
  ConfigReader& net_section = cfg.Section("network");
  const ScanNetOptions net_opt =
      ReadScanNetOptions(net_section, net_defaults, ctx.seed, ctx.threads);
  // The localizers on the raw log (MCL, and the filter inside the hybrid).
  // Defaults differ from MclOptions' (AMCL's) where a real robot and a 5 ms
  // budget call for it:
  //  - mcl_particles 5000, mcl.min_particles 2000: KLD-sampling over 0.5 m x
  //    10 degree bins shrinks a tracking cloud to min_particles, and 100 are
  //    too few to resolve centimetres;
  //  - mcl.motion_alphas 0.2 each, in this model's variance form (std =
  //    sqrt(alpha1 rot^2 + alpha2 trans^2), AMCL's "diff-corrected" form),
  //    for odometry with a poor heading;
  //  - mcl.max_beams 60, mcl.resample_interval 1 (nav2's);
  //  - mcl.update_min_d 0, mcl.update_min_a_deg 0: filter every scan (AMCL's
  //    0.2 m / 30 degree gates only save CPU).
  // sigma_hit, z_hit, z_rand and kld_bin_xy keep AMCL's values.
  const int mcl_particles = cfg.Get("mcl_particles", 5000, 10, 1000000);
  ConfigReader& mcl_section = cfg.Section("mcl");
  MclOptions mcl_opt;
  mcl_opt.min_particles = mcl_section.Get("min_particles", 2000, 1, 1000000);
  mcl_opt.sensor.max_beams = mcl_section.Get("max_beams", 60, 1, 100000);
  mcl_opt.sensor.sigma_hit = mcl_section.Get("sigma_hit", mcl_opt.sensor.sigma_hit, 1e-3, 10.0);
  mcl_opt.sensor.z_hit = mcl_section.Get("z_hit", mcl_opt.sensor.z_hit, 1e-6, 1.0);
  mcl_opt.sensor.z_rand = mcl_section.Get("z_rand", mcl_opt.sensor.z_rand, 0.0, 1.0);
  mcl_opt.update_min_d = mcl_section.Get("update_min_d", 0.0, 0.0, 100.0);
  mcl_opt.update_min_a = DegToRad(mcl_section.Get("update_min_a_deg", 0.0, 0.0, 360.0));
  mcl_opt.resample_interval = mcl_section.Get("resample_interval", 1, 1, 1000);
  mcl_opt.kld_bin_xy = mcl_section.Get("kld_bin_xy", mcl_opt.kld_bin_xy, 1e-3, 100.0);
  {
    const std::vector<double> a =
        mcl_section.Get("motion_alphas", std::vector<double>{0.2, 0.2, 0.2, 0.2});
    Require(a.size() == 4, mcl_section.Where("motion_alphas") +
                               "'mcl.motion_alphas' must be 4 numbers (alpha1..alpha4)");
    mcl_opt.motion = {a[0], a[1], a[2], a[3]};
  }
  // Readings at or beyond this range (m) are no returns for the localizers:
  // the map holds only what the mapper saw within 'map_max_range', so a
  // longer beam may end at a wall that is not in the map. Default:
  // map_max_range.
  const double loc_max_range = mcl_section.Get("laser_max_range", map_max_range, 1.0, 200.0);
  // Run the CSAIL localizers on every raw scan from the first to the last
  // paired one (about 0.2 s apart, as MRPT's anchor did; false: only on the
  // paired scans, about 1 s apart: 5.1-5.6 cm). Scores are taken at the
  // paired scans (the reference poses) either way.
  const bool all_scans = cfg.Get("all_scans", true);
  const int global_particles = cfg.Get("global_particles", ctx.quick ? 5000 : 20000, 10, 10000000);
  const int hybrid_particles = cfg.Get("hybrid_particles", 2000, 10, 1000000);
  // The network the EKF and hybrid on the raw log read: "global" (the
  // sim-trained global network), "ensemble" (the responsible networks'
  // ensemble, its EnsembleHypotheses as the hybrid's candidates; needs them
  // trained on that building) or "auto" (the ensemble when it is trained
  // there, else the global network). The global network's single candidate
  // per scan rarely passes the hybrid's min_source_confidence on real scans;
  // the ensemble's do, and the hybrid settles (hybrid_settle_updates) so
  // that its confident wrong candidates do not pull a tracking filter off.
  const std::string localizer_network_key =
      cfg.GetChoice("localizer_network", "auto", {"auto", "global", "ensemble"});
  // The hybrid stops asking its network once its filter has been sure of
  // itself (confidence >= 0.9) for this many updates in a row (0: never;
  // HybridOptions::settle_updates): the network finds the robot, the map
  // keeps it.
  const int hybrid_settle_updates = cfg.Get("hybrid_settle_updates", 20, 0, 100000);
  // A settled hybrid wakes and asks its network again when the per-beam
  // likelihood's fast average stays below this fraction of the slow one
  // (HybridOptions::wake_likelihood_ratio; 0: never), for kidnap recovery.
  const double hybrid_wake_ratio =
      cfg.Get("hybrid_wake_likelihood_ratio", HybridOptions().wake_likelihood_ratio, 0.0, 1.0);
  cfg.Finish();
  Require(global_particles >= mcl_opt.min_particles && mcl_particles >= mcl_opt.min_particles,
          cfg.Where("global_particles") +
              "'global_particles' and 'mcl_particles' must be >= 'mcl.min_particles' (" +
              std::to_string(mcl_opt.min_particles) + ")");
  Require(holdout_offset < holdout_every,
          cfg.Where("holdout_offset") + "'holdout_offset' must be < 'holdout_every'");

  ExperimentResult r;
  r.config_used = cfg.Effective();
  // The buildings: shipped names through the datasets folder, other
  // entries as corrected logs.
  std::filesystem::path root;
  std::vector<BuildingSource> sources;
  {
    const auto& shipped = ShippedBuildings();
    std::vector<std::string> entries;
    std::stringstream ss(dataset);
    for (std::string n; std::getline(ss, n, ',');) {
      if (n == "all") {
        entries.insert(entries.end(), shipped.begin(), shipped.end());
      } else if (!n.empty()) {
        entries.push_back(n);
      }
    }
    Require(!entries.empty(), cfg.Where("dataset") + "'dataset' names no building");
    for (const std::string& n : entries) {
      if (std::find(shipped.begin(), shipped.end(), n) != shipped.end()) {
        if (root.empty()) root = io::FindDatasetsDirectory(datasets_dir);
        sources.push_back(ShippedBuilding(root, n));
        continue;
      }
      Require(std::filesystem::is_regular_file(n),
              cfg.Where("dataset") + "'dataset': '" + n +
                  "' is neither a shipped building (all, intel-lab, aces, mit-csail) nor a "
                  "CARMEN log file");
      BuildingSource src;
      src.name = LogStem(n);
      src.log = n;
      src.seed_index = shipped.size() + sources.size();
      sources.push_back(src);
    }
    Require(raw_log.empty() == pairing.empty(),
            cfg.Where(raw_log.empty() ? "pairing" : "raw_log") +
                "'raw_log' and 'pairing' go together (a raw log and the pairing of its scans)");
    if (!raw_log.empty()) {
      Require(sources.size() == 1 && sources[0].raw.empty(),
              cfg.Where("raw_log") + "'raw_log': needs a single 'dataset' log without its own");
      sources[0].raw = raw_log;
      sources[0].pairing = pairing;
    }
    int with_raw = 0;
    for (size_t i = 0; i < sources.size(); ++i) {
      with_raw += sources[i].raw.empty() ? 0 : 1;
      for (size_t k = 0; k < i; ++k) {
        Require(sources[k].name != sources[i].name,
                cfg.Where("dataset") + "'dataset': two buildings named '" + sources[i].name + "'");
      }
    }
    Require(with_raw <= 1,
            cfg.Where("dataset") + "'dataset': at most one building with raw odometry per run");
  }
  std::vector<bool> responsible_here(sources.size());
  {
    std::vector<std::string> resp;
    std::stringstream ss(responsible_buildings);
    for (std::string n; std::getline(ss, n, ',');) {
      if (!n.empty()) resp.push_back(n);
    }
    for (const std::string& n : resp) {
      bool known = n == "all" || n == "auto";
      for (size_t i = 0; i < sources.size(); ++i) {
        const bool here =
            n == "all" ||
            (n == "auto" && (!sources[i].raw.empty() || sources[i].seed_index >= 3)) ||
            n == sources[i].name || n == sources[i].log.string();
        responsible_here[i] = responsible_here[i] || here;
        known = known || here;
      }
      std::string valid;
      for (const BuildingSource& b : sources) valid += ", " + b.name;
      Require(known, cfg.Where("responsible_buildings") + "'responsible_buildings': '" + n +
                         "' is not a building of 'dataset' (valid: all, auto" + valid + ")");
    }
  }
  bool ensemble_on_raw = false;
  for (size_t i = 0; i < sources.size(); ++i) {
    ensemble_on_raw = ensemble_on_raw || (responsible_train != "off" && responsible_here[i] &&
                                          !sources[i].raw.empty());
  }
  const std::string localizer_network = localizer_network_key == "auto"
                                            ? (ensemble_on_raw ? "ensemble" : "global")
                                            : localizer_network_key;
  Require(localizer_network != "ensemble" || ensemble_on_raw,
          cfg.Where("localizer_network") +
              "'localizer_network': ensemble needs the responsible networks trained on the "
              "building with raw odometry ('responsible_train' not off, that building in "
              "'responsible_buildings')");
  if (!root.empty()) r.metrics["datasets_dir"] = root.string();
  std::vector<std::pair<std::string, std::vector<double>>> cdf_x, cdf_f;
  io::Figure cdf_fig;
  cdf_fig.title = "ANN position error on held-out real segments";
  cdf_fig.x_label = "position error (m)";
  cdf_fig.y_label = "fraction of test scans";
  cdf_fig.log_x = true;
  cdf_fig.key = "bottom right";

  for (size_t bi = 0; bi < sources.size(); ++bi) {
    const std::string& name = sources[bi].name;
    // Seeds follow the building, not its place in 'dataset': a building
    // gets the same numbers alone as with the others.
    const uint64_t bs = sources[bi].seed_index;
    log::Infof("real: %s: loading", name.c_str());
    const Building b = LoadBuilding(sources[bi], static_cast<size_t>(max_scans));
    nlohmann::json& bm = r.metrics["buildings"][name];
    bm["scans"] = b.scans.size();
    bm["skipped_log_lines"] = b.skipped_lines;
    if (b.skipped_lines > 0) {
      r.notes.push_back(name + ": the reader skipped " + std::to_string(b.skipped_lines) +
                        " malformed line(s) of the corrected log (first: " + b.first_error + ")");
    }
    // 1. The map at the reference poses.
    KnownPoseMapperOptions mo;
    mo.resolution = resolution;
    mo.max_range = map_max_range;
    const KnownPoseMap map = BuildKnownPoseMap(b.scans, mo);
    io::WriteMapServer(ctx.Path(name + "_map.yaml").string(), map.grid);
    io::WritePng(ctx.Path(name + "_map.png").string(),
                 io::RenderMapWithTrajectory(map.grid, Trajectory(b.scans)));
    r.figures.push_back({name + "_map.png",
                         name + ": occupancy map built at the corrected poses (" +
                             std::to_string(resolution).substr(0, 4) +
                             " m cells, black occupied, grey unknown) with the trajectory (green)",
                         true});
    bm["map"] = {{"width", map.grid.width()},
                 {"height", map.grid.height()},
                 {"resolution_m", resolution},
                 {"occupied_cells", map.grid.CountState(CellState::kOccupied)},
                 {"free_cells", map.grid.CountState(CellState::kFree)}};

    // 2. ANN on real scans, held-out segments.
    const LaserScan& geom = b.scans.front().scan;
    size_t no_return = 0, total = 0;
    for (const PosedScan& s : b.scans) {
      for (float v : s.scan.ranges) no_return += v >= s.scan.max_range ? 1 : 0;
      total += s.scan.size();
    }
    const double dropout = total ? static_cast<double>(no_return) / total : 0.0;
    LaserOptions net_laser = LaserForScan(geom, sim_noise, dropout);
    net_laser.max_range = net_max_range;
    const Dataset real = RealDataset(b, net_laser, map.grid);
    const SegmentSplitResult split =
        SegmentSplit(real.size(), std::min<int>(segments, static_cast<int>(real.size())),
                     holdout_every, holdout_offset);
    Require(!split.train.empty() && !split.test.empty(),
            "real: " + name + ": too few scans for the segment split");
    bm["train_scans"] = split.train.size();
    bm["test_scans"] = split.test.size();
    TargetSpec targets;
    targets.x = targets.y = true;
    targets.heading = HeadingEncoding::kSinCos;
    const ScanNetCodec codec = ScanNetCodec::ForDataset(real.meta, targets);
    const nn::TrainData train = BuildTrainData(real, codec, split.train);
    const nn::TrainData test = BuildTrainData(real, codec, split.test);
    ScanNetOptions opt = net_opt;
    opt.seed = DeriveSeed(ctx.seed, 10 + bs);
    const TrainedScanNet real_net = TrainScanNetwork(opt, train, &test, name + " real");
    const AnnEval real_eval = EvaluateNet(real_net.network, codec, real, split.test);
    bm["ann_real"] = ErrJson(real_eval);
    bm["ann_real"]["training_time_s"] = real_net.training_time_s;
    // On its own training scans: tells underfitting from failing to
    // generalise to the held-out places.
    bm["ann_real"]["train_position_error_m"] =
        ToJson(Summarize(EvaluateNet(real_net.network, codec, real, split.train).position_m));
    bm["ann_real"]["epochs"] = real_net.epochs;
    bm["ann_real"]["best_epoch"] = real_net.best_epoch;

    // 3. Simulation to reality: scans simulated in the built map at the
    // training poses (jittered, repeated), tested on the real test scans.
    WorldSpec sim_world;
    sim_world.source = name + " (built map)";
    sim_world.world.name = name;
    sim_world.world.grid = map.grid;
    sim_world.laser = LaserForScan(geom, sim_noise, dropout);
    sim_world.laser.max_range = std::min(geom.max_range, map_max_range * 4);
    Rng jitter_rng(DeriveSeed(ctx.seed, 100 + bs));
    std::vector<Pose2D> sim_poses;
    for (int rep = 0; rep < sim_repeats; ++rep) {
      for (size_t i : split.train) {
        Pose2D p = real.samples[i].pose;
        if (rep > 0) {
          p.x += Uniform(jitter_rng, -sim_jitter, sim_jitter);
          p.y += Uniform(jitter_rng, -sim_jitter, sim_jitter);
        }
        sim_poses.push_back(p);
      }
    }
    std::vector<CellIndex> free;
    if (sim_free_poses > 0 ||
        (responsible_here[bi] && (responsible_train == "sim" || sequence_check == "nets"))) {
      free = FreeCells(map.grid, sim_clearance);
      Require(!free.empty(), "real: " + name + ": the built map has no free cell with " +
                                 std::to_string(sim_clearance) + " m clearance");
      bm["sim_free_area_m2"] =
          static_cast<double>(free.size()) * map.grid.resolution() * map.grid.resolution();
    }
    // 'count' poses uniformly over the free cells, uniform headings.
    const auto free_poses = [&](int count, Rng& rng, std::vector<Pose2D>& poses) {
      SampleFreePoses(map.grid, free, count, rng, poses);
    };
    free_poses(sim_free_poses, jitter_rng, sim_poses);
    const Dataset sim_data = ScanPoses(sim_world, sim_poses, true, DeriveSeed(ctx.seed, 200 + bs));
    std::optional<PoseErrors> resp_eval;
    // The trained ensemble (empty when not run here) and its measurement
    // noise for the localizers (median errors on the real training scans).
    std::vector<ResponsibleNets> members;
    double resp_stddev_xy = 0.0, resp_stddev_theta = 0.0;
    // At every real scan of the log (NaN where the networks trained on it):
    // the ensemble's position error, and the least error of any answer its
    // networks give (every member's every region network), which bounds
    // what any choice among their answers could reach.
    std::vector<double> resp_all_err, resp_best_err, resp_sim_err, resp_seq_err, resp_seq_best_err;
    if (responsible_train != "off" && responsible_here[bi]) {
      Dataset rtrain = real, rtest = real;
      rtrain.samples.clear();
      rtest.samples.clear();
      for (size_t i : split.train) rtrain.samples.push_back(real.samples[i]);
      for (size_t i : split.test) rtest.samples.push_back(real.samples[i]);
      ResponsibleNetsOptions ro = resp_opt;
      ro.seed = DeriveSeed(ctx.seed, 400 + bs);
      ro.threads = ctx.threads;
      Dataset resp_sim;
      if (responsible_train == "sim") {
        // Free-space poses only (not the training trajectory's scans).
        std::vector<Pose2D> poses;
        Rng pose_rng(DeriveSeed(ctx.seed, 500 + bs));
        free_poses(responsible_poses, pose_rng, poses);
        WorldSpec resp_world = sim_world;
        resp_world.laser.dropout_probability = responsible_dropout;
        resp_sim = ScanPoses(resp_world, poses, true, DeriveSeed(ctx.seed, 600 + bs));
        // The networks read ranges up to net_max_range, as the real-trained
        // ones: farther readings count as no returns (the wall direction
        // and the ring ignore them).
        resp_sim.meta.laser.max_range = net_max_range;
      }
      // Member m's seed: DeriveSeed(ro.seed, seed_base + m); 'regions' > 0
      // overrides the split's.
      const auto train_members = [&](int regions, uint64_t seed_base) {
        return TrainEnsemble(responsible_train == "sim" ? resp_sim : rtrain, ro,
                             responsible_ensemble, regions, seed_base, ctx.threads);
      };
      const auto seconds_since = [](std::chrono::steady_clock::time_point t0) {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      };
      const auto t_resp = std::chrono::steady_clock::now();
      members = train_members(0, 0);
      const double resp_train_s = seconds_since(t_resp);
      // The sequence vote's ensemble: the members above, or as many trained
      // on the same scans with sequence_regions regions (seeds derived
      // apart from theirs).
      std::vector<ResponsibleNets> seq_trained;
      double seq_train_s = 0.0;
      double profile_train_s = 0.0;  // the range-profile networks' (sequence_check nets)
      if (sequence_regions > 0 && sequence_regions != members[0].regions()) {
        const auto t_seq = std::chrono::steady_clock::now();
        seq_trained = train_members(sequence_regions, 1000);
        seq_train_s = seconds_since(t_seq);
      }
      const std::span<const ResponsibleNets> seq_members =
          seq_trained.empty() ? std::span<const ResponsibleNets>(members) : seq_trained;
      // The ensemble's errors (EstimateByEnsemble) on a dataset, and the
      // members' own.
      const auto ensemble_errors = [&](const Dataset& d) {
        PoseErrors e;
        for (const Sample& smp : d.samples) {
          const EnsembleEstimate est = EstimateByEnsemble(members, smp.ranges);
          e.position_m.push_back(Distance(est.pose, smp.pose));
          e.heading_deg.push_back(HeadingErrorDeg(est.pose.theta, smp.pose.theta));
        }
        return e;
      };
      std::vector<double> member_median, member_accuracy;
      double mean_accuracy = 0.0;
      for (const ResponsibleNets& m : members) {
        const PoseErrors me = EvaluateNets(m, rtest);
        member_median.push_back(Median(me.position_m));
        member_accuracy.push_back(me.region_accuracy);
        mean_accuracy += me.region_accuracy / static_cast<double>(members.size());
      }
      resp_all_err.assign(real.samples.size(), kNaN);
      resp_best_err.assign(real.samples.size(), kNaN);
      resp_seq_best_err.assign(real.samples.size(), kNaN);
      resp_sim_err.assign(real.samples.size(), kNaN);
      std::vector<bool> unseen(real.samples.size(), responsible_train == "sim");
      for (size_t i : split.test) unseen[i] = true;
      // The ensemble's answer at every real scan, once: the unseen ones give
      // the segment table, the test and training scans its errors below.
      std::vector<Pose2D> ensemble_pose(real.samples.size());
      for (size_t i = 0; i < real.samples.size(); ++i) {
        const Sample& smp = real.samples[i];
        ensemble_pose[i] = EstimateByEnsemble(members, smp.ranges).pose;
        if (!unseen[i]) continue;
        resp_all_err[i] = Distance(ensemble_pose[i], smp.pose);
        // The least error of any answer of an ensemble's region networks.
        const auto best_answer = [&](std::span<const ResponsibleNets> ensemble) {
          double best = std::numeric_limits<double>::infinity();
          for (const ResponsibleNets& m : ensemble) {
            for (int k = 0; k < m.regions(); ++k) {
              best = std::min(best, Distance(m.RegionEstimate(k, smp.ranges), smp.pose));
            }
          }
          return best;
        };
        resp_best_err[i] = best_answer(members);
        resp_seq_best_err[i] = seq_trained.empty() ? resp_best_err[i] : best_answer(seq_trained);
      }
      // The sequence vote along every run of consecutive unseen scans.
      resp_seq_err.assign(real.samples.size(), kNaN);
      std::vector<double> seq_update_us;  // wall time of each Update
      int seq_time_reversals = 0;
      {
        // The candidate check: the range-profile networks (trained here on
        // ray casts in the built map, which they alone carry into the
        // vote), or the map itself (the diagnostic bound).
        const RayCaster check_caster(map.grid);
        CandidateCheck check;
        std::optional<RangeProfileNets> profile_nets;
        if (sequence_check == "nets") {
          const auto t_prof = std::chrono::steady_clock::now();
          RangeProfileNetsOptions po = profile_opt;
          po.seed = DeriveSeed(ctx.seed, 2000 + bs);
          po.threads = ctx.threads;
          Rng prof_rng(DeriveSeed(ctx.seed, 2100 + bs));
          std::vector<Pose2D> poses;
          free_poses(profile_positions, prof_rng, poses);
          std::vector<Eigen::Vector2d> positions;
          for (const Pose2D& p : poses) positions.push_back(p.translation());
          profile_nets =
              TrainRangeProfilesInMap(map.grid, positions, po, net_max_range, ctx.threads);
          profile_train_s = seconds_since(t_prof);
          check = ProfileCheck(*profile_nets, real.meta.laser, check_tolerance, check_stride);
        } else if (sequence_check == "map") {
          check =
              MapCheck(check_caster, real.meta.laser, check_tolerance, check_stride, net_max_range);
        }
        // The scans the vote reads: every raw scan (CSAIL with
        // sequence_all_scans; a raw scan counts as unseen when the next
        // paired scan is), else the paired ones. 'paired' is the scan's index
        // in real.samples, -1 between them.
        struct VoteScan {
          std::span<const float> ranges;
          double time;
          int paired;
          bool unseen;
        };
        std::vector<VoteScan> vote_scans;
        if (sequence_all_scans && !b.all_raw_scans.empty()) {
          size_t next = 0;
          for (size_t ri = 0; ri < b.all_raw_scans.size() && next < real.samples.size(); ++ri) {
            const LaserScan& raw = b.all_raw_scans[ri];
            if (static_cast<int>(raw.ranges.size()) != real.meta.laser.beams) {
              throw InputError(b.name + ": raw scan " + std::to_string(b.all_raw_first + ri) +
                               " (" + b.raw_name + ", from 0) has " +
                               std::to_string(raw.ranges.size()) + " ranges, the paired ones " +
                               std::to_string(real.meta.laser.beams));
            }
            const bool is_paired = b.all_raw_truth[ri].has_value();
            vote_scans.push_back({raw.ranges, b.all_raw_times[ri],
                                  is_paired ? static_cast<int>(next) : -1, unseen[next]});
            next += is_paired;
          }
        } else {
          for (size_t i = 0; i < real.samples.size(); ++i) {
            vote_scans.push_back({real.samples[i].ranges, b.times[i], static_cast<int>(i),
                                  static_cast<bool>(unseen[i])});
          }
        }
        SequenceVote vote(seq_members, seq_opt, check);
        std::vector<SequenceScan> seq_scans;
        for (const VoteScan& vs : vote_scans) seq_scans.push_back({vs.ranges, vs.time, vs.unseen});
        const SequenceVoteTrace trace = RunSequenceVote(vote, seq_scans);
        for (size_t v = 0; v < vote_scans.size(); ++v) {
          if (vote_scans[v].paired < 0 || !trace.answers[v]) continue;
          const size_t i = static_cast<size_t>(vote_scans[v].paired);
          resp_seq_err[i] = Distance(*trace.answers[v], real.samples[i].pose);
        }
        seq_update_us = trace.update_us;
        const int time_reversals = trace.time_reversals;
        seq_time_reversals = time_reversals;
      }
      const auto errors_at = [&](const std::vector<size_t>& indices) {
        PoseErrors e;
        for (size_t i : indices) {
          const Pose2D& truth = real.samples[i].pose;
          e.position_m.push_back(Distance(ensemble_pose[i], truth));
          e.heading_deg.push_back(HeadingErrorDeg(ensemble_pose[i].theta, truth.theta));
        }
        return e;
      };
      PoseErrors te = errors_at(split.test);
      te.region_accuracy = mean_accuracy;
      const PoseErrors tr = errors_at(split.train);
      resp_stddev_xy = std::max(0.3, Median(tr.position_m));
      resp_stddev_theta = DegToRad(std::max(5.0, Median(tr.heading_deg)));
      resp_eval = te;
      bm["ann_responsible"] = {
          {"regions", members[0].regions()},
          {"ensemble", responsible_ensemble},
          {"trained_on", responsible_train},
          {"features", std::string(ScanFeaturesName(resp_opt.features))},
          {"train_scans", responsible_train == "sim" ? resp_sim.size() : rtrain.size()},
          {"training_time_s", resp_train_s},
          {"position_error_m", ToJson(Summarize(te.position_m))},
          {"heading_error_deg", ToJson(Summarize(te.heading_deg))},
          {"region_accuracy", mean_accuracy},
          {"member_position_error_median_m", member_median},
          {"member_region_accuracy", member_accuracy},
          {"train_position_error_m", ToJson(Summarize(tr.position_m))}};
      double seq_median = kNaN;
      {
        std::vector<double> best;
        for (size_t i : split.test) best.push_back(resp_best_err[i]);
        bm["ann_responsible"]["best_answer_position_error_m"] = ToJson(Summarize(best));
        std::vector<double> seq;
        for (size_t i : split.test) seq.push_back(resp_seq_err[i]);
        bm["ann_responsible"]["sequence_position_error_m"] = ToJson(Summarize(seq));
        if (!seq.empty()) seq_median = Median(seq);
        std::vector<double> seq_best;
        for (size_t i : split.test) seq_best.push_back(resp_seq_best_err[i]);
        bm["ann_responsible"]["sequence_best_answer_position_error_m"] =
            ToJson(Summarize(seq_best));
        bm["ann_responsible"]["sequence_regions"] = seq_members[0].regions();
        bm["ann_responsible"]["sequence_training_time_s"] = seq_train_s;
        bm["ann_responsible"]["sequence_check"] = sequence_check;
        if (sequence_check == "nets") {
          bm["ann_responsible"]["sequence_check_training_time_s"] = profile_train_s;
        }
        bm["ann_responsible"]["sequence_update_us_median"] = Median(seq_update_us);
        bm["ann_responsible"]["sequence_scans"] = seq_update_us.size();
        // Scans stamped before the one the vote read last (read with dt 0).
        bm["ann_responsible"]["sequence_time_reversals"] = seq_time_reversals;
      }
      if (responsible_train == "sim") {
        // Fresh simulated scans at the real test poses: what the networks
        // would reach if the real scans looked like the simulated ones. The
        // laser of their training (no random dropouts unless
        // responsible_dropout): the sim-to-real step's laser drops the log's
        // no-return fraction at random, which these networks never saw.
        std::vector<Pose2D> test_poses;
        for (const Sample& smp : rtest.samples) test_poses.push_back(smp.pose);
        WorldSpec test_world = sim_world;
        test_world.laser.dropout_probability = responsible_dropout;
        const Dataset sim_test = ScanPoses(test_world, test_poses, true, DeriveSeed(ctx.seed, 450));
        double sim_accuracy = 0.0;
        for (const ResponsibleNets& m : members) {
          sim_accuracy += EvaluateNets(m, sim_test).region_accuracy / members.size();
        }
        bm["ann_responsible"]["sim_test_position_error_m"] =
            ToJson(Summarize(ensemble_errors(sim_test).position_m));
        bm["ann_responsible"]["sim_test_region_accuracy"] = sim_accuracy;
        // The same at every pose of the log (the segment table's
        // 'ANN, simulated scans').
        std::vector<Pose2D> all_poses;
        for (const Sample& smp : real.samples) all_poses.push_back(smp.pose);
        const Dataset sim_all = ScanPoses(test_world, all_poses, true, DeriveSeed(ctx.seed, 451));
        for (size_t i = 0; i < real.samples.size(); ++i) {
          resp_sim_err[i] = Distance(EstimateByEnsemble(members, sim_all.samples[i].ranges).pose,
                                     real.samples[i].pose);
        }
      }
      log::Infof(
          "real: %s: responsible nets (%d x %d regions, %s-trained): median %.2f m, mean region "
          "accuracy %.3f on the real test scans; sequence vote (%d x %d regions): median %.2f m, "
          "%.0f us/scan",
          name.c_str(), responsible_ensemble, members[0].regions(), responsible_train.c_str(),
          Summarize(te.position_m).median, mean_accuracy, responsible_ensemble,
          seq_members[0].regions(), seq_median, Median(seq_update_us));
    }

    const nn::TrainData sim_train = BuildTrainData(sim_data, codec);
    opt.seed = DeriveSeed(ctx.seed, 300 + bs);
    const TrainedScanNet sim_net = TrainScanNetwork(opt, sim_train, &test, name + " sim");
    const AnnEval sim_eval = EvaluateNet(sim_net.network, codec, real, split.test);
    bm["ann_sim"] = ErrJson(sim_eval);
    bm["ann_sim"]["train_scans"] = sim_data.size();
    bm["sim_to_real_gap_median_m"] = Median(sim_eval.position_m) - Median(real_eval.position_m);
    bm["laser"] = {
        {"beams", geom.size()}, {"no_return_fraction", dropout}, {"no_return_m", geom.max_range}};
    {
      for (const auto& [label, eval] : {std::pair<std::string, const AnnEval*>{"real", &real_eval},
                                        std::pair<std::string, const AnnEval*>{"sim", &sim_eval}}) {
        auto [x, f] = Cdf(eval->position_m);
        const std::string cx = cdf_fig.AddColumn(name + "_" + label + "_err", x);
        const std::string cf = cdf_fig.AddColumn(name + "_" + label + "_cdf", f);
        io::Series series;
        series.x = cx;
        series.y = cf;
        series.title = name + " " + label + "-trained";
        series.style = io::SeriesStyle::kSteps;
        cdf_fig.series.push_back(series);
      }
      if (resp_eval) {
        auto [x, f] = Cdf(resp_eval->position_m);
        io::Series series;
        series.x = cdf_fig.AddColumn(name + "_responsible_err", x);
        series.y = cdf_fig.AddColumn(name + "_responsible_cdf", f);
        series.title = name + " responsible (" + responsible_train + "-trained)";
        series.style = io::SeriesStyle::kSteps;
        cdf_fig.series.push_back(series);
      }
    }

    if (b.raw_odometry.empty()) {
      bm["dead_reckoning"] = nullptr;
      r.notes.push_back(name +
                        ": the log's ODOM/FLASER poses are SLAM-corrected (PROVENANCE.md), no "
                        "raw odometry, so no dead-reckoning comparison.");
      continue;
    }
    // 4. Dead reckoning from the first reference pose, at the test scans.
    std::vector<double> dr_err;
    const Pose2D start = b.scans.front().robot_pose;
    const Pose2D odo0 = b.raw_odometry.front();
    std::vector<Pose2D> dr_pose(b.scans.size());
    for (size_t i = 0; i < b.scans.size(); ++i) {
      dr_pose[i] = start * (odo0.inverse() * b.raw_odometry[i]);
    }
    for (size_t i : split.test) dr_err.push_back(Distance(dr_pose[i], b.scans[i].robot_pose));
    bm["dead_reckoning"] = {{"position_error_m", ToJson(Summarize(dr_err))}};
    bm["ann_real_minus_dr_median_m"] = Median(real_eval.position_m) - Median(dr_err);
    if (resp_eval) {
      bm["ann_responsible_minus_dr_median_m"] = Median(resp_eval->position_m) - Median(dr_err);
      SegmentComparison(b, dr_pose, resp_all_err, resp_best_err, resp_sim_err, resp_seq_err,
                        resp_seq_best_err, segments, holdout_every, holdout_offset, ctx, bm, r);
    }

    // 5. Baselines on the raw odometry at the reference scans.
    const std::vector<LaserScan>& rec_scans = all_scans ? b.all_raw_scans : b.raw_scans;
    const std::vector<Pose2D>& rec_odo = all_scans ? b.all_raw_odometry : b.raw_odometry;
    std::vector<LocalizeRecord> recs(rec_scans.size());
    for (size_t i = 0; i < recs.size(); ++i) {
      recs[i].time = all_scans ? b.all_raw_times[i] : b.times[i];
      recs[i].odometry = {rec_odo[i > 0 ? i - 1 : 0], rec_odo[i]};
      recs[i].odometry_pose = rec_odo[i];
      recs[i].scan = ClipScan(rec_scans[i], loc_max_range);
      recs[i].truth = all_scans ? b.all_raw_truth[i] : std::optional(b.scans[i].robot_pose);
    }
    const LaserOptions loc_laser = LaserForScan(recs.front().scan, 0.03, 0.0);
    NetworkPoseSourceOptions so;
    so.stddev_x = so.stddev_y = std::max(0.3, Median(sim_eval.position_m));
    so.stddev_theta = DegToRad(std::max(5.0, Median(sim_eval.heading_deg)));
    NetworkPoseSource global_source({NetworkPart{&sim_net.network, codec}}, so);
    std::optional<ResponsibleEnsembleSource> ensemble_source;
    if (localizer_network == "ensemble") {
      ensemble_source.emplace(members, resp_stddev_xy, resp_stddev_theta);
    }
    PoseMeasurementSource& source =
        ensemble_source ? static_cast<PoseMeasurementSource&>(*ensemble_source) : global_source;
    LocalizerOptions lo;
    lo.mcl = mcl_opt;
    // The hybrid's filter keeps its own resampling interval and seed.
    lo.hybrid.mcl.motion = mcl_opt.motion;
    lo.hybrid.mcl.sensor = mcl_opt.sensor;
    lo.hybrid.mcl.min_particles = std::min(mcl_opt.min_particles, hybrid_particles);
    lo.hybrid.mcl.update_min_d = mcl_opt.update_min_d;
    lo.hybrid.mcl.update_min_a = mcl_opt.update_min_a;
    lo.hybrid.mcl.kld_bin_xy = mcl_opt.kld_bin_xy;
    lo.mcl.max_particles = mcl_particles;
    lo.mcl.global_particles = global_particles;
    lo.hybrid.mcl.max_particles = hybrid_particles;
    lo.hybrid.mcl.global_particles = global_particles;
    lo.hybrid.settle_updates = hybrid_settle_updates;
    lo.hybrid.wake_likelihood_ratio = hybrid_wake_ratio;
    auto dmap = std::make_shared<const DistanceMap>(map.grid, lo.mcl.sensor.max_distance);
    nlohmann::json& cm = r.metrics["csail"];
    cm["localizer_network"] = ensemble_source ? "ensemble" : "global";
    io::Figure err_fig;
    err_fig.title = "MIT CSAIL: position error at the reference scans";
    err_fig.x_label = "time (s)";
    err_fig.y_label = "position error (m)";
    err_fig.log_y = true;
    err_fig.key = "bottom right outside";
    err_fig.width = 1000;
    const std::string tcol = err_fig.AddColumn("time_s", b.times);
    LocalizeScoring scoring;
    const std::vector<std::pair<std::string, bool>> runs = {
        {"dr", false}, {"mcl", false}, {"ekf", false},  {"hybrid", false},
        {"mcl", true}, {"ekf", true},  {"hybrid", true}};
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    cov.diagonal() << 0.1 * 0.1, 0.1 * 0.1, DegToRad(5.0) * DegToRad(5.0);
    for (size_t k = 0; k < runs.size(); ++k) {
      const auto& [method, global] = runs[k];
      const std::string key = method + (global ? "_global" : "_tracking");
      std::unique_ptr<Localizer> loc =
          MakeMethod(method, map.grid, loc_laser, lo, DeriveSeed(ctx.seed, 500 + k), &source, dmap);
      if (global) {
        loc->ResetGlobal();
      } else {
        loc->Reset(start, cov);
      }
      const LocalizeTrace trace = RunLocalizer(*loc, recs);
      const LocalizeScore score = ScoreTrace(trace, recs, scoring);
      cm[key] = ScoreJson(score, trace);
      // How much the hybrid used its network: measurements read (valid
      // candidates), updates that injected proposals, candidates proposed.
      // With no injection at all it ran as plain MCL at its particle budget.
      if (const auto* h = dynamic_cast<const HybridLocalizer*>(loc.get())) {
        cm[key]["network_use"] = NetworkUseJson(h->hybrid_stats());
      }
      log::Infof("real: csail %s: median %.3f m, p95 %.3f m, %.0f us/scan", key.c_str(),
                 score.position.median, score.position.p95, score.update_us_median);
      std::vector<double> e = score.position_error_m;
      for (double& v : e) v = std::isfinite(v) ? std::max(v, 1e-3) : kNaN;
      io::Series series;
      series.x = tcol;
      series.y = err_fig.AddColumn(key, e);
      series.title = key;
      err_fig.series.push_back(series);
      WriteTrajectoryCsv(ctx.Path("csail_" + key + ".csv"), recs, trace);
    }
    // A kidnapping on the real log: the hybrid tracks from the first
    // reference pose up to record k = n / 3, then reads the records from
    // m = 2n / 3 on with no odometry across the gap, so it believes itself
    // where it was while the scans come from elsewhere. It has settled by
    // then (hybrid_settle_updates), so only waking
    // (hybrid_wake_likelihood_ratio) brings its network back; "asleep"
    // (wake ratio 0) shows what settling alone would leave. Scored from
    // record k on; time_to_localize counts records from k.
    {
      const size_t k = recs.size() / 3, m = 2 * recs.size() / 3;
      std::vector<LocalizeRecord> kid(recs.begin(), recs.begin() + static_cast<std::ptrdiff_t>(k));
      kid.insert(kid.end(), recs.begin() + static_cast<std::ptrdiff_t>(m), recs.end());
      kid[k].odometry.previous = kid[k].odometry.current;
      std::optional<Pose2D> before, after;
      for (size_t i = k; i-- > 0 && !before;) before = recs[i].truth;
      for (size_t i = m; i < recs.size() && !after; ++i) after = recs[i].truth;
      const double jump = before && after ? Distance(*before, *after) : kNaN;
      std::string kidnap_note;
      for (const bool awake : {true, false}) {
        const std::string key = awake ? "hybrid_kidnapped" : "hybrid_kidnapped_asleep";
        LocalizerOptions klo = lo;
        if (!awake) klo.hybrid.wake_likelihood_ratio = 0.0;
        std::unique_ptr<Localizer> loc = MakeMethod("hybrid", map.grid, loc_laser, klo,
                                                    DeriveSeed(ctx.seed, 520), &source, dmap);
        loc->Reset(start, cov);
        const LocalizeTrace trace = RunLocalizer(*loc, kid);
        const LocalizeScore score = ScoreTrace(trace, kid, scoring, k);
        cm[key] = ScoreJson(score, trace);
        const HybridStats& hs = dynamic_cast<const HybridLocalizer&>(*loc).hybrid_stats();
        cm[key]["network_use"] = NetworkUseJson(hs);
        cm[key]["kidnap_record"] = k;
        cm[key]["kidnap_distance_m"] = jump;
        std::fprintf(
            stderr,
            "real: csail %s (at record %zu, %.1f m away): relocalized after %s records, "
            "woke %ld times\n",
            key.c_str(), k, jump,
            score.time_to_localize ? std::to_string(*score.time_to_localize).c_str() : "never",
            hs.wakes);
        WriteTrajectoryCsv(ctx.Path("csail_" + key + ".csv"), kid, trace);
        kidnap_note += std::string(awake ? "" : "; asleep (hybrid_wake_likelihood_ratio 0) ") +
                       (score.time_to_localize
                            ? "after " + std::to_string(*score.time_to_localize) + " records"
                            : std::string("never")) +
                       (awake ? " (woke " + std::to_string(hs.wakes) + " times)" : "");
      }
      char away[32];
      std::snprintf(away, sizeof away, "%.1f", jump);
      r.notes.push_back("CSAIL kidnapping (csail/hybrid_kidnapped): after record " +
                        std::to_string(k) + " the hybrid is fed the log from record " +
                        std::to_string(m) + " on (" + away +
                        " m away) with no odometry across the gap; it relocalizes (10 reference "
                        "scans within 0.5 m) " +
                        kidnap_note + ".");
    }
    r.figures.push_back(FigureRef::From(io::WriteFigure(err_fig, ctx.Path("csail_error.png")),
                                        "MIT CSAIL: position error (m, log scale) at the " +
                                            std::to_string(recs.size()) +
                                            " reference scans per method and start"));
  }
  if (!cdf_fig.series.empty()) {
    r.figures.push_back(FigureRef::From(
        io::WriteFigure(cdf_fig, ctx.Path("ann_error_cdf.png")),
        "Empirical CDF of the scan -> pose network's position error (m, log scale) on the "
        "held-out trajectory segments: the global network trained on real scans, and on "
        "scans simulated in the built map; the responsible networks"));
  }
  r.targets.push_back({"/csail/mcl_tracking/position_error_m/median", Comparison::kLessEqual, 0.05,
                       "goal: annloc MCL tracking on CSAIL (MRPT anchor 0.037 m)"});
  r.targets.push_back({"/csail/mcl_tracking/update_us_median", Comparison::kLessEqual, 5000.0,
                       "goal: <= 5 ms per scan (MRPT anchor 51 ms)"});
  // time_to_localize_scans counts the localizer's scans up to the first of
  // the 10 good reference scans. On the paired scans (every scan a
  // reference one) the "10 consecutive reference poses within the
  // first 30 scans" is a run that starts by scan 20; on every raw scan
  // (about 5 per reference pose) 30 scans hold only about 6 reference
  // poses, so there it is a run that starts within the first 30 scans.
  // Beyond that: back on track within a minute of the log (at about 5
  // raw scans per second; 12 paired scans a minute) after the kidnapping.
  r.targets.push_back(
      {"/csail/hybrid_kidnapped/time_to_localize_scans", Comparison::kLessEqual,
       all_scans ? 300.0 : 60.0,
       "extra goal: the settled hybrid wakes and relocalizes after a kidnapping on the real "
       "log within a minute of it"});
  r.targets.push_back(
      {"/csail/hybrid_global/time_to_localize_scans", Comparison::kLessEqual,
       all_scans ? 30.0 : 20.0,
       all_scans ? "goal: hybrid localizes globally within the first 30 raw scans (the first of "
                   "10 consecutive reference scans within 0.5 m)"
                 : "goal: hybrid localizes globally (10 consecutive reference scans within 0.5 "
                   "m) within the first 30 scans"});
  r.targets.push_back({"/buildings/mit-csail/ann_responsible_minus_dr_median_m", Comparison::kLess,
                       0.0,
                       "goal: ANN alone (responsible networks, wall-aligned, trained in "
                       "simulation) beats dead reckoning on held-out segments"});
  r.targets.push_back({"/buildings/mit-csail/ann_responsible_segments_losing_to_dr",
                       Comparison::kLessEqual, 0.0,
                       "extra goal: a single scan's answer alone (the per-scan vote, no "
                       "sequence) beats dead reckoning everywhere (every segment of the log "
                       "whose scans its networks never trained on)"});
  r.targets.push_back({"/buildings/mit-csail/ann_sequence_segments_losing_to_dr",
                       Comparison::kLessEqual, 0.0,
                       "goal: ANN alone beats dead reckoning everywhere (every segment of the "
                       "log; the sequence vote: networks over the scan sequence with a speed "
                       "bound, no odometry, no map)"});
  r.notes.push_back(
      "Split: each log's reference scans are cut into " + std::to_string(segments) +
      " contiguous trajectory segments; segments with index % " + std::to_string(holdout_every) +
      " == " + std::to_string(holdout_offset) +
      " are the test set (temporally disjoint; the robot revisits corridors, so test places "
      "may have been seen at other times).");
  r.notes.push_back(
      std::string(all_scans ? "CSAIL localizers run on every raw scan from the first to the last "
                              "paired one (about 0.2 s apart, as MRPT's anchor),"
                            : "CSAIL localizers run on the paired scans only (about 1 s apart),") +
      " on the raw odometry of mit-csail.clf.gz, and are scored at the paired scans (truth = "
      "corrected pose); time_to_localize counts raw scans. The EKF and hybrid read the network "
      "named by csail/localizer_network ('localizer_network': by default the ensemble of "
      "responsible networks, whose candidates are then the hybrid's proposals, when it is "
      "trained on CSAIL, else the sim-trained global network). csail/hybrid_*/network_use "
      "counts the hybrid's injections of the network's candidates (with none, it ran as MCL "
      "at its particle budget) and the update after which it settled and stopped asking "
      "(hybrid_settle_updates " +
      std::to_string(hybrid_settle_updates) + "; -1: never).");
  if (responsible_train != "off") {
    r.notes.push_back(
        "ANN alone (ann_responsible, scored against dead reckoning): an ensemble of " +
        std::to_string(responsible_ensemble) + " x " + std::to_string(resp_opt.split.regions) +
        " responsible regions (their seeds, so their splits, differ; they vote, "
        "responsible_nets.h EstimateByEnsemble) on " +
        std::string(ScanFeaturesName(resp_opt.features)) + " features, trained on " +
        (responsible_train == "sim"
             ? std::to_string(responsible_poses) +
                   " scans simulated at uniform free-space poses of the built map"
             : std::string("the real training scans")) +
        ", on " + responsible_buildings + ".");
  }
  r.metrics["wall_time_s"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return r;
}

}  // namespace

void RegisterRealExperiment() {
  RegisterExperiment("real",
                     "real logs (Intel, ACES, MIT CSAIL): known-pose maps, scan->pose ANN on "
                     "held-out segments, sim-to-real, CSAIL baselines",
                     RunReal);
}

}  // namespace annloc
