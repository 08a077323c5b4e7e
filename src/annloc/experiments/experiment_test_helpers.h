#ifndef ANNLOC_EXPERIMENTS_EXPERIMENT_TEST_HELPERS_H_
#define ANNLOC_EXPERIMENTS_EXPERIMENT_TEST_HELPERS_H_

// Test-only: a fixture that gives each test its own scratch output
// directory, the registered experiments, no gnuplot rendering, and a quick
// experiment context; the learned layer's helpers (a tiny ensemble).

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "annloc/experiments/experiment.h"
#include "annloc/learned/learned_test_helpers.h"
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

}  // namespace annloc

#endif  // ANNLOC_EXPERIMENTS_EXPERIMENT_TEST_HELPERS_H_
