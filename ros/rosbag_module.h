#ifndef ANNLOC_ROS_ROSBAG_MODULE_H_
#define ANNLOC_ROS_ROSBAG_MODULE_H_

// The ROS bag functions of rosbag_io.h as a loadable module. The ROS 1
// libraries behind them (rosbag, boost, Python through rospack) take most of
// a process's start-up to load and relocate, so the annloc tool does not
// link them: its rosbag_io functions (rosbag_loader.cc) load the module
// libannloc_rosbag.so on their first call, from the tool's own folder or,
// for an installed tool, from ANNLOC_ROSBAG_MODULE_DIR relative to it.

#include <string>
#include <utility>
#include <vector>

#include "ros/rosbag_io.h"

namespace annloc::rosbag_io {

// The module's table of entry points; the module and the tool are built
// from the same tree, so 'version' only guards against a stale module.
struct ModuleApi {
  int version;
  void (*write_bag)(const std::string& path, const BagContents& contents, const BagTopics& topics);
  std::vector<std::pair<std::string, std::string>> (*bag_topic_list)(const std::string& path);
  BagContents (*read_bag)(const std::string& path, const BagTopics& topics, bool require_truth);
};

inline constexpr int kModuleApiVersion = 1;
inline constexpr const char* kModuleFile = "libannloc_rosbag.so";
inline constexpr const char* kModuleSymbol = "annloc_rosbag_module_api";

}  // namespace annloc::rosbag_io

// Defined by the module: its entry points (never null).
extern "C" const annloc::rosbag_io::ModuleApi* annloc_rosbag_module_api();

#endif  // ANNLOC_ROS_ROSBAG_MODULE_H_
