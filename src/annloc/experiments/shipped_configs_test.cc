#include <filesystem>
#include <string>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/experiments/experiment.h"
#include "annloc/source_dir.h"
#include "gtest/gtest.h"
#include "yaml-cpp/yaml.h"

namespace annloc {
namespace {

namespace fs = std::filesystem;

// Every configs/<name>.yaml belongs to a registered experiment, and every
// key in it (full and --quick) is one the experiment reads.
TEST(ShippedConfigsTest, EveryKeyIsKnownToItsExperiment) {
  RegisterAllExperiments();
  const fs::path dir = fs::path(ANNLOC_SOURCE_DIR) / "configs";
  ASSERT_TRUE(fs::is_directory(dir)) << dir;
  int checked = 0;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".yaml") continue;
    const std::string name = e.path().stem().string();
    ASSERT_TRUE(FindExperiment(name).has_value()) << e.path() << ": no experiment '" << name << "'";
    for (const bool quick : {false, true}) {
      ExperimentContext ctx;
      ctx.quick = quick;
      ctx.config_source = e.path().string();
      EXPECT_NO_THROW(CheckExperimentConfig(name, ctx)) << e.path() << " quick " << quick;
      ASSERT_TRUE(ShippedConfig(name, quick).IsMap()) << e.path();
    }
    ++checked;
  }
  EXPECT_GE(checked, 11);
}

// The dotted names of the keys of 'node' (sections recursively) that 'shipped'
// does not hold; a null value in 'shipped' counts (a value derived from
// others or from the command line).
void MissingKeys(const YAML::Node& node, const YAML::Node& shipped, const std::string& prefix,
                 std::vector<std::string>* missing) {
  for (const auto& kv : node) {
    const std::string key = kv.first.Scalar();
    const YAML::Node s = shipped.IsMap() ? shipped[key] : YAML::Node();
    if (!s.IsDefined()) {
      missing->push_back(prefix + key);
    } else if (kv.second.IsMap() && s.IsMap()) {
      MissingKeys(kv.second, s, prefix + key + ".", missing);
    }
  }
}

// Every registered experiment ships a config that holds every key it reads,
// for full and --quick runs.
TEST(ShippedConfigsTest, EveryExperimentShipsEveryKeyItReads) {
  RegisterAllExperiments();
  const std::vector<ExperimentInfo> all = ListExperiments();
  ASSERT_GE(all.size(), 11u);
  for (const ExperimentInfo& info : all) {
    for (const bool quick : {false, true}) {
      const YAML::Node shipped = ShippedConfig(info.name, quick);
      ASSERT_TRUE(shipped.IsMap()) << "configs/" << info.name << ".yaml missing";
      ExperimentContext ctx;
      ctx.quick = quick;
      const YAML::Node effective = CheckExperimentConfig(info.name, ctx);
      ASSERT_TRUE(effective.IsMap()) << info.name;
      std::vector<std::string> missing;
      MissingKeys(effective, shipped, "", &missing);
      std::string list;
      for (const std::string& k : missing) list += " " + k;
      EXPECT_TRUE(missing.empty())
          << "configs/" << info.name << ".yaml (quick " << quick << ") lacks:" << list;
    }
  }
}

// A key left out of a config is reported by name.
TEST(ShippedConfigsTest, MissingKeysNamesTheSectionPath) {
  const YAML::Node effective = YAML::Load("{a: 1, s: {x: 1, y: 2}, d: 3}");
  const YAML::Node shipped = YAML::Load("{a: 1, s: {x: 1}, d: ~}");
  std::vector<std::string> missing;
  MissingKeys(effective, shipped, "", &missing);
  ASSERT_EQ(missing.size(), 1u);
  EXPECT_EQ(missing[0], "s.y");
}

// The check itself fails on a key the experiment does not read.
TEST(ShippedConfigsTest, AnUnknownKeyFailsTheCheck) {
  RegisterAllExperiments();
  ExperimentContext ctx;
  ctx.config = YAML::Load("{no_such_key: 1}");
  try {
    CheckExperimentConfig("real", ctx);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown key 'no_such_key'"), std::string::npos)
        << e.what();
  }
}

// The user's config goes over the shipped one, map by map.
TEST(ShippedConfigsTest, MergeKeepsTheShippedKeysTheUserLeaves) {
  const YAML::Node base = YAML::Load("{a: 1, s: {x: 1, y: 2}, l: [1, 2]}");
  const YAML::Node user = YAML::Load("{s: {y: 3}, l: [5], b: 2}");
  const YAML::Node m = MergeConfig(base, user);
  EXPECT_EQ(m["a"].as<int>(), 1);
  EXPECT_EQ(m["b"].as<int>(), 2);
  EXPECT_EQ(m["s"]["x"].as<int>(), 1);
  EXPECT_EQ(m["s"]["y"].as<int>(), 3);
  ASSERT_EQ(m["l"].size(), 1u);
  EXPECT_EQ(m["l"][0].as<int>(), 5);
  EXPECT_EQ(base["s"]["y"].as<int>(), 2);  // unchanged
}

}  // namespace
}  // namespace annloc
