// Cross-checks against libfann 2.2 (float build), in memory: forward passes
// for every activation and network type, and training trajectories.
#include <cmath>
#include <cstdlib>
#include <vector>

#include "gtest/gtest.h"

#ifdef ANNLOC_HAVE_FANN
#include "annloc/nn/fann_test_util.h"
#include "annloc/nn/trainer.h"

// FANN seeds rand() from /dev/urandom whenever it creates a network (and
// then draws a sparse net's connections from it), which would make the
// sparse cases differ from run to run. libfann calls fann_seed_rand through
// its PLT, so this definition replaces it: the tests' srand() calls decide.
void fann_seed_rand() {}

namespace annloc::nn {
namespace {

using fann_test::AnnlocWeights;
using fann_test::FannData;
using fann_test::FannWeights;
using fann_test::NetworkFromFann;
using fann_test::RandomData;

struct fann* CreateFann(int type, const std::vector<unsigned>& layers) {
  srand(4242 + type);  // the sparse connections (see fann_seed_rand above)
  if (type == 1)
    return fann_create_shortcut_array(static_cast<unsigned>(layers.size()), layers.data());
  if (type == 2)
    return fann_create_sparse_array(0.6f, static_cast<unsigned>(layers.size()), layers.data());
  return fann_create_standard_array(static_cast<unsigned>(layers.size()), layers.data());
}

TEST(FannAgreementTest, ForwardEveryActivationAndType) {
  const std::vector<unsigned> layers = {5, 7, 4, 3};
  for (int act = 0; act < kNumFann22Activations; ++act) {
    for (int type = 0; type < 3; ++type) {
      struct fann* ann = CreateFann(type, layers);
      fann_set_activation_function_hidden(ann, static_cast<fann_activationfunc_enum>(act));
      fann_set_activation_function_output(ann, static_cast<fann_activationfunc_enum>(act));
      fann_set_activation_steepness_hidden(ann, 0.7f);
      fann_set_activation_steepness_output(ann, 0.9f);
      // Per-neuron settings where FANN allows them.
      fann_set_activation_function(ann, FANN_SIGMOID_SYMMETRIC, 1, 2);
      fann_set_activation_steepness(ann, 0.3f, 2, 1);
      srand(100 + act * 3 + type);
      fann_randomize_weights(ann, -1.0f, 1.0f);
      const Network net = NetworkFromFann(ann);
      const TrainData d = RandomData(7 + act, 25, 5, 3);
      std::vector<float> mine(3), batch(d.size() * 3);
      net.RunBatch(d.inputs, d.size(), batch);
      for (size_t i = 0; i < d.size(); ++i) {
        std::vector<float> in(d.input(i).begin(), d.input(i).end());
        const float* ref = fann_run(ann, in.data());
        net.Run(d.input(i), mine);
        for (int k = 0; k < 3; ++k) {
          const double tol = 1e-6 * std::max(1.0f, std::fabs(ref[k]));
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
  int epochs = 50;
  double weight_tol = 1e-3;  // relative to the largest weight
};

// 50 epochs from the same FANN initial weights: per-epoch MSE within 1e-3
// relative, final weights close.
TEST(FannAgreementTest, TrainingTrajectoriesMatch) {
  const std::vector<Case> cases = {
      {FANN_TRAIN_INCREMENTAL, Algorithm::kIncremental, FANN_ERRORFUNC_LINEAR, false},
      {FANN_TRAIN_INCREMENTAL, Algorithm::kIncremental, FANN_ERRORFUNC_LINEAR, true},
      {FANN_TRAIN_BATCH, Algorithm::kBatch, FANN_ERRORFUNC_TANH, true},
      {FANN_TRAIN_BATCH, Algorithm::kBatch, FANN_ERRORFUNC_TANH, false},
      {FANN_TRAIN_RPROP, Algorithm::kRprop, FANN_ERRORFUNC_TANH, false},
      {FANN_TRAIN_RPROP, Algorithm::kRprop, FANN_ERRORFUNC_TANH, true},
      {FANN_TRAIN_RPROP, Algorithm::kRprop, FANN_ERRORFUNC_LINEAR, false},
      // Quickprop's quadratic step amplifies rounding differences; the fast
      // path stays within 1e-3 for 20 epochs here, FANN order is exact.
      {FANN_TRAIN_QUICKPROP, Algorithm::kQuickprop, FANN_ERRORFUNC_TANH, false, 20, 1e-2},
      {FANN_TRAIN_QUICKPROP, Algorithm::kQuickprop, FANN_ERRORFUNC_TANH, true},
  };
  const TrainData d = RandomData(5, 120, 8, 3);
  FannData fd(d);
  for (int type = 0; type < 3; ++type) {
    for (const Case& c : cases) {
      // FANN 2.2's incremental update of sparse nets reads the wrong source
      // neurons (fann_update_weights uses prev_neurons[i] for every
      // connection); annloc does not copy that bug.
      if (type == 2 && c.alg == Algorithm::kIncremental) continue;
      struct fann* ann = CreateFann(type, {8, 9, 3});
      fann_set_activation_function_hidden(ann, FANN_SIGMOID_SYMMETRIC);
      fann_set_activation_function_output(ann, FANN_SIGMOID_SYMMETRIC);
      fann_set_training_algorithm(ann, c.fann_alg);
      fann_set_train_error_function(ann, c.errfn);
      srand(77);
      fann_randomize_weights(ann, -0.1f, 0.1f);
      TrainerOptions o;
      o.algorithm = c.alg;
      o.error_function =
          c.errfn == FANN_ERRORFUNC_TANH ? ErrorFunction::kTanh : ErrorFunction::kLinear;
      o.fann_order = c.fann_order;
      Trainer tr(NetworkFromFann(ann), o);
      for (int e = 0; e < c.epochs; ++e) {
        const float ref = fann_train_epoch(ann, fd.d);
        const unsigned ref_bits = fann_get_bit_fail(ann);
        const EpochStats s = tr.TrainEpoch(d);
        if (std::fabs(s.mse_fann - ref) > 1e-3 * ref) {
          ADD_FAILURE() << "type " << type << " alg " << AlgorithmName(c.alg)
                        << (c.fann_order ? " (FANN order)" : "") << " epoch " << e + 1 << ": "
                        << s.mse_fann << " vs FANN " << ref;
          break;
        }
        if (c.fann_order) {  // bit-identical to libfann
          EXPECT_EQ(s.mse_fann, static_cast<double>(ref));
          EXPECT_EQ(s.bit_fail, static_cast<long>(ref_bits))
              << "type " << type << " alg " << AlgorithmName(c.alg) << " epoch " << e + 1;
        }
      }
      const auto fw = FannWeights(ann), mw = AnnlocWeights(tr.network());
      ASSERT_EQ(fw.size(), mw.size());
      double max_diff = 0, max_w = 0;
      for (size_t i = 0; i < fw.size(); ++i) {
        max_diff = std::max(max_diff, static_cast<double>(std::fabs(fw[i] - mw[i])));
        max_w = std::max(max_w, static_cast<double>(std::fabs(fw[i])));
      }
      if (c.fann_order) {
        EXPECT_EQ(max_diff, 0.0) << "type " << type << " alg " << AlgorithmName(c.alg);
      }
      EXPECT_LT(max_diff, c.weight_tol * std::max(1.0, max_w))
          << "type " << type << " alg " << AlgorithmName(c.alg);
      EXPECT_NEAR(Evaluate(tr.network(), d).mse_fann, fann_test_data(ann, fd.d),
                  1e-3 * fann_test_data(ann, fd.d));
      fann_destroy(ann);
    }
  }
}

// SARPROP draws random steps (FANN from rand()). With the same draws
// (rand() / RAND_MAX injected) FANN order reproduces libfann bit for bit;
// with annloc's own generator the final MSE is compared over several seeds.
TEST(FannAgreementTest, SarpropMatchesFann) {
  const TrainData d = RandomData(9, 200, 8, 2);
  FannData fd(d);
  double fann_sum = 0, own_sum = 0;
  for (unsigned seed = 1; seed <= 3; ++seed) {
    struct fann* ann = fann_create_standard(3, 8, 10, 2);
    fann_set_activation_function_hidden(ann, FANN_SIGMOID_SYMMETRIC);
    fann_set_activation_function_output(ann, FANN_SIGMOID_SYMMETRIC);
    fann_set_training_algorithm(ann, FANN_TRAIN_SARPROP);
    srand(seed);
    fann_randomize_weights(ann, -0.1f, 0.1f);
    const Network start = NetworkFromFann(ann);
    TrainerOptions o;
    o.algorithm = Algorithm::kSarprop;
    o.seed = seed;
    Trainer own(start, o);
    o.fann_order = true;
    o.sarprop_uniform = [] { return static_cast<float>(rand()) / RAND_MAX; };
    Trainer same(start, o);
    for (int e = 0; e < 100; ++e) {
      // Both see the same rand() sequence in every epoch.
      srand(1000 * seed + e);
      const float ref = fann_train_epoch(ann, fd.d);
      srand(1000 * seed + e);
      EXPECT_EQ(same.TrainEpoch(d).mse_fann, static_cast<double>(ref))
          << "seed " << seed << " epoch " << e + 1;
      own.TrainEpoch(d);
    }
    EXPECT_EQ(fann_test::AnnlocWeights(same.network()), FannWeights(ann));
    fann_sum += fann_test_data(ann, fd.d);
    own_sum += Evaluate(own.network(), d).mse_fann;
    fann_destroy(ann);
  }
  EXPECT_NEAR(own_sum, fann_sum, 0.1 * fann_sum);
}

}  // namespace
}  // namespace annloc::nn
#endif  // ANNLOC_HAVE_FANN
