#ifndef ANNLOC_APPS_ANNLOC_BAG_COMMANDS_H_
#define ANNLOC_APPS_ANNLOC_BAG_COMMANDS_H_

// ROS 1 bags where the commands take a CARMEN log (`annloc replay`,
// `annloc train`): a path ending in ".bag" is read as `annloc bag to-carmen`
// reads it (the topics and frames chosen by the same flags) into a CARMEN
// log in memory.
//
//   BagReadArgs bag;
//   AddBagReadOptions(cmd, &bag);                  // --scan-topic, ...
//   io::CarmenLog log = ReadLogOrBag(path, {}, bag);

#include <cstddef>
#include <string>

#include "CLI/CLI.hpp"
#include "annloc/io/carmen.h"
#include "ros/rosbag_io.h"

namespace annloc::cli {

struct BagReadArgs {
  rosbag_io::BagTopics topics;
  std::string odom_frame = "odom";
  std::string base_frame = "base_link";
};

// --scan-topic, --tf-topic, --truth-topic, --odom-frame, --base-frame.
void AddBagReadOptions(CLI::App* c, BagReadArgs* a);

// Whether 'path' names a bag (ends in ".bag").
bool IsBagPath(const std::string& path);

// The bag as the CARMEN log text `annloc bag to-carmen` writes: per scan
// on topics.scan an ODOM (the odom -> base transform interpolated at the
// scan's time) and a FLASER (ROBOTLASER1 for other geometries), a TRUEPOS
// for a scan with a reference pose within 0.05 s. InputError naming the
// bag: not a bag, no such scan topic (naming the topics it has), no
// odometry transform (naming the transforms it has), scans of varying
// geometry. 'scans' and 'truths' (may be null) receive the counts.
std::string BagToCarmenText(const std::string& path, const BagReadArgs& a, size_t* scans,
                            size_t* truths);

// A bag (IsBagPath) through BagToCarmenText, parsed in memory; anything
// else io::ReadCarmenLog(path, options).
io::CarmenLog ReadLogOrBag(const std::string& path, const io::CarmenReadOptions& options,
                           const BagReadArgs& bag);

}  // namespace annloc::cli

#endif  // ANNLOC_APPS_ANNLOC_BAG_COMMANDS_H_
