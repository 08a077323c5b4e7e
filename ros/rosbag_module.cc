// The module's entry point: the functions of rosbag_io.cc, compiled into
// libannloc_rosbag.so with them (C++17, the ROS headers' standard).
#include "ros/rosbag_module.h"

extern "C" __attribute__((visibility("default"))) const annloc::rosbag_io::ModuleApi*
annloc_rosbag_module_api() {
  namespace rb = annloc::rosbag_io;
  static const rb::ModuleApi api{rb::kModuleApiVersion, &rb::WriteBag, &rb::BagTopicList,
                                 &rb::ReadBag};
  return &api;
}
