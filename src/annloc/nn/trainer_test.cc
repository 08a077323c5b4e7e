#include "annloc/nn/trainer.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "annloc/common/error.h"
#include "gtest/gtest.h"

namespace annloc::nn {
namespace {

TrainData Xor(bool symmetric) {
  TrainData d;
  const float lo = symmetric ? -1.0f : 0.0f;
  for (int a = 0; a < 2; ++a) {
    for (int b = 0; b < 2; ++b) {
      d.Add(std::vector<float>{a ? 1.0f : lo, b ? 1.0f : lo},
            std::vector<float>{(a ^ b) ? 1.0f : lo});
    }
  }
  return d;
}

TrainData Random(uint64_t seed, size_t rows, int nin, int nout, float lo, float hi) {
  Rng rng(seed);
  TrainData d;
  d.num_inputs = nin;
  d.num_outputs = nout;
  for (size_t i = 0; i < rows * nin; ++i)
    d.inputs.push_back(static_cast<float>(Uniform(rng, -1, 1)));
  for (size_t i = 0; i < rows * nout; ++i)
    d.outputs.push_back(static_cast<float>(Uniform(rng, lo, hi)));
  return d;
}

Network Make(std::vector<int> layers, Activation hidden, Activation out, uint64_t seed,
             Topology t = Topology::kLayered, float rate = 1.0f, float hs = 0.5f, float os = 0.5f,
             float w = 0.5f) {
  NetworkOptions o;
  o.layers = std::move(layers);
  o.hidden_activation = hidden;
  o.output_activation = out;
  o.hidden_steepness = hs;
  o.output_steepness = os;
  o.topology = t;
  o.connection_rate = rate;
  o.init_min = -w;
  o.init_max = w;
  Rng rng(seed);
  return Network::Create(o, rng);
}

// Loss whose negative gradient FANN's slopes are for non-symmetric outputs
// and the LINEAR error function: E = 1/2 sum (t - y)^2; with SOFTMAX outputs
// the cross-entropy -sum t log y.
template <typename T>
double Loss(const BasicNetwork<T>& n, const BasicTrainData<T>& d) {
  double e = 0;
  std::vector<T> y(n.num_outputs());
  const bool softmax = n.output_activation() == Activation::kSoftmax;
  for (size_t i = 0; i < d.size(); ++i) {
    n.Run(d.input(i), y);
    for (int k = 0; k < n.num_outputs(); ++k) {
      const double t = d.output(i)[k];
      e += softmax ? -t * std::log(static_cast<double>(y[k])) : 0.5 * (t - y[k]) * (t - y[k]);
    }
  }
  return e;
}

// Central differences with step h; returns the largest error relative to
// 1 + |numeric|.
template <typename T>
double GradientCheck(BasicNetwork<T> net, const BasicTrainData<T>& d, double tol,
                     const std::string& what, T h = T(1e-2)) {
  TrainerOptions o;
  o.error_function = ErrorFunction::kLinear;
  BasicTrainer<T> tr(net, o);
  const auto slopes = tr.Slopes(d);
  double worst = 0;
  for (size_t li = 0; li < net.layers().size(); ++li) {
    const auto& l = net.layers()[li];
    for (int j = 0; j < l.weights.rows(); ++j) {
      for (int c = 0; c < l.weights.cols(); ++c) {
        if (l.mask.size() > 0 && l.mask(j, c) == 0) continue;
        const T w0 = l.weights(j, c);
        net.SetWeight(static_cast<int>(li) + 1, j, c, w0 + h);
        const double ep = Loss(net, d);
        net.SetWeight(static_cast<int>(li) + 1, j, c, w0 - h);
        const double em = Loss(net, d);
        net.SetWeight(static_cast<int>(li) + 1, j, c, w0);
        const double numeric = -(ep - em) / (2.0 * h);
        EXPECT_NEAR(slopes[li](j, c), numeric, tol * (1 + std::fabs(numeric)))
            << what << " layer " << li << " (" << j << "," << c << ")";
        worst = std::max(worst, std::fabs(slopes[li](j, c) - numeric) / (1 + std::fabs(numeric)));
      }
    }
  }
  return worst;
}

TEST(TrainerTest, NamesRoundTrip) {
  for (Algorithm a : AllAlgorithms()) EXPECT_EQ(AlgorithmFromName(AlgorithmName(a)), a);
  EXPECT_EQ(AllAlgorithms().size(), 8u);
  EXPECT_EQ(AlgorithmFromName("FANN_TRAIN_RPROP"), Algorithm::kRprop);
  EXPECT_FALSE(AlgorithmFromName("sgd").has_value());
  TrainerOptions o;  // FANN's defaults
  EXPECT_EQ(o.algorithm, Algorithm::kRprop);
  EXPECT_EQ(o.error_function, ErrorFunction::kTanh);
  EXPECT_FLOAT_EQ(o.learning_rate, 0.7f);
  EXPECT_FLOAT_EQ(o.rprop_delta_max, 50.0f);
  EXPECT_FLOAT_EQ(o.quickprop_mu, 1.75f);
  EXPECT_FLOAT_EQ(o.sarprop_temperature, 0.015f);
}

// Backprop slopes equal -dE/dw numerically, for every trainable hidden
// activation (steepness 1, where FANN's derivatives are exact), every
// topology, and a linear output.
TEST(TrainerTest, GradientCheckEveryActivationAndTopology) {
  const TrainData d = Random(11, 6, 3, 2, -0.8f, 0.8f);
  for (Activation a : AllActivations()) {
    if (!IsTrainable(a) || a == Activation::kSoftmax || a == Activation::kSigmoidStepwise ||
        a == Activation::kSigmoidSymmetricStepwise || a == Activation::kLinearPiece ||
        a == Activation::kLinearPieceSymmetric || a == Activation::kRelu ||
        a == Activation::kLeakyRelu) {
      continue;  // piecewise: kinks make central differences unreliable
    }
    for (auto [t, rate] :
         {std::pair{Topology::kLayered, 1.0f}, std::pair{Topology::kShortcut, 1.0f},
          std::pair{Topology::kLayered, 0.6f}}) {
      Network n = Make({3, 4, 3, 2}, a, Activation::kLinear, 5, t, rate, 1.0f, 1.0f, 0.3f);
      GradientCheck(n, d, 3e-3, std::string(ActivationName(a)));
    }
  }
  // Sigmoid outputs with FANN's default steepness 0.5.
  const TrainData d01 = Random(12, 6, 3, 2, 0.2f, 0.8f);
  GradientCheck(Make({3, 4, 2}, Activation::kSigmoidSymmetric, Activation::kSigmoid, 6), d01, 3e-3,
                "sigmoid out");
}

TEST(TrainerTest, GradientCheckSoftmaxCrossEntropy) {
  TrainData d = Random(13, 8, 4, 3, 0, 1);
  for (size_t i = 0; i < d.size(); ++i) {  // one-hot targets
    for (int k = 0; k < 3; ++k) d.outputs[i * 3 + k] = (static_cast<int>(i) % 3 == k) ? 1.0f : 0.0f;
  }
  Network n = Make({4, 5, 3}, Activation::kSigmoidSymmetric, Activation::kSoftmax, 7,
                   Topology::kLayered, 1.0f, 0.5f, 1.0f);
  GradientCheck(n, d, 3e-3, "softmax");
}

TEST(TrainerTest, EveryAlgorithmLearnsXor) {
  for (Algorithm a : AllAlgorithms()) {
    TrainerOptions o;
    o.algorithm = a;
    o.max_epochs = a == Algorithm::kAdam ? 3000 : 1000;
    o.desired_error = 0.01f;
    if (a == Algorithm::kBatch || a == Algorithm::kIncremental)
      o.error_function = ErrorFunction::kLinear;
    if (a == Algorithm::kAdam) o.adam_learning_rate = 0.05f;
    if (a == Algorithm::kIncremental) o.learning_rate = 0.3f;
    double best = 1;
    for (uint64_t seed = 1; seed <= 5 && best > 0.01; ++seed) {
      o.seed = seed;
      Trainer tr(Make({2, 4, 1}, Activation::kSigmoidSymmetric, Activation::kSigmoidSymmetric, seed,
                      Topology::kLayered, 1, 0.5f, 0.5f, 0.5f),
                 o);
      const TrainResult r = tr.Train(Xor(true));
      best = std::min(best, Evaluate(tr.network(), Xor(true)).mse_fann);
      if (r.reached_desired_error) {
        EXPECT_LE(r.curve.back().mse_fann, 0.01);
      }
    }
    EXPECT_LT(best, 0.02) << AlgorithmName(a);
  }
}

TEST(TrainerTest, RpropFirstStepIsFannsAndTextbookDiffers) {
  const TrainData d = Xor(true);
  const Network n =
      Make({2, 3, 1}, Activation::kSigmoidSymmetric, Activation::kSigmoidSymmetric, 3);
  for (Algorithm a : {Algorithm::kRprop, Algorithm::kIrpropMinus}) {
    TrainerOptions o;
    o.algorithm = a;
    Trainer tr(n, o);
    tr.TrainEpoch(d);
    const float expected = a == Algorithm::kRprop ? 0.12f : 0.1f;  // FANN: max(0.1)*1.2
    const auto& w0 = n.layers()[0].weights;
    const auto& w1 = tr.network().layers()[0].weights;
    for (Eigen::Index i = 0; i < w0.size(); ++i) {
      EXPECT_NEAR(std::fabs(w1.data()[i] - w0.data()[i]), expected, 1e-6) << AlgorithmName(a);
    }
  }
}

TEST(TrainerTest, DeterministicAndThreadsAgree) {
  const TrainData d = Random(21, 2048, 64, 3, -0.9f, 0.9f);
  const Network n =
      Make({64, 24, 3}, Activation::kSigmoidSymmetric, Activation::kSigmoidSymmetric, 4);
  TrainerOptions o;
  o.max_epochs = 20;
  Trainer a(n, o), b(n, o);
  const auto ra = a.Train(d), rb = b.Train(d);
  for (int e = 0; e < 20; ++e) EXPECT_EQ(ra.curve[e].mse_fann, rb.curve[e].mse_fann);
}

// The bit patterns of every weight, layer by layer.
std::vector<uint32_t> WeightBits(const Network& n) {
  std::vector<uint32_t> bits;
  for (const auto& l : n.layers()) {
    for (Eigen::Index i = 0; i < l.weights.size(); ++i) {
      uint32_t b;
      std::memcpy(&b, l.weights.data() + i, sizeof b);
      bits.push_back(b);
    }
  }
  return bits;
}

TEST(TrainerTest, ThreadCountDoesNotChangeOneBit) {
  // 3000 rows x 2212 multiply-adds per epoch: enough work for three threads,
  // and the rows do not split evenly into the 256-row blocks.
  const TrainData d = Random(23, 3000, 64, 4, -0.9f, 0.9f);
  const Network n =
      Make({64, 32, 4}, Activation::kSigmoidSymmetric, Activation::kSigmoidSymmetric, 5);
  struct Case {
    Algorithm algorithm;
    int batch_size;
    int epochs;
  };
  for (const Case c : {Case{Algorithm::kRprop, 0, 40}, Case{Algorithm::kQuickprop, 0, 8},
                       Case{Algorithm::kBatch, 0, 8}, Case{Algorithm::kSarprop, 0, 8},
                       Case{Algorithm::kIrpropPlus, 0, 8}, Case{Algorithm::kAdam, 0, 8},
                       Case{Algorithm::kAdam, 2000, 4}}) {
    TrainerOptions o;
    o.algorithm = c.algorithm;
    o.batch_size = c.batch_size;
    o.shuffle = c.batch_size > 0;
    o.max_epochs = c.epochs;
    o.desired_error = 0;
    Trainer one(n, o);
    const auto r1 = one.Train(d);
    const std::vector<uint32_t> w1 = WeightBits(one.network());
    for (int threads : {2, 3}) {
      o.threads = threads;
      Trainer many(n, o);
      const auto rt = many.Train(d);
      const std::string what = std::string(AlgorithmName(c.algorithm)) + " batch " +
                               std::to_string(c.batch_size) + ", " + std::to_string(threads) +
                               " threads";
      ASSERT_EQ(r1.curve.size(), rt.curve.size()) << what;
      for (size_t e = 0; e < r1.curve.size(); ++e) {
        EXPECT_EQ(r1.curve[e].mse_fann, rt.curve[e].mse_fann) << what << ", epoch " << e;
        EXPECT_EQ(r1.curve[e].bit_fail, rt.curve[e].bit_fail) << what << ", epoch " << e;
      }
      const std::vector<uint32_t> wt = WeightBits(many.network());
      ASSERT_EQ(w1.size(), wt.size());
      size_t differ = 0;
      for (size_t i = 0; i < w1.size(); ++i) differ += w1[i] != wt[i];
      EXPECT_EQ(differ, 0u) << what << ": weights differing in a bit";
    }
  }
}

TEST(TrainerTest, ResumeEqualsContinuing) {
  const TrainData d = Random(22, 64, 5, 2, -0.9f, 0.9f);
  const Network n =
      Make({5, 6, 2}, Activation::kSigmoidSymmetric, Activation::kSigmoidSymmetric, 8);
  for (Algorithm a : AllAlgorithms()) {
    TrainerOptions o;
    o.algorithm = a;
    o.max_epochs = 10;
    o.shuffle = true;
    if (a == Algorithm::kIncremental) o.learning_momentum = 0.3f;
    Trainer full(n, o);
    full.Train(d);
    const auto r_full = full.Train(d);
    Trainer first(n, o);
    first.Train(d);
    const std::string state = first.SaveState();
    Trainer resumed(first.network(), o);
    resumed.LoadState(state);
    const auto r_res = resumed.Train(d);
    ASSERT_EQ(r_full.curve.size(), r_res.curve.size());
    for (size_t e = 0; e < r_full.curve.size(); ++e) {
      EXPECT_EQ(r_full.curve[e].mse_fann, r_res.curve[e].mse_fann) << AlgorithmName(a);
      EXPECT_EQ(r_full.curve[e].epoch, r_res.curve[e].epoch);
    }
    // Without the state, RPROP restarts from delta_zero (FANN issue #102).
    if (a == Algorithm::kRprop) {
      Trainer fresh(first.network(), o);
      EXPECT_NE(fresh.Train(d).curve.back().mse_fann, r_full.curve.back().mse_fann);
    }
  }
  Trainer t(n, TrainerOptions{});
  EXPECT_THROW(t.LoadState("garbage"), InputError);
  TrainerOptions q;
  q.algorithm = Algorithm::kQuickprop;
  Trainer tq(n, q);
  EXPECT_THROW(tq.LoadState(t.SaveState()), InputError);
}

// Mini-batch Adam against a reference built from the gradient primitive
// (Slopes on the gathered rows) and the textbook update (Kingma & Ba 2015,
// Algorithm 1), visiting the rows in the order a Fisher-Yates shuffle with
// the trainer's seed gives.
TEST(TrainerTest, MiniBatchAdamIsAlgorithmOneOnShuffledBatches) {
  const TrainData d = Random(31, 50, 4, 2, -0.9f, 0.9f);
  const Network n =
      Make({4, 5, 2}, Activation::kSigmoidSymmetric, Activation::kSigmoidSymmetric, 3);
  TrainerOptions o;
  o.algorithm = Algorithm::kAdam;
  o.adam_learning_rate = 0.01f;
  o.batch_size = 16;  // batches of 16, 16, 16, 2
  o.seed = 77;
  o.max_epochs = 2;
  Trainer trainer(n, o);
  const TrainResult res = trainer.Train(d);
  ASSERT_EQ(res.curve.size(), 2u);

  Network ref = n;
  std::vector<Eigen::MatrixXd> m(ref.layers().size()), v(ref.layers().size());
  for (size_t li = 0; li < m.size(); ++li) {
    m[li] = v[li] =
        Eigen::MatrixXd::Zero(ref.layers()[li].weights.rows(), ref.layers()[li].weights.cols());
  }
  Rng rng(o.seed);
  int t = 0;
  for (int epoch = 0; epoch < 2; ++epoch) {
    std::vector<size_t> order(d.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    for (size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[UniformIndex(rng, i)]);
    for (size_t b0 = 0; b0 < order.size(); b0 += 16) {
      TrainData batch;
      for (size_t k = b0; k < std::min(order.size(), b0 + 16); ++k) {
        batch.Add(d.input(order[k]), d.output(order[k]));
      }
      TrainerOptions plain;
      plain.algorithm = Algorithm::kAdam;
      Trainer probe(ref, plain);
      const auto slopes = probe.Slopes(batch);  // -dE/dw summed over the batch
      ++t;
      for (size_t li = 0; li < m.size(); ++li) {
        Network::Matrix w = ref.layers()[li].weights;  // the slopes' layout
        for (Eigen::Index i = 0; i < w.size(); ++i) {
          const double g = -slopes[li].data()[i] / static_cast<double>(batch.size());
          m[li].data()[i] = 0.9 * m[li].data()[i] + 0.1 * g;
          v[li].data()[i] = 0.999 * v[li].data()[i] + 0.001 * g * g;
          const double mhat = m[li].data()[i] / (1 - std::pow(0.9, t));
          const double vhat = v[li].data()[i] / (1 - std::pow(0.999, t));
          w.data()[i] -= static_cast<float>(0.01 * mhat / (std::sqrt(vhat) + 1e-8));
        }
        ref.SetWeights(static_cast<int>(li) + 1, w);
      }
    }
  }
  EXPECT_EQ(t, 8);
  for (size_t li = 0; li < m.size(); ++li) {
    const Network::Matrix& a = trainer.network().layers()[li].weights;
    const Network::Matrix& b = ref.layers()[li].weights;
    ASSERT_EQ(a.size(), b.size());
    for (Eigen::Index i = 0; i < a.size(); ++i) {
      EXPECT_NEAR(a.data()[i], b.data()[i], 2e-5) << "layer " << li << " weight " << i;
    }
  }
  // The weights moved: eight steps of up to 0.01 each.
  EXPECT_GT((trainer.network().layers()[0].weights - n.layers()[0].weights).cwiseAbs().maxCoeff(),
            0.02f);
}

TEST(TrainerTest, MiniBatchAdamCoversFullBatchAndLearnsFasterPerEpoch) {
  // A learnable target: two smooth functions of the inputs.
  TrainData d = Random(32, 400, 6, 2, -0.8f, 0.8f);
  for (size_t i = 0; i < d.size(); ++i) {
    const float* x = d.inputs.data() + i * 6;
    d.outputs[2 * i] = 0.5f * std::sin(x[0] + x[1]);
    d.outputs[2 * i + 1] = 0.5f * x[2] * x[3];
  }
  const Network n = Make({6, 12, 2}, Activation::kSigmoidSymmetric, Activation::kLinear, 5);
  TrainerOptions o;
  o.algorithm = Algorithm::kAdam;
  o.adam_learning_rate = 0.01f;
  o.max_epochs = 5;
  Trainer full(n, o);
  const auto r_full = full.Train(d);
  // A batch at least as large as the data is the full-batch update.
  o.batch_size = 400;
  Trainer whole(n, o);
  const auto r_whole = whole.Train(d);
  for (size_t e = 0; e < r_full.curve.size(); ++e) {
    EXPECT_EQ(r_full.curve[e].mse_fann, r_whole.curve[e].mse_fann);
  }
  // Batches of 20 make 20 updates an epoch: far lower error after 5 epochs.
  o.batch_size = 20;
  Trainer mini(n, o), again(n, o);
  const auto r_mini = mini.Train(d), r_again = again.Train(d);
  const double e_full = Evaluate(full.network(), d).mse, e_mini = Evaluate(mini.network(), d).mse;
  EXPECT_LT(e_mini, 0.5 * e_full) << "full " << e_full << " mini " << e_mini;
  EXPECT_EQ(r_mini.curve.back().mse_fann, r_again.curve.back().mse_fann);  // same seed
  o.seed = 2;
  Trainer other(n, o);
  EXPECT_NE(other.Train(d).curve.back().mse_fann, r_mini.curve.back().mse_fann);
  // Resuming from a saved state continues the same batches and step count.
  o.seed = 1;
  o.max_epochs = 3;
  Trainer first(n, o);
  first.Train(d);
  Trainer resumed(first.network(), o);
  resumed.LoadState(first.SaveState());
  Trainer straight(n, o);
  straight.Train(d);
  const auto r_straight = straight.Train(d), r_resumed = resumed.Train(d);
  for (size_t e = 0; e < r_straight.curve.size(); ++e) {
    EXPECT_EQ(r_straight.curve[e].mse_fann, r_resumed.curve[e].mse_fann);
  }
  // Mini-batches are Adam's only.
  TrainerOptions bad;
  bad.batch_size = 10;
  EXPECT_THROW(bad.Validate(), InputError);
  bad.algorithm = Algorithm::kAdam;
  bad.batch_size = -1;
  EXPECT_THROW(bad.Validate(), InputError);
}

TEST(TrainerTest, ValidationTracksBestEpochAndStops) {
  const TrainData d = Random(23, 40, 4, 1, -0.9f, 0.9f);
  const TrainData v = Random(24, 40, 4, 1, -0.9f, 0.9f);
  TrainerOptions o;
  o.max_epochs = 200;
  Trainer tr(Make({4, 12, 1}, Activation::kSigmoidSymmetric, Activation::kSigmoidSymmetric, 9), o);
  const TrainResult r = tr.Train(d, &v);
  ASSERT_EQ(r.curve.size(), 200u);
  double best = 1e9;
  int best_epoch = 0;
  for (const auto& s : r.curve) {
    if (s.test_mse_fann < best) {
      best = s.test_mse_fann;
      best_epoch = s.epoch;
    }
    EXPECT_NEAR(s.mse, 4 * s.mse_fann,
                1e-9 + 1e-6 * s.mse);  // tanh outputs: FANN MSE = 1/4
  }
  EXPECT_EQ(r.best_epoch, best_epoch);
  ASSERT_TRUE(r.best_network.has_value());
  EXPECT_NEAR(Evaluate(*r.best_network, v).mse_fann, best, 1e-9);

  // Desired error and bit-fail stops; callback stop.
  TrainerOptions s;
  s.max_epochs = 2000;
  s.desired_error = 0.01f;
  Trainer t2(Make({2, 4, 1}, Activation::kSigmoidSymmetric, Activation::kSigmoidSymmetric, 2), s);
  const TrainResult r2 = t2.Train(Xor(true));
  EXPECT_TRUE(r2.reached_desired_error);
  EXPECT_LE(r2.curve.back().mse_fann, 0.01);
  EXPECT_LT(r2.curve.size(), 2000u);
  s.stop_function = StopFunction::kBit;
  s.desired_error = 0;
  Trainer t3(Make({2, 4, 1}, Activation::kSigmoidSymmetric, Activation::kSigmoidSymmetric, 2), s);
  const TrainResult r3 = t3.Train(Xor(true));
  EXPECT_TRUE(r3.reached_desired_error);
  EXPECT_EQ(r3.curve.back().bit_fail, 0);
  Trainer t4(Make({2, 4, 1}, Activation::kSigmoidSymmetric, Activation::kSigmoidSymmetric, 2), s);
  int calls = 0;
  const TrainResult r4 =
      t4.Train(Xor(true), nullptr, [&](const EpochStats&) { return ++calls < 5; });
  EXPECT_TRUE(r4.stopped_by_callback);
  EXPECT_EQ(r4.curve.size(), 5u);
}

TEST(TrainerTest, RejectsMismatchedDataAndUntrainableNets) {
  Trainer tr(Make({2, 3, 1}, Activation::kSigmoidSymmetric, Activation::kSigmoidSymmetric, 1), {});
  TrainData bad = Random(1, 4, 3, 1, 0, 1);
  EXPECT_THROW(tr.TrainEpoch(bad), InputError);
  EXPECT_THROW(tr.TrainEpoch(TrainData{}), InputError);
  EXPECT_THROW(Trainer(Make({2, 3, 1}, Activation::kThreshold, Activation::kLinear, 1), {}),
               InputError);
  TrainerOptions o;
  o.threads = 0;
  EXPECT_THROW(Trainer(Make({2, 3, 1}, Activation::kLinear, Activation::kLinear, 1), o),
               InputError);
}

// The same gradient checks in double precision hold to 1e-7 (float: 3e-3),
// with a step of 1e-5 (the float check needs 1e-2).
TEST(TrainerTest, DoubleGradientCheckIsTighter) {
  const TrainDataD d = Random(11, 6, 3, 2, -0.8f, 0.8f).Cast<double>();
  const TrainData df = Random(11, 6, 3, 2, -0.8f, 0.8f);
  double worst_double = 0, worst_float = 0;
  for (Activation a :
       {Activation::kSigmoidSymmetric, Activation::kSigmoid, Activation::kGaussian,
        Activation::kElliotSymmetric, Activation::kSinSymmetric, Activation::kLinear}) {
    for (auto [t, rate] :
         {std::pair{Topology::kLayered, 1.0f}, std::pair{Topology::kShortcut, 1.0f},
          std::pair{Topology::kLayered, 0.6f}}) {
      const Network n = Make({3, 4, 3, 2}, a, Activation::kLinear, 5, t, rate, 1.0f, 1.0f, 0.3f);
      const std::string what(ActivationName(a));
      worst_double = std::max(worst_double, GradientCheck(n.Cast<double>(), d, 1e-7, what, 1e-5));
      worst_float = std::max(worst_float, GradientCheck(n, df, 3e-3, what));
    }
  }
  EXPECT_LT(worst_double, 1e-7);
  EXPECT_LT(worst_double * 1000, worst_float);  // and far tighter than float's
}

// Double training from the same weights follows float training closely on a
// small problem (RPROP's sign decisions and the float rounding diverge only
// slowly); the double FANN-order mode equals the double fast path to 1e-10
// (other summation order; QuickProp amplifies it most: 2e-12 here).
TEST(TrainerTest, DoubleTrainingMatchesFloat) {
  const TrainData d = Random(31, 80, 6, 2, -0.8f, 0.8f);
  const TrainDataD dd = d.Cast<double>();
  const Network n =
      Make({6, 8, 2}, Activation::kSigmoidSymmetric, Activation::kSigmoidSymmetric, 14);
  for (Algorithm a : {Algorithm::kRprop, Algorithm::kBatch, Algorithm::kIncremental,
                      Algorithm::kQuickprop, Algorithm::kAdam}) {
    TrainerOptions o;
    o.algorithm = a;
    o.max_epochs = 30;
    Trainer f(n, o);
    TrainerD g(n.Cast<double>(), o);
    const TrainResult rf = f.Train(d);
    const TrainResultD rg = g.Train(dd);
    ASSERT_EQ(rf.curve.size(), rg.curve.size());
    for (size_t e = 0; e < rf.curve.size(); ++e) {
      EXPECT_NEAR(rg.curve[e].mse_fann, rf.curve[e].mse_fann, 1e-3 * rf.curve[e].mse_fann)
          << AlgorithmName(a) << " epoch " << e + 1;
    }
    EXPECT_LT(rg.curve.back().mse_fann, rg.curve.front().mse_fann) << AlgorithmName(a);
    o.fann_order = true;
    TrainerD exact(n.Cast<double>(), o);
    const TrainResultD re = exact.Train(dd);
    for (size_t e = 0; e < re.curve.size(); ++e) {
      EXPECT_NEAR(re.curve[e].mse, rg.curve[e].mse, 1e-10 * rg.curve[e].mse)
          << AlgorithmName(a) << " epoch " << e + 1;
    }
  }
}

// Resuming a double trainer from its saved state continues exactly.
TEST(TrainerTest, DoubleResumeEqualsContinuing) {
  const TrainDataD d = Random(22, 64, 5, 2, -0.9f, 0.9f).Cast<double>();
  const NetworkD n =
      Make({5, 6, 2}, Activation::kSigmoidSymmetric, Activation::kSigmoidSymmetric, 8)
          .Cast<double>();
  TrainerOptions o;
  o.max_epochs = 10;
  TrainerD full(n, o);
  full.Train(d);
  const auto r_full = full.Train(d);
  TrainerD first(n, o);
  first.Train(d);
  TrainerD resumed(first.network(), o);
  resumed.LoadState(first.SaveState());
  const auto r_res = resumed.Train(d);
  for (size_t e = 0; e < r_full.curve.size(); ++e) {
    EXPECT_EQ(r_full.curve[e].mse_fann, r_res.curve[e].mse_fann);
  }
  EXPECT_EQ(full.network().layers()[0].weights, resumed.network().layers()[0].weights);
}

}  // namespace
}  // namespace annloc::nn
