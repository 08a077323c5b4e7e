#include "annloc/nn/network.h"

#include <cmath>
#include <thread>
#include <vector>

#include "annloc/common/error.h"
#include "gtest/gtest.h"

namespace annloc::nn {
namespace {

NetworkOptions Opts(std::vector<int> layers, Topology t = Topology::kLayered,
                    float rate = 1.0f) {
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
  EXPECT_EQ(s.num_connections(), 3u + 3u + 5u);  // FANN: output neuron has 5 links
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
  n.mutable_weights(1) << 0.5f, -1.0f, 0.25f;
  float out[1];
  const float in[2] = {2.0f, 3.0f};
  n.Run(in, out);
  EXPECT_FLOAT_EQ(out[0], 0.5f * (0.5f * 2 - 3 + 0.25f));  // LINEAR outputs s * net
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

}  // namespace
}  // namespace annloc::nn
