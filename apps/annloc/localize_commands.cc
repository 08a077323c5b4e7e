// annloc localize | replay: run one localizer (dr, markov, mcl, ekf, ann,
// hybrid) on a simulated run in a world or on a recorded CARMEN log, and
// write the estimated trajectory, its scores and the map with truth,
// odometry and estimate drawn. (`annloc map` belongs to the real-data
// commands.)
//
//   annloc localize rooms --method hybrid --scenario global -o out/
//   annloc localize run.log --world rooms --method mcl -o out/
//   annloc replay run.log --method ekf --net out/net --map maps/willow/map.yaml -o out/
//
// Outputs in OUTDIR: trajectory.csv (localize_run.h's WriteTrajectoryCsv),
// metrics.json (ScoreJson plus the run's settings; scores need a truth:
// TRUEPOS lines in a log), map.png (truth green, odometry red, estimate blue),
// view.html (the replay page, io/run_view.h, with view_frames.jsonl and
// view_map.png).
// On a log, the laser (beams, field of view, beam angles, max range) is the
// one of the log's first front laser message unless --beams is given (then
// the world's laser with that many beams, and every scan must match it).
// The networks of ekf/ann/sequence/hybrid come from --model (a model
// directory, `annloc train`), or from --net (a ResponsibleNets directory, as
// saved by the compare and grid experiments); without either, a model is
// trained as `annloc train` would and saved in OUTDIR/model. A model must
// read the laser's beam geometry and, unless --allow-other-map, be trained on
// the map used. replay scores against TRUEPOS when the log has it, else
// against the log's own poses (a SLAM-corrected log; --truth); with --pairing
// (a raw log and the pairing of its scans with a corrected log's poses,
// io/csail_pairing.h) against the paired corrected poses.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iterator>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/common/log.h"
#include "annloc/common/random.h"
#include "annloc/experiments/grid_experiment.h"
#include "annloc/experiments/localize_run.h"
#include "annloc/experiments/real_experiment.h"
#include "annloc/io/carmen.h"
#include "annloc/io/csail_pairing.h"
#include "annloc/io/image.h"
#include "annloc/io/learned_io.h"
#include "annloc/io/limits.h"
#include "annloc/io/model_io.h"
#include "annloc/io/output_guard.h"
#include "annloc/io/posed_scans.h"
#include "annloc/io/report.h"
#include "annloc/io/world_file.h"
#include "annloc/learned/known_pose_mapper.h"
#include "annloc/learned/localization_model.h"
#include "annloc/learned/metrics.h"
#include "annloc/learned/responsible_nets.h"
#include "annloc/localization/factory.h"
#include "apps/annloc/bag_commands.h"
#include "apps/annloc/commands.h"
#include "apps/annloc/train_commands.h"

namespace annloc::cli {
namespace {

// The product hybrid's candidates: the fine members' (narrow, accurate in
// their regions) followed by the per-scan ensemble's (with the model's
// validated, broad spread, which covers a weak model's errors).
class HybridCandidateSource : public PoseMeasurementSource {
 public:
  HybridCandidateSource(const LocalizationModel& model, const ProductCandidates& c)
      : fine_(model.VoteMembers(), c.stddev_xy_m, c.stddev_theta_rad, c.per_member),
        coarse_(model.members, model.stddev_xy_m, model.stddev_theta_rad) {}
  std::optional<PoseEstimate> Measure(const LaserScan& scan) override {
    return coarse_.Measure(scan);
  }
  std::vector<PoseEstimate> Hypotheses(const LaserScan& scan) override {
    std::vector<PoseEstimate> out = fine_.Hypotheses(scan);
    for (PoseEstimate& e : coarse_.Hypotheses(scan)) out.push_back(e);
    return out;
  }

 private:
  ResponsibleEnsembleSource fine_;
  ResponsibleEnsembleSource coarse_;
};

namespace fs = std::filesystem;

struct LocalizeArgs {
  std::string input;  // world or log
  std::string world;  // --world / --map for logs
  std::string method = "mcl";
  std::string net;
  std::string model;
  std::string truth = "auto";
  std::string pairing;  // --pairing: raw log <-> corrected poses
  bool allow_other_map = false;
  bool quick = false;
  int threads = 2;
  LaserArgs laser;
  std::optional<int> particles;
  std::optional<int> beams;
  std::string scenario = "tracking";
  std::string path = "loop";
  double duration = 60.0;
  int scan_every = 4;
  uint64_t seed = 1;
  std::string output;
  BagReadArgs bag;  // a .bag input: its topics and frames
};

// Memory (bytes) a simulated run keeps: per step when its records are all
// kept (a kidnapped run), per record when they are made as the run goes
// (the scores' and the map's few numbers).
constexpr double kKeptStepBytes = 13e3;
constexpr double kStreamedRecordBytes = 128;

bool LooksLikeLog(const std::string& s) {
  const auto ends = [&](const std::string& suffix) {
    return s.size() >= suffix.size() &&
           s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  return ends(".log") || ends(".log.gz") || ends(".clf") || ends(".txt") || ends(".gz");
}

// The world's network: --net, or a quick one trained and saved in OUTDIR/net.
ResponsibleNets LoadOrTrainNet(const LocalizeArgs& a, const WorldSpec& spec, const fs::path& out,
                               double* stddev_xy, double* stddev_theta) {
  ResponsibleNets nets;
  if (!a.net.empty()) {
    nets = io::ReadResponsibleNets(a.net);
  } else {
    log::Infof("training a network for '%s' (use --net to reuse one)", spec.source.c_str());
    LatticeOptions lo;
    lo.spacing_m = 0.5;
    lo.headings = 8;
    lo.max_points = 400;
    ResponsibleNetsOptions o;
    o.split.regions = 4;
    o.region_net.hidden = {32};
    o.region_net.trainer.max_epochs = 150;
    o.classifier.trainer.max_epochs = 100;
    o.seed = DeriveSeed(a.seed, 2);
    nets = ResponsibleNets::Train(CollectLattice(spec, lo, DeriveSeed(a.seed, 1)), o);
    io::WriteResponsibleNets(out / "net", nets);
  }
  Require(nets.beams() == spec.laser.beams,
          "--net: the network reads " + std::to_string(nets.beams()) + " beams, the laser has " +
              std::to_string(spec.laser.beams));
  // Measurement noise from held-out poses (median error, floored).
  const Dataset test = CollectTestPoses(spec, 100, 0.1, DeriveSeed(a.seed, 3));
  const PoseErrors e = EvaluateNets(nets, test);
  const ErrorStats pe = Summarize(e.position_m), he = Summarize(e.heading_deg);
  *stddev_xy = std::max(0.05, std::isfinite(pe.median) ? pe.median : 1.0);
  *stddev_theta = DegToRad(std::max(2.0, std::isfinite(he.median) ? he.median : 30.0));
  return nets;
}

const std::vector<std::string>& CliMethods() {
  static const std::vector<std::string> m = {"dr",  "markov",   "mcl",   "ekf",
                                             "ann", "sequence", "hybrid"};
  return m;
}

bool NeedsNetworks(const std::string& method) {
  return method == "ekf" || method == "ann" || method == "sequence" || method == "hybrid";
}

// The reference pose of every front laser message of a corrected log: the
// laser line's own pose, as the known-pose mapper reads it.
std::vector<Pose2D> LogPoses(const io::CarmenLog& log, const std::string& name) {
  std::vector<Pose2D> out;
  for (const PosedScan& s : io::PosedScansFromCarmen(log, name, io::MapPoseSource::kLaserPose)) {
    out.push_back(s.robot_pose);
  }
  return out;
}

// The records of a raw log paired with a corrected one (--pairing): every
// front-laser scan from the first paired one to the last, with its own
// odometry; the paired ones carry the corrected pose as their reference.
std::vector<LocalizeRecord> PairedRecords(const io::CarmenLog& log, const std::string& log_name,
                                          const std::string& pairing_path,
                                          std::vector<LocalizeRecord> records) {
  const std::vector<io::CsailPair> pairs = io::ReadCsailPairing(pairing_path);
  io::CheckCsailPairing(pairs, pairing_path, log, log_name);
  // RecordsFromCarmen leaves out the front scans before the first odometry.
  const size_t front = static_cast<size_t>(std::count_if(
      log.lasers.begin(), log.lasers.end(),
      [](const io::CarmenLaser& l) { return l.kind != io::CarmenLaser::Kind::kRlaser; }));
  const size_t skipped = front - records.size();
  for (const io::CsailPair& p : pairs) {
    Require(static_cast<size_t>(p.raw_index) >= skipped,
            pairing_path + ":" + std::to_string(p.line) + ": raw scan " +
                std::to_string(p.raw_index) + " of '" + log_name +
                "' comes before its first "
                "odometry");
  }
  for (LocalizeRecord& r : records) r.truth.reset();
  const size_t first = static_cast<size_t>(pairs.front().raw_index) - skipped;
  const size_t last = static_cast<size_t>(pairs.back().raw_index) - skipped;
  for (const io::CsailPair& p : pairs) {
    records[static_cast<size_t>(p.raw_index) - skipped].truth = p.corrected;
  }
  std::vector<LocalizeRecord> out(
      std::make_move_iterator(records.begin() + static_cast<long>(first)),
      std::make_move_iterator(records.begin() + static_cast<long>(last) + 1));
  out.front().odometry.previous = out.front().odometry.current;
  return out;
}

// The errors at the held-out segments of the real-data experiment
// (SegmentSplit: the scored scans cut into 10 segments in time, every 5th
// from the 3rd held out), so a replay compares with its figures. 'score'
// scores every record from the first (one error per record with a truth).
nlohmann::json HeldOutSegmentsJson(const LocalizeScore& score) {
  constexpr int kSegments = 10, kEvery = 5, kOffset = 2;
  const size_t scored = score.position_error_m.size();
  nlohmann::json j = {{"segments", kSegments}, {"every", kEvery}, {"offset", kOffset}};
  if (scored < static_cast<size_t>(kSegments)) return nullptr;
  const SegmentSplitResult split = SegmentSplit(scored, kSegments, kEvery, kOffset);
  std::vector<double> pe, he;
  for (size_t k : split.test) {
    pe.push_back(score.position_error_m[k]);
    he.push_back(score.heading_error_deg[k]);
  }
  j["scans"] = split.test.size();
  j["position_error_m"] = ToJson(Summarize(pe));
  j["heading_error_deg"] = ToJson(Summarize(he));
  return j;
}

nlohmann::json Percentiles(std::vector<double> v) {
  std::vector<double> f;
  for (double x : v) {
    if (std::isfinite(x)) f.push_back(x);
  }
  if (f.empty()) return {{"median", nullptr}, {"p95", nullptr}};
  const ErrorStats s = Summarize(f);
  return {{"median", s.median}, {"p95", s.p95}};
}

void RunLocalize(const LocalizeArgs& a, bool replay) {
  Require(std::find(CliMethods().begin(), CliMethods().end(), a.method) != CliMethods().end(),
          "--method: unknown method '" + a.method +
              "' (valid: dr, markov, mcl, ekf, ann, sequence, hybrid)");
  Require(a.model.empty() || a.net.empty(), "--model and --net: give one of them");
  const fs::path out(a.output);
  io::CheckOutputDirectories({{"-o", out}}, {{"input", a.input}});
  io::EnsureDirectory(out);
  const bool is_log =
      replay || ((LooksLikeLog(a.input) || IsBagPath(a.input)) && fs::is_regular_file(a.input));

  // The model first: it may carry the map.
  std::optional<io::LoadedModel> loaded;
  if (!a.model.empty()) loaded = io::ReadModel(a.model);
  std::string world_name = is_log ? a.world : a.input;
  WorldSpec spec;
  if (world_name.empty()) {
    Require(is_log && loaded && loaded->map,
            (replay ? std::string("replay") : std::string("localize")) +
                ": a log needs --map MAP.yaml (or --world WORLD), or a --model that holds its map");
    spec.world.grid = *loaded->map;
    spec.world.name = a.model + "/map.yaml";
    spec.source = spec.world.name;
  } else {
    spec = io::LoadWorld(world_name);
  }
  std::optional<io::CarmenLog> log;
  if (is_log) {
    io::CarmenReadOptions ro;
    ro.skip_bad_lines = true;
    log = ReadLogOrBag(a.input, ro, a.bag);
  }
  const std::optional<LaserOptions> laser_arg = LaserFromArgs(a.laser);
  // A log without laser options: the laser is the one that took its scans.
  const bool laser_from_log = is_log && !a.beams && !laser_arg;
  if (laser_from_log) {
    spec.laser = LaserFromCarmen(*log, spec.laser, a.input);
  } else if (laser_arg) {
    spec.laser = *laser_arg;
  } else if (a.beams) {
    io::LaserOverrides ov;
    ov.beams = a.beams;
    spec.laser = io::ApplyLaserOverrides(spec.laser, ov);
  }
  if (loaded) {
    CheckModelLaser(loaded->model, spec.laser, a.model,
                    is_log ? "the log '" + a.input + "'" : "the world's laser");
    const MapIdentity here = IdentifyMap(spec.world.grid);
    Require(a.allow_other_map || here.hash == loaded->model.map.hash,
            "the model '" + a.model + "' was trained on map " + loaded->model.map.hash + ", '" +
                spec.source + "' is map " + here.hash + " (--allow-other-map to run anyway)");
  }

  // The records: kept in 'records' (a log, a kidnapped run), or made by the
  // simulator as the run goes (a tracking or global run), so that the
  // memory of a long run does not grow with its duration. 'each_record'
  // hands them out in order and returns their count, 'record_count', the
  // first being 'first'.
  std::vector<LocalizeRecord> records;
  std::function<size_t(const std::function<void(const LocalizeRecord&)>&)> each_record;
  size_t record_count = 0;
  LocalizeRecord first;
  size_t score_from = 0;
  std::string truth_used = "simulation";
  double log_max_range = spec.laser.max_range;  // the laser's own, for metrics
  if (is_log) {
    if (a.scenario == "kidnapped") {
      throw InputError("--scenario kidnapped needs a simulated run (a log cannot be teleported)");
    }
    records = RecordsFromCarmen(*log, spec.laser, a.input);
    const bool has_truepos =
        std::any_of(records.begin(), records.end(),
                    [](const LocalizeRecord& r) { return r.truth.has_value(); });
    std::string truth = a.truth;
    if (truth == "auto") truth = !a.pairing.empty() ? "pairing" : has_truepos ? "truepos" : "log";
    Require(truth != "truepos" || has_truepos,
            "--truth truepos: the log '" + a.input + "' has no TRUEPOS lines");
    Require(a.pairing.empty() || truth == "pairing" || truth == "none",
            "--truth " + truth +
                ": with --pairing the reference poses are the pairing's "
                "(--truth pairing or none)");
    Require(truth != "pairing" || !a.pairing.empty(), "--truth pairing needs --pairing FILE");
    if (!a.pairing.empty()) {
      records = PairedRecords(*log, a.input, a.pairing, std::move(records));
      if (truth == "none") {
        for (LocalizeRecord& r : records) r.truth.reset();
      }
    } else if (truth == "log") {
      const std::vector<Pose2D> poses = LogPoses(*log, a.input);
      Require(poses.size() == records.size(), a.input + ": " + std::to_string(poses.size()) +
                                                  " laser poses for " +
                                                  std::to_string(records.size()) + " scans");
      for (size_t i = 0; i < records.size(); ++i) records[i].truth = poses[i];
    } else if (truth == "none") {
      for (LocalizeRecord& r : records) r.truth.reset();
    }
    truth_used = truth;
    log.reset();  // the records hold what the run reads
    // The map-based localizers read what a map built from a log holds.
    log_max_range = spec.laser.max_range;
    if (spec.laser.max_range > kLogMapMaxRange && laser_from_log) {
      spec.laser.max_range = kLogMapMaxRange;
      for (LocalizeRecord& r : records) {
        r.scan.max_range = kLogMapMaxRange;
        for (float& v : r.scan.ranges) v = std::min(v, static_cast<float>(kLogMapMaxRange));
      }
    }
  } else {
    PathOptions po;
    po.loop_laps = 20;
    // A global run starts at a seed-drawn point of the path (a time in
    // [0, duration) of a drive that long longer): the seeds vary the start.
    double offset_s = 0.0;
    if (a.scenario == "global") {
      Rng rng(DeriveSeed(a.seed, 0x6c6f63));
      offset_s = Uniform(rng, 0.0, a.duration);
    }
    const auto drive = [&spec, &a, po,
                        offset_s](const std::function<void(const LocalizeRecord&)>& on_record) {
      return DriveRecords(spec, a.path, a.duration + offset_s, a.seed, po, offset_s, a.scan_every,
                          on_record);
    };
    const double run_steps = (a.duration + offset_s) / spec.robot.dt;
    if (a.scenario == "kidnapped") {
      io::CheckMemoryCost("--duration " + std::to_string(a.duration), run_steps * kKeptStepBytes);
      drive([&records](const LocalizeRecord& r) { records.push_back(r); });
      Require(!records.empty(), "localize: no scans");
      records = KidnapRecords(records, 0, records.size() * 2 / 3, &score_from);
    } else {
      io::CheckMemoryCost("--duration " + std::to_string(a.duration),
                          run_steps / a.scan_every * kStreamedRecordBytes);
      // A first drive counts the records (the replay page spaces its frames
      // by the count); the run drives again, with the same seed.
      record_count = drive([&first, &record_count](const LocalizeRecord& r) {
        if (record_count++ == 0) first = r;
      });
      each_record = drive;
    }
  }
  if (!each_record) {
    Require(!records.empty(), "localize: no scans");
    records.front().odometry.previous = records.front().odometry.current;
    record_count = records.size();
    first = records.front();
    each_record = [&records](const std::function<void(const LocalizeRecord&)>& on_record) {
      for (const LocalizeRecord& r : records) on_record(r);
      return records.size();
    };
  }
  Require(record_count > 0, "localize: no scans");
  const LocalizeScoring scoring;
  // A simulated run has a truth at every record.
  const size_t scored = records.empty()
                            ? record_count
                            : static_cast<size_t>(std::count_if(
                                  records.begin() + static_cast<long>(score_from), records.end(),
                                  [](const LocalizeRecord& r) { return r.truth.has_value(); }));
  Require(truth_used == "none" || scored >= static_cast<size_t>(scoring.hold_scans),
          a.input + ": " + std::to_string(scored) + " scans with a reference pose, at least " +
              std::to_string(scoring.hold_scans) +
              " needed to score (--truth none to run unscored)");

  // The networks.
  LocalizerOptions opts = ProductLocalizerOptions();
  if (a.particles) {
    Require(*a.particles >= 1, "--particles must be >= 1");
    opts.mcl.max_particles = *a.particles;
    opts.mcl.min_particles = std::min(opts.mcl.min_particles, *a.particles);
    opts.mcl.global_particles = std::max(opts.mcl.min_particles, *a.particles);
    opts.hybrid.mcl.max_particles = *a.particles;
    opts.hybrid.mcl.min_particles = std::min(opts.hybrid.mcl.min_particles, *a.particles);
    opts.hybrid.mcl.global_particles = std::max(opts.hybrid.mcl.min_particles, *a.particles);
  }
  fs::create_directories(out);
  std::optional<ResponsibleNets> nets;
  std::unique_ptr<PoseMeasurementSource> source;
  std::optional<LocalizationModel> model;
  size_t net_bytes = 0;
  bool trained_here = false;
  if (NeedsNetworks(a.method) && !a.net.empty()) {
    Require(a.method != "sequence", "--method sequence needs a --model (not --net)");
    double sxy = 0.1, sth = 0.05;
    nets = LoadOrTrainNet(a, spec, out, &sxy, &sth);
    source = std::make_unique<ResponsibleNetsSource>(*nets, sxy, sth);
    net_bytes = nets->ByteSize();
  } else if (NeedsNetworks(a.method)) {
    if (loaded) {
      model = std::move(loaded->model);
    } else {
      log::Infof(
          "no --model: training one as `annloc train%s` would (saved in %s; pass --model to reuse "
          "it)",
          a.quick ? " --quick" : "", (out / "model").c_str());
      ModelSource src;
      src.grid = spec.world.grid;
      src.laser = spec.laser;
      src.name = is_log ? a.input : spec.source;
      TrainArgs ta;
      ta.seed = a.seed;
      ta.threads = a.threads;
      ta.quick = a.quick;
      model = TrainFromSource(src, ta);
      io::WriteModel(out / "model", *model, &spec.world.grid);
      trained_here = true;
    }
    if (model->laser.max_range != spec.laser.max_range)
      model->laser.max_range = spec.laser.max_range;
    // The hybrid proposes around the fine members' answers in their
    // regions (the sequence vote's members, ProductCandidateOptions); the
    // other methods read the per-scan ensemble's single answer.
    if (a.method == "hybrid") {
      source = std::make_unique<HybridCandidateSource>(*model, ProductCandidateOptions());
    } else {
      source = std::make_unique<ResponsibleEnsembleSource>(model->members, model->stddev_xy_m,
                                                           model->stddev_theta_rad);
    }
    net_bytes = model->ByteSize();
  }
  std::unique_ptr<Localizer> loc;
  if (a.method == "sequence") {
    loc = std::make_unique<SequenceLocalizer>(*model, &spec.world.grid);
  } else {
    loc = MakeMethod(a.method, spec.world.grid, spec.laser, opts, a.seed, source.get(), nullptr,
                     net_bytes);
  }
  const std::optional<Pose2D> start = first.truth;
  if (a.scenario == "global") {
    loc->ResetGlobal();
  } else {
    // Tracking from the true start when known, else from the first odometry
    // pose (a log whose odometry frame is the map frame).
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    cov(0, 0) = cov(1, 1) = 0.01;
    cov(2, 2) = DegToRad(5.0) * DegToRad(5.0);
    loc->Reset(start.value_or(first.odometry_pose), cov);
  }
  // The run, its outputs written as it goes: the replay page's frames
  // (view.html), the trajectory, the scores and the map's lines.
  LocalizeViewRecorder view(out, a.method + " " + a.scenario + " on " + a.input, spec.world,
                            spec.laser, record_count, first, a.method, source.get(),
                            {{"world", spec.source}, {"seed", std::to_string(a.seed)}});
  TrajectoryCsvWriter trajectory(out / "trajectory.csv");
  LocalizeScorer scorer(scoring, score_from);
  std::vector<double> update_us;
  update_us.reserve(record_count);
  io::Polyline truth_line{{}, io::kTruthColor, "truth"};
  io::Polyline odo_line{{}, io::kOdometryColor, "odometry"};
  io::Polyline est_line{{}, io::kEstimateColor, "estimate"};
  std::vector<Pose2D> odometry_poses;
  // Odometry drawn in the map frame: anchored at the first truth (or the
  // first estimate) like dead reckoning.
  std::optional<Pose2D> anchor = start;
  bool has_truth = false;
  size_t index = 0;
  const size_t ran = each_record([&](const LocalizeRecord& r) {
    double us = 0.0;
    const PoseEstimate e = UpdateTimed(*loc, r, &us);
    update_us.push_back(us);
    view.Observe(index, r, *loc, e);
    trajectory.Add(r, e, us);
    scorer.Add(index, r, e);
    has_truth = has_truth || r.truth.has_value();
    if (r.truth) truth_line.points.push_back(r.truth->translation());
    if (!anchor && e.valid) anchor = e.pose;
    if (e.valid) est_line.points.push_back(e.pose.translation());
    odometry_poses.push_back(r.odometry_pose);
    ++index;
  });
  Require(ran == record_count, "localize: the simulated run changed between its drives");
  const fs::path page = view.Finish();
  const LocalizeScore score = scorer.Score(update_us);

  trajectory.Commit();
  nlohmann::json m = ScoreJson(score, loc->RuntimeBytes(), record_count);
  m["update_us"] = Percentiles(update_us);
  m["truth"] = truth_used;
  if (!a.pairing.empty()) m["pairing"] = a.pairing;
  if (is_log && truth_used != "none") m["held_out_segments"] = HeldOutSegmentsJson(score);
  m["method"] = a.method;
  m["scenario"] = a.scenario;
  m["input"] = a.input;
  m["world"] = spec.source;
  m["seed"] = a.seed;
  m["has_truth"] = has_truth;
  m["scored_from_scan"] = score_from;
  m["model"] = !a.model.empty() ? nlohmann::json(a.model)
               : trained_here   ? nlohmann::json((out / "model").string())
                                : nlohmann::json(nullptr);
  m["model_trained_here"] = trained_here;
  m["laser"] = {{"source", laser_from_log ? "log" : "world"},
                {"beams", spec.laser.beams},
                {"fov_deg", RadToDeg(spec.laser.fov)},
                {"first_beam_deg", RadToDeg(spec.laser.mount.theta + spec.laser.angle_min())},
                {"max_range_m", log_max_range}};
  io::WriteJsonFile(out / "metrics.json", m);

  io::RenderOptions ro;
  ro.scale = std::clamp(
      800 / std::max(1, std::max(spec.world.grid.width(), spec.world.grid.height())), 1, 8);
  ro.line_width = 2;
  if (anchor) {
    const Pose2D a0 = first.odometry_pose;
    for (const Pose2D& p : odometry_poses) {
      odo_line.points.push_back((*anchor * Between(a0, p)).translation());
    }
  }
  ro.trajectories = {truth_line, odo_line, est_line};
  io::WritePng((out / "map.png").string(), io::RenderWorld(spec.world, ro));

  std::printf(
      "%s %s on %s: %zu scans, position error median %.3f m p95 %.3f m, heading "
      "median %.2f deg, localized at scan %s, %.1f us per update\n",
      a.method.c_str(), a.scenario.c_str(), a.input.c_str(), record_count, score.position.median,
      score.position.p95, score.heading.median,
      score.time_to_localize ? std::to_string(*score.time_to_localize).c_str() : "never",
      score.update_us_median);
  std::printf("wrote %s, %s, %s\n", (out / "trajectory.csv").c_str(),
              (out / "metrics.json").c_str(), (out / "map.png").c_str());
  std::printf("view: %s\n", page.c_str());
}

void AddCommon(CLI::App* c, LocalizeArgs* a) {
  c->add_option("--method", a->method, "dr|markov|mcl|ekf|ann|sequence|hybrid")
      ->capture_default_str();
  c->add_option("--model", a->model,
                "model directory (`annloc train`; default for ekf/ann/sequence/hybrid: train "
                "one)");
  c->add_option("--net", a->net, "network directory (ResponsibleNets) instead of a model");
  c->add_flag("--allow-other-map", a->allow_other_map,
              "run a model trained on another map than the one used");
  c->add_flag("--quick", a->quick, "train a quick model when none is given");
  c->add_option("--threads", a->threads, "threads of a training")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  AddLaserOptions(c, &a->laser, true);
  c->add_option("--particles", a->particles, "max particles of mcl/hybrid");
  c->add_option("--beams", a->beams,
                "laser beams (override the world's laser; without it, a log's laser geometry "
                "comes from its scans)");
  c->add_option("--scenario", a->scenario,
                "tracking|global|kidnapped (a simulated global run starts at a point of the "
                "path drawn from --seed)")
      ->check(CLI::IsMember({"tracking", "global", "kidnapped"}))
      ->capture_default_str();
  c->add_option("--seed", a->seed, "seed of the run and the localizer")->capture_default_str();
  c->add_option("-o,--output", a->output, "output directory")->required();
}

}  // namespace

void RegisterLocalizeCommands(CLI::App& app) {
  auto args = std::make_shared<LocalizeArgs>();
  CLI::App* loc = app.add_subcommand(
      "localize", "run a localizer on a simulated run in WORLD or on a CARMEN log");
  loc->add_option("input", args->input, "world (name or file) or CARMEN log")->required();
  loc->add_option("--world,--map", args->world,
                  "the world of a log (name, world file or map YAML)");
  loc->add_option("--path", args->path, "simulated path: loop|lawnmower|spiral|line|rotate")
      ->capture_default_str();
  loc->add_option("--duration", args->duration, "simulated run length (s)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  loc->add_option("--scan-every", args->scan_every, "simulation steps per scan used")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  AddCommon(loc, args.get());
  loc->callback([args] { RunLocalize(*args, false); });

  auto rargs = std::make_shared<LocalizeArgs>();
  CLI::App* rep = app.add_subcommand("replay", "run a localizer on a CARMEN log");
  rep->add_option("log", rargs->input, "CARMEN log (plain or gzip) or ROS bag (.bag)")
      ->required()
      ->check(CLI::ExistingFile);
  rep->add_option("--world,--map", rargs->world,
                  "the log's world (name, world file or map YAML; default: the --model's map)");
  rep->add_option("--truth", rargs->truth,
                  "reference poses: auto (TRUEPOS if the log has them, else the log's own "
                  "poses, as in a SLAM-corrected log; the pairing's with --pairing), truepos, "
                  "log, pairing, none")
      ->check(CLI::IsMember({"auto", "truepos", "log", "pairing", "none"}))
      ->capture_default_str();
  rep->add_option("--pairing", rargs->pairing,
                  "pairing of this raw log's scans with a corrected log's poses (as "
                  "data/mit-csail/csail-corrected-to-raw.txt): replays every scan from the first "
                  "paired one to the last, scored at the paired ones")
      ->check(CLI::ExistingFile);
  AddCommon(rep, rargs.get());
  AddBagReadOptions(rep, &rargs->bag);
  rep->callback([rargs] { RunLocalize(*rargs, true); });
}

}  // namespace annloc::cli
