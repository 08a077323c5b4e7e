#ifndef ANNLOC_ROS_ROSBAG_IO_H_
#define ANNLOC_ROS_ROSBAG_IO_H_

// ROS 1 bag files (rosbag format 2.0, through librosbag) holding a planar
// robot's run: laser scans (sensor_msgs/LaserScan), odometry and the laser
// mounting as tf (tf2_msgs/TFMessage on /tf and, latched, /tf_static) and
// reference poses (nav_msgs/Odometry, as stageros' base_pose_ground_truth).
//
// This header is the boundary between annloc (C++20) and ROS 1, whose
// generated message headers compile only up to C++17: it uses nothing but
// the standard library, and the implementation is the only translation unit
// that includes librosbag.
//
// Frames and units follow REP 103 / REP 105: metres, radians, headings
// counter-clockwise from +x; times are ROS times (s since the Unix epoch,
// > 0). A no return is +Inf (REP 117) when written; any reading outside
// [range_min, range_max] or not finite reads as a no return.

#include <string>
#include <utility>
#include <vector>

namespace annloc::rosbag_io {

// One sensor_msgs/LaserScan.
struct BagScan {
  double stamp = 0.0;  // s (ROS time)
  std::string frame_id = "laser";
  double angle_min = 0.0;        // rad, laser frame
  double angle_increment = 0.0;  // rad
  double range_min = 0.0;        // m
  double range_max = 0.0;        // m
  double scan_time = 0.0;        // s between scans (0: unknown)
  std::vector<float> ranges;     // m
};

// A planar transform parent -> child (one geometry_msgs/TransformStamped):
// the child frame's pose in the parent frame.
struct BagTransform {
  double stamp = 0.0;  // s
  std::string parent, child;
  double x = 0.0, y = 0.0, theta = 0.0;  // m, m, rad (yaw of the rotation)
};

// A planar pose (the position and yaw of one nav_msgs/Odometry).
struct BagPose {
  double stamp = 0.0;  // s
  std::string frame_id = "map";
  std::string child_frame_id = "base_link";
  double x = 0.0, y = 0.0, theta = 0.0;
};

// Topic names (with or without the leading '/'; bags store them with it).
struct BagTopics {
  std::string scan = "/scan";
  std::string tf = "/tf";
  std::string tf_static = "/tf_static";
  std::string truth = "/base_pose_ground_truth";
};

struct BagContents {
  std::vector<BagScan> scans;
  std::vector<BagTransform> tf;         // dynamic transforms, in bag order
  std::vector<BagTransform> tf_static;  // written latched, at the first scan's time
  std::vector<BagPose> truth;
};

// Writes 'contents' to 'path' (a temporary file renamed into place, so a
// failure leaves no partial bag). Messages are ordered by time in the bag
// (tf at a scan's stamp before the scan). Throws annloc::InputError naming
// the path when it cannot be written or a time is not a valid ROS time.
void WriteBag(const std::string& path, const BagContents& contents, const BagTopics& topics = {});

// The topics of a bag with their message types, sorted by name. Throws
// annloc::InputError "'path': ..." when the file is not a readable bag.
std::vector<std::pair<std::string, std::string>> BagTopicList(const std::string& path);

// Reads the scans of topics.scan, the transforms of topics.tf and
// topics.tf_static and the poses of topics.truth; a topic given as "" is
// not read. Throws annloc::InputError "'path' has no topic '/x' of type T
// (its topics: /a (type), ...)" when the scan topic is missing, or when
// 'require_truth' is set and the truth topic is missing.
BagContents ReadBag(const std::string& path, const BagTopics& topics, bool require_truth);

}  // namespace annloc::rosbag_io

#endif  // ANNLOC_ROS_ROSBAG_IO_H_
