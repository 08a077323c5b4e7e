// annloc bag from-carmen | to-carmen | info: CARMEN logs <-> ROS 1 bags.
//
//   annloc bag from-carmen data/mit-csail/mit-csail.clf.gz -o csail.bag
//       --pairing data/mit-csail/csail-corrected-to-raw.txt
//   annloc bag to-carmen csail.bag -o csail.log
//   annloc bag info csail.bag
//
// A bag made from a log holds, per front laser message (FLASER, ROBOTLASER1,
// RAWLASER1) in file order: the scan as sensor_msgs/LaserScan on /scan
// (frame 'laser', no returns as +Inf), the odometry pose of the message as
// the tf odom -> base_link at the scan's time on /tf, and, when the scan has
// a reference pose, that pose (map frame) as nav_msgs/Odometry on
// /base_pose_ground_truth (stageros' name). The laser's mounting is one
// latched tf base_link -> laser on /tf_static. Reference poses come from the
// log's TRUEPOS messages (the nearest within 0.05 s) or from --pairing, a
// file of rows "corrected_idx raw_idx ipc_time logger_time raw_x raw_y
// raw_theta x y theta" (data/mit-csail/csail-corrected-to-raw.txt: raw_idx
// counts the log's front laser messages from 0). Times are the messages'
// ipc_timestamp (Unix time in real logs).
//
// to-carmen reads the scan topic, interpolates the odometry tf at each scan
// and takes the reference pose nearest in time (within 0.05 s), and writes a
// CARMEN log (io/carmen.h's writer: FLASER when the laser has its geometry,
// else ROBOTLASER1; TRUEPOS only for scans with a reference pose).
#include "apps/annloc/bag_commands.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/common/log.h"
#include "annloc/experiments/localize_run.h"
#include "annloc/io/atomic_file.h"
#include "annloc/io/carmen.h"
#include "annloc/io/csail_pairing.h"
#include "annloc/sensor/laser.h"
#include "apps/annloc/commands.h"
#include "ros/rosbag_io.h"

namespace annloc::cli {
namespace {

namespace rb = annloc::rosbag_io;

struct BagArgs {
  std::string input;
  std::string output;
  std::string pairing;
  size_t first = 0;
  size_t count = 0;  // 0: to the end
  BagReadArgs read;
  std::string map_frame = "map";
  std::string laser_frame = "laser";
};

constexpr double kTruthToleranceS = 0.05;

void RunFromCarmen(const BagArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  const io::CarmenLog log = io::ReadCarmenLog(a.input);
  const LaserOptions laser = LaserFromCarmen(log, LaserOptions{}, a.input);
  std::vector<LocalizeRecord> records = RecordsFromCarmen(log, laser, a.input, kTruthToleranceS);
  if (!a.pairing.empty()) {
    const size_t front = static_cast<size_t>(std::count_if(
        log.lasers.begin(), log.lasers.end(),
        [](const io::CarmenLaser& l) { return l.kind != io::CarmenLaser::Kind::kRlaser; }));
    Require(front == records.size(), "--pairing: " + a.input +
                                         " has front laser messages without odometry, so its "
                                         "indices cannot be paired");
    for (const io::CsailPair& p : io::ReadCsailPairing(a.pairing)) {
      Require(static_cast<size_t>(p.raw_index) < records.size(),
              "--pairing: " + a.pairing + ": raw index " + std::to_string(p.raw_index) +
                  " is beyond the log's " + std::to_string(records.size()) + " scans");
      records[static_cast<size_t>(p.raw_index)].truth = p.corrected;
    }
  }
  Require(a.first < records.size(), "--first " + std::to_string(a.first) + ": the log has " +
                                        std::to_string(records.size()) + " scans");
  const size_t end = a.count == 0 ? records.size() : std::min(records.size(), a.first + a.count);

  rb::BagContents c;
  rb::BagTransform mount;
  mount.stamp = records[a.first].time;
  mount.parent = a.read.base_frame;
  mount.child = a.laser_frame;
  mount.x = laser.mount.x;
  mount.y = laser.mount.y;
  mount.theta = laser.mount.theta;
  c.tf_static.push_back(mount);
  size_t truths = 0;
  for (size_t i = a.first; i < end; ++i) {
    const LocalizeRecord& r = records[i];
    rb::BagScan s;
    s.stamp = r.time;
    s.frame_id = a.laser_frame;
    s.angle_min = r.scan.angle_min;
    s.angle_increment = r.scan.angle_increment;
    s.range_min = r.scan.min_range;
    s.range_max = r.scan.max_range;
    if (i + 1 < end) s.scan_time = std::max(0.0, records[i + 1].time - r.time);
    s.ranges = r.scan.ranges;
    for (float& v : s.ranges) {
      if (v >= r.scan.max_range) v = std::numeric_limits<float>::infinity();
    }
    c.scans.push_back(std::move(s));
    rb::BagTransform odom;
    odom.stamp = r.time;
    odom.parent = a.read.odom_frame;
    odom.child = a.read.base_frame;
    odom.x = r.odometry_pose.x;
    odom.y = r.odometry_pose.y;
    odom.theta = r.odometry_pose.theta;
    c.tf.push_back(odom);
    if (r.truth) {
      rb::BagPose p;
      p.stamp = r.time;
      p.frame_id = a.map_frame;
      p.child_frame_id = a.read.base_frame;
      p.x = r.truth->x;
      p.y = r.truth->y;
      p.theta = r.truth->theta;
      c.truth.push_back(p);
      ++truths;
    }
  }
  rb::WriteBag(a.output, c, a.read.topics);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  log::Infof("bag: %zu scans (%d beams), %zu reference poses, %.1f s of log -> %s in %.2f s",
             end - a.first, laser.beams, truths, records[end - 1].time - records[a.first].time,
             a.output.c_str(), s);
}

// The planar pose of 'child' in 'parent' at time t, linearly interpolated
// between the transforms of that pair (held constant beyond the ends).
std::optional<Pose2D> PoseAt(const std::vector<rb::BagTransform>& tf, double t, size_t* hint) {
  size_t i = *hint;
  while (i + 1 < tf.size() && tf[i + 1].stamp <= t) ++i;
  *hint = i;
  const rb::BagTransform& a = tf[i];
  if (t <= a.stamp || i + 1 >= tf.size()) return Pose2D{a.x, a.y, a.theta};
  const rb::BagTransform& b = tf[i + 1];
  const double u = (t - a.stamp) / (b.stamp - a.stamp);
  return Pose2D{a.x + u * (b.x - a.x), a.y + u * (b.y - a.y),
                NormalizeAngle(a.theta + u * NormalizeAngle(b.theta - a.theta))};
}

}  // namespace

std::string BagToCarmenText(const std::string& input, const BagReadArgs& a, size_t* scans,
                            size_t* truths) {
  const rb::BagContents c = rb::ReadBag(input, a.topics, false);
  Require(!c.scans.empty(), "'" + input + "': no messages on '" + a.topics.scan + "'");
  std::vector<rb::BagTransform> odom;
  std::vector<std::string> pairs;
  for (const rb::BagTransform& t : c.tf) {
    if (t.parent == a.odom_frame && t.child == a.base_frame) {
      odom.push_back(t);
    } else if (std::find(pairs.begin(), pairs.end(), t.parent + " -> " + t.child) == pairs.end()) {
      pairs.push_back(t.parent + " -> " + t.child);
    }
  }
  if (odom.empty()) {
    std::string have;
    for (const std::string& p : pairs) have += (have.empty() ? "" : ", ") + p;
    throw InputError("'" + input + "': no transform " + a.odom_frame + " -> " + a.base_frame +
                     " on '" + a.topics.tf + "' (its transforms: " +
                     (have.empty() ? "none" : have) + "; see --odom-frame, --base-frame)");
  }
  std::stable_sort(odom.begin(), odom.end(),
                   [](const auto& x, const auto& y) { return x.stamp < y.stamp; });
  Pose2D mount;
  for (const rb::BagTransform& t : c.tf_static) {
    if (t.parent == a.base_frame && t.child == c.scans.front().frame_id)
      mount = {t.x, t.y, t.theta};
  }
  // The laser of the first scan; every scan must share its geometry.
  const rb::BagScan& s0 = c.scans.front();
  LaserScan geom;
  geom.angle_min = s0.angle_min;
  geom.angle_increment = s0.angle_increment;
  geom.max_range = s0.range_max;
  geom.min_range = s0.range_min;
  geom.ranges.resize(s0.ranges.size());
  Require(s0.ranges.size() >= 2 && s0.range_max > 0,
          "'" + input + "': the first scan has " + std::to_string(s0.ranges.size()) +
              " beams and range_max " + std::to_string(s0.range_max));
  SimRun run;
  run.world_source = input;
  run.path = "bag";
  run.laser = LaserForScan(geom, 0.0, 0.0);
  run.laser.mount = mount * run.laser.mount;
  // LaserScan carries float32 angles: a 180-degree laser facing forward
  // reads as one to within 1e-5 rad, and is written as such (FLASER).
  const auto snap = [](double* v, double to) {
    if (std::abs(*v - to) < 1e-5) *v = to;
  };
  snap(&run.laser.fov, kPi);
  snap(&run.laser.mount.theta, 0.0);
  size_t hint = 0, ti = 0;
  std::vector<bool> has_truth;
  for (size_t k = 0; k < c.scans.size(); ++k) {
    const rb::BagScan& s = c.scans[k];
    if (s.ranges.size() != s0.ranges.size() || std::abs(s.angle_min - s0.angle_min) > 1e-6 ||
        std::abs(s.angle_increment - s0.angle_increment) > 1e-7) {
      throw InputError(
          "'" + input + "': scan " + std::to_string(k) + " has " + std::to_string(s.ranges.size()) +
          " beams or other angles than the first scan's " + std::to_string(s0.ranges.size()));
    }
    RunStep step;
    step.time = s.stamp;
    step.odom_pose = *PoseAt(odom, s.stamp, &hint);
    step.true_pose = step.odom_pose;
    bool truth = false;
    while (ti + 1 < c.truth.size() &&
           std::abs(c.truth[ti + 1].stamp - s.stamp) <= std::abs(c.truth[ti].stamp - s.stamp)) {
      ++ti;
    }
    if (!c.truth.empty() && std::abs(c.truth[ti].stamp - s.stamp) <= kTruthToleranceS) {
      step.true_pose = {c.truth[ti].x, c.truth[ti].y, c.truth[ti].theta};
      truth = true;
    }
    has_truth.push_back(truth);
    const float max_r = static_cast<float>(run.laser.max_range);
    step.ranges.resize(s.ranges.size());
    for (size_t i = 0; i < s.ranges.size(); ++i) {
      const float r = s.ranges[i];
      step.ranges[i] = std::isfinite(r) && r >= s.range_min && r < max_r ? r : max_r;
    }
    run.steps.push_back(std::move(step));
  }
  // The writer gives every step a TRUEPOS; keep those of the scans that
  // have a reference pose.
  const std::string text = io::FormatCarmenLog(run);
  std::string out;
  out.reserve(text.size());
  size_t pos = 0, step = 0;
  while (pos < text.size()) {
    const size_t nl = text.find('\n', pos);
    const size_t len = (nl == std::string::npos ? text.size() : nl + 1) - pos;
    const bool truepos = text.compare(pos, 8, "TRUEPOS ") == 0;
    if (!truepos || has_truth[step]) out.append(text, pos, len);
    if (truepos) ++step;
    pos += len;
  }
  if (scans) *scans = run.steps.size();
  if (truths) *truths = static_cast<size_t>(std::count(has_truth.begin(), has_truth.end(), true));
  return out;
}

bool IsBagPath(const std::string& path) {
  return path.size() > 4 && path.compare(path.size() - 4, 4, ".bag") == 0;
}

io::CarmenLog ReadLogOrBag(const std::string& path, const io::CarmenReadOptions& options,
                           const BagReadArgs& bag) {
  if (!IsBagPath(path)) return io::ReadCarmenLog(path, options);
  return io::ParseCarmenLog(BagToCarmenText(path, bag, nullptr, nullptr), path, options);
}

void AddBagReadOptions(CLI::App* c, BagReadArgs* a) {
  c->add_option("--scan-topic", a->topics.scan, "LaserScan topic of a bag")->capture_default_str();
  c->add_option("--tf-topic", a->topics.tf, "tf topic of a bag (odometry)")->capture_default_str();
  c->add_option("--truth-topic", a->topics.truth, "reference poses of a bag (nav_msgs/Odometry)")
      ->capture_default_str();
  c->add_option("--odom-frame", a->odom_frame, "odometry frame of a bag")->capture_default_str();
  c->add_option("--base-frame", a->base_frame, "robot frame of a bag")->capture_default_str();
}

namespace {

void RunToCarmen(const BagArgs& a) {
  size_t scans = 0, truths = 0;
  const std::string out = BagToCarmenText(a.input, a.read, &scans, &truths);
  const std::string name = a.output;
  const bool gz = name.size() > 3 && name.compare(name.size() - 3, 3, ".gz") == 0;
  io::WriteFileAtomic(a.output, gz ? io::GzipCompress(out, 6) : out);
  log::Infof("bag: %zu scans, %zu with a reference pose -> %s", scans, truths, a.output.c_str());
}

void RunInfo(const BagArgs& a) {
  for (const auto& [topic, type] : rb::BagTopicList(a.input)) {
    std::printf("%s %s\n", topic.c_str(), type.c_str());
  }
}

}  // namespace

void RegisterBagCommands(CLI::App& app) {
  CLI::App* bag = app.add_subcommand("bag", "convert between CARMEN logs and ROS 1 bags");
  bag->require_subcommand(1);

  auto fa = std::make_shared<BagArgs>();
  CLI::App* from = bag->add_subcommand("from-carmen", "write a CARMEN log as a ROS bag");
  from->add_option("log", fa->input, "CARMEN log (plain or gzip)")
      ->required()
      ->check(CLI::ExistingFile);
  from->add_option("-o,--output", fa->output, "output bag")->required();
  from->add_option("--pairing", fa->pairing,
                   "reference poses by scan index (csail-corrected-to-raw.txt format)")
      ->check(CLI::ExistingFile);
  from->add_option("--first", fa->first, "first scan (0-based front laser message)")
      ->capture_default_str();
  from->add_option("--count", fa->count, "scans to write (0: to the end)")->capture_default_str();
  from->add_option("--map-frame", fa->map_frame, "frame of the reference poses")
      ->capture_default_str();
  from->add_option("--laser-frame", fa->laser_frame, "frame of the scans")->capture_default_str();
  AddBagReadOptions(from, &fa->read);
  from->callback([fa] { RunFromCarmen(*fa); });

  auto ta = std::make_shared<BagArgs>();
  CLI::App* to = bag->add_subcommand("to-carmen", "write a ROS bag's scans and odometry as CARMEN");
  to->add_option("bag", ta->input, "ROS bag")->required()->check(CLI::ExistingFile);
  to->add_option("-o,--output", ta->output, "output CARMEN log (.gz: gzip-compressed)")->required();
  AddBagReadOptions(to, &ta->read);
  to->callback([ta] { RunToCarmen(*ta); });

  auto ia = std::make_shared<BagArgs>();
  CLI::App* info = bag->add_subcommand("info", "list a bag's topics and types");
  info->add_option("bag", ia->input, "ROS bag")->required()->check(CLI::ExistingFile);
  info->callback([ia] { RunInfo(*ia); });
}

}  // namespace annloc::cli
