#include "annloc/io/fann_net_io.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/io/atomic_file.h"
#include "annloc/io/fann_data_io.h"
#include "annloc/nn/cascade.h"
#include "gtest/gtest.h"

#if __has_include(<floatfann.h>)
#include <floatfann.h>
#define ANNLOC_IO_HAVE_FANN 1
#endif

namespace annloc::io {
namespace {

namespace fs = std::filesystem;

class FannNetIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("annloc_fann_net_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

nn::Network MakeNet(nn::Topology t, float rate, uint64_t seed) {
  nn::NetworkOptions o;
  o.layers = {4, 5, 3, 2};
  o.topology = t;
  o.connection_rate = rate;
  o.hidden_activation = nn::Activation::kSigmoidSymmetric;
  o.output_activation = nn::Activation::kLinear;
  o.init_min = -1;
  o.init_max = 1;
  Rng rng(seed);
  return nn::Network::Create(o, rng);
}

std::string ToCrlf(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '\n') out += '\r';
    out += c;
  }
  return out;
}

TEST_F(FannNetIoTest, OwnFilesRoundTripForEveryType) {
  for (auto [t, rate] :
       {std::pair{nn::Topology::kLayered, 1.0f}, std::pair{nn::Topology::kShortcut, 1.0f},
        std::pair{nn::Topology::kLayered, 0.5f}}) {
    nn::Network n = MakeNet(t, rate, 3);
    nn::TrainData d;
    d.Add(std::vector<float>{1, 2, 3, 4}, std::vector<float>{0, 1});
    d.Add(std::vector<float>{2, 2, 5, 4}, std::vector<float>{1, 3});
    n.SetScaling(d, -1, 1, -1, 1);  // column 1 and 3 are constant
    const fs::path p = dir_ / "n.net";
    WriteFannNet(p, n);
    const std::string text = ReadFile(p);
    EXPECT_EQ(text.rfind("FANN_FLO_2.1\nnum_layers=4\nlearning_rate=0.700000\n", 0), 0u);
    const nn::Network m = ReadFannNet(p);
    EXPECT_EQ(FormatFannNet(m), text);
    std::vector<float> a(2), b(2);
    const std::vector<float> in = {0.3f, -0.2f, 0.9f, 0.1f};
    n.RunScaled(in, a);
    m.RunScaled(in, b);
    EXPECT_EQ(a, b);
    // CRLF files (FANN rejects them) read the same.
    EXPECT_EQ(FormatFannNet(ParseFannNet(ToCrlf(text), "crlf.net")), text);
  }
}

TEST_F(FannNetIoTest, RejectsMalformedFilesWithFileAndLine) {
  const std::string good = FormatFannNet(MakeNet(nn::Topology::kLayered, 1.0f, 4));
  auto replace = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    const size_t at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) s.replace(at, from.size(), to);
    return s;
  };
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"FANN_FLO_2.2" + good.substr(12), "x.net:1:"},
      {"FANN_FIX_2.0" + good.substr(12), "x.net:1:"},
      {replace("learning_rate=0.700000", "learning_rate=abc"), "x.net:3:"},
      {replace("learning_rate=0.700000", "learning_rate=nan"), "x.net:3:"},
      {replace("num_layers=4", "num_layers=5"), "x.net:33:"},
      {replace("network_type=0", "network_type=7"), "x.net:5:"},
      {replace("learning_momentum=0.000000\n", ""), "x.net: missing key"},
      {replace("training_algorithm=2", "training_algorithm=2\nbogus=1"), "x.net:8:"},
      {replace("(5, 5, 5.0", "(5, 5 5.0"), "x.net:35:"},
      {replace("(5, 5, 5.0", "(5, 99, 5.0"), "x.net:35:"},
      {replace("(5, 5, 5.0", "(6, 5, 5.0"), "x.net:36:"},       // counts disagree
      {good.substr(0, good.size() - 200), "x.net:36:"},         // truncated connections
      {replace("weight)=(0, ", "weight)=(5, "), "x.net:36:"},   // neuron 5 wired to itself
      {replace("weight)=(0, ", "weight)=(11, "), "x.net:36:"},  // wired to a later neuron
      {replace("weight)=(0, ", "weight)=(0, nan) (0, 1"), "x.net:36:"},
      {replace("weight)=(0, ", "weight)=(-1, "), "x.net:36:"},
  };
  for (const auto& [text, where] : bad) {
    try {
      ParseFannNet(text, "x.net");
      ADD_FAILURE() << "accepted a file that should fail at " << where;
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(where, 0), 0u) << e.what();
    }
  }
  // Truncated anywhere: an InputError (or, by chance, a valid file), never a crash.
  for (size_t cut = 0; cut < good.size(); cut += 37) {
    try {
      ParseFannNet(good.substr(0, cut), "cut.net");
    } catch (const InputError&) {
    }
  }
  EXPECT_THROW(ReadFannNet(dir_ / "missing.net"), InputError);
}

// SOFTMAX classifiers are saved as LINEAR outputs plus the annloc extension
// line, and read back as SOFTMAX with the same weights and outputs.
nn::Network MakeSoftmaxNet() {
  nn::NetworkOptions o;
  o.layers = {4, 6, 3};
  o.hidden_activation = nn::Activation::kSigmoidSymmetric;
  o.output_activation = nn::Activation::kSoftmax;
  o.output_steepness = 0.75f;
  o.init_min = -1;
  o.init_max = 1;
  Rng rng(21);
  return nn::Network::Create(o, rng);
}

TEST_F(FannNetIoTest, SoftmaxRoundTripsWithExtensionLine) {
  const nn::Network net = MakeSoftmaxNet();
  const std::string text = FormatFannNet(net);
  ASSERT_GE(text.size(), 35u);
  EXPECT_EQ(text.substr(text.size() - 33), "annloc_output_activation=SOFTMAX\n");
  // The neuron list holds FANN's LINEAR for the output neurons.
  EXPECT_EQ(text.find(", 20, "), std::string::npos);
  const nn::Network back = ParseFannNet(text, "soft.net");
  EXPECT_EQ(back.output_activation(), nn::Activation::kSoftmax);
  EXPECT_EQ(FormatFannNet(back), text);
  std::vector<float> in = {0.3f, -0.7f, 0.1f, 0.9f}, a(3), b(3);
  net.Run(in, a);
  back.Run(in, b);
  EXPECT_EQ(a, b);
  EXPECT_NEAR(a[0] + a[1] + a[2], 1.0f, 1e-6);
  // Without the extension line it is a plain LINEAR-output net.
  const std::string plain = text.substr(0, text.size() - 34);
  EXPECT_EQ(ParseFannNet(plain, "plain.net").output_activation(), nn::Activation::kLinear);
  // The extension only accepts SOFTMAX on LINEAR output neurons.
  EXPECT_THROW(ParseFannNet(plain + "annloc_output_activation=TANH\n", "x.net"), InputError);
  std::string wrong = text;
  const size_t pos = wrong.rfind("(7, 0, ");  // an output neuron (6 hidden + bias inputs)
  ASSERT_NE(pos, std::string::npos);
  wrong.replace(pos, 7, "(7, 5, ");
  EXPECT_THROW(ParseFannNet(wrong, "x.net"), InputError);
  // A hidden SOFTMAX layer cannot be saved.
  nn::Network hidden = net;
  hidden.SetActivation(1, nn::Activation::kSoftmax);
  EXPECT_THROW(FormatFannNet(hidden), InputError);
}

#ifdef ANNLOC_IO_HAVE_FANN
// libfann 2.2 ignores the trailing extension line: it loads the file as a
// LINEAR-output net whose outputs are the logits; softmax of them gives
// annloc's outputs.
TEST_F(FannNetIoTest, LibfannLoadsSoftmaxFileAsLogits) {
  const nn::Network net = MakeSoftmaxNet();
  const fs::path p = dir_ / "soft.net";
  WriteFannNet(p, net);
  struct fann* ann = fann_create_from_file(p.c_str());
  ASSERT_NE(ann, nullptr);
  EXPECT_EQ(fann_get_num_output(ann), 3u);
  for (int i = 0; i < 10; ++i) {
    std::vector<float> in = {0.1f * i, -0.2f * i + 0.5f, 0.3f, -0.05f * i}, mine(3);
    net.Run(in, mine);
    const float* z = fann_run(ann, in.data());
    const float mx = std::max({z[0], z[1], z[2]});
    double sum = 0;
    for (int k = 0; k < 3; ++k) sum += std::exp(z[k] - mx);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(mine[k], std::exp(z[k] - mx) / sum, 1e-6) << "sample " << i;
    }
  }
  // libfann saves it back without the line (a plain LINEAR net).
  const fs::path q = dir_ / "fann_saved.net";
  ASSERT_EQ(fann_save(ann, q.c_str()), 0);
  EXPECT_EQ(ReadFile(q) + "annloc_output_activation=SOFTMAX\n", ReadFile(p));
  fann_destroy(ann);
}

// Networks written by libfann (layered, shortcut, sparse; with and without
// scaling) load in annloc, give fann_run's outputs, and save back
// byte-identical. Networks written by annloc load in libfann and agree.
TEST_F(FannNetIoTest, LibfannInteropByteIdentical) {
  const unsigned layers[] = {5, 6, 4, 3};
  for (int type = 0; type < 3; ++type) {
    for (int scaled = 0; scaled < 2; ++scaled) {
      struct fann* ann = type == 0   ? fann_create_standard_array(4, layers)
                         : type == 1 ? fann_create_shortcut_array(4, layers)
                                     : fann_create_sparse_array(0.5f, 4, layers);
      fann_set_activation_function_hidden(ann, FANN_ELLIOT_SYMMETRIC);
      fann_set_activation_function_output(ann, FANN_SIGMOID);
      fann_set_activation_function(ann, FANN_GAUSSIAN, 1, 3);
      fann_set_activation_steepness(ann, 0.25f, 2, 0);
      fann_set_learning_rate(ann, 0.3f);
      fann_set_training_algorithm(ann, FANN_TRAIN_QUICKPROP);
      fann_set_rprop_delta_min(ann, 1e-7f);
      srand(10 + type);
      fann_randomize_weights(ann, -2.0f, 2.0f);
      struct fann_train_data* d = fann_create_train(20, 5, 3);
      for (unsigned i = 0; i < 20; ++i) {
        for (unsigned j = 0; j < 5; ++j) d->input[i][j] = 10.0f * rand() / RAND_MAX;
        for (unsigned j = 0; j < 3; ++j) d->output[i][j] = static_cast<float>(rand()) / RAND_MAX;
      }
      if (scaled) fann_set_scaling_params(ann, d, -1, 1, 0, 1);
      const fs::path p = dir_ / ("fann" + std::to_string(type) + std::to_string(scaled) + ".net");
      ASSERT_EQ(fann_save(ann, p.c_str()), 0);
      const std::string text = ReadFile(p);
      const nn::Network net = ReadFannNet(p);
      EXPECT_EQ(FormatFannNet(net), text) << "type " << type << " scaled " << scaled;
      EXPECT_EQ(net.scaling().empty(), scaled == 0);
      for (unsigned i = 0; i < 20; ++i) {
        std::vector<float> in(d->input[i], d->input[i] + 5), mine(3);
        net.Run(in, mine);
        const float* ref = fann_run(ann, in.data());
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(mine[k], ref[k], 1e-6);
        if (scaled) {
          std::vector<float> s = in;
          fann_scale_input(ann, s.data());
          const float* r = fann_run(ann, s.data());
          std::vector<float> descaled(r, r + 3);
          fann_descale_output(ann, descaled.data());
          net.RunScaled(in, mine);
          for (int k = 0; k < 3; ++k) EXPECT_NEAR(mine[k], descaled[k], 1e-5);
        }
      }
      // annloc writes, libfann reads.
      const fs::path q = dir_ / "ours.net";
      WriteFannNet(q, net);
      struct fann* back = fann_create_from_file(q.c_str());
      ASSERT_NE(back, nullptr);
      for (unsigned i = 0; i < 20; ++i) {
        std::vector<float> in(d->input[i], d->input[i] + 5), mine(3);
        net.Run(in, mine);
        const float* ref = fann_run(back, in.data());
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(mine[k], ref[k], 1e-6);
      }
      fann_destroy(back);
      fann_destroy_train(d);
      fann_destroy(ann);
    }
  }
}
// fann_save_to_fixed and fann_save_train_to_fixed (libfann's float build)
// write exactly what annloc's fixed-point export writes for the same net
// and data, for every activation FANN runs in fixed point, every network
// type and weight ranges that move the decimal point (0.01 gives the
// largest, 15; 2000 a small one); fann_save_to_fixed's return value is
// annloc's decimal point.
TEST_F(FannNetIoTest, FixedExportByteIdenticalToLibfann) {
  const fann_activationfunc_enum acts[] = {FANN_LINEAR,
                                           FANN_THRESHOLD,
                                           FANN_THRESHOLD_SYMMETRIC,
                                           FANN_SIGMOID,
                                           FANN_SIGMOID_STEPWISE,
                                           FANN_SIGMOID_SYMMETRIC,
                                           FANN_SIGMOID_SYMMETRIC_STEPWISE,
                                           FANN_LINEAR_PIECE,
                                           FANN_LINEAR_PIECE_SYMMETRIC};
  const float ranges[] = {0.01f, 0.1f, 1.5f, 30.0f, 2000.0f};
  const unsigned layers[] = {4, 5, 3, 2};
  std::vector<int> seen_dp;
  int n = 0;
  for (fann_activationfunc_enum act : acts) {
    for (int type = 0; type < 3; ++type) {
      for (float range : ranges) {
        srand(50 + n++);
        struct fann* ann = type == 0   ? fann_create_standard_array(4, layers)
                           : type == 1 ? fann_create_shortcut_array(4, layers)
                                       : fann_create_sparse_array(0.6f, 4, layers);
        fann_set_activation_function_hidden(ann, act);
        fann_set_activation_function_output(ann, act);
        fann_set_activation_steepness_hidden(ann, 0.75f);
        fann_set_activation_steepness(ann, 1.3f, 1, 0);
        fann_set_bit_fail_limit(ann, 0.2f);
        srand(7 + n);
        fann_randomize_weights(ann, -range, range);
        const fs::path flo = dir_ / "float.net", fix = dir_ / "fixed.net";
        ASSERT_EQ(fann_save(ann, flo.c_str()), 0);
        const int dp = fann_save_to_fixed(ann, fix.c_str());
        const nn::Network net = ReadFannNet(flo);
        const std::string what = "act " + std::to_string(act) + " type " + std::to_string(type) +
                                 " range " + std::to_string(range);
        EXPECT_EQ(nn::FannFixedDecimalPoint(net), dp) << what;
        EXPECT_EQ(FormatFixedFannNet(nn::ToFixed(net)), ReadFile(fix)) << what;
        seen_dp.push_back(dp);

        struct fann_train_data* d = fann_create_train(6, 4, 2);
        for (unsigned i = 0; i < 6; ++i) {
          for (unsigned j = 0; j < 4; ++j) d->input[i][j] = 2.0f * rand() / RAND_MAX - 1.0f;
          for (unsigned j = 0; j < 2; ++j) d->output[i][j] = static_cast<float>(rand()) / RAND_MAX;
        }
        const int data_dp = dp < 0 ? 0 : dp;
        const fs::path fd = dir_ / "fixed.data";
        ASSERT_EQ(fann_save_train_to_fixed(d, fd.c_str(), data_dp), 0);
        nn::TrainData mine;
        for (unsigned i = 0; i < 6; ++i) {
          mine.Add(std::vector<float>(d->input[i], d->input[i] + 4),
                   std::vector<float>(d->output[i], d->output[i] + 2));
        }
        const std::string fixed_text = ReadFile(fd);
        EXPECT_EQ(FormatFixedFannData(nn::ToFixedData(mine, data_dp)), fixed_text) << what;
        // The fixed data reads back as the same integers.
        EXPECT_EQ(FormatFixedFannData(ParseFixedFannData(fixed_text, "fixed.data")), fixed_text);
        fann_destroy_train(d);
        fann_destroy(ann);
      }
    }
  }
  std::sort(seen_dp.begin(), seen_dp.end());
  EXPECT_EQ(seen_dp.back(), 15);
  EXPECT_LT(seen_dp.front(), 10);
}
// A cascade network annloc trains (with each training algorithm FANN's
// cascade accepts) loads in libfann with the same outputs and training
// algorithm, and one libfann's fann_cascadetrain_on_data trains (SARPROP)
// loads in annloc with the same outputs and algorithm and saves back
// byte-identically.
TEST_F(FannNetIoTest, CascadeNetsInteroperateWithLibfann) {
  nn::TrainData data;
  for (int i = 0; i < 60; ++i) {
    const float a = -1 + 2 * (i % 10) / 9.0f, b = -1 + 2 * (i / 10) / 5.0f;
    data.Add(std::vector<float>{a, b}, std::vector<float>{0.7f * std::sin(2 * a * b)});
  }
  nn::NetworkOptions o;
  o.layers = {2, 1};
  o.topology = nn::Topology::kShortcut;
  o.output_activation = nn::Activation::kSigmoidSymmetric;
  std::vector<float> y(1);
  for (int alg : {FANN_TRAIN_RPROP, FANN_TRAIN_QUICKPROP, FANN_TRAIN_SARPROP}) {
    Rng rng(4);
    nn::Network start = nn::Network::Create(o, rng);
    start.mutable_fann_params().training_algorithm = alg;
    nn::CascadeOptions c;
    c.max_neurons = 3;
    c.neurons_between_reports = 0;
    const nn::Network mine = nn::CascadeTrain(start, data, c, rng).network;
    ASSERT_EQ(mine.num_layers(), 5);
    const fs::path p = dir_ / "cascade_annloc.net";
    WriteFannNet(p, mine);
    struct fann* back = fann_create_from_file(p.c_str());
    ASSERT_NE(back, nullptr);
    EXPECT_EQ(static_cast<int>(fann_get_training_algorithm(back)), alg);
    for (size_t i = 0; i < data.size(); ++i) {
      std::vector<float> in(data.input(i).begin(), data.input(i).end());
      mine.Run(data.input(i), y);
      EXPECT_NEAR(y[0], fann_run(back, in.data())[0], 1e-6) << alg;
    }
    fann_destroy(back);
  }

  struct fann* ann = fann_create_shortcut(2, 2, 1);
  fann_set_activation_function_output(ann, FANN_SIGMOID_SYMMETRIC);
  struct fann_train_data* d = fann_create_train(static_cast<unsigned>(data.size()), 2, 1);
  for (size_t i = 0; i < data.size(); ++i) {
    std::copy(data.input(i).begin(), data.input(i).end(), d->input[i]);
    d->output[i][0] = data.output(i)[0];
  }
  fann_set_training_algorithm(ann, FANN_TRAIN_SARPROP);
  srand(3);
  fann_randomize_weights(ann, -0.1f, 0.1f);
  fann_cascadetrain_on_data(ann, d, 3, 0, 0.0f);
  // libfann 2.2's fann_destroy does not free the candidate scores.
  free(ann->cascade_candidate_scores);
  ann->cascade_candidate_scores = nullptr;
  const fs::path q = dir_ / "cascade_fann.net";
  ASSERT_EQ(fann_save(ann, q.c_str()), 0);
  const nn::Network theirs = ReadFannNet(q);
  EXPECT_EQ(theirs.num_layers(), 5);
  EXPECT_EQ(theirs.fann_params().training_algorithm, FANN_TRAIN_SARPROP);
  EXPECT_EQ(FormatFannNet(theirs), ReadFile(q));
  for (size_t i = 0; i < data.size(); ++i) {
    std::vector<float> in(data.input(i).begin(), data.input(i).end());
    theirs.Run(data.input(i), y);
    EXPECT_NEAR(y[0], fann_run(ann, in.data())[0], 1e-6);
  }
  fann_destroy_train(d);
  fann_destroy(ann);
}
#endif

}  // namespace
}  // namespace annloc::io
