// Experiment configs: the YAML of --config, then the first line as a --set
// assignment applied to it and the effective config read back.
#include "annloc/experiments/config.h"
#include "fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  annloc::fuzz::Init();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const size_t nl = text.find('\n');
  const std::string assignment = text.substr(0, nl);
  const std::string body = nl == std::string::npos ? "" : text.substr(nl + 1);
  annloc::fuzz::Expect([&] {
    YAML::Node config = annloc::ParseConfigText(body, "fuzz");
    annloc::ApplyOverride(config, assignment);
    annloc::ConfigReader r(config, "fuzz");
    r.Get<double>("learning_rate", 0.7);
    r.Get<int>("epochs", 10);
    r.Get<std::string>("world", std::string("arena"));
  });
  return 0;
}
