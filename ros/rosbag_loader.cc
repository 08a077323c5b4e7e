// rosbag_io.h's functions for the annloc tool: each forwards to the module
// libannloc_rosbag.so (rosbag_module.h), loaded once, on the first call.
#include <dlfcn.h>
#include <unistd.h>

#include <filesystem>
#include <mutex>
#include <string>
#include <system_error>

#include "annloc/common/error.h"
#include "ros/rosbag_module.h"

namespace annloc::rosbag_io {
namespace {

// The folder of the running executable ("" if /proc is not mounted).
std::filesystem::path ExecutableDir() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path() : exe.parent_path();
}

// Loads the module beside the executable, else where an installed tool keeps
// it; throws InputError naming every place tried.
const ModuleApi& LoadModule() {
  const std::filesystem::path dir = ExecutableDir();
  const std::filesystem::path candidates[] = {
      dir / kModuleFile, (dir / ANNLOC_ROSBAG_MODULE_DIR / kModuleFile).lexically_normal()};
  std::string tried;
  for (const std::filesystem::path& p : candidates) {
    void* handle = dlopen(p.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr) {
      tried += (tried.empty() ? "" : "; ") + std::string(dlerror());
      continue;
    }
    using Entry = const ModuleApi* (*)();
    const auto entry = reinterpret_cast<Entry>(dlsym(handle, kModuleSymbol));
    const ModuleApi* api = entry != nullptr ? entry() : nullptr;
    if (api == nullptr || api->version != kModuleApiVersion) {
      tried += (tried.empty() ? "" : "; ") + p.string() + ": not this build's bag module";
      dlclose(handle);
      continue;
    }
    return *api;  // Kept loaded for the rest of the process.
  }
  throw InputError("cannot load the ROS bag support (" + tried + ")");
}

const ModuleApi& Module() {
  static std::mutex mutex;
  static const ModuleApi* api = nullptr;
  const std::lock_guard<std::mutex> lock(mutex);
  if (api == nullptr) api = &LoadModule();
  return *api;
}

}  // namespace

void WriteBag(const std::string& path, const BagContents& contents, const BagTopics& topics) {
  Module().write_bag(path, contents, topics);
}

std::vector<std::pair<std::string, std::string>> BagTopicList(const std::string& path) {
  return Module().bag_topic_list(path);
}

BagContents ReadBag(const std::string& path, const BagTopics& topics, bool require_truth) {
  return Module().read_bag(path, topics, require_truth);
}

}  // namespace annloc::rosbag_io
