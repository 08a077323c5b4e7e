#ifndef ANNLOC_EXPERIMENTS_EXPERIMENT_TEST_HELPERS_H_
#define ANNLOC_EXPERIMENTS_EXPERIMENT_TEST_HELPERS_H_

// Test-only: a fixture that gives each test its own scratch output
// directory, the registered experiments, no gnuplot rendering, and a quick
// experiment context; a tiny ensemble of responsible networks.

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "annloc/experiments/experiment.h"
#include "annloc/experiments/responsible_nets.h"
#include "annloc/sim/collection.h"
#include "annloc/sim/test_worlds.h"
#include "gtest/gtest.h"
#include "yaml-cpp/yaml.h"

namespace annloc {

class ExperimentTestBase : public ::testing::Test {
 protected:
  // 'prefix' names the scratch directory: <tmp>/annloc_<prefix>_test_<pid>_<test>.
  explicit ExperimentTestBase(std::string prefix) : prefix_(std::move(prefix)) {}

  void SetUp() override {
    setenv("ANNLOC_GNUPLOT", "", 1);  // no rendering in tests
    dir_ = std::filesystem::temp_directory_path() /
           ("annloc_" + prefix_ + "_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    RegisterAllExperiments();
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // A quick run (seed 5, 2 threads) with 'yaml' as the user config.
  ExperimentContext Context(const std::string& yaml, const std::string& world = "") {
    ExperimentContext ctx;
    ctx.out_dir = dir_;
    ctx.seed = 5;
    ctx.quick = true;
    ctx.threads = 2;
    ctx.world = world;
    ctx.config = YAML::Load(yaml);
    return ctx;
  }

  std::string prefix_;
  std::filesystem::path dir_;
};

// Two members of 3 regions (seeds 21, 22), trained for 'epochs' on a 0.5 m
// lattice (2 headings) of a 6 x 4 m arena with items and a 72-beam laser:
// small enough for the sanitizer build.
struct TinyEnsemble {
  Dataset train;
  std::vector<ResponsibleNets> members;
};
inline TinyEnsemble MakeTinyEnsemble(int epochs) {
  WorldSpec spec = sim_testing::MakeArena(6.0, 4.0, /*items=*/true, /*rooms=*/false, 0.05);
  spec.laser.beams = 72;
  spec.laser.max_range = 8.0;
  CollectionSpec c;
  c.pattern = "grid";
  c.grid.spacing = 0.5;
  c.grid.headings = 2;
  c.margin = 0.1;
  TinyEnsemble e;
  e.train = Collect(spec, c, 5);
  for (uint64_t seed : {21, 22}) {
    ResponsibleNetsOptions o;
    o.split.regions = 3;
    o.region_net.hidden = {10};
    o.region_net.trainer.max_epochs = epochs;
    o.classifier.hidden = {8};
    o.classifier.trainer.max_epochs = epochs;
    o.seed = seed;
    e.members.push_back(ResponsibleNets::Train(e.train, o));
  }
  return e;
}

}  // namespace annloc

#endif  // ANNLOC_EXPERIMENTS_EXPERIMENT_TEST_HELPERS_H_
