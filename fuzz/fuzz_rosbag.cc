// ROS 1 bags (format 2.0) read through librosbag: the topic list, then the
// scans, transforms and reference poses that `annloc bag to-carmen` and
// `annloc replay` read.
#include "fuzz/fuzz_util.h"
#include "ros/rosbag_io.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  annloc::fuzz::Init();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = annloc::fuzz::ScratchFile(data, size, ".bag");
  annloc::fuzz::Expect([&] { annloc::rosbag_io::BagTopicList(path); });
  annloc::fuzz::Expect([&] { annloc::rosbag_io::ReadBag(path, {}, false); });
  return 0;
}
