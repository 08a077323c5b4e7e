// Cross-checks of annloc's fixed-point networks against libfixedfann 2.2
// (FANN's fixed-point build): the files annloc writes load in libfixedfann
// and save back byte-identically, and fann_run / fann_test_data give exactly
// annloc's integers. Its own test binary (nn_fixedfann_test): libfixedfann
// exports the same symbol names as libfann.
#include <fixedfann.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/common/random.h"
#include "annloc/io/atomic_file.h"
#include "annloc/io/fann_net_io.h"
#include "annloc/nn/fixed_point.h"
#include "annloc/nn/network.h"
#include "gtest/gtest.h"

namespace annloc::nn {
namespace {

namespace fs = std::filesystem;

class FixedFannAgreementTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("annloc_fixedfann_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

// Random fixed-point inputs in [-multiplier, multiplier] (libfixedfann warns
// beyond that) and targets in [-multiplier, multiplier].
FixedData RandomFixedData(Rng& rng, int rows, int nin, int nout, int32_t m) {
  FixedData d;
  d.num_inputs = nin;
  d.num_outputs = nout;
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < nin; ++j) d.inputs.push_back(static_cast<int32_t>(Uniform(rng, -m, m)));
    for (int j = 0; j < nout; ++j) d.outputs.push_back(static_cast<int32_t>(Uniform(rng, -m, m)));
  }
  return d;
}

// FANN's fann_update_stepwise tables for every decimal point a file can
// give, read from the loaded network.
TEST_F(FixedFannAgreementTest, StepTablesMatch) {
  NetworkOptions o;
  o.layers = {2, 2, 1};
  Rng rng(3);
  const Network net = Network::Create(o, rng);
  for (int dp = 0; dp <= 15; ++dp) {
    FixedNetwork f = ToFixed(net);
    f.decimal_point = dp;
    const fs::path p = dir_ / "tables.net";
    io::WriteFileAtomic(p, io::FormatFixedFannNet(f));
    struct fann* ann = fann_create_from_file(p.c_str());
    ASSERT_NE(ann, nullptr) << dp;
    const FixedStepTables t = FixedStepTables::For(dp);
    for (int i = 0; i < 6; ++i) {
      EXPECT_EQ(t.sigmoid_results[i], ann->sigmoid_results[i]) << "dp " << dp << " i " << i;
      EXPECT_EQ(t.sigmoid_values[i], ann->sigmoid_values[i]) << "dp " << dp << " i " << i;
      EXPECT_EQ(t.symmetric_results[i], ann->sigmoid_symmetric_results[i])
          << "dp " << dp << " i " << i;
      EXPECT_EQ(t.symmetric_values[i], ann->sigmoid_symmetric_values[i])
          << "dp " << dp << " i " << i;
    }
    fann_destroy(ann);
  }
}

// Every activation libfixedfann runs, on layered, shortcut and sparse nets,
// with weight ranges that give different decimal points: the exported file
// loads in libfixedfann, which saves it back byte for byte, and its
// fann_run outputs and fann_test_data MSE / bit fails are annloc's exactly.
TEST_F(FixedFannAgreementTest, OutputsIdenticalEveryRunnableActivation) {
  const std::vector<Activation> acts = {Activation::kLinear,
                                        Activation::kThreshold,
                                        Activation::kThresholdSymmetric,
                                        Activation::kSigmoid,
                                        Activation::kSigmoidStepwise,
                                        Activation::kSigmoidSymmetric,
                                        Activation::kSigmoidSymmetricStepwise,
                                        Activation::kLinearPiece,
                                        Activation::kLinearPieceSymmetric};
  const float ranges[] = {0.05f, 0.6f, 3.0f, 40.0f};
  int checked = 0;
  for (Activation hidden : acts) {
    for (int type = 0; type < 3; ++type) {
      for (float range : ranges) {
        NetworkOptions o;
        o.layers = {5, 6, 4, 3};
        o.hidden_activation = hidden;
        // The output: a bounded function, so the outputs stay in range.
        o.output_activation = acts[(static_cast<int>(hidden) + type) % acts.size()];
        o.hidden_steepness = 0.7f;
        o.output_steepness = 0.35f;
        o.topology = type == 1 ? Topology::kShortcut : Topology::kLayered;
        o.connection_rate = type == 2 ? 0.6f : 1.0f;
        o.init_min = -range;
        o.init_max = range;
        Rng rng(100 + static_cast<uint64_t>(hidden) * 7 + type * 3 + checked);
        Network net = Network::Create(o, rng);
        net.SetNeuronSteepness(1, 2, 1.3f);
        const FixedNetwork f = ToFixed(net);
        const std::string text = io::FormatFixedFannNet(f);
        const fs::path p = dir_ / "net.net";
        io::WriteFileAtomic(p, text);
        const std::string what = std::string(ActivationName(hidden)) + " type " +
                                 std::to_string(type) + " range " + std::to_string(range);
        struct fann* ann = fann_create_from_file(p.c_str());
        ASSERT_NE(ann, nullptr) << what;
        EXPECT_EQ(static_cast<int>(fann_get_decimal_point(ann)), f.decimal_point) << what;
        const fs::path q = dir_ / "back.net";
        ASSERT_EQ(fann_save(ann, q.c_str()), 0) << what;  // fixed builds return 0
        EXPECT_EQ(io::ReadFile(q), text) << what;

        const FixedNetwork parsed = io::ParseFixedFannNet(text, "net.net");
        const FixedRunner runner(parsed, "net.net");
        const int32_t m = runner.multiplier();
        const FixedData d = RandomFixedData(rng, 30, 5, 3, m);
        std::vector<int32_t> mine(3);
        struct fann_train_data* fd = fann_create_train(static_cast<unsigned>(d.size()), 5, 3);
        for (size_t i = 0; i < d.size(); ++i) {
          std::vector<int> in(d.input(i).begin(), d.input(i).end());
          std::copy(in.begin(), in.end(), fd->input[i]);
          std::copy(d.output(i).begin(), d.output(i).end(), fd->output[i]);
          const int* ref = fann_run(ann, in.data());
          runner.Run(d.input(i), mine);
          for (int k = 0; k < 3; ++k) ASSERT_EQ(mine[k], ref[k]) << what << " sample " << i;
        }
        const float mse = fann_test_data(ann, fd);
        const FixedTestResult r = runner.Test(d);
        EXPECT_EQ(static_cast<float>(r.mse), mse) << what;
        EXPECT_EQ(r.bit_fail, static_cast<long>(fann_get_bit_fail(ann))) << what;
        fann_destroy_train(fd);
        fann_destroy(ann);
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, static_cast<int>(acts.size()) * 3 * 4);
}

// Expects 'f' to throw InputError naming the activation 'a'.
template <typename F>
void ExpectRefusedByName(Activation a, const std::string& what, F f) {
  try {
    f();
    ADD_FAILURE() << ActivationName(a) << " accepted (" << what << ")";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(ActivationName(a)), std::string::npos)
        << what << ": " << e.what();
  }
}

// Every function of FANN 2.2 (and annloc's own) is either runnable in fixed
// point or refused by name, as a hidden and as an output function, both on
// export (ToFixed) and on loading a FANN_FIX file (FixedRunner); and the
// runnable set is libfixedfann's: a fixed file with a refused function
// makes its fann_run raise FANN_E_CANT_USE_ACTIVATION (SIN and COS, for
// which it has no case, it leaves without a value), one with a runnable
// function runs without an error.
TEST_F(FixedFannAgreementTest, RefusesFunctionsFannCannotRunFixed) {
  int refused = 0;
  for (int code = 0; code < kNumActivations; ++code) {
    const Activation a = static_cast<Activation>(code);
    const std::string name(ActivationName(a));
    for (bool output : {false, true}) {
      if (a == Activation::kSoftmax && !output) continue;  // output layers only
      NetworkOptions o;
      o.layers = {2, 3, 1};
      o.hidden_activation = output ? Activation::kSigmoidSymmetric : a;
      o.output_activation = output ? a : Activation::kSigmoidSymmetric;
      Rng rng(1);
      const Network net = Network::Create(o, rng);
      const std::string what = name + (output ? " output" : " hidden");
      // The same network with a runnable function in its place, then the
      // function written into its fixed-point file.
      NetworkOptions ro = o;
      (output ? ro.output_activation : ro.hidden_activation) = Activation::kSigmoid;
      Rng rng2(1);
      FixedNetwork f = ToFixed(Network::Create(ro, rng2));
      const size_t first = output ? 2 + 1 + 3 + 1 : 2 + 1;
      const size_t count = output ? 1 : 3;
      if (code < kNumFann22Activations) {
        for (size_t g = first; g < first + count; ++g) f.layout.neurons[g].activation = code;
      }
      const std::string text = io::FormatFixedFannNet(f);
      if (FixedPointRunnable(a)) {
        EXPECT_NO_THROW((void)ToFixed(net)) << what;
        EXPECT_NO_THROW(FixedRunner(io::ParseFixedFannNet(text, "net.net"), "net.net")) << what;
      } else {
        ++refused;
        ExpectRefusedByName(a, what + ", export", [&] { (void)ToFixed(net); });
        if (code < kNumFann22Activations) {
          ExpectRefusedByName(a, what + ", load", [&] {
            FixedRunner(io::ParseFixedFannNet(text, "net.net"), "net.net");
          });
        }
      }
      if (code >= kNumFann22Activations) continue;  // not in libfixedfann
      const fs::path p = dir_ / "act.net";
      io::WriteFileAtomic(p, text);
      struct fann* ann = fann_create_from_file(p.c_str());
      ASSERT_NE(ann, nullptr) << what;
      fann_set_error_log(reinterpret_cast<struct fann_error*>(ann), nullptr);
      int in[2] = {1000, -2000}, in2[2] = {-3000, 500};
      const int y = fann_run(ann, in)[0];
      const unsigned err = fann_get_errno(reinterpret_cast<struct fann_error*>(ann));
      const int y2 = fann_run(ann, in2)[0];
      if (FixedPointRunnable(a)) {
        EXPECT_EQ(err, 0u) << what;
      } else if (a == Activation::kSin || a == Activation::kCos) {
        // No case in 2.2's fixed-point fann_run: no error, but the neurons
        // never take a value, so the output ignores the input.
        EXPECT_EQ(err, 0u) << what;
        EXPECT_EQ(y, y2) << what;
      } else {
        EXPECT_EQ(err, static_cast<unsigned>(FANN_E_CANT_USE_ACTIVATION)) << what;
      }
      fann_destroy(ann);
    }
  }
  // ELLIOT(_SYMMETRIC), GAUSSIAN(_SYMMETRIC, _STEPWISE), SIN(_SYMMETRIC),
  // COS(_SYMMETRIC), RELU, LEAKY_RELU hidden and output, SOFTMAX output.
  EXPECT_EQ(refused, 2 * 11 + 1);
}

}  // namespace
}  // namespace annloc::nn
