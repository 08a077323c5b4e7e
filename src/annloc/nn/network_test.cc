#include "annloc/nn/network.h"

#include <algorithm>
#include <cmath>
#include <span>
#include <thread>
#include <vector>

#include "annloc/common/error.h"
#include "gtest/gtest.h"

namespace annloc::nn {
namespace {

NetworkOptions Opts(std::vector<int> layers, Topology t = Topology::kLayered, float rate = 1.0f) {
  NetworkOptions o;
  o.layers = std::move(layers);
  o.topology = t;
  o.connection_rate = rate;
  o.hidden_activation = Activation::kSigmoidSymmetric;
  o.output_activation = Activation::kSigmoidSymmetric;
  return o;
}

TEST(NetworkTest, DefaultsAreFanns) {
  NetworkOptions o;
  EXPECT_EQ(o.hidden_activation, Activation::kSigmoidStepwise);
  EXPECT_FLOAT_EQ(o.hidden_steepness, 0.5f);
  EXPECT_FLOAT_EQ(o.init_min, -0.1f);
  FannParams p;
  EXPECT_FLOAT_EQ(p.learning_rate, 0.7f);
  EXPECT_EQ(p.training_algorithm, 2);
}

TEST(NetworkTest, ShapesAndConnectionCounts) {
  Rng rng(1);
  const Network a = Network::Create(Opts({360, 30, 3}), rng);
  EXPECT_EQ(a.num_inputs(), 360);
  EXPECT_EQ(a.num_outputs(), 3);
  EXPECT_EQ(a.num_connections(), 10923u);  // FANN's figure for 360-30-3
  EXPECT_EQ(a.ByteSize(), 10923u * sizeof(float));
  const Network s = Network::Create(Opts({2, 2, 1}, Topology::kShortcut), rng);
  EXPECT_EQ(s.num_connections(),
            3u + 3u + 5u);  // FANN: output neuron has 5 links
  for (const auto& l : a.layers()) {
    EXPECT_LE(l.weights.maxCoeff(), 0.1f);
    EXPECT_GE(l.weights.minCoeff(), -0.1f);
  }
}

TEST(NetworkTest, SparseRespectsRateAndMask) {
  Rng rng(2);
  const Network n = Network::Create(Opts({20, 10, 4}, Topology::kLayered, 0.3f), rng);
  EXPECT_TRUE(n.sparse());
  // Layer 1: max(max(20, 10), round(0.3 * 200)) = 60 links + 10 biases.
  EXPECT_EQ(n.layers()[0].file_cols.size(), 70u);
  const auto& l = n.layers()[0];
  for (int j = 0; j < l.size; ++j) {
    for (int c = 0; c <= l.src_count; ++c) {
      if (l.mask(j, c) == 0) {
        EXPECT_EQ(l.weights(j, c), 0.0f);
      }
    }
  }
  // Every input feeds at least one neuron.
  for (int c = 0; c < l.src_count; ++c) EXPECT_GT(l.mask.col(c).sum(), 0.0f);
}

TEST(NetworkTest, ValidateRejectsBadOptions) {
  Rng rng(1);
  NetworkOptions o = Opts({3});
  EXPECT_THROW(Network::Create(o, rng), InputError);
  o = Opts({3, 0, 1});
  EXPECT_THROW(Network::Create(o, rng), InputError);
  o = Opts({3, 2, 1});
  o.hidden_steepness = 0;
  EXPECT_THROW(Network::Create(o, rng), InputError);
  o = Opts({3, 2, 1}, Topology::kShortcut, 0.5f);
  EXPECT_THROW(Network::Create(o, rng), InputError);
}

TEST(NetworkTest, RunMatchesHandComputation) {
  Rng rng(3);
  NetworkOptions o = Opts({2, 1});
  o.output_activation = Activation::kLinear;
  o.output_steepness = 0.5f;
  Network n = Network::Create(o, rng);
  n.SetWeights(1, (MatrixRM(1, 3) << 0.5f, -1.0f, 0.25f).finished());
  float out[1];
  const float in[2] = {2.0f, 3.0f};
  n.Run(in, out);
  EXPECT_FLOAT_EQ(out[0],
                  0.5f * (0.5f * 2 - 3 + 0.25f));  // LINEAR outputs s * net
}

// Same inputs, same outputs bit for bit, wherever the caller's buffers lie
// (closed-loop experiments rely on it), on the packed path and on the
// matrix path after mutable_weights().
TEST(NetworkTest, RunIsBitIdenticalForAnyBufferAlignment) {
  for (Topology t : {Topology::kLayered, Topology::kShortcut}) {
    Rng rng(9);
    NetworkOptions o = Opts({37, 19, 5}, t);
    o.init_min = -1;
    o.init_max = 1;
    Network n = Network::Create(o, rng);
    for (int pass = 0; pass < 2; ++pass) {
      if (pass == 1) n.mutable_weights(1)(0, 0) += 0.125f;  // switches to the matrix path
      std::vector<float> in_store(37 + 16), out_store(5 + 16);
      for (size_t i = 0; i < in_store.size(); ++i) in_store[i] = std::sin(0.7f * i);
      std::vector<float> first;
      for (int off = 0; off < 16; ++off) {
        for (size_t i = 0; i < 37; ++i) in_store[off + i] = std::sin(0.7f * i);
        std::span<const float> in(in_store.data() + off, 37);
        std::span<float> out(out_store.data() + (15 - off), 5);
        n.Run(in, out);
        if (off == 0) {
          first.assign(out.begin(), out.end());
        } else {
          for (int j = 0; j < 5; ++j) ASSERT_EQ(out[j], first[j]) << off << " " << j << " " << pass;
        }
      }
    }
  }
}

TEST(NetworkTest, BatchEqualsSingleAndThreadsAgree) {
  for (Topology t : {Topology::kLayered, Topology::kShortcut}) {
    Rng rng(4);
    NetworkOptions o = Opts({7, 5, 4, 3}, t);
    o.init_min = -1;
    o.init_max = 1;
    const Network n = Network::Create(o, rng);
    const size_t rows = 300;
    std::vector<float> in(rows * 7), batch(rows * 3), single(rows * 3);
    for (auto& v : in) v = static_cast<float>(Uniform(rng, -1, 1));
    n.RunBatch(in, rows, batch);
    for (size_t i = 0; i < rows; ++i) {
      n.Run({in.data() + 7 * i, 7}, {single.data() + 3 * i, 3});
    }
    for (size_t i = 0; i < batch.size(); ++i) EXPECT_NEAR(batch[i], single[i], 1e-6);
    // Concurrent Run() on one shared network gives the same answers.
    std::vector<std::vector<float>> res(4, std::vector<float>(rows * 3));
    std::vector<std::thread> th;
    for (int k = 0; k < 4; ++k) {
      th.emplace_back([&, k] {
        for (size_t i = 0; i < rows; ++i) {
          n.Run({in.data() + 7 * i, 7}, {res[k].data() + 3 * i, 3});
        }
      });
    }
    for (auto& x : th) x.join();
    for (int k = 0; k < 4; ++k) EXPECT_EQ(res[k], single);
  }
}

TEST(NetworkTest, LayoutRoundTripIsExact) {
  for (auto [t, rate] : {std::pair{Topology::kLayered, 1.0f}, std::pair{Topology::kShortcut, 1.0f},
                         std::pair{Topology::kLayered, 0.5f}}) {
    Rng rng(5);
    const Network n = Network::Create(Opts({4, 6, 3, 2}, t, rate), rng);
    const FannLayout a = n.ToFannLayout();
    const FannLayout b = Network::FromFannLayout(a).ToFannLayout();
    ASSERT_EQ(a.neurons.size(), b.neurons.size());
    ASSERT_EQ(a.connections.size(), b.connections.size());
    for (size_t i = 0; i < a.connections.size(); ++i) {
      EXPECT_EQ(a.connections[i].from, b.connections[i].from);
      EXPECT_EQ(a.connections[i].weight, b.connections[i].weight);
    }
    EXPECT_EQ(a.layer_sizes, b.layer_sizes);
  }
}

TEST(NetworkTest, FromFannLayoutRejectsBrokenWiring) {
  Rng rng(6);
  const FannLayout good = Network::Create(Opts({2, 2, 1}), rng).ToFannLayout();
  auto expect_bad = [&](FannLayout f, const char* what) {
    f.connections_line = 40;
    try {
      Network::FromFannLayout(f, "x.net");
      ADD_FAILURE() << "accepted: " << what;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("x.net:"), std::string::npos) << e.what();
    }
  };
  FannLayout f = good;
  f.connections[0].from = 3;  // neuron 3 is the first hidden neuron itself
  expect_bad(f, "self");
  f = good;
  f.connections[0].from = 7;  // a later neuron
  expect_bad(f, "later");
  f = good;
  f.connections[1].from = f.connections[0].from;
  expect_bad(f, "duplicate");
  f = good;
  f.connections.pop_back();
  expect_bad(f, "count");
  f = good;
  f.connections[2].weight = std::nanf("");
  expect_bad(f, "nan");
  f = good;
  f.neurons[3].activation = 42;
  expect_bad(f, "activation");
  f = good;
  f.layer_sizes[1] = 9;
  expect_bad(f, "layer size");
  f = good;
  f.network_type = 3;
  expect_bad(f, "type");
}

TEST(NetworkTest, NguyenWidrowNormsAndFannInit) {
  Rng rng(7);
  NetworkOptions o = Opts({10, 8, 2});
  o.init = WeightInit::kNguyenWidrow;
  const Network n = Network::Create(o, rng);
  const double beta = 0.7 * std::pow(8.0, 1.0 / 10);
  const auto& l = n.layers()[0];
  for (int j = 0; j < l.size; ++j) {
    EXPECT_NEAR(l.weights.row(j).head(10).norm(), beta, 1e-5);
    EXPECT_LE(std::fabs(l.weights(j, 10)), beta);
  }
  // FANN's init_weights: non-negative non-bias weights up to the scale.
  TrainData d;
  d.Add(std::vector<float>(10, -2.0f), std::vector<float>{0, 0});
  d.Add(std::vector<float>(10, 2.0f), std::vector<float>{1, 1});
  Network m = Network::Create(Opts({10, 8, 2}), rng);
  m.InitWeightsFann(d, rng);
  const float scale = static_cast<float>(std::pow(0.7 * 8, 1.0 / 10) / 4.0);
  for (const auto& layer : m.layers()) {
    EXPECT_GE(layer.weights.leftCols(layer.src_count).minCoeff(), 0.0f);
    EXPECT_LE(layer.weights.maxCoeff(), scale);
  }
}

TEST(NetworkTest, ScalingIsRobustToConstantColumns) {
  TrainData d;
  d.Add(std::vector<float>{1, 5}, std::vector<float>{0});
  d.Add(std::vector<float>{3, 5}, std::vector<float>{2});
  Rng rng(8);
  Network n = Network::Create(Opts({2, 2, 1}), rng);
  n.SetScaling(d, -1, 1, -1, 1);
  std::vector<float> row = {1, 5};
  n.scaling().input.Scale(row);
  EXPECT_FLOAT_EQ(row[0], -1.0f);  // mean - 1 sigma -> new_min
  EXPECT_TRUE(std::isfinite(row[1]));
  EXPECT_FLOAT_EQ(row[1], 0.0f);
  std::vector<float> out = {1.0f};
  n.scaling().output.Descale(out);
  EXPECT_FLOAT_EQ(out[0], 2.0f);
  float y[1];
  n.RunScaled(std::vector<float>{2, 5}, y);
  EXPECT_TRUE(std::isfinite(y[0]));
}

// A plain reference forward pass in double on the weight matrices.
template <typename T>
std::vector<double> NaiveRun(const BasicNetwork<T>& n, std::span<const T> in) {
  std::vector<double> v(in.begin(), in.end());
  for (const auto& l : n.layers()) {
    v.resize(l.offset + l.size);
    for (int j = 0; j < l.size; ++j) {
      double z = l.weights(j, l.src_count);
      for (int c = 0; c < l.src_count; ++c) z += l.weights(j, c) * v[l.src_offset + c];
      const double st = l.steepness[j];
      const double u = std::clamp(st * z, -150.0 / st, 150.0 / st);
      v[l.offset + j] = ActivationValue(l.activation[j], u);
    }
  }
  return {v.end() - n.num_outputs(), v.end()};
}

// Run() packs each layer to a SIMD width chosen by its size and splits it
// into chunks of up to 4 packets; every size and topology gives the
// reference outputs (and RunBatch's, a different code path).
TEST(NetworkTest, PackedRunMatchesReferenceForManyLayerSizes) {
  const std::vector<int> sizes = {1,  2,  3,  4,  5,  7,  8,  9,  15, 16,
                                  17, 20, 30, 31, 33, 47, 64, 65, 100};
  Rng rng(11);
  for (Topology t : {Topology::kLayered, Topology::kShortcut}) {
    for (size_t k = 0; k < sizes.size(); ++k) {
      const int h = sizes[k], o = sizes[(k * 7 + 3) % sizes.size()];
      NetworkOptions opt = Opts({13, h, o}, t);
      opt.output_activation = Activation::kLinear;
      opt.init_min = -0.5f;
      opt.init_max = 0.5f;
      const Network n = Network::Create(opt, rng);
      const NetworkD nd = n.Cast<double>();
      std::vector<float> in(13), out(o), batch(o);
      std::vector<double> in_d(13), out_d(o);
      for (int rep = 0; rep < 5; ++rep) {
        for (int i = 0; i < 13; ++i) in_d[i] = in[i] = static_cast<float>(Uniform(rng, -1, 1));
        n.Run(in, out);
        n.RunBatch(in, 1, batch);
        nd.Run(in_d, out_d);
        const std::vector<double> ref = NaiveRun<float>(n, in);
        for (int j = 0; j < o; ++j) {
          EXPECT_NEAR(out[j], ref[j], 1e-5 * (1 + std::fabs(ref[j]))) << h << "-" << o;
          EXPECT_NEAR(batch[j], ref[j], 1e-5 * (1 + std::fabs(ref[j]))) << h << "-" << o;
          EXPECT_NEAR(out_d[j], ref[j], 1e-12 * (1 + std::fabs(ref[j]))) << h << "-" << o;
        }
      }
    }
  }
}

// A softmax output layer, per sample and in batches (the vectorised row
// kernel the trainers share), against softmax(clamp(s z)) in double: for
// layer sizes around the SIMD widths, a steepness that puts some logits on
// the clamp, every output in (0, 1] and each row summing to 1.
TEST(NetworkTest, SoftmaxMatchesReferenceInBatchesAndAtTheClamp) {
  Rng rng(12);
  for (int o : {2, 3, 15, 16, 17, 64, 256}) {
    NetworkOptions opt = Opts({9, 20, o});
    opt.output_activation = Activation::kSoftmax;
    opt.output_steepness = 40.0f;  // |s z| reaches 150 / s ... 150
    opt.init_min = -1.5f;
    opt.init_max = 1.5f;
    const Network n = Network::Create(opt, rng);
    const auto& out_layer = n.layers().back();
    const size_t rows = 37;
    std::vector<float> in(rows * 9), batch(rows * o), single(o);
    for (auto& v : in) v = static_cast<float>(Uniform(rng, -1, 1));
    n.RunBatch(in, rows, batch);
    int clamped = 0;
    for (size_t r = 0; r < rows; ++r) {
      const std::span<const float> x(in.data() + 9 * r, 9);
      n.Run(x, single);
      // The reference: the hidden layer from NaiveRun's recurrence, then the
      // softmax in double.
      std::vector<double> v(x.begin(), x.end());
      for (const auto& l : n.layers()) {
        v.resize(l.offset + l.size);
        std::vector<double> u(l.size);
        for (int j = 0; j < l.size; ++j) {
          double z = l.weights(j, l.src_count);
          for (int c = 0; c < l.src_count; ++c) z += l.weights(j, c) * v[l.src_offset + c];
          const double st = l.steepness[j];
          u[j] = std::clamp(st * z, -150.0 / st, 150.0 / st);
          if (&l == &out_layer && std::fabs(u[j]) >= 150.0 / st) ++clamped;
          v[l.offset + j] = ActivationValue(l.activation[j], u[j]);
        }
        if (&l == &out_layer) {
          const double mx = *std::max_element(u.begin(), u.end());
          double sum = 0;
          for (int j = 0; j < l.size; ++j) sum += std::exp(u[j] - mx);
          for (int j = 0; j < l.size; ++j) v[l.offset + j] = std::exp(u[j] - mx) / sum;
        }
      }
      double row_sum = 0;
      for (int j = 0; j < o; ++j) {
        const double ref = v[out_layer.offset + j];
        const float b = batch[r * o + j];
        EXPECT_NEAR(b, ref, 2e-6 + 1e-5 * ref) << o << " row " << r << " out " << j;
        EXPECT_NEAR(single[j], ref, 2e-6 + 1e-5 * ref) << o << " row " << r << " out " << j;
        EXPECT_GE(b, 0.0f);
        EXPECT_LE(b, 1.0f);
        row_sum += b;
      }
      EXPECT_NEAR(row_sum, 1.0, 1e-5) << o << " row " << r;
    }
    EXPECT_GT(clamped, 0) << o;  // the clamp was exercised
  }
}

// Writes through mutable_weights() are seen by Run() (on its slower path);
// a copy, or SetWeight, packs again.
TEST(NetworkTest, MutableWeightsAreSeenByRunAndCopies) {
  Rng rng(12);
  Network n = Network::Create(Opts({6, 5, 2}), rng);
  const std::vector<float> in = {0.3f, -0.2f, 0.9f, 0.1f, -0.7f, 0.5f};
  std::vector<float> before(2), after(2), copied(2), set(2);
  n.Run(in, before);
  n.mutable_weights(1)(2, 3) += 0.8f;
  n.mutable_weights(2)(1, 5) = -0.6f;  // a bias
  n.Run(in, after);
  const std::vector<double> ref = NaiveRun<float>(n, in);
  for (int j = 0; j < 2; ++j) EXPECT_NEAR(after[j], ref[j], 1e-6);
  EXPECT_NE(after, before);
  const Network copy = n;  // packed again: other summation order
  copy.Run(in, copied);
  for (int j = 0; j < 2; ++j) EXPECT_NEAR(copied[j], after[j], 1e-6);
  n.SetWeight(1, 0, 0, 0.25f);
  n.Run(in, set);
  const std::vector<double> ref2 = NaiveRun<float>(n, in);
  for (int j = 0; j < 2; ++j) EXPECT_NEAR(set[j], ref2[j], 1e-6);
}

// A double network from the same options and seed holds the float
// network's uniform draws unrounded (Nguyen-Widrow rescales them, so only
// nearly); Cast converts exactly (float -> double) and back.
TEST(NetworkTest, DoubleNetworksMirrorFloatOnes) {
  for (WeightInit init : {WeightInit::kUniform, WeightInit::kNguyenWidrow}) {
    NetworkOptions o = Opts({9, 7, 3});
    o.init = init;
    Rng r1(13), r2(13);
    const Network f = Network::Create(o, r1);
    const NetworkD d = NetworkD::Create(o, r2);
    for (size_t li = 0; li < f.layers().size(); ++li) {
      const auto& wf = f.layers()[li].weights;
      const auto& wd = d.layers()[li].weights;
      for (Eigen::Index i = 0; i < wf.size(); ++i) {
        if (init == WeightInit::kUniform) {
          EXPECT_EQ(wf.data()[i], static_cast<float>(wd.data()[i]));
        } else {
          EXPECT_NEAR(wf.data()[i], wd.data()[i], 1e-6);
        }
      }
    }
    const NetworkD c = f.Cast<double>();
    const Network back = c.Cast<float>();
    EXPECT_EQ(back.layers()[0].weights, f.layers()[0].weights);
    EXPECT_EQ(c.layers()[1].weights, f.layers()[1].weights.cast<double>());
    std::vector<float> in(9, 0.3f), yf(3);
    std::vector<double> in_d(9, static_cast<double>(0.3f)), yc(3), yd(3);
    f.Run(in, yf);
    c.Run(in_d, yc);
    d.Run(in_d, yd);
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(yc[j], yf[j], 1e-6);
      EXPECT_NEAR(yd[j], yf[j], 1e-6);
    }
  }
  // FANN's fann_type defaults in each build's precision.
  Rng r1(1), r2(1);
  EXPECT_EQ(Network::Create(Opts({2, 2, 1}), r1).fann_params().bit_fail_limit,
            static_cast<double>(0.35f));
  EXPECT_EQ(NetworkD::Create(Opts({2, 2, 1}), r2).fann_params().bit_fail_limit, 0.35);
}

}  // namespace
}  // namespace annloc::nn
