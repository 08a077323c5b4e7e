// rosbag_io.h through librosbag (compiled as C++17: ROS 1 message headers
// use std::allocator<void>::rebind, which C++20 removed).
#include "ros/rosbag_io.h"

#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2_msgs/TFMessage.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <set>
#include <tuple>

#include "annloc/common/error.h"

namespace annloc::rosbag_io {
namespace {

std::string Slashed(const std::string& topic) {
  return topic.empty() || topic[0] == '/' ? topic : "/" + topic;
}

ros::Time ToRosTime(double t, const std::string& where) {
  if (!std::isfinite(t) || t < 1e-9 || t > 4294967295.0) {
    throw InputError(where + ": time " + std::to_string(t) +
                     " s is not a valid ROS time (must be in (0, 2^32) s; CARMEN logs carry "
                     "Unix times)");
  }
  return ros::Time(t);
}

geometry_msgs::Quaternion Yaw(double theta) {
  geometry_msgs::Quaternion q;
  q.w = std::cos(theta / 2);
  q.z = std::sin(theta / 2);
  q.x = q.y = 0.0;
  return q;
}

double YawOf(const geometry_msgs::Quaternion& q) {
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}

geometry_msgs::TransformStamped ToMsg(const BagTransform& t, const std::string& where) {
  geometry_msgs::TransformStamped m;
  m.header.stamp = ToRosTime(t.stamp, where);
  m.header.frame_id = t.parent;
  m.child_frame_id = t.child;
  m.transform.translation.x = t.x;
  m.transform.translation.y = t.y;
  m.transform.translation.z = 0.0;
  m.transform.rotation = Yaw(t.theta);
  return m;
}

BagTransform FromMsg(const geometry_msgs::TransformStamped& m) {
  BagTransform t;
  t.stamp = m.header.stamp.toSec();
  t.parent = m.header.frame_id;
  t.child = m.child_frame_id;
  t.x = m.transform.translation.x;
  t.y = m.transform.translation.y;
  t.theta = YawOf(m.transform.rotation);
  return t;
}

std::string TopicsText(const std::vector<std::pair<std::string, std::string>>& topics) {
  if (topics.empty()) return "none";
  std::string s;
  for (const auto& [name, type] : topics) {
    if (!s.empty()) s += ", ";
    s += name + " (" + type + ")";
  }
  return s;
}

}  // namespace

void WriteBag(const std::string& path, const BagContents& c, const BagTopics& topics) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  const fs::path tmp =
      target.parent_path() / ("." + target.filename().string() + ".tmp" + std::to_string(getpid()));
  // Messages by time; at equal times tf, then the scan, then the truth.
  enum Kind { kTf = 0, kScan = 1, kTruth = 2 };
  std::vector<std::tuple<double, int, size_t>> order;
  order.reserve(c.scans.size() + c.tf.size() + c.truth.size());
  for (size_t i = 0; i < c.tf.size(); ++i) order.emplace_back(c.tf[i].stamp, kTf, i);
  for (size_t i = 0; i < c.scans.size(); ++i) order.emplace_back(c.scans[i].stamp, kScan, i);
  for (size_t i = 0; i < c.truth.size(); ++i) order.emplace_back(c.truth[i].stamp, kTruth, i);
  std::stable_sort(order.begin(), order.end(), [](const auto& a, const auto& b) {
    return std::tie(std::get<0>(a), std::get<1>(a)) < std::tie(std::get<0>(b), std::get<1>(b));
  });
  try {
    rosbag::Bag bag(tmp.string(), rosbag::bagmode::Write);
    bag.setCompression(rosbag::compression::LZ4);
    if (!c.tf_static.empty()) {
      tf2_msgs::TFMessage m;
      for (const BagTransform& t : c.tf_static) m.transforms.push_back(ToMsg(t, path));
      // Latched, as tf2's StaticTransformBroadcaster advertises it, so that
      // rosbag play re-publishes it latched.
      auto header = boost::make_shared<ros::M_string>();
      (*header)["callerid"] = "/annloc_bag";
      (*header)["latching"] = "1";
      (*header)["type"] = ros::message_traits::DataType<tf2_msgs::TFMessage>::value();
      (*header)["md5sum"] = ros::message_traits::MD5Sum<tf2_msgs::TFMessage>::value();
      (*header)["message_definition"] =
          ros::message_traits::Definition<tf2_msgs::TFMessage>::value();
      const double t0 = order.empty() ? c.tf_static.front().stamp : std::get<0>(order.front());
      bag.write(Slashed(topics.tf_static), ToRosTime(t0, path), m, header);
    }
    for (const auto& [t, kind, i] : order) {
      const ros::Time stamp = ToRosTime(t, path);
      if (kind == kTf) {
        tf2_msgs::TFMessage m;
        m.transforms.push_back(ToMsg(c.tf[i], path));
        bag.write(Slashed(topics.tf), stamp, m);
      } else if (kind == kScan) {
        const BagScan& s = c.scans[i];
        sensor_msgs::LaserScan m;
        m.header.stamp = stamp;
        m.header.frame_id = s.frame_id;
        m.header.seq = static_cast<uint32_t>(i);
        m.angle_min = static_cast<float>(s.angle_min);
        m.angle_increment = static_cast<float>(s.angle_increment);
        m.angle_max = static_cast<float>(
            s.angle_min + s.angle_increment * (s.ranges.empty() ? 0.0 : s.ranges.size() - 1.0));
        m.range_min = static_cast<float>(s.range_min);
        m.range_max = static_cast<float>(s.range_max);
        m.scan_time = static_cast<float>(s.scan_time);
        m.time_increment = 0.0f;
        m.ranges = s.ranges;
        bag.write(Slashed(topics.scan), stamp, m);
      } else {
        const BagPose& p = c.truth[i];
        nav_msgs::Odometry m;
        m.header.stamp = stamp;
        m.header.frame_id = p.frame_id;
        m.child_frame_id = p.child_frame_id;
        m.pose.pose.position.x = p.x;
        m.pose.pose.position.y = p.y;
        m.pose.pose.orientation = Yaw(p.theta);
        bag.write(Slashed(topics.truth), stamp, m);
      }
    }
    bag.close();
  } catch (const rosbag::BagException& e) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw InputError("'" + path + "': cannot write the bag: " + e.what());
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw InputError("'" + path + "': cannot write the bag: " + ec.message());
  }
}

std::vector<std::pair<std::string, std::string>> BagTopicList(const std::string& path) {
  std::vector<std::pair<std::string, std::string>> out;
  try {
    rosbag::Bag bag(path, rosbag::bagmode::Read);
    rosbag::View view(bag);
    std::set<std::pair<std::string, std::string>> seen;
    for (const rosbag::ConnectionInfo* c : view.getConnections()) {
      seen.insert({c->topic, c->datatype});
    }
    out.assign(seen.begin(), seen.end());
  } catch (const rosbag::BagException& e) {
    throw InputError("'" + path + "': not a readable ROS bag: " + e.what());
  }
  return out;
}

BagContents ReadBag(const std::string& path, const BagTopics& topics, bool require_truth) {
  const std::vector<std::pair<std::string, std::string>> list = BagTopicList(path);
  const auto has = [&](const std::string& topic, const std::string& type) {
    return std::any_of(list.begin(), list.end(), [&](const auto& p) {
      return p.first == Slashed(topic) && p.second == type;
    });
  };
  const auto require = [&](const std::string& topic, const std::string& type) {
    if (!has(topic, type)) {
      throw InputError("'" + path + "' has no topic '" + Slashed(topic) + "' of type " + type +
                       " (its topics: " + TopicsText(list) + ")");
    }
  };
  require(topics.scan, "sensor_msgs/LaserScan");
  if (require_truth) require(topics.truth, "nav_msgs/Odometry");
  BagContents c;
  try {
    rosbag::Bag bag(path, rosbag::bagmode::Read);
    std::vector<std::string> names = {Slashed(topics.scan)};
    if (!topics.tf.empty()) names.push_back(Slashed(topics.tf));
    if (!topics.tf_static.empty()) names.push_back(Slashed(topics.tf_static));
    if (!topics.truth.empty()) names.push_back(Slashed(topics.truth));
    rosbag::View view(bag, rosbag::TopicQuery(names));
    for (const rosbag::MessageInstance& m : view) {
      const std::string& topic = m.getTopic();
      if (topic == Slashed(topics.scan)) {
        if (auto s = m.instantiate<sensor_msgs::LaserScan>()) {
          BagScan b;
          b.stamp = s->header.stamp.toSec();
          b.frame_id = s->header.frame_id;
          b.angle_min = s->angle_min;
          b.angle_increment = s->angle_increment;
          b.range_min = s->range_min;
          b.range_max = s->range_max;
          b.scan_time = s->scan_time;
          b.ranges = s->ranges;
          c.scans.push_back(std::move(b));
        }
      } else if (topic == Slashed(topics.truth)) {
        if (auto o = m.instantiate<nav_msgs::Odometry>()) {
          BagPose p;
          p.stamp = o->header.stamp.toSec();
          p.frame_id = o->header.frame_id;
          p.child_frame_id = o->child_frame_id;
          p.x = o->pose.pose.position.x;
          p.y = o->pose.pose.position.y;
          p.theta = YawOf(o->pose.pose.orientation);
          c.truth.push_back(p);
        }
      } else if (auto t = m.instantiate<tf2_msgs::TFMessage>()) {
        std::vector<BagTransform>& dst = topic == Slashed(topics.tf) ? c.tf : c.tf_static;
        for (const geometry_msgs::TransformStamped& ts : t->transforms) dst.push_back(FromMsg(ts));
      }
    }
  } catch (const rosbag::BagException& e) {
    throw InputError("'" + path + "': cannot read the bag: " + e.what());
  }
  return c;
}

}  // namespace annloc::rosbag_io
