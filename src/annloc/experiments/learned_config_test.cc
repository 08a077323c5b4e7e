#include "annloc/experiments/learned_config.h"

#include <string>
#include <vector>

#include "annloc/common/error.h"
#include "gtest/gtest.h"
#include "yaml-cpp/yaml.h"

namespace annloc {
namespace {

TEST(ReadScanNetOptions, BadKeysAndValuesNameTheKey) {
  {
    ConfigReader r(YAML::Load("network: {hidden: [5, 3], epochs: 7, algorithm: irprop+}"),
                   "c.yaml");
    const ScanNetOptions o = ReadScanNetOptions(r.Section("network"), {}, 1, 1);
    r.Finish();
    EXPECT_EQ(o.hidden, (std::vector<int>{5, 3}));
    EXPECT_EQ(o.trainer.max_epochs, 7);
    EXPECT_EQ(o.trainer.algorithm, nn::Algorithm::kIrpropPlus);
  }
  {
    ConfigReader r(YAML::Load("network: {hidden_activation: BOGUS}"), "c.yaml");
    try {
      ReadScanNetOptions(r.Section("network"), {}, 1, 1);
      FAIL();
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("network.hidden_activation"), std::string::npos)
          << e.what();
    }
  }
  {
    ConfigReader r(
        YAML::Load("network: {algorithm: adam, batch_size: 32, adam_learning_rate: 0.01}"),
        "c.yaml");
    const ScanNetOptions o = ReadScanNetOptions(r.Section("network"), {}, 1, 1);
    r.Finish();
    EXPECT_EQ(o.trainer.batch_size, 32);
    EXPECT_FLOAT_EQ(o.trainer.adam_learning_rate, 0.01f);
    ConfigReader bad(YAML::Load("network: {algorithm: rprop, batch_size: 32}"), "c.yaml");
    try {
      ReadScanNetOptions(bad.Section("network"), {}, 1, 1);
      FAIL();
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("network.batch_size"), std::string::npos) << e.what();
    }
  }
  {
    ConfigReader r(YAML::Load("network: {hiden: [3]}"), "c.yaml");
    ReadScanNetOptions(r.Section("network"), {}, 1, 1);
    try {
      r.Finish();
      FAIL();
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("hiden"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace annloc
