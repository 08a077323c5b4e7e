#include "annloc/experiments/config.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "annloc/common/error.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace annloc {
namespace {

using ::testing::HasSubstr;

// The message of the InputError thrown by 'f' ("" if none).
template <typename F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ConfigReaderTest, ReadsValuesAndDefaults) {
  const YAML::Node n = YAML::Load(
      "epochs: 50\nrate: 0.25\nname: tanh\nquick: yes\n"
      "hidden: [20, 10]\n");
  ConfigReader r(n, "rot.yaml");
  EXPECT_EQ(r.Get("epochs", 200), 50);
  EXPECT_DOUBLE_EQ(r.Get("rate", 0.7), 0.25);
  EXPECT_EQ(r.Get("name", "sigmoid"), "tanh");
  EXPECT_TRUE(r.Get("quick", false));
  EXPECT_EQ(r.Get("hidden", std::vector<int>{5}), (std::vector<int>{20, 10}));
  EXPECT_EQ(r.Get("missing", 7), 7);
  EXPECT_EQ(r.Get<uint64_t>("big", 1ULL << 40), 1ULL << 40);
  EXPECT_NO_THROW(r.Finish());
}

TEST(ConfigReaderTest, NullNodeMeansAllDefaults) {
  ConfigReader r(YAML::Node(), "config");
  EXPECT_EQ(r.Get("epochs", 200), 200);
  EXPECT_NO_THROW(r.Finish());
  ConfigReader null_value(YAML::Load("epochs: ~"));
  EXPECT_EQ(null_value.Get("epochs", 3), 3);
}

TEST(ConfigReaderTest, UnknownKeyNamesKeyAndLine) {
  const YAML::Node n = YAML::Load("epochs: 50\n\nepoch: 10\n");
  ConfigReader r(n, "rot.yaml");
  r.Get("epochs", 200);
  r.Get("rate", 0.5);
  const std::string msg = ErrorOf([&] { r.Finish(); });
  EXPECT_THAT(msg, HasSubstr("rot.yaml:3: unknown key 'epoch'"));
  EXPECT_THAT(msg, HasSubstr("known: epochs, rate"));
  EXPECT_EQ(msg.find('\n'), std::string::npos);  // one line
}

TEST(ConfigReaderTest, UnknownKeyInSectionIsDotted) {
  const YAML::Node n = YAML::Load("network:\n  hidden: 3\n  activaton: tanh\n");
  ConfigReader r(n, "c.yaml");
  ConfigReader& net = r.Section("network");
  EXPECT_EQ(net.Get("hidden", 1), 3);
  net.Get("activation", "sigmoid");
  EXPECT_THAT(ErrorOf([&] { r.Finish(); }), HasSubstr("c.yaml:3: unknown key 'network.activaton'"));
}

TEST(ConfigReaderTest, WrongTypeNamesKeyLineAndValue) {
  const YAML::Node n = YAML::Load(
      "a: 1\nepochs: many\nrate: [1, 2]\nlist: 3\nflag: maybe\n"
      "n: 2.5\nu: -1\n");
  ConfigReader r(n, "x.yaml");
  EXPECT_EQ(ErrorOf([&] { r.Get("epochs", 1); }),
            "x.yaml:2: key 'epochs' must be an integer, got 'many'");
  EXPECT_EQ(ErrorOf([&] { r.Get("rate", 1.0); }),
            "x.yaml:3: key 'rate' must be a number, got a list");
  EXPECT_EQ(ErrorOf([&] { r.Get("list", std::vector<double>{}); }),
            "x.yaml:4: key 'list' must be a list of numbers, got '3'");
  EXPECT_THAT(ErrorOf([&] { r.Get("flag", true); }), HasSubstr("must be a boolean"));
  EXPECT_THAT(ErrorOf([&] { r.Get("n", 1); }), HasSubstr("x.yaml:6: key 'n'"));
  EXPECT_THAT(ErrorOf([&] { r.Get<uint64_t>("u", 1); }), HasSubstr("x.yaml:7: key 'u'"));
  EXPECT_THAT(ErrorOf([&] { r.Get<std::string>("rate", "x"); }), HasSubstr("must be a string"));
}

TEST(ConfigReaderTest, RangesAndChoices) {
  const YAML::Node n = YAML::Load("epochs: 0\nmethod: qprop\n");
  ConfigReader r(n, "x.yaml");
  EXPECT_EQ(ErrorOf([&] { r.Get("epochs", 10, 1, 1000); }),
            "x.yaml:1: key 'epochs' must be in [1, 1000], got 0");
  EXPECT_EQ(ErrorOf([&] {
              r.GetChoice("method", "rprop", {"rprop", "batch"});
            }),
            "x.yaml:2: key 'method' must be one of rprop, batch, got 'qprop'");
  EXPECT_EQ(r.Get("other", 5, 1, 10), 5);
}

TEST(ConfigReaderTest, NonMapConfigIsAnError) {
  EXPECT_THAT(ErrorOf([] { ConfigReader r(YAML::Load("- 1\n- 2\n"), "l.yaml"); }),
              HasSubstr("l.yaml:1: the config must be a mapping"));
  const YAML::Node n = YAML::Load("network: 3\n");
  ConfigReader r(n, "s.yaml");
  EXPECT_THAT(ErrorOf([&] { r.Section("network"); }),
              HasSubstr("s.yaml:1: 'network' must be a mapping"));
}

TEST(ConfigReaderTest, EffectiveRecordsDefaultsInOrder) {
  const YAML::Node n = YAML::Load("rate: 0.5\nnetwork:\n  hidden: [4]\n");
  ConfigReader r(n, "c.yaml");
  r.Get("epochs", 200);
  r.Get("rate", 0.7);
  ConfigReader& net = r.Section("network");
  net.Get("hidden", std::vector<int>{20});
  net.Get("activation", "sigmoid");
  r.Get("world", "");
  r.Get("noise", 0.1);
  r.Get("weights", std::vector<double>{0.25, 1e-8});
  r.Finish();
  YAML::Emitter e;
  e << r.Effective();
  EXPECT_EQ(std::string(e.c_str()),
            "epochs: 200\nrate: 0.5\nnetwork:\n  hidden:\n    - 4\n  activation: sigmoid\n"
            "world: \"\"\nnoise: 0.1\nweights:\n  - 0.25\n  - 1e-08");
  // The effective config reads back to the same values.
  ConfigReader again(YAML::Load(e.c_str()), "used.yaml");
  EXPECT_EQ(again.Get("epochs", 1), 200);
  EXPECT_EQ(again.Get("noise", 0.0), 0.1);
  EXPECT_EQ(again.Get("weights", std::vector<double>{}), (std::vector<double>{0.25, 1e-8}));
  EXPECT_EQ(again.Section("network").Get("activation", "x"), "sigmoid");
}

TEST(ApplyOverrideTest, SetsScalarsListsAndNestedKeys) {
  YAML::Node c;
  ApplyOverride(c, "epochs=20");
  ApplyOverride(c, "network.hidden=[8, 4]");
  ApplyOverride(c, "network.activation=tanh");
  ApplyOverride(c, "name=a=b");
  ConfigReader r(c, "config");
  EXPECT_EQ(r.Get("epochs", 1), 20);
  EXPECT_EQ(r.Section("network").Get("hidden", std::vector<int>{}), (std::vector<int>{8, 4}));
  EXPECT_EQ(r.Section("network").Get("activation", "x"), "tanh");
  EXPECT_EQ(r.Get("name", ""), "a=b");
  r.Finish();
}

TEST(ApplyOverrideTest, OverridesFileValuesAndHasNoLine) {
  YAML::Node c = YAML::Load("epochs: 5\nrate: 1\n");
  ApplyOverride(c, "epochs=oops");
  ConfigReader r(c, "f.yaml");
  EXPECT_EQ(r.Get("rate", 0.0), 1.0);
  EXPECT_EQ(ErrorOf([&] { r.Get("epochs", 1); }),
            "f.yaml: key 'epochs' must be an integer, got 'oops'");
}

TEST(ApplyOverrideTest, MalformedAssignments) {
  YAML::Node c;
  EXPECT_THAT(ErrorOf([&] { ApplyOverride(c, "epochs"); }),
              HasSubstr("--set 'epochs': expected key=value"));
  EXPECT_THAT(ErrorOf([&] { ApplyOverride(c, "=3"); }), HasSubstr("expected key=value"));
  EXPECT_THAT(ErrorOf([&] { ApplyOverride(c, "a..b=3"); }), HasSubstr("empty key"));
  EXPECT_THAT(ErrorOf([&] { ApplyOverride(c, "a=[1, 2"); }), HasSubstr("invalid YAML"));
  ApplyOverride(c, "a=3");
  EXPECT_THAT(ErrorOf([&] { ApplyOverride(c, "a.b=3"); }), HasSubstr("'a' is not a section"));
}

TEST(LoadConfigFileTest, SyntaxErrorNamesFileAndLine) {
  const std::filesystem::path p = std::filesystem::temp_directory_path() /
                                  ("annloc_cfg_" + std::to_string(::getpid()) + ".yaml");
  {
    std::ofstream f(p);
    f << "a: 1\nb: [1, 2\nc: 3\n";
  }
  const std::string msg = ErrorOf([&] { LoadConfigFile(p.string()); });
  EXPECT_THAT(msg, HasSubstr(p.string() + ":"));
  std::filesystem::remove(p);
  EXPECT_THAT(ErrorOf([] { LoadConfigFile("/nonexistent/x.yaml"); }),
              HasSubstr("cannot read '/nonexistent/x.yaml'"));
  EXPECT_FALSE(LoadConfigFile("").IsDefined() && !LoadConfigFile("").IsNull());
}

}  // namespace
}  // namespace annloc
