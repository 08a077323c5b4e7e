#include "annloc/experiments/real_experiment.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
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
#include "annloc/common/random.h"
#include "annloc/experiments/experiment.h"
#include "annloc/experiments/grid_experiment.h"
#include "annloc/experiments/learned_config.h"
#include "annloc/experiments/localize_run.h"
#include "annloc/experiments/run_pages.h"
#include "annloc/io/building_logs.h"
#include "annloc/io/datasets.h"
#include "annloc/io/image.h"
#include "annloc/io/map_server.h"
#include "annloc/io/plot.h"
#include "annloc/io/posed_scans.h"
#include "annloc/learned/building.h"
#include "annloc/learned/known_pose_mapper.h"
#include "annloc/learned/localization_model.h"
#include "annloc/learned/log_evaluation.h"
#include "annloc/learned/metrics.h"
#include "annloc/learned/scan_net.h"
#include "annloc/localization/factory.h"
#include "annloc/localization/hybrid.h"
#include "annloc/sim/dataset.h"
#include "annloc/sim/world_spec.h"
#include "annloc/world/distance_map.h"

namespace annloc {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double Median(std::vector<double> v) { return v.empty() ? kNaN : Summarize(std::move(v)).median; }

using io::BuildingSource;
using io::LogStem;
using io::ShippedBuilding;
using io::ShippedBuildings;

// The experiment's settings (configs/real.yaml documents each key).
struct RealSettings {
  std::string datasets_dir, dataset, raw_log, pairing;
  int max_scans = 0;
  double resolution = 0.05, map_max_range = 20.0;
  int segments = 10, holdout_every = 5, holdout_offset = 2;
  double net_max_range = 20.0, sim_noise = 0.03, sim_jitter = 0.1, sim_clearance = 0.3;
  int sim_repeats = 3, sim_free_poses = 0;
  std::string responsible_train, responsible_buildings, sequence_check;
  MapFreeOptions map_free;
  ScanNetOptions net;
  MclOptions mcl;
  int mcl_particles = 5000, global_particles = 20000, hybrid_particles = 2000;
  double loc_max_range = 20.0;
  bool all_scans = true;
  std::string localizer_network;
  int hybrid_settle_updates = 20;
  double hybrid_wake_ratio = 0.25;
};

RealSettings ReadRealSettings(ConfigReader& cfg, const ExperimentContext& ctx) {
  RealSettings s;
  s.datasets_dir = cfg.Get("datasets_dir", "");
  s.dataset = cfg.Get("dataset", ctx.quick ? std::string("mit-csail") : std::string("all"));
  s.raw_log = cfg.Get("raw_log", "");
  s.pairing = cfg.Get("pairing", "");
  s.max_scans = cfg.Get("max_scans", ctx.quick ? 120 : 0, 0, 10000000);
  s.resolution = cfg.Get("resolution", ctx.quick ? 0.1 : 0.05, 0.01, 1.0);
  s.map_max_range = cfg.Get("map_max_range", 20.0, 1.0, 200.0);
  s.segments = cfg.Get("segments", 10, 2, 1000);
  s.holdout_every = cfg.Get("holdout_every", 5, 2, 1000);
  s.holdout_offset = cfg.Get("holdout_offset", 2, 0, 999);
  s.net_max_range = cfg.Get("net_max_range", 20.0, 1.0, 200.0);
  s.sim_noise = cfg.Get("sim_noise_stddev", 0.03, 0.0, 1.0);
  s.sim_repeats = cfg.Get("sim_repeats", 3, 1, 100);
  s.sim_jitter = cfg.Get("sim_jitter_m", 0.1, 0.0, 2.0);
  s.sim_free_poses = cfg.Get("sim_free_poses", 0, 0, 10000000);
  s.sim_clearance = cfg.Get("sim_clearance_m", 0.3, 0.0, 5.0);
  s.responsible_train = cfg.GetChoice("responsible_train", "sim", {"off", "real", "sim"});
  MapFreeOptions& mf = s.map_free;
  mf.train_in_simulation = s.responsible_train == "sim";
  mf.max_range = s.net_max_range;
  mf.simulated_poses = cfg.Get("responsible_poses", ctx.quick ? 1500 : 30000, 1, 10000000);
  s.responsible_buildings = cfg.Get("responsible_buildings", "auto");
  mf.dropout = cfg.Get("responsible_dropout", 0.0, 0.0, 1.0);
  mf.ensemble = cfg.Get("responsible_ensemble", ctx.quick ? 1 : 3, 1, 16);
  SequenceVoteOptions& seq = mf.sequence;
  seq = ModelSequenceDefaults();
  seq.max_speed_mps = cfg.Get("sequence_max_speed_mps", seq.max_speed_mps, 1e-3, 100.0);
  seq.slack_m = cfg.Get("sequence_slack_m", seq.slack_m, 0.0, 100.0);
  mf.sequence_all_scans = cfg.Get("sequence_all_scans", true);
  // Five scans a second pile up a wrong place's evidence five times as fast.
  seq.jump_cost_per_m =
      cfg.Get("sequence_jump_cost_per_m",
              mf.sequence_all_scans ? seq.jump_cost_per_m : SequenceVoteOptions().jump_cost_per_m,
              0.0, 100.0);
  seq.memory = cfg.Get("sequence_memory", seq.memory, 0.0, 1.0);
  seq.per_member = cfg.Get("sequence_per_member", seq.per_member, 1, 256);
  mf.sequence_regions = cfg.Get("sequence_regions", ctx.quick ? 8 : 128, 0, 1024);
  s.sequence_check = cfg.GetChoice("sequence_check", "nets", {"off", "nets", "map"});
  const std::string& check = s.sequence_check;
  mf.check = check == "nets"  ? SequenceCheckKind::kNets
             : check == "map" ? SequenceCheckKind::kMap
                              : SequenceCheckKind::kOff;
  seq.check_weight = cfg.Get("sequence_check_weight", seq.check_weight, 0.0, 1000.0);
  seq.refine_evaluations =
      cfg.Get("sequence_refine_evaluations", seq.refine_evaluations, 0, 100000);
  seq.refine_step_m = cfg.Get("sequence_refine_step_m", seq.refine_step_m, 1e-3, 10.0);
  seq.refine_step_rad = cfg.Get("sequence_refine_step_rad", seq.refine_step_rad, 1e-4, kPi);
  seq.carry = cfg.Get("sequence_carry", check == "off" ? 0 : seq.carry, 0, 100000);
  mf.check_tolerance_m = cfg.Get("sequence_check_tolerance_m", 0.3, 0.01, 10.0);
  mf.check_stride = cfg.Get("sequence_check_stride", 4, 1, 1000);
  mf.profile_positions =
      cfg.Get("sequence_check_positions", ctx.quick ? 3000 : 100000, 1, 10000000);
  mf.profile.split.regions = cfg.Get("sequence_check_regions", ctx.quick ? 8 : 128, 1, kMaxRegions);
  mf.profile.bearings = cfg.Get("sequence_check_bearings", 72, 4, 3600);
  mf.profile.net.trainer.max_epochs =
      cfg.Get("sequence_check_epochs", ctx.quick ? 20 : 200, 1, 100000);
  const int profile_hidden = cfg.Get("sequence_check_hidden", ctx.quick ? 16 : 64, 1, 10000);
  mf.profile.net.hidden = {profile_hidden, profile_hidden};
  {
    // The model's members for a laser of less than 360 degrees.
    LaserOptions partial;
    partial.fov = kPi;
    mf.members = ReadNetsOptions(cfg.Section("responsible"),
                                 ModelMemberOptions(partial, ctx.quick, ctx.quick ? 4 : 8));
  }
  ScanNetOptions net_defaults;
  net_defaults.hidden = {40};
  net_defaults.trainer.max_epochs = ctx.quick ? 40 : 250;
  s.net = ReadScanNetOptions(cfg.Section("network"), net_defaults, ctx.seed, ctx.threads);
  s.mcl_particles = cfg.Get("mcl_particles", 5000, 10, 1000000);
  ConfigReader& mc = cfg.Section("mcl");
  MclOptions& mcl = s.mcl;
  mcl.min_particles = mc.Get("min_particles", 2000, 1, 1000000);
  mcl.sensor.max_beams = mc.Get("max_beams", 60, 1, 100000);
  mcl.sensor.sigma_hit = mc.Get("sigma_hit", mcl.sensor.sigma_hit, 1e-3, 10.0);
  mcl.sensor.z_hit = mc.Get("z_hit", mcl.sensor.z_hit, 1e-6, 1.0);
  mcl.sensor.z_rand = mc.Get("z_rand", mcl.sensor.z_rand, 0.0, 1.0);
  mcl.update_min_d = mc.Get("update_min_d", 0.0, 0.0, 100.0);
  mcl.update_min_a = DegToRad(mc.Get("update_min_a_deg", 0.0, 0.0, 360.0));
  mcl.resample_interval = mc.Get("resample_interval", 1, 1, 1000);
  mcl.kld_bin_xy = mc.Get("kld_bin_xy", mcl.kld_bin_xy, 1e-3, 100.0);
  const std::vector<double> a = mc.Get("motion_alphas", std::vector<double>{0.2, 0.2, 0.2, 0.2});
  Require(a.size() == 4,
          mc.Where("motion_alphas") + "'mcl.motion_alphas' must be 4 numbers (alpha1..alpha4)");
  mcl.motion = {a[0], a[1], a[2], a[3]};
  s.loc_max_range = mc.Get("laser_max_range", s.map_max_range, 1.0, 200.0);
  s.all_scans = cfg.Get("all_scans", true);
  s.global_particles = cfg.Get("global_particles", ctx.quick ? 5000 : 20000, 10, 10000000);
  s.hybrid_particles = cfg.Get("hybrid_particles", 2000, 10, 1000000);
  s.localizer_network = cfg.GetChoice("localizer_network", "auto", {"auto", "global", "ensemble"});
  s.hybrid_settle_updates = cfg.Get("hybrid_settle_updates", 20, 0, 100000);
  s.hybrid_wake_ratio =
      cfg.Get("hybrid_wake_likelihood_ratio", HybridOptions().wake_likelihood_ratio, 0.0, 1.0);
  cfg.Finish();
  Require(s.global_particles >= mcl.min_particles && s.mcl_particles >= mcl.min_particles,
          cfg.Where("global_particles") +
              "'global_particles' and 'mcl_particles' must be >= 'mcl.min_particles' (" +
              std::to_string(mcl.min_particles) + ")");
  Require(s.holdout_offset < s.holdout_every,
          cfg.Where("holdout_offset") + "'holdout_offset' must be < 'holdout_every'");
  return s;
}

// The buildings of 'dataset': shipped names through the datasets folder
// (*root, found on first use), other entries as corrected logs.
std::vector<BuildingSource> ResolveBuildings(const RealSettings& s, ConfigReader& cfg,
                                             std::filesystem::path* root) {
  const auto& shipped = ShippedBuildings();
  std::vector<std::string> entries;
  std::stringstream ss(s.dataset);
  for (std::string n; std::getline(ss, n, ',');) {
    if (n == "all") {
      entries.insert(entries.end(), shipped.begin(), shipped.end());
    } else if (!n.empty()) {
      entries.push_back(n);
    }
  }
  Require(!entries.empty(), cfg.Where("dataset") + "'dataset' names no building");
  std::vector<BuildingSource> sources;
  for (const std::string& n : entries) {
    if (std::find(shipped.begin(), shipped.end(), n) != shipped.end()) {
      if (root->empty()) *root = io::FindDatasetsDirectory(s.datasets_dir);
      sources.push_back(ShippedBuilding(*root, n));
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
  Require(s.raw_log.empty() == s.pairing.empty(),
          cfg.Where(s.raw_log.empty() ? "pairing" : "raw_log") +
              "'raw_log' and 'pairing' go together (a raw log and the pairing of its scans)");
  if (!s.raw_log.empty()) {
    Require(sources.size() == 1 && sources[0].raw.empty(),
            cfg.Where("raw_log") + "'raw_log': needs a single 'dataset' log without its own");
    sources[0].raw = s.raw_log;
    sources[0].pairing = s.pairing;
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
  return sources;
}

// Per building: whether the map-free localizers run there
// ('responsible_buildings': all, auto, names or logs; auto: the buildings
// with raw odometry and every log given by its path).
std::vector<bool> ResponsibleHere(const RealSettings& s, const std::vector<BuildingSource>& sources,
                                  ConfigReader& cfg) {
  std::vector<bool> here(sources.size());
  std::stringstream ss(s.responsible_buildings);
  for (std::string n; std::getline(ss, n, ',');) {
    if (n.empty()) continue;
    bool known = n == "all" || n == "auto";
    for (size_t i = 0; i < sources.size(); ++i) {
      const bool h = n == "all" ||
                     (n == "auto" && (!sources[i].raw.empty() || sources[i].seed_index >= 3)) ||
                     n == sources[i].name || n == sources[i].log.string();
      here[i] = here[i] || h;
      known = known || h;
    }
    std::string valid;
    for (const BuildingSource& b : sources) valid += ", " + b.name;
    Require(known, cfg.Where("responsible_buildings") + "'responsible_buildings': '" + n +
                       "' is not a building of 'dataset' (valid: all, auto" + valid + ")");
  }
  return here;
}

std::string Opt(const std::optional<double>& v) {
  if (!v) return "n/a";
  char out[32];
  std::snprintf(out, sizeof out, "%.2f", *v);
  return out;
}

nlohmann::json OptJson(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

// The segment-by-segment comparison of the map-free localizers against dead
// reckoning: bm["segments"] and its counts, the table csail_segments.csv,
// the figure csail_ann_vs_dr.png and a note.
void WriteSegmentComparison(const ReferenceLog& b, const std::vector<Pose2D>& dr_pose,
                            const MapFreeEvaluation& e, const RealSettings& s,
                            const ExperimentContext& ctx, nlohmann::json& bm, ExperimentResult& r) {
  const size_t n = b.scans.size();
  std::vector<double> dr_err(n), time(n);
  for (size_t i = 0; i < n; ++i) {
    dr_err[i] = Distance(dr_pose[i], b.scans[i].robot_pose);
    time[i] = b.times[i] - b.times.front();
  }
  const std::vector<SegmentComparisonRow> seg_rows =
      CompareBySegment(time, dr_err, e, s.segments, s.holdout_every, s.holdout_offset);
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
  int seq_unreachable = 0;
  // out_of_reach: segments lost even by the best answer; real_gap: lost on
  // the real scans but won on simulated ones at the same poses.
  std::string out_of_reach, seq_out_of_reach, real_gap;
  const auto append = [](std::string& list, int segment) {
    list += (list.empty() ? "" : ", ") + std::to_string(segment);
  };
  for (const SegmentComparisonRow& row : seg_rows) {
    ++compared;
    won += row.ensemble_wins;
    seq_won += row.sequence_wins;
    seq_compared += row.sequence_m.has_value();
    held_compared += row.held_out;
    held_won += row.held_out && row.ensemble_wins;
    rows.push_back({{"segment", row.segment},
                    {"time_s", {row.t0_s, row.t1_s}},
                    {"held_out", row.held_out},
                    {"scans", row.scans},
                    {"dead_reckoning_median_m", row.dead_reckoning_m},
                    {"ann_responsible_median_m", row.ensemble_m},
                    {"best_answer_median_m", row.best_m},
                    {"ann_responsible_sim_scans_median_m", OptJson(row.simulated_m)},
                    {"ann_sequence_median_m", OptJson(row.sequence_m)},
                    {"sequence_best_answer_median_m", OptJson(row.sequence_best_m)}});
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.0f-%.0f", row.t0_s, row.t1_s);
    table.rows.push_back(
        {std::to_string(row.segment), buf, row.held_out ? "yes" : "no", std::to_string(row.scans),
         Opt(row.dead_reckoning_m), Opt(row.ensemble_m), Opt(row.best_m), Opt(row.simulated_m),
         Opt(row.sequence_m), Opt(row.sequence_best_m), row.ensemble_wins ? "yes" : "no",
         !row.sequence_m ? std::string("n/a") : (row.sequence_wins ? "yes" : "no")});
    const double dr_med = row.dead_reckoning_m;
    if (row.simulated_m && *row.simulated_m < dr_med && row.ensemble_m >= dr_med) {
      append(real_gap, row.segment);
    }
    if (row.best_m >= dr_med) append(out_of_reach, row.segment);
    if (row.sequence_best_m && *row.sequence_best_m >= dr_med) {
      append(seq_out_of_reach, row.segment);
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
  const auto floor_err = [](std::vector<double> errs) {
    for (double& v : errs) v = std::isnan(v) ? kNaN : std::max(v, 1e-3);
    return errs;
  };
  for (const auto& [key, title, values] :
       {std::tuple<std::string, std::string, const std::vector<double>*>{"dead_reckoning",
                                                                         "dead reckoning", &dr_err},
        {"ann_responsible", "ANN (ensemble of responsible networks)", &e.ensemble_error_m},
        {"best_answer", "best answer of its networks", &e.best_error_m},
        {"ann_sim_scans", "ANN on scans simulated at the same poses", &e.simulated_error_m},
        {"ann_sequence", "ANN, sequence vote (speed bound, no odometry)", &e.sequence_error_m},
        {"sequence_best_answer", "best answer of the sequence vote's networks",
         &e.sequence_best_error_m}}) {
    const bool points =
        key == "best_answer" || key == "ann_sim_scans" || key == "sequence_best_answer";
    if ((key == "ann_sim_scans" || key == "ann_sequence" || key == "sequence_best_answer") &&
        std::all_of(values->begin(), values->end(), [](double v) { return std::isnan(v); })) {
      continue;
    }
    // sequence_regions 0: the vote chose among the responsible networks,
    // whose best answer is already plotted.
    if (key == "sequence_best_answer" &&
        std::equal(values->begin(), values->end(), e.best_error_m.begin(), e.best_error_m.end(),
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

nlohmann::json ErrJson(const ScanNetErrors& e) {
  return {{"position_error_m", ToJson(Summarize(e.position_m))},
          {"heading_error_deg", ToJson(Summarize(e.heading_deg))}};
}

// The sequence vote's median position error (m) at the 'test' scans.
double SequenceMedian(const MapFreeEvaluation& e, const std::vector<size_t>& test) {
  std::vector<double> v;
  for (size_t i : test) v.push_back(e.sequence_error_m[i]);
  return Median(v);
}

// The map-free localizers' metrics at the test scans.
nlohmann::json MapFreeJson(const MapFreeEvaluation& e, const RealSettings& s,
                           const std::vector<size_t>& test) {
  const auto at_test = [&](const std::vector<double>& per_scan) {
    std::vector<double> v;
    for (size_t i : test) v.push_back(per_scan[i]);
    return ToJson(Summarize(v));
  };
  nlohmann::json j = {{"regions", e.members[0].regions()},
                      {"ensemble", s.map_free.ensemble},
                      {"trained_on", s.responsible_train},
                      {"features", std::string(ScanFeaturesName(s.map_free.members.features))},
                      {"train_scans", e.train_scans},
                      {"training_time_s", e.training_s},
                      {"position_error_m", ToJson(Summarize(e.test.position_m))},
                      {"heading_error_deg", ToJson(Summarize(e.test.heading_deg))},
                      {"region_accuracy", e.mean_region_accuracy},
                      {"member_position_error_median_m", e.member_median_m},
                      {"member_region_accuracy", e.member_region_accuracy},
                      {"train_position_error_m", ToJson(Summarize(e.train.position_m))},
                      {"best_answer_position_error_m", at_test(e.best_error_m)},
                      {"sequence_position_error_m", at_test(e.sequence_error_m)},
                      {"sequence_best_answer_position_error_m", at_test(e.sequence_best_error_m)},
                      {"sequence_regions", e.sequence_regions},
                      {"sequence_training_time_s", e.sequence_training_s},
                      {"sequence_check", s.sequence_check},
                      {"sequence_update_us_median", Median(e.sequence_update_us)},
                      {"sequence_scans", e.sequence_update_us.size()},
                      {"sequence_time_reversals", e.sequence_time_reversals}};
  if (s.map_free.check == SequenceCheckKind::kNets) {
    j["sequence_check_training_time_s"] = e.profile_training_s;
  }
  if (e.simulated_test) {
    j["sim_test_position_error_m"] = ToJson(*e.simulated_test);
    j["sim_test_region_accuracy"] = e.simulated_test_region_accuracy;
  }
  return j;
}

// A step curve of the empirical CDF of 'errors' (m) in 'fig'.
void AddCdf(io::Figure& fig, const std::string& column, const std::string& title,
            std::vector<double> errors) {
  std::sort(errors.begin(), errors.end());
  std::vector<double> f(errors.size());
  for (size_t i = 0; i < errors.size(); ++i) f[i] = static_cast<double>(i + 1) / errors.size();
  io::Series series;
  series.x = fig.AddColumn(column + "_err", errors);
  series.y = fig.AddColumn(column + "_cdf", f);
  series.title = title;
  series.style = io::SeriesStyle::kSteps;
  fig.series.push_back(series);
}

// The localizer records of the raw log: every raw scan from the first to
// the last paired one (all_scans), else the paired ones; truth at the
// paired scans.
std::vector<LocalizeRecord> RawLogRecords(const ReferenceLog& b, const RealSettings& s) {
  const std::vector<LaserScan>& scans = s.all_scans ? b.all_raw_scans : b.raw_scans;
  const std::vector<Pose2D>& odo = s.all_scans ? b.all_raw_odometry : b.raw_odometry;
  std::vector<LocalizeRecord> recs(scans.size());
  for (size_t i = 0; i < recs.size(); ++i) {
    recs[i].time = s.all_scans ? b.all_raw_times[i] : b.times[i];
    recs[i].odometry = {odo[i > 0 ? i - 1 : 0], odo[i]};
    recs[i].odometry_pose = odo[i];
    recs[i].scan = ClipScan(scans[i], s.loc_max_range);
    recs[i].truth = s.all_scans ? b.all_raw_truth[i] : std::optional(b.scans[i].robot_pose);
  }
  return recs;
}

// DR, MCL, EKF and the hybrid on the raw log from the first reference pose
// (tracking) and from no prior (global), then the hybrid kidnapped: it
// tracks up to record k = n / 3 and then reads the records from 2n / 3 on
// with no odometry across the gap, awake and with waking off. Writes
// r.metrics["csail"], the trajectory CSVs and csail_error.png.
void RunRawLogLocalizers(const ReferenceLog& b, const OccupancyGrid& grid, const RealSettings& s,
                         PoseMeasurementSource& source, bool ensemble, const ExperimentContext& ctx,
                         ExperimentResult& r) {
  const std::vector<LocalizeRecord> recs = RawLogRecords(b, s);
  const Pose2D start = b.scans.front().robot_pose;
  const LaserOptions loc_laser = LaserForScan(recs.front().scan, 0.03, 0.0);
  const LocalizerOptions lo =
      LogLocalizerOptions(s.mcl, s.mcl_particles, s.global_particles, s.hybrid_particles,
                          s.hybrid_settle_updates, s.hybrid_wake_ratio);
  auto dmap = std::make_shared<const DistanceMap>(grid, lo.mcl.sensor.max_distance);
  nlohmann::json& cm = r.metrics["csail"];
  cm["localizer_network"] = ensemble ? "ensemble" : "global";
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
  // The replay pages: the tracking runs on one, the global runs on another.
  MethodsView tracking_view(recs, {"dr", "mcl", "ekf", "hybrid"});
  MethodsView global_view(recs, {"mcl", "ekf", "hybrid"});
  for (size_t k = 0; k < runs.size(); ++k) {
    const auto& [method, global] = runs[k];
    const std::string key = method + (global ? "_global" : "_tracking");
    std::unique_ptr<Localizer> loc =
        MakeMethod(method, grid, loc_laser, lo, DeriveSeed(ctx.seed, 500 + k), &source, dmap);
    if (global) {
      loc->ResetGlobal();
    } else {
      loc->Reset(start, cov);
    }
    const bool uses_net = method == "ekf" || method == "hybrid";
    const LocalizeTrace trace =
        RunLocalizer(*loc, recs,
                     (global ? global_view : tracking_view)
                         .Observer(global ? k - 4 : k, uses_net ? &source : nullptr));
    const LocalizeScore score = ScoreTrace(trace, recs, scoring);
    cm[key] = ScoreJson(score, trace);
    if (const auto* h = dynamic_cast<const HybridLocalizer*>(loc.get())) {
      cm[key]["network_use"] = NetworkUseJson(h->hybrid_stats());
    }
    log::Infof("real: csail %s: median %.3f m, p95 %.3f m, %.0f us/scan", key.c_str(),
               score.position.median, score.position.p95, score.update_us_median);
    std::vector<double> err = score.position_error_m;
    for (double& v : err) v = std::isfinite(v) ? std::max(v, 1e-3) : kNaN;
    io::Series series;
    series.x = tcol;
    series.y = err_fig.AddColumn(key, err);
    series.title = key;
    err_fig.series.push_back(series);
    WriteTrajectoryCsv(ctx.Path("csail_" + key + ".csv"), recs, trace);
  }
  {
    World world;
    world.name = b.name;
    world.grid = grid;
    tracking_view.Write(ctx.out_dir, "csail_tracking_view", b.name + ": tracking from the start",
                        world, loc_laser, {{"scans", std::to_string(recs.size())}});
    global_view.Write(ctx.out_dir, "csail_global_view", b.name + ": global, no start", world,
                      loc_laser, {{"scans", std::to_string(recs.size())}});
  }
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
    std::unique_ptr<Localizer> loc =
        MakeMethod("hybrid", grid, loc_laser, klo, DeriveSeed(ctx.seed, 520), &source, dmap);
    loc->Reset(start, cov);
    const LocalizeTrace trace = RunLocalizer(*loc, kid);
    const LocalizeScore score = ScoreTrace(trace, kid, scoring, k);
    cm[key] = ScoreJson(score, trace);
    const HybridStats& hs = dynamic_cast<const HybridLocalizer&>(*loc).hybrid_stats();
    cm[key]["network_use"] = NetworkUseJson(hs);
    cm[key]["kidnap_record"] = k;
    cm[key]["kidnap_distance_m"] = jump;
    const std::string after_text =
        score.time_to_localize ? std::to_string(*score.time_to_localize) : "never";
    log::Infof(
        "real: csail %s (at record %zu, %.1f m away): relocalized after %s records, "
        "woke %ld times",
        key.c_str(), k, jump, after_text.c_str(), hs.wakes);
    WriteTrajectoryCsv(ctx.Path("csail_" + key + ".csv"), kid, trace);
    kidnap_note +=
        std::string(awake ? "" : "; asleep (hybrid_wake_likelihood_ratio 0) ") +
        (score.time_to_localize ? "after " + std::to_string(*score.time_to_localize) + " records"
                                : std::string("never")) +
        (awake ? " (woke " + std::to_string(hs.wakes) + " times)" : "");
  }
  char away[32];
  std::snprintf(away, sizeof away, "%.1f", jump);
  r.notes.push_back("CSAIL kidnapping (csail/hybrid_kidnapped): after record " + std::to_string(k) +
                    " the hybrid is fed the log from record " + std::to_string(m) + " on (" + away +
                    " m away) with no odometry across the gap; it relocalizes (10 reference "
                    "scans within 0.5 m) " +
                    kidnap_note + ".");
  r.figures.push_back(FigureRef::From(io::WriteFigure(err_fig, ctx.Path("csail_error.png")),
                                      "MIT CSAIL: position error (m, log scale) at the " +
                                          std::to_string(recs.size()) +
                                          " reference scans per method and start"));
}

// The targets (thesis and named goals) and the notes on the method.
void AddTargetsAndNotes(const RealSettings& s, ExperimentResult& r) {
  r.targets.push_back({"/csail/mcl_tracking/position_error_m/median", Comparison::kLessEqual, 0.05,
                       "goal: annloc MCL tracking on CSAIL (MRPT anchor 0.037 m)"});
  r.targets.push_back({"/csail/mcl_tracking/update_us_median", Comparison::kLessEqual, 5000.0,
                       "goal: <= 5 ms per scan (MRPT anchor 51 ms)"});
  // On every raw scan (about 5 per reference pose) 30 scans hold about 6
  // reference poses; a minute of the log is about 300 raw or 60 paired scans.
  r.targets.push_back(
      {"/csail/hybrid_kidnapped/time_to_localize_scans", Comparison::kLessEqual,
       s.all_scans ? 300.0 : 60.0,
       "extra goal: the settled hybrid wakes and relocalizes after a kidnapping on the real "
       "log within a minute of it"});
  r.targets.push_back(
      {"/csail/hybrid_global/time_to_localize_scans", Comparison::kLessEqual,
       s.all_scans ? 30.0 : 20.0,
       s.all_scans ? "goal: hybrid localizes globally within the first 30 raw scans (the first of "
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
      "Split: each log's reference scans are cut into " + std::to_string(s.segments) +
      " contiguous trajectory segments; segments with index % " + std::to_string(s.holdout_every) +
      " == " + std::to_string(s.holdout_offset) +
      " are the test set (temporally disjoint; the robot revisits corridors, so test places "
      "may have been seen at other times).");
  r.notes.push_back(
      std::string(s.all_scans
                      ? "CSAIL localizers run on every raw scan from the first to the last "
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
      std::to_string(s.hybrid_settle_updates) + "; -1: never).");
  if (s.responsible_train != "off") {
    r.notes.push_back(
        "ANN alone (ann_responsible, scored against dead reckoning): an ensemble of " +
        std::to_string(s.map_free.ensemble) + " x " +
        std::to_string(s.map_free.members.split.regions) +
        " responsible regions (their seeds, so their splits, differ; they vote, "
        "responsible_nets.h EstimateByEnsemble) on " +
        std::string(ScanFeaturesName(s.map_free.members.features)) + " features, trained on " +
        (s.responsible_train == "sim"
             ? std::to_string(s.map_free.simulated_poses) +
                   " scans simulated at uniform free-space poses of the built map"
             : std::string("the real training scans")) +
        ", on " + s.responsible_buildings + ".");
  }
}

ExperimentResult RunReal(const ExperimentContext& ctx) {
  const auto t_start = std::chrono::steady_clock::now();
  ConfigReader cfg = ctx.Config();
  const RealSettings s = ReadRealSettings(cfg, ctx);
  ExperimentResult r;
  r.config_used = cfg.Effective();
  std::filesystem::path root;
  const std::vector<BuildingSource> sources = ResolveBuildings(s, cfg, &root);
  const std::vector<bool> responsible_here = ResponsibleHere(s, sources, cfg);
  bool ensemble_on_raw = false;
  for (size_t i = 0; i < sources.size(); ++i) {
    ensemble_on_raw = ensemble_on_raw || (s.responsible_train != "off" && responsible_here[i] &&
                                          !sources[i].raw.empty());
  }
  const std::string localizer_network = s.localizer_network == "auto"
                                            ? (ensemble_on_raw ? "ensemble" : "global")
                                            : s.localizer_network;
  Require(localizer_network != "ensemble" || ensemble_on_raw,
          cfg.Where("localizer_network") +
              "'localizer_network': ensemble needs the responsible networks trained on the "
              "building with raw odometry ('responsible_train' not off, that building in "
              "'responsible_buildings')");
  if (!root.empty()) r.metrics["datasets_dir"] = root.string();
  io::Figure cdf_fig;
  cdf_fig.title = "ANN position error on held-out real segments";
  cdf_fig.x_label = "position error (m)";
  cdf_fig.y_label = "fraction of test scans";
  cdf_fig.log_x = true;
  cdf_fig.key = "bottom right";

  for (size_t bi = 0; bi < sources.size(); ++bi) {
    const std::string& name = sources[bi].name;
    const uint64_t bs = sources[bi].seed_index;  // seeds follow the building
    log::Infof("real: %s: loading", name.c_str());
    int skipped = 0;
    std::string first_error;
    const ReferenceLog b =
        io::ReadBuildingLogs(sources[bi], static_cast<size_t>(s.max_scans), &skipped, &first_error);
    nlohmann::json& bm = r.metrics["buildings"][name];
    bm["scans"] = b.scans.size();
    bm["skipped_log_lines"] = skipped;
    if (skipped > 0) {
      r.notes.push_back(name + ": the reader skipped " + std::to_string(skipped) +
                        " malformed line(s) of the corrected log (first: " + first_error + ")");
    }
    // 1. The map at the reference poses.
    KnownPoseMapperOptions mo;
    mo.resolution = s.resolution;
    mo.max_range = s.map_max_range;
    const KnownPoseMap map = BuildKnownPoseMap(b.scans, mo);
    io::WriteMapServer(ctx.Path(name + "_map.yaml").string(), map.grid);
    io::WritePng(ctx.Path(name + "_map.png").string(),
                 io::RenderMapWithTrajectory(map.grid, Trajectory(b.scans)));
    r.figures.push_back({name + "_map.png",
                         name + ": occupancy map built at the corrected poses (" +
                             std::to_string(s.resolution).substr(0, 4) +
                             " m cells, black occupied, grey unknown) with the trajectory (green)",
                         true});
    bm["map"] = {{"width", map.grid.width()},
                 {"height", map.grid.height()},
                 {"resolution_m", s.resolution},
                 {"occupied_cells", map.grid.CountState(CellState::kOccupied)},
                 {"free_cells", map.grid.CountState(CellState::kFree)}};

    // 2. The global scan -> pose network on real scans, held-out segments.
    const LaserScan& geom = b.scans.front().scan;
    const double dropout = NoReturnFraction(b.scans);
    LaserOptions net_laser = LaserForScan(geom, s.sim_noise, dropout);
    net_laser.max_range = s.net_max_range;
    const Dataset real = ReferenceDataset(b, net_laser, map.grid);
    const SegmentSplitResult split =
        SegmentSplit(real.size(), std::min<int>(s.segments, static_cast<int>(real.size())),
                     s.holdout_every, s.holdout_offset);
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
    ScanNetOptions opt = s.net;
    opt.seed = DeriveSeed(ctx.seed, 10 + bs);
    const TrainedScanNet real_net = TrainScanNetwork(opt, train, &test, name + " real");
    const ScanNetErrors real_eval = EvaluateScanNet(real_net.network, codec, real, split.test);
    bm["ann_real"] = ErrJson(real_eval);
    bm["ann_real"]["training_time_s"] = real_net.training_time_s;
    bm["ann_real"]["train_position_error_m"] =
        ToJson(Summarize(EvaluateScanNet(real_net.network, codec, real, split.train).position_m));
    bm["ann_real"]["epochs"] = real_net.epochs;
    bm["ann_real"]["best_epoch"] = real_net.best_epoch;

    // 3. Simulation to reality: scans simulated in the built map at the
    // training poses (jittered, repeated) and free poses.
    WorldSpec sim_world;
    sim_world.source = name + " (built map)";
    sim_world.world.name = name;
    sim_world.world.grid = map.grid;
    sim_world.laser = LaserForScan(geom, s.sim_noise, dropout);
    sim_world.laser.max_range = std::min(geom.max_range, s.map_max_range * 4);
    Rng jitter_rng(DeriveSeed(ctx.seed, 100 + bs));
    std::vector<Pose2D> train_poses, sim_poses;
    for (size_t i : split.train) train_poses.push_back(real.samples[i].pose);
    JitteredPoses(train_poses, s.sim_repeats, s.sim_jitter, jitter_rng, sim_poses);
    const bool map_free_here = s.responsible_train != "off" && responsible_here[bi];
    std::vector<CellIndex> free;
    if (s.sim_free_poses > 0 ||
        (responsible_here[bi] && (s.responsible_train == "sim" || s.sequence_check == "nets"))) {
      free = FreeCells(map.grid, s.sim_clearance);
      Require(!free.empty(), "real: " + name + ": the built map has no free cell with " +
                                 std::to_string(s.sim_clearance) + " m clearance");
      bm["sim_free_area_m2"] =
          static_cast<double>(free.size()) * map.grid.resolution() * map.grid.resolution();
    }
    SampleFreePoses(map.grid, free, s.sim_free_poses, jitter_rng, sim_poses);
    const Dataset sim_data = ScanPoses(sim_world, sim_poses, true, DeriveSeed(ctx.seed, 200 + bs));
    std::optional<MapFreeEvaluation> map_free;
    if (map_free_here) {
      map_free =
          EvaluateMapFree(b, real, split, sim_world, free, s.map_free, ctx.seed, bs, ctx.threads);
      bm["ann_responsible"] = MapFreeJson(*map_free, s, split.test);
      log::Infof(
          "real: %s: responsible nets (%d x %d regions, %s-trained): median %.2f m, mean region "
          "accuracy %.3f on the real test scans; sequence vote (%d x %d regions): median %.2f m, "
          "%.0f us/scan",
          name.c_str(), s.map_free.ensemble, map_free->members[0].regions(),
          s.responsible_train.c_str(), Summarize(map_free->test.position_m).median,
          map_free->mean_region_accuracy, s.map_free.ensemble, map_free->sequence_regions,
          SequenceMedian(*map_free, split.test), Median(map_free->sequence_update_us));
    }
    const nn::TrainData sim_train = BuildTrainData(sim_data, codec);
    opt.seed = DeriveSeed(ctx.seed, 300 + bs);
    const TrainedScanNet sim_net = TrainScanNetwork(opt, sim_train, &test, name + " sim");
    const ScanNetErrors sim_eval = EvaluateScanNet(sim_net.network, codec, real, split.test);
    bm["ann_sim"] = ErrJson(sim_eval);
    bm["ann_sim"]["train_scans"] = sim_data.size();
    bm["sim_to_real_gap_median_m"] = Median(sim_eval.position_m) - Median(real_eval.position_m);
    bm["laser"] = {
        {"beams", geom.size()}, {"no_return_fraction", dropout}, {"no_return_m", geom.max_range}};
    AddCdf(cdf_fig, name + "_real", name + " real-trained", real_eval.position_m);
    AddCdf(cdf_fig, name + "_sim", name + " sim-trained", sim_eval.position_m);
    if (map_free) {
      AddCdf(cdf_fig, name + "_responsible",
             name + " responsible (" + s.responsible_train + "-trained)",
             map_free->test.position_m);
    }
    if (b.raw_odometry.empty()) {
      bm["dead_reckoning"] = nullptr;
      r.notes.push_back(name +
                        ": the log's ODOM/FLASER poses are SLAM-corrected (PROVENANCE.md), no "
                        "raw odometry, so no dead-reckoning comparison.");
      continue;
    }
    // 4. Dead reckoning from the first reference pose, at the test scans.
    const std::vector<Pose2D> dr_pose = DeadReckoningPoses(b);
    std::vector<double> dr_err;
    for (size_t i : split.test) dr_err.push_back(Distance(dr_pose[i], b.scans[i].robot_pose));
    bm["dead_reckoning"] = {{"position_error_m", ToJson(Summarize(dr_err))}};
    bm["ann_real_minus_dr_median_m"] = Median(real_eval.position_m) - Median(dr_err);
    if (map_free) {
      bm["ann_responsible_minus_dr_median_m"] = Median(map_free->test.position_m) - Median(dr_err);
      WriteSegmentComparison(b, dr_pose, *map_free, s, ctx, bm, r);
    }

    // 5. The localizers on the raw log, reading the global network or the
    // ensemble.
    NetworkPoseSourceOptions so;
    so.stddev_x = so.stddev_y = std::max(0.3, Median(sim_eval.position_m));
    so.stddev_theta = DegToRad(std::max(5.0, Median(sim_eval.heading_deg)));
    NetworkPoseSource global_source({NetworkPart{&sim_net.network, codec}}, so);
    std::optional<ResponsibleEnsembleSource> ensemble_source;
    if (localizer_network == "ensemble") {
      ensemble_source.emplace(map_free->members, map_free->stddev_xy_m, map_free->stddev_theta_rad);
    }
    PoseMeasurementSource& source =
        ensemble_source ? static_cast<PoseMeasurementSource&>(*ensemble_source) : global_source;
    RunRawLogLocalizers(b, map.grid, s, source, ensemble_source.has_value(), ctx, r);
  }
  if (!cdf_fig.series.empty()) {
    r.figures.push_back(FigureRef::From(
        io::WriteFigure(cdf_fig, ctx.Path("ann_error_cdf.png")),
        "Empirical CDF of the scan -> pose network's position error (m, log scale) on the "
        "held-out trajectory segments: the global network trained on real scans, and on "
        "scans simulated in the built map; the responsible networks"));
  }
  AddTargetsAndNotes(s, r);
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
