// annloc_node: annloc's localization as a ROS 1 node, with ROS amcl's
// interface (topics, services, tf, parameter names), docs/ros.md.
//
//   rosrun annloc annloc_node _map_file:=map.yaml _method:=mcl
//   rosrun annloc annloc_node _map_file:=map.yaml _model:=model   # hybrid
//   rosrun annloc annloc_node _model:=model _method:=sequence     # map-free
//
// Subscribes: scan (sensor_msgs/LaserScan, any field of view and beam
// count), initialpose (geometry_msgs/PoseWithCovarianceStamped), map
// (nav_msgs/OccupancyGrid, latched; not when ~map_file names a map_server
// YAML). Odometry: tf ~odom_frame_id -> ~base_frame_id at each scan's time;
// the laser's mounting: tf ~base_frame_id -> the scan's frame.
// Publishes: amcl_pose (geometry_msgs/PoseWithCovarianceStamped, the
// filter's covariance), particlecloud (geometry_msgs/PoseArray),
// ~candidates (the networks' proposals, PoseArray), tf ~global_frame_id ->
// ~odom_frame_id (REP 105, stamped scan time + ~transform_tolerance) for
// every scan, ~status (diagnostic_msgs/DiagnosticArray: method, particles,
// update time, whether the networks were asked, scans received / dropped).
// Services: global_localization, request_nomotion_update (std_srvs/Empty).
//
// Scans are processed in order by one worker thread from a queue of
// ~scan_queue_size scans (100, as amcl's laser filter queue); a scan that arrives when the queue is
// full pushes out the oldest, which is counted as dropped, so the count says whether the node keeps
// up.
//
// ~model: a model directory written by `annloc train` (node_core.h says how
// each method uses it and how it is checked against the map and the laser).
//
// Exit status: 0 on shutdown, 1 when no map arrives within ~map_timeout,
// 2 for a malformed parameter, an unreadable ~map_file or ~model, or a model
// for another map (one ROS_FATAL line naming it).
//
// Compiled as C++17 (ROS 1's message headers); annloc is reached through
// node_core.h only.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PoseArray.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <malloc.h>
#include <nav_msgs/OccupancyGrid.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <std_srvs/Empty.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>

#include <atomic>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "annloc/common/error.h"
#include "ros/node_core.h"

namespace {

using annloc::InputError;
namespace an = annloc::node;

std::string TypeName(const XmlRpc::XmlRpcValue& v) {
  switch (v.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean:
      return "a boolean";
    case XmlRpc::XmlRpcValue::TypeInt:
      return "an integer";
    case XmlRpc::XmlRpcValue::TypeDouble:
      return "a number";
    case XmlRpc::XmlRpcValue::TypeString:
      return "the string '" + std::string(v) + "'";
    case XmlRpc::XmlRpcValue::TypeArray:
      return "a list";
    case XmlRpc::XmlRpcValue::TypeStruct:
      return "a dictionary";
    default:
      return "a value of another type";
  }
}

// Private parameters, each read with its type checked: a malformed one is
// an InputError naming it.
class Params {
 public:
  explicit Params(const ros::NodeHandle& pnh) : pnh_(pnh) {}
  bool Has(const std::string& name) const { return pnh_.hasParam(name); }
  double Double(const std::string& name, double fallback) const {
    XmlRpc::XmlRpcValue v;
    if (!pnh_.getParam(name, v)) return fallback;
    double out = 0.0;
    if (v.getType() == XmlRpc::XmlRpcValue::TypeDouble) {
      out = static_cast<double>(v);
    } else if (v.getType() == XmlRpc::XmlRpcValue::TypeInt) {
      out = static_cast<int>(v);
    } else {
      throw InputError("parameter '~" + name + "': expected a number, got " + TypeName(v));
    }
    if (!std::isfinite(out)) throw InputError("parameter '~" + name + "': not a finite number");
    return out;
  }
  int Int(const std::string& name, int fallback) const {
    XmlRpc::XmlRpcValue v;
    if (!pnh_.getParam(name, v)) return fallback;
    if (v.getType() == XmlRpc::XmlRpcValue::TypeInt) return static_cast<int>(v);
    if (v.getType() == XmlRpc::XmlRpcValue::TypeDouble) {
      const double d = static_cast<double>(v);
      if (d == std::floor(d) && std::abs(d) < 2e9) return static_cast<int>(d);
    }
    throw InputError("parameter '~" + name + "': expected an integer, got " + TypeName(v));
  }
  bool Bool(const std::string& name, bool fallback) const {
    XmlRpc::XmlRpcValue v;
    if (!pnh_.getParam(name, v)) return fallback;
    if (v.getType() != XmlRpc::XmlRpcValue::TypeBoolean) {
      throw InputError("parameter '~" + name + "': expected a boolean, got " + TypeName(v));
    }
    return static_cast<bool>(v);
  }
  std::string String(const std::string& name, const std::string& fallback) const {
    XmlRpc::XmlRpcValue v;
    if (!pnh_.getParam(name, v)) return fallback;
    if (v.getType() != XmlRpc::XmlRpcValue::TypeString) {
      throw InputError("parameter '~" + name + "': expected a string, got " + TypeName(v));
    }
    return static_cast<std::string>(v);
  }

 private:
  ros::NodeHandle pnh_;
};

double YawOf(const geometry_msgs::Quaternion& q) {
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}

geometry_msgs::Quaternion Yaw(double theta) {
  geometry_msgs::Quaternion q;
  q.z = std::sin(theta / 2);
  q.w = std::cos(theta / 2);
  return q;
}

an::Pose PoseOf(const geometry_msgs::Transform& t) {
  return {t.translation.x, t.translation.y, YawOf(t.rotation)};
}

// a * b and a^-1 for planar poses.
an::Pose Compose(const an::Pose& a, const an::Pose& b) {
  const double c = std::cos(a.theta), s = std::sin(a.theta);
  return {a.x + c * b.x - s * b.y, a.y + s * b.x + c * b.y,
          std::remainder(a.theta + b.theta, 2 * M_PI)};
}
an::Pose Inverse(const an::Pose& a) {
  const double c = std::cos(a.theta), s = std::sin(a.theta);
  return {-c * a.x - s * a.y, s * a.x - c * a.y, -a.theta};
}

// The tf history kept (s): a scan may wait in the queue while the
// networks train at the first one (seconds of wall time, more of bag time
// when a bag plays fast), and its odometry must still be there.
constexpr double kTfCacheS = 120.0;

// Scans between returns of freed heap to the system (malloc_trim).
constexpr long kTrimEveryScans = 100;

class Node {
 public:
  Node(ros::NodeHandle nh, ros::NodeHandle pnh)
      : nh_(nh), pnh_(pnh), tf_buffer_(ros::Duration(kTfCacheS)), tf_listener_(tf_buffer_) {
    const Params p(pnh_);
    an::Params& c = params_;
    c.method = p.String("method", c.method);
    c.min_particles = p.Int("min_particles", c.min_particles);
    c.max_particles = p.Int("max_particles", c.max_particles);
    c.global_particles = p.Int("global_particles", c.global_particles);
    c.kld_err = p.Double("kld_err", c.kld_err);
    c.kld_z = p.Double("kld_z", c.kld_z);
    c.update_min_d = p.Double("update_min_d", c.update_min_d);
    c.update_min_a = p.Double("update_min_a", c.update_min_a);
    c.resample_interval = p.Int("resample_interval", c.resample_interval);
    c.recovery_alpha_slow = p.Double("recovery_alpha_slow", c.recovery_alpha_slow);
    c.recovery_alpha_fast = p.Double("recovery_alpha_fast", c.recovery_alpha_fast);
    c.relocalize_fit = p.Double("relocalize_fit", c.relocalize_fit);
    c.relocalize_updates = p.Int("relocalize_updates", c.relocalize_updates);
    c.laser_max_beams = p.Int("laser_max_beams", c.laser_max_beams);
    c.laser_z_hit = p.Double("laser_z_hit", c.laser_z_hit);
    c.laser_z_rand = p.Double("laser_z_rand", c.laser_z_rand);
    c.laser_sigma_hit = p.Double("laser_sigma_hit", c.laser_sigma_hit);
    c.laser_likelihood_max_dist =
        p.Double("laser_likelihood_max_dist", c.laser_likelihood_max_dist);
    c.laser_max_range = p.Double("laser_max_range", c.laser_max_range);
    c.laser_min_range = p.Double("laser_min_range", c.laser_min_range);
    c.odom_alpha1 = p.Double("odom_alpha1", c.odom_alpha1);
    c.odom_alpha2 = p.Double("odom_alpha2", c.odom_alpha2);
    c.odom_alpha3 = p.Double("odom_alpha3", c.odom_alpha3);
    c.odom_alpha4 = p.Double("odom_alpha4", c.odom_alpha4);
    // odom_alpha5 (amcl: translation noise of an omnidirectional base) is
    // read for its type only: the model is the differential drive's.
    (void)p.Double("odom_alpha5", 0.2);
    const std::string odom_model = p.String("odom_model_type", "diff-corrected");
    if (odom_model != "diff-corrected" && odom_model != "diff") {
      throw InputError("parameter '~odom_model_type': '" + odom_model +
                       "' is not supported (valid: diff-corrected, diff)");
    }
    const std::string laser_model = p.String("laser_model_type", "likelihood_field");
    if (laser_model != "likelihood_field") {
      throw InputError("parameter '~laser_model_type': '" + laser_model +
                       "' is not supported (valid: likelihood_field)");
    }
    const int seed = p.Int("seed", 1);
    if (seed < 0) throw InputError("parameter '~seed': must be >= 0");
    c.seed = static_cast<uint64_t>(seed);
    c.net_regions = p.Int("net_regions", c.net_regions);
    c.net_spacing = p.Double("net_spacing", c.net_spacing);
    c.net_max_poses = p.Int("net_max_poses", c.net_max_poses);
    c.model = p.String("model", "");
    c.allow_other_map = p.Bool("allow_other_map", false);
    global_frame_ = p.String("global_frame_id", "map");
    odom_frame_ = p.String("odom_frame_id", "odom");
    base_frame_ = p.String("base_frame_id", "base_link");
    transform_tolerance_ = p.Double("transform_tolerance", 0.1);
    map_file_ = p.String("map_file", "");
    map_timeout_ = p.Double("map_timeout", 10.0);
    if (map_timeout_ < 0) throw InputError("parameter '~map_timeout': must be >= 0");
    tf_timeout_ = p.Double("tf_timeout", 0.5);
    const int queue = p.Int("scan_queue_size", 100);
    if (queue < 1) throw InputError("parameter '~scan_queue_size': must be >= 1");
    scan_queue_size_ = static_cast<size_t>(queue);
    if (p.Has("initial_pose_x") || p.Has("initial_pose_y") || p.Has("initial_pose_a")) {
      an::Pose start{p.Double("initial_pose_x", 0.0), p.Double("initial_pose_y", 0.0),
                     p.Double("initial_pose_a", 0.0)};
      an::Covariance cov{};
      cov[0] = p.Double("initial_cov_xx", 0.5 * 0.5);
      cov[4] = p.Double("initial_cov_yy", 0.5 * 0.5);
      cov[8] = p.Double("initial_cov_aa", (M_PI / 12) * (M_PI / 12));
      initial_ = std::make_pair(start, cov);
    }
  }

  // Returns the exit status.
  int Run() {
    an::Grid grid;
    if (!map_file_.empty()) {
      grid = an::LoadMapFile(map_file_);
    } else if (an::MapFreeMethod(params_.method) && !params_.model.empty()) {
      // Map-free on a model: no map needed (the model's own, if it holds
      // one, for the MCL fallback).
    } else {
      std::optional<an::Grid> got;
      ros::Subscriber sub = nh_.subscribe<nav_msgs::OccupancyGrid>(
          "map", 1, [&got](const nav_msgs::OccupancyGrid::ConstPtr& m) {
            an::Grid g;
            g.width = static_cast<int>(m->info.width);
            g.height = static_cast<int>(m->info.height);
            g.resolution = m->info.resolution;
            g.origin = {m->info.origin.position.x, m->info.origin.position.y,
                        YawOf(m->info.origin.orientation)};
            g.data.assign(m->data.begin(), m->data.end());
            got = std::move(g);
          });
      const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(map_timeout_);
      while (ros::ok() && !got && (map_timeout_ == 0 || ros::WallTime::now() < until)) {
        ros::spinOnce();
        ros::WallDuration(0.02).sleep();
      }
      if (!got) {
        if (!ros::ok()) return 0;
        ROS_FATAL(
            "annloc_node: no map: nothing on topic '%s' within ~map_timeout (%.1f s) and "
            "~map_file is not set",
            nh_.resolveName("map").c_str(), map_timeout_);
        return 1;
      }
      grid = std::move(*got);
    }
    core_ = an::Core::Create(params_, grid);
    if (initial_) {
      core_->SetPose(initial_->first, initial_->second);
    } else {
      core_->GlobalLocalization();
    }
    ROS_INFO("annloc_node: method %s, map %d x %d cells at %.3f m, particles %d..%d%s%s",
             params_.method.c_str(), grid.width, grid.height, grid.resolution,
             params_.min_particles, params_.max_particles, params_.model.empty() ? "" : ", model ",
             params_.model.c_str());

    pose_pub_ = nh_.advertise<geometry_msgs::PoseWithCovarianceStamped>("amcl_pose", 100, true);
    cloud_pub_ = nh_.advertise<geometry_msgs::PoseArray>("particlecloud", 2, true);
    cand_pub_ = pnh_.advertise<geometry_msgs::PoseArray>("candidates", 2, true);
    status_pub_ = pnh_.advertise<diagnostic_msgs::DiagnosticArray>("status", 100, true);
    scan_sub_ = nh_.subscribe("scan", 100, &Node::OnScan, this);
    initial_sub_ = nh_.subscribe("initialpose", 2, &Node::OnInitialPose, this);
    global_srv_ = nh_.advertiseService("global_localization", &Node::OnGlobal, this);
    nomotion_srv_ = nh_.advertiseService("request_nomotion_update", &Node::OnNoMotion, this);

    std::thread worker([this] { Work(); });
    ros::AsyncSpinner spinner(2);
    spinner.start();
    ros::waitForShutdown();
    {
      std::lock_guard<std::mutex> lock(mailbox_mutex_);
      stop_ = true;
    }
    mailbox_cv_.notify_all();
    worker.join();
    ROS_INFO("annloc_node: %ld scans received, %ld processed, %ld dropped", received_.load(),
             processed_.load(), dropped_.load());
    return 0;
  }

 private:
  void OnScan(const sensor_msgs::LaserScan::ConstPtr& scan) {
    ++received_;
    {
      std::lock_guard<std::mutex> lock(mailbox_mutex_);
      if (pending_.size() >= scan_queue_size_) {
        pending_.pop_front();
        ++dropped_;
      }
      pending_.push_back(scan);
    }
    mailbox_cv_.notify_one();
  }

  void OnInitialPose(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& m) {
    if (!m->header.frame_id.empty() && m->header.frame_id != global_frame_ &&
        m->header.frame_id != "/" + global_frame_) {
      ROS_WARN("annloc_node: ignoring initialpose in frame '%s' (expected '%s')",
               m->header.frame_id.c_str(), global_frame_.c_str());
      return;
    }
    const an::Pose p{m->pose.pose.position.x, m->pose.pose.position.y,
                     YawOf(m->pose.pose.orientation)};
    an::Covariance cov{};
    const int idx[3] = {0, 1, 5};
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) cov[3 * r + k] = m->pose.covariance[6 * idx[r] + idx[k]];
    }
    std::lock_guard<std::mutex> lock(core_mutex_);
    try {
      core_->SetPose(p, cov);
      ROS_INFO("annloc_node: initial pose (%.3f, %.3f, %.3f)", p.x, p.y, p.theta);
    } catch (const InputError& e) {
      ROS_ERROR("annloc_node: initialpose: %s", e.what());
    }
  }

  bool OnGlobal(std_srvs::Empty::Request&, std_srvs::Empty::Response&) {
    std::lock_guard<std::mutex> lock(core_mutex_);
    core_->GlobalLocalization();
    ROS_INFO("annloc_node: global localization");
    return true;
  }

  bool OnNoMotion(std_srvs::Empty::Request&, std_srvs::Empty::Response&) {
    std::lock_guard<std::mutex> lock(core_mutex_);
    core_->RequestNoMotionUpdate();
    return true;
  }

  void Work() {
    for (;;) {
      sensor_msgs::LaserScan::ConstPtr scan;
      {
        std::unique_lock<std::mutex> lock(mailbox_mutex_);
        mailbox_cv_.wait(lock, [this] { return stop_ || !pending_.empty(); });
        if (stop_) return;
        scan = pending_.front();
        pending_.pop_front();
      }
      Process(*scan);
      // glibc keeps freed heap mapped (the peak of a global start's
      // particles, message buffers of other threads): handing it back now
      // and then makes the resident size follow what is live.
      if (++processed_ % kTrimEveryScans == 0) malloc_trim(0);
    }
  }

  bool Lookup(const std::string& target, const std::string& source, const ros::Time& t,
              an::Pose* out) {
    try {
      const geometry_msgs::TransformStamped ts =
          tf_buffer_.lookupTransform(target, source, t, ros::Duration(tf_timeout_));
      *out = PoseOf(ts.transform);
      return true;
    } catch (const tf2::TransformException& e) {
      ROS_WARN_THROTTLE(5.0, "annloc_node: no transform %s -> %s at %.3f: %s", target.c_str(),
                        source.c_str(), t.toSec(), e.what());
      return false;
    }
  }

  void Process(const sensor_msgs::LaserScan& m) {
    an::Pose mount, odom;
    if (!Lookup(base_frame_, m.header.frame_id, ros::Time(0), &mount) ||
        !Lookup(odom_frame_, base_frame_, m.header.stamp, &odom)) {
      ++skipped_;
      return;
    }
    an::Scan s;
    s.angle_min = m.angle_min;
    s.angle_increment = m.angle_increment;
    s.range_min = m.range_min;
    s.range_max = m.range_max;
    s.ranges = m.ranges;
    s.stamp = m.header.stamp.toSec();
    an::Estimate e;
    an::Status st;
    std::vector<an::Pose> particles, candidates;
    {
      std::lock_guard<std::mutex> lock(core_mutex_);
      std::string error;
      try {
        e = core_->Update(odom, s, mount, &error);
      } catch (const InputError& ex) {
        ROS_ERROR_THROTTLE(5.0, "annloc_node: scan %u: %s", m.header.seq, ex.what());
        ++skipped_;
        return;
      }
      if (!error.empty()) ROS_ERROR("annloc_node: %s", error.c_str());
      st = core_->status();
      if (st.relocalizations > relocalizations_) {
        ROS_WARN(
            "annloc_node: scan %u: the scans do not fit the map at the estimate (%.2f of a "
            "perfect fit, below ~relocalize_fit %.2f for %d updates); relocalizing globally",
            m.header.seq, st.scan_fit, params_.relocalize_fit, params_.relocalize_updates);
        relocalizations_ = st.relocalizations;
      }
      if (st.filter_updated) particles = core_->Particles();
      if (st.network_asked) candidates = core_->Candidates();
    }
    if (!e.valid) return;
    const ros::Time stamp = m.header.stamp;
    if (st.filter_updated) {
      geometry_msgs::PoseWithCovarianceStamped pm;
      pm.header.stamp = stamp;
      pm.header.frame_id = global_frame_;
      pm.pose.pose.position.x = e.pose.x;
      pm.pose.pose.position.y = e.pose.y;
      pm.pose.pose.orientation = Yaw(e.pose.theta);
      const int idx[3] = {0, 1, 5};
      for (int r = 0; r < 3; ++r) {
        for (int k = 0; k < 3; ++k)
          pm.pose.covariance[6 * idx[r] + idx[k]] = e.covariance[3 * r + k];
      }
      pose_pub_.publish(pm);
      geometry_msgs::PoseArray cloud;
      cloud.header = pm.header;
      cloud.poses.resize(particles.size());
      for (size_t i = 0; i < particles.size(); ++i) {
        cloud.poses[i].position.x = particles[i].x;
        cloud.poses[i].position.y = particles[i].y;
        cloud.poses[i].orientation = Yaw(particles[i].theta);
      }
      cloud_pub_.publish(cloud);
    }
    if (st.network_asked) {
      geometry_msgs::PoseArray cand;
      cand.header.stamp = stamp;
      cand.header.frame_id = global_frame_;
      cand.poses.resize(candidates.size());
      for (size_t i = 0; i < candidates.size(); ++i) {
        cand.poses[i].position.x = candidates[i].x;
        cand.poses[i].position.y = candidates[i].y;
        cand.poses[i].orientation = Yaw(candidates[i].theta);
      }
      cand_pub_.publish(cand);
    }
    // map -> odom = (map -> base) * (odom -> base)^-1, future-dated by the
    // tolerance as amcl does, for every scan.
    const an::Pose map_odom = Compose(e.pose, Inverse(odom));
    geometry_msgs::TransformStamped t;
    t.header.stamp = stamp + ros::Duration(transform_tolerance_);
    t.header.frame_id = global_frame_;
    t.child_frame_id = odom_frame_;
    t.transform.translation.x = map_odom.x;
    t.transform.translation.y = map_odom.y;
    t.transform.rotation = Yaw(map_odom.theta);
    tf_broadcaster_.sendTransform(t);
    PublishStatus(st, stamp);
  }

  void PublishStatus(const an::Status& st, const ros::Time& stamp) {
    diagnostic_msgs::DiagnosticArray a;
    a.header.stamp = stamp;
    diagnostic_msgs::DiagnosticStatus s;
    s.name = ros::this_node::getName() + ": localization";
    s.hardware_id = "annloc";
    s.level = st.fallback.empty() ? diagnostic_msgs::DiagnosticStatus::OK
                                  : diagnostic_msgs::DiagnosticStatus::WARN;
    s.message = st.fallback.empty() ? st.method : st.method + " (fallback: " + st.fallback + ")";
    const auto kv = [&s](const std::string& k, const std::string& v) {
      diagnostic_msgs::KeyValue x;
      x.key = k;
      x.value = v;
      s.values.push_back(x);
    };
    char buf[64];
    kv("method", st.method);
    kv("model", st.model);
    kv("particles", std::to_string(st.particles));
    std::snprintf(buf, sizeof(buf), "%.3f", st.update_ms);
    kv("update_ms", buf);
    kv("filter_updated", st.filter_updated ? "true" : "false");
    kv("network_asked", st.network_asked ? "true" : "false");
    kv("network_measurements", std::to_string(st.network_measurements));
    kv("network_injections", std::to_string(st.network_injections));
    std::snprintf(buf, sizeof(buf), "%.2f", st.network_train_s);
    kv("network_train_s", buf);
    std::snprintf(buf, sizeof(buf), "%.3f", st.scan_fit);
    kv("scan_fit", buf);
    kv("relocalizations", std::to_string(st.relocalizations));
    kv("scans_received", std::to_string(received_.load()));
    kv("scans_processed", std::to_string(processed_.load() + 1));
    kv("scans_dropped", std::to_string(dropped_.load()));
    kv("scans_without_tf", std::to_string(skipped_.load()));
    kv("fallback", st.fallback);
    a.status.push_back(s);
    status_pub_.publish(a);
  }

  ros::NodeHandle nh_, pnh_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;
  an::Params params_;
  long relocalizations_ = 0;  // the core's count at the last warning
  std::string global_frame_, odom_frame_, base_frame_, map_file_;
  double transform_tolerance_ = 0.1, map_timeout_ = 10.0, tf_timeout_ = 0.5;
  std::optional<std::pair<an::Pose, an::Covariance>> initial_;
  std::unique_ptr<an::Core> core_;
  std::mutex core_mutex_;

  ros::Publisher pose_pub_, cloud_pub_, cand_pub_, status_pub_;
  ros::Subscriber scan_sub_, initial_sub_;
  ros::ServiceServer global_srv_, nomotion_srv_;

  std::mutex mailbox_mutex_;
  std::condition_variable mailbox_cv_;
  std::deque<sensor_msgs::LaserScan::ConstPtr> pending_;
  size_t scan_queue_size_ = 100;
  bool stop_ = false;
  std::atomic<long> received_{0}, processed_{0}, dropped_{0}, skipped_{0};
};

}  // namespace

int main(int argc, char** argv) {
  // Two malloc arenas at most: scans are received, processed and published
  // on different threads, and an arena per thread pins memory of its own.
  mallopt(M_ARENA_MAX, 2);
  ros::init(argc, argv, "annloc_node");
  ros::NodeHandle nh, pnh("~");
  try {
    Node node(nh, pnh);
    return node.Run();
  } catch (const InputError& e) {
    ROS_FATAL("annloc_node: error: %s", e.what());
    return 2;
  }
}
