// Cross-checks of the double-precision engine (NetworkD, TrainerD, double
// .net files) against libdoublefann 2.2, in memory and through files. Its own
// test binary (nn_doublefann_test): libdoublefann exports the same symbol
// names as libfann, so the two cannot be linked into one program.
#include <doublefann.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "annloc/io/atomic_file.h"
#include "annloc/io/fann_net_io.h"
#include "annloc/nn/fann_test_util.h"
#include "annloc/nn/trainer.h"
#include "gtest/gtest.h"

// FANN seeds rand() from /dev/urandom whenever it creates a network (and
// then draws a sparse net's connections from it), which would make the
// sparse cases differ from run to run. libdoublefann calls fann_seed_rand
// through its PLT, so this definition replaces it: the tests' srand() calls
// decide.
void fann_seed_rand() {}

namespace annloc::nn {
namespace {

using fann_test::AnnlocWeights;
using fann_test::FannData;
using fann_test::FannWeights;
using fann_test::NetworkFromFann;
using fann_test::RandomData;
static_assert(std::is_same_v<fann_test::Scalar, double>, "doublefann.h must come first");

struct fann* CreateFann(int type, const std::vector<unsigned>& layers) {
  srand(4242 + type);  // the sparse connections (see fann_seed_rand above)
  const auto n = static_cast<unsigned>(layers.size());
  if (type == 1) return fann_create_shortcut_array(n, layers.data());
  if (type == 2) return fann_create_sparse_array(0.6f, n, layers.data());
  return fann_create_standard_array(n, layers.data());
}

// Outputs agree with libdoublefann's fann_run to 1e-12 (relative to max(1,
// |y|)) for every activation and network type; the summation order differs.
TEST(DoubleFannAgreementTest, ForwardEveryActivationAndType) {
  const std::vector<unsigned> layers = {5, 7, 4, 3};
  for (int act = 0; act < kNumFann22Activations; ++act) {
    for (int type = 0; type < 3; ++type) {
      struct fann* ann = CreateFann(type, layers);
      fann_set_activation_function_hidden(ann, static_cast<fann_activationfunc_enum>(act));
      fann_set_activation_function_output(ann, static_cast<fann_activationfunc_enum>(act));
      fann_set_activation_steepness_hidden(ann, 0.7);
      fann_set_activation_steepness_output(ann, 0.9);
      fann_set_activation_function(ann, FANN_SIGMOID_SYMMETRIC, 1, 2);
      fann_set_activation_steepness(ann, 0.3, 2, 1);
      srand(100 + act * 3 + type);
      fann_randomize_weights(ann, -1.0, 1.0);
      const NetworkD net = NetworkFromFann(ann);
      const TrainDataD d = RandomData(7 + act, 25, 5, 3);
      std::vector<double> mine(3), batch(d.size() * 3);
      net.RunBatch(d.inputs, d.size(), batch);
      for (size_t i = 0; i < d.size(); ++i) {
        std::vector<double> in(d.input(i).begin(), d.input(i).end());
        const double* ref = fann_run(ann, in.data());
        net.Run(d.input(i), mine);
        for (int k = 0; k < 3; ++k) {
          const double tol = 1e-12 * std::max(1.0, std::fabs(ref[k]));
          EXPECT_NEAR(mine[k], ref[k], tol) << "act " << act << " type " << type;
          EXPECT_NEAR(batch[i * 3 + k], ref[k], tol) << "act " << act << " type " << type;
        }
      }
      fann_destroy(ann);
    }
  }
}

struct Case {
  fann_train_enum fann_alg;
  Algorithm alg;
  fann_errorfunc_enum errfn;
  bool fann_order;
};

// 50 epochs from the same initial weights: in FANN order TrainerD reproduces
// libdoublefann bit for bit (MSE, bit fails, weights); the fast path (other
// summation order) stays within 1e-6 relative in the MSE (which FANN
// accumulates in a float) and 1e-9 in the weights, 1e-5 for QuickProp, whose
// quadratic step amplifies rounding differences (measured: 1.1e-6).
TEST(DoubleFannAgreementTest, TrainingTrajectoriesMatch) {
  const std::vector<Case> cases = {
      {FANN_TRAIN_INCREMENTAL, Algorithm::kIncremental, FANN_ERRORFUNC_LINEAR, false},
      {FANN_TRAIN_INCREMENTAL, Algorithm::kIncremental, FANN_ERRORFUNC_LINEAR, true},
      {FANN_TRAIN_BATCH, Algorithm::kBatch, FANN_ERRORFUNC_TANH, false},
      {FANN_TRAIN_BATCH, Algorithm::kBatch, FANN_ERRORFUNC_TANH, true},
      {FANN_TRAIN_RPROP, Algorithm::kRprop, FANN_ERRORFUNC_TANH, false},
      {FANN_TRAIN_RPROP, Algorithm::kRprop, FANN_ERRORFUNC_TANH, true},
      {FANN_TRAIN_RPROP, Algorithm::kRprop, FANN_ERRORFUNC_LINEAR, false},
      {FANN_TRAIN_QUICKPROP, Algorithm::kQuickprop, FANN_ERRORFUNC_TANH, false},
      {FANN_TRAIN_QUICKPROP, Algorithm::kQuickprop, FANN_ERRORFUNC_TANH, true},
  };
  const TrainDataD d = RandomData(5, 120, 8, 3);
  FannData fd(d);
  for (int type = 0; type < 3; ++type) {
    for (const Case& c : cases) {
      // FANN's incremental update of sparse nets reads the wrong sources
      // (see fann_agreement_test.cc); annloc does not copy that bug.
      if (type == 2 && c.alg == Algorithm::kIncremental) continue;
      const std::string what = "type " + std::to_string(type) + " " +
                               std::string(AlgorithmName(c.alg)) +
                               (c.fann_order ? " (FANN order)" : "");
      struct fann* ann = CreateFann(type, {8, 9, 3});
      fann_set_activation_function_hidden(ann, FANN_SIGMOID_SYMMETRIC);
      fann_set_activation_function_output(ann, FANN_SIGMOID_SYMMETRIC);
      fann_set_training_algorithm(ann, c.fann_alg);
      fann_set_train_error_function(ann, c.errfn);
      srand(77);
      fann_randomize_weights(ann, -0.1, 0.1);
      TrainerOptions o;
      o.algorithm = c.alg;
      o.error_function =
          c.errfn == FANN_ERRORFUNC_TANH ? ErrorFunction::kTanh : ErrorFunction::kLinear;
      o.fann_order = c.fann_order;
      TrainerD tr(NetworkFromFann(ann), o);
      for (int e = 0; e < 50; ++e) {
        const float ref = fann_train_epoch(ann, fd.d);
        const unsigned ref_bits = fann_get_bit_fail(ann);
        const EpochStats s = tr.TrainEpoch(d);
        if (c.fann_order) {
          ASSERT_EQ(s.mse_fann, static_cast<double>(ref)) << what << " epoch " << e + 1;
          ASSERT_EQ(s.bit_fail, static_cast<long>(ref_bits)) << what << " epoch " << e + 1;
        } else {
          // FANN accumulates the MSE in a float; compare at float resolution.
          ASSERT_NEAR(s.mse_fann, ref, 1e-6 * ref) << what << " epoch " << e + 1;
        }
      }
      const auto fw = FannWeights(ann), mw = AnnlocWeights(tr.network());
      ASSERT_EQ(fw.size(), mw.size());
      double max_diff = 0;
      for (size_t i = 0; i < fw.size(); ++i)
        max_diff = std::max(max_diff, std::fabs(fw[i] - mw[i]));
      if (c.fann_order) {
        EXPECT_EQ(max_diff, 0.0) << what;
      } else {
        EXPECT_LT(max_diff, c.alg == Algorithm::kQuickprop ? 1e-5 : 1e-9) << what;
      }
      fann_destroy(ann);
    }
  }
}

// SARPROP with libdoublefann's own rand() draws injected: bit for bit.
TEST(DoubleFannAgreementTest, SarpropMatchesFannExactly) {
  const TrainDataD d = RandomData(9, 200, 8, 2);
  FannData fd(d);
  struct fann* ann = fann_create_standard(3, 8, 10, 2);
  fann_set_activation_function_hidden(ann, FANN_SIGMOID_SYMMETRIC);
  fann_set_activation_function_output(ann, FANN_SIGMOID_SYMMETRIC);
  fann_set_training_algorithm(ann, FANN_TRAIN_SARPROP);
  srand(3);
  fann_randomize_weights(ann, -0.1, 0.1);
  TrainerOptions o;
  o.algorithm = Algorithm::kSarprop;
  o.fann_order = true;
  o.sarprop_uniform = [] { return static_cast<float>(rand()) / RAND_MAX; };
  TrainerD same(NetworkFromFann(ann), o);
  for (int e = 0; e < 60; ++e) {
    srand(1000 + e);
    const float ref = fann_train_epoch(ann, fd.d);
    srand(1000 + e);
    ASSERT_EQ(same.TrainEpoch(d).mse_fann, static_cast<double>(ref)) << "epoch " << e + 1;
  }
  EXPECT_EQ(AnnlocWeights(same.network()), FannWeights(ann));
  fann_destroy(ann);
}

class DoubleFannFilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("annloc_doublefann_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

// .net files written by libdoublefann (layered, shortcut, sparse, with and
// without scaling) load as NetworkD and save back byte-identically; files
// annloc writes load in libdoublefann, run the same and save identically.
TEST_F(DoubleFannFilesTest, DoubleFilesRoundTripBothWays) {
  const TrainDataD d = RandomData(21, 30, 5, 2);
  FannData fd(d);
  for (int type = 0; type < 3; ++type) {
    for (bool scaled : {false, true}) {
      const std::string what = "type " + std::to_string(type) + (scaled ? " scaled" : "");
      struct fann* ann = CreateFann(type, {5, 6, 2});
      fann_set_activation_function_hidden(ann, FANN_SIGMOID_SYMMETRIC);
      fann_set_activation_function_output(ann, FANN_LINEAR);
      fann_set_activation_steepness_output(ann, 0.3);  // not a float value
      srand(31 + type);
      fann_randomize_weights(ann, -1.0, 1.0);
      if (scaled) fann_set_scaling_params(ann, fd.d, -1, 1, -1, 1);
      const std::string fann_path = (dir_ / "fann.net").string();
      ASSERT_EQ(fann_save(ann, fann_path.c_str()), 0);
      const std::string fann_text = io::ReadFile(fann_path);
      const NetworkD net = io::ReadFannNet<double>(fann_path);
      EXPECT_EQ(io::FormatFannNet(net), fann_text) << what;
      EXPECT_EQ(net.layers().back().steepness[0], 0.3) << what;  // unrounded

      const std::string own_path = (dir_ / "own.net").string();
      io::WriteFannNet(own_path, net);
      struct fann* back = fann_create_from_file(own_path.c_str());
      ASSERT_NE(back, nullptr) << what;
      const std::string again_path = (dir_ / "again.net").string();
      ASSERT_EQ(fann_save(back, again_path.c_str()), 0);
      EXPECT_EQ(io::ReadFile(again_path), fann_text) << what;
      std::vector<double> mine(2);
      for (size_t i = 0; i < d.size(); ++i) {
        std::vector<double> in(d.input(i).begin(), d.input(i).end());
        const double* ref = fann_run(back, in.data());
        net.Run(d.input(i), mine);
        for (int k = 0; k < 2; ++k) {
          EXPECT_NEAR(mine[k], ref[k], 1e-12 * std::max(1.0, std::fabs(ref[k]))) << what;
        }
      }
      fann_destroy(back);
      fann_destroy(ann);
    }
  }
}

}  // namespace
}  // namespace annloc::nn
