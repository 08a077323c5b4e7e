// Cascade2 training: structure and error against libfann 2.2's
// fann_cascadetrain_on_data from the same start (same initial weights and
// the same candidate draws through rand()), and basic properties.
#include "annloc/nn/cascade.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/nn/trainer.h"
#include "gtest/gtest.h"

#ifdef ANNLOC_HAVE_FANN
#include "annloc/nn/fann_test_util.h"
#endif

namespace annloc::nn {
namespace {

// A smooth 2-D regression problem in (-1, 1): 80 samples on a grid.
TrainData SmoothProblem() {
  TrainData d;
  for (int i = 0; i < 8; ++i) {
    for (int j = 0; j < 10; ++j) {
      const float a = -1 + 2 * (i + 0.5f) / 8, b = -1 + 2 * (j + 0.5f) / 10;
      const float t = 0.8f * std::tanh(3 * a * b) + 0.1f * std::sin(4 * a);
      d.Add(std::vector<float>{a, b}, std::vector<float>{t});
    }
  }
  return d;
}

Network ShortcutStart(uint64_t seed) {
  NetworkOptions o;
  o.layers = {2, 1};
  o.topology = Topology::kShortcut;
  o.output_activation = Activation::kSigmoidSymmetric;
  Rng rng(seed);
  return Network::Create(o, rng);
}

TEST(CascadeTest, AddsNeuronsAndLowersTheError) {
  const TrainData d = SmoothProblem();
  const Network start = ShortcutStart(3);
  CascadeOptions o;
  o.max_neurons = 4;
  Rng rng(7);
  const CascadeResult r = CascadeTrain(start, d, o, rng);
  // Inputs + bias, four one-neuron layers, the output.
  const std::vector<int> want = {2, 1, 1, 1, 1, 1};
  EXPECT_EQ(r.network.layer_sizes(), want);
  ASSERT_GE(r.reports.size(), 2u);
  EXPECT_EQ(r.reports.front().neurons, 0);
  // Hidden units must help: a linear-in-features output cannot fit
  // tanh(3ab) (its best FANN MSE is above 0.04).
  const double first = r.reports.front().mse_fann, last = r.reports.back().mse_fann;
  EXPECT_GT(first, 0.04);
  EXPECT_LT(last, 0.5 * first);
  // The network's own test error is the final report's (same weights, MSE
  // of the last output epoch measured before its update: close).
  const TestResult t = Evaluate(r.network, d);
  EXPECT_NEAR(t.mse_fann, last, 0.1 * last);
  // Deterministic.
  Rng rng2(7);
  const CascadeResult r2 = CascadeTrain(start, d, o, rng2);
  EXPECT_EQ(r2.network.ToFannLayout().connections.size(),
            r.network.ToFannLayout().connections.size());
  EXPECT_EQ(Evaluate(r2.network, d).mse_fann, t.mse_fann);
}

TEST(CascadeTest, StopsAtTheDesiredErrorAndRefusesOtherTrainers) {
  const TrainData d = SmoothProblem();
  CascadeOptions o;
  o.max_neurons = 20;
  o.desired_error = 0.02f;
  Rng rng(1);
  const CascadeResult r = CascadeTrain(ShortcutStart(3), d, o, rng);
  EXPECT_TRUE(r.reached_desired_error);
  EXPECT_LT(r.network.num_layers(), 22);
  EXPECT_LE(Evaluate(r.network, d).mse_fann, 0.03);

  // FANN's cascade cannot use BATCH or INCREMENTAL: refused by name.
  for (int alg : {0, 1, 7}) {
    Network net = ShortcutStart(3);
    net.mutable_fann_params().training_algorithm = alg;
    try {
      CascadeTrain(net, d, o, rng);
      ADD_FAILURE() << "algorithm " << alg << " accepted";
    } catch (const InputError& e) {
      const std::string want = alg == 0   ? "FANN_TRAIN_INCREMENTAL"
                               : alg == 1 ? "FANN_TRAIN_BATCH"
                                          : "7 (not a FANN training algorithm)";
      EXPECT_NE(std::string(e.what()).find(want), std::string::npos) << e.what();
    }
  }
  NetworkOptions layered;
  layered.layers = {2, 1};
  Rng r3(1);
  EXPECT_THROW(CascadeTrain(Network::Create(layered, r3), d, o, rng), InputError);
}

#ifdef ANNLOC_HAVE_FANN
using fann_test::FannData;
using fann_test::NetworkFromFann;

// Three outputs of the smooth problem's inputs (the candidates' output
// weights are installed per output).
TrainData ThreeOutputProblem() {
  TrainData d;
  for (int i = 0; i < 8; ++i) {
    for (int j = 0; j < 10; ++j) {
      const float a = -1 + 2 * (i + 0.5f) / 8, b = -1 + 2 * (j + 0.5f) / 10;
      d.Add(std::vector<float>{a, b},
            std::vector<float>{0.8f * std::tanh(3 * a * b), 0.6f * std::sin(3 * a) * b,
                               0.5f * (a * a - b)});
    }
  }
  return d;
}

// From the same start and the same candidate draws (rand() after one
// srand), annloc installs the same neurons as libfann (function and
// effective weights of each), ends within 1% of libfann's error and gives
// the same outputs to 1e-3, with each algorithm FANN's cascade accepts, on
// one output and on three. The sums are taken in another order, so the
// weights are close, not equal.
TEST(CascadeTest, MatchesLibfannCascade) {
  for (const TrainData& d : {SmoothProblem(), ThreeOutputProblem()}) {
    FannData fd(d);
    for (fann_train_enum alg : {FANN_TRAIN_RPROP, FANN_TRAIN_QUICKPROP, FANN_TRAIN_SARPROP}) {
      struct fann* ann = fann_create_shortcut(2, 2, static_cast<unsigned>(d.num_outputs));
      fann_set_activation_function_output(ann, FANN_SIGMOID_SYMMETRIC);
      fann_set_training_algorithm(ann, alg);
      srand(5);
      fann_randomize_weights(ann, -0.1f, 0.1f);
      const Network start = NetworkFromFann(ann);
      const int neurons = 3;
      srand(11);
      fann_cascadetrain_on_data(ann, fd.d, neurons, 0, 0.0f);
      // libfann 2.2's fann_destroy does not free the candidate scores.
      free(ann->cascade_candidate_scores);
      ann->cascade_candidate_scores = nullptr;
      const Network fann_net = NetworkFromFann(ann);

      CascadeOptions o;
      o.max_neurons = neurons;
      o.neurons_between_reports = 0;
      o.uniform = [](float lo, float hi) {
        return lo + (hi - lo) * static_cast<float>(rand()) / (RAND_MAX + 1.0f);
      };
      o.sarprop_uniform = [] { return static_cast<float>(rand()) / RAND_MAX; };
      srand(11);
      Rng unused(1);
      const CascadeResult r = CascadeTrain(start, d, o, unused);
      ASSERT_EQ(r.network.layer_sizes(), fann_net.layer_sizes()) << alg;
      for (int li = 0; li < neurons; ++li) {
        EXPECT_EQ(r.network.layers()[li].activation[0], fann_net.layers()[li].activation[0])
            << alg << " " << li;
        // Candidates of one function whose steepness x weights agree are the
        // same neuron (their scores tie up to float rounding, and either
        // may win): compare the effective weights s w.
        const auto& ma = r.network.layers()[li];
        const auto& mf = fann_net.layers()[li];
        const Eigen::VectorXf ea = ma.steepness[0] * ma.weights.row(0).transpose();
        const Eigen::VectorXf ef = mf.steepness[0] * mf.weights.row(0).transpose();
        EXPECT_LE((ea - ef).norm(), 0.02 * ef.norm())
            << alg << " " << li << ": steepness " << ma.steepness[0] << " and " << mf.steepness[0];
      }
      const double mine = Evaluate(r.network, d).mse_fann;
      const double ref = fann_test_data(ann, fd.d);
      EXPECT_NEAR(mine, ref, 0.01 * ref) << alg << ": annloc " << mine << " libfann " << ref;
      // And the outputs, sample by sample.
      std::vector<float> y(d.num_outputs);
      float worst = 0;
      for (size_t i = 0; i < d.size(); ++i) {
        r.network.Run(d.input(i), y);
        const float* f = fann_run(ann, fd.d->input[i]);
        for (int k = 0; k < d.num_outputs; ++k) worst = std::max(worst, std::fabs(y[k] - f[k]));
      }
      // Float rounding: about 1e-7 here; 2.4e-4 where QuickProp's tied
      // candidates of one function and s * w installed the other one.
      EXPECT_LE(worst, 1e-3f) << alg << " outputs " << d.num_outputs;
      fann_destroy(ann);
    }
  }
}
#endif

}  // namespace
}  // namespace annloc::nn
