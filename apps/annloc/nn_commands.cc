// annloc nn train|test|run|info: the neural-network engine on FANN files.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "CLI/CLI.hpp"
#include "annloc/common/error.h"
#include "annloc/common/progress.h"
#include "annloc/common/random.h"
#include "annloc/io/atomic_file.h"
#include "annloc/io/fann_data_io.h"
#include "annloc/io/fann_net_io.h"
#include "annloc/io/output_guard.h"
#include "annloc/io/plot.h"
#include "annloc/nn/trainer.h"
#include "apps/annloc/commands.h"

namespace annloc::cli {
namespace {

namespace fs = std::filesystem;

struct TrainArgs {
  std::string data, output, layers, hidden = "SIGMOID_STEPWISE", out_act = "SIGMOID_STEPWISE";
  float steepness = 0.5f;
  std::string algorithm = "rprop";
  int epochs = 1000;
  int batch_size = 0;          // Adam's samples per update (0: full batch)
  float learning_rate = 0.0f;  // 0: the algorithm's default
  float desired_error = 0.0f;
  std::string test_data, init, resume;
  uint64_t seed = 1;
  int threads = 1;
  bool save_state = false;
  std::string precision = "float";
};

// --precision: float (FANN's floatfann, the default) or double (doublefann).
bool IsDouble(const std::string& precision) {
  Require(precision == "float" || precision == "double",
          "--precision: must be 'float' or 'double', got '" + precision + "'");
  return precision == "double";
}

nn::Activation ParseActivation(const std::string& name, const char* option) {
  auto a = nn::ActivationFromName(name);
  Require(a.has_value(), std::string(option) + ": unknown activation '" + name + "' (one of " +
                             nn::ActivationNameList() + ")");
  return *a;
}

std::vector<int> ParseLayers(const std::string& s) {
  std::vector<int> out;
  std::stringstream ss(s);
  std::string tok;
  while (std::getline(ss, tok, ',')) {
    char* end = nullptr;
    const long v = std::strtol(tok.c_str(), &end, 10);
    Require(!tok.empty() && end && *end == 0 && v > 0 && v <= 100000,
            "--layers: '" + s + "' is not a comma-separated list of sizes");
    out.push_back(static_cast<int>(v));
  }
  Require(out.size() >= 2, "--layers: need at least input and output sizes");
  return out;
}

void WriteCurve(const fs::path& net_path, const std::vector<nn::EpochStats>& curve) {
  io::Figure f;
  f.title = "training error";
  f.x_label = "epoch";
  f.y_label = "MSE";
  f.log_y = true;
  std::vector<double> epoch, mse_fann, mse, bits, test_fann, test;
  for (const auto& s : curve) {
    epoch.push_back(s.epoch);
    mse_fann.push_back(s.mse_fann);
    mse.push_back(s.mse);
    bits.push_back(static_cast<double>(s.bit_fail));
    test_fann.push_back(s.test_mse_fann);
    test.push_back(s.test_mse);
  }
  f.AddColumn("epoch", epoch);
  f.AddColumn("mse_fann", mse_fann);
  f.AddColumn("mse", mse);
  f.AddColumn("bit_fail", bits);
  f.AddColumn("test_mse_fann", test_fann);
  f.AddColumn("test_mse", test);
  f.series.push_back({"epoch", "mse", "training MSE", io::SeriesStyle::kLines, "", {}});
  f.series.push_back({"epoch",
                      "mse_fann",
                      "training MSE (FANN, halved symmetric)",
                      io::SeriesStyle::kLines,
                      "",
                      {}});
  if (!curve.empty() && !std::isnan(curve.front().test_mse)) {
    f.series.push_back({"epoch", "test_mse", "test MSE", io::SeriesStyle::kLines, "", {}});
  }
  fs::path png = net_path;
  png.replace_extension(".png");
  const io::FigureFiles files = io::WriteFigure(f, png);
  if (!files.rendered) {
    std::fprintf(stderr, "annloc: warning: no PNG of the MSE curve: %s\n", files.message.c_str());
  }
}

// Training in precision T (float or double): data, network and arithmetic.
template <typename T>
void RunTrain(const TrainArgs& a) {
  using Data = nn::BasicTrainData<T>;
  io::CheckOutputs({{"-o", a.output}},
                   {{"data", a.data}, {"--test-data", a.test_data}, {"--init", a.init}});
  const Data data = io::ReadFannData<T>(a.data);
  std::unique_ptr<Data> test;
  if (!a.test_data.empty()) test = std::make_unique<Data>(io::ReadFannData<T>(a.test_data));
  Rng rng(a.seed);
  nn::BasicNetwork<T> net;
  if (!a.init.empty()) {
    net = io::ReadFannNet<T>(a.init);
  } else {
    nn::NetworkOptions o;
    o.layers = a.layers.empty() ? std::vector<int>{data.num_inputs, 30, data.num_outputs}
                                : ParseLayers(a.layers);
    o.hidden_activation = ParseActivation(a.hidden, "--hidden-activation");
    o.output_activation = ParseActivation(a.out_act, "--output-activation");
    o.hidden_steepness = o.output_steepness = a.steepness;
    net = nn::BasicNetwork<T>::Create(o, rng);
  }
  Require(net.num_inputs() == data.num_inputs && net.num_outputs() == data.num_outputs,
          a.data + ": data has " + std::to_string(data.num_inputs) + " inputs and " +
              std::to_string(data.num_outputs) + " outputs, the network " +
              std::to_string(net.num_inputs()) + " and " + std::to_string(net.num_outputs()));
  const fs::path out(a.output);
  if (a.epochs == 0 && a.resume.empty() && !a.save_state) {
    // Nothing to train: save the network as it is (a FANN-written --init net
    // comes back byte-identical), even if it could not be trained.
    io::WriteFannNet(out, net);
    return;
  }
  nn::TrainerOptions t =
      a.init.empty() ? nn::TrainerOptions{} : nn::TrainerOptions::FromFannParams(net.fann_params());
  const auto alg = nn::AlgorithmFromName(a.algorithm);
  Require(alg.has_value(), "--algorithm: unknown '" + a.algorithm +
                               "' (rprop, irprop-, irprop+, quickprop, sarprop, batch, "
                               "incremental, adam)");
  t.algorithm = *alg;
  t.max_epochs = a.epochs;
  t.desired_error = a.desired_error;
  t.seed = a.seed;
  t.threads = a.threads;
  t.batch_size = a.batch_size;
  Require(a.learning_rate >= 0 && std::isfinite(a.learning_rate),
          "--learning-rate: must be > 0 (or 0 for the algorithm's default)");
  if (a.learning_rate > 0) {
    t.learning_rate = a.learning_rate;
    t.adam_learning_rate = a.learning_rate;
  }
  try {
    t.Validate();
  } catch (const InputError& e) {
    throw InputError(std::string("--algorithm/--batch-size/--learning-rate: ") + e.what());
  }
  std::fprintf(stderr, "annloc nn train: seed %llu, %s, %d epochs, %s precision\n",
               static_cast<unsigned long long>(a.seed), a.algorithm.c_str(), a.epochs,
               a.precision.c_str());
  nn::BasicTrainer<T> trainer(std::move(net), t);
  if (!a.resume.empty()) trainer.LoadState(io::ReadFile(a.resume));
  Progress progress("train", a.epochs);
  const int start_epoch = trainer.epoch();
  char extra[128];
  const nn::BasicTrainResult<T> r = trainer.Train(data, test.get(), [&](const nn::EpochStats& s) {
    if (progress.enabled()) {
      if (test) {
        std::snprintf(extra, sizeof extra, "MSE %.6g test %.6g", s.mse, s.test_mse);
      } else {
        std::snprintf(extra, sizeof extra, "MSE %.6g", s.mse);
      }
      progress.Update(s.epoch - start_epoch, extra);
    }
    return true;
  });
  progress.Finish();
  io::WriteFannNet(out, trainer.network());
  if (a.save_state) {
    fs::path state = out;
    state.replace_extension(".state");
    io::WriteFileAtomic(state, trainer.SaveState());
  }
  if (!r.curve.empty()) {
    WriteCurve(out, r.curve);
    const auto& last = r.curve.back();
    std::printf("epochs %d  MSE %.9g  MSE(FANN) %.9g  bit_fail %ld%s\n", last.epoch, last.mse,
                last.mse_fann, last.bit_fail,
                r.reached_desired_error ? "  (desired error reached)" : "");
    if (test)
      std::printf("best test epoch %d  test MSE(FANN) %.9g\n", r.best_epoch, r.best_mse_fann);
  }
}

template <typename T>
void RunTest(const std::string& net_path, const std::string& data_path, bool json) {
  const nn::BasicNetwork<T> net = io::ReadFannNet<T>(net_path);
  const nn::BasicTrainData<T> d = io::ReadFannData<T>(data_path);
  const nn::TestResult r =
      nn::Evaluate(net, d, static_cast<float>(net.fann_params().bit_fail_limit));
  if (json) {
    std::printf("{\"mse_fann\": %.9g, \"mse\": %.9g, \"bit_fail\": %ld}\n", r.mse_fann, r.mse,
                r.bit_fail);
  } else {
    std::printf(
        "MSE (FANN, symmetric outputs halved): %.9g\nMSE (conventional): %.9g\n"
        "bit fails: %ld\n",
        r.mse_fann, r.mse, r.bit_fail);
  }
}

template <typename T>
void RunRun(const std::string& net_path, const std::string& data_path, const std::string& out) {
  io::CheckOutputs({{"-o", out}}, {{"net", net_path}, {"data", data_path}});
  const nn::BasicNetwork<T> net = io::ReadFannNet<T>(net_path);
  const nn::BasicTrainData<T> d = io::ReadFannData<T>(data_path);
  Require(d.num_inputs == net.num_inputs(), data_path + ": " + std::to_string(d.num_inputs) +
                                                " inputs, network expects " +
                                                std::to_string(net.num_inputs()));
  io::AtomicFile f(out);
  std::vector<T> y(net.num_outputs());
  char buf[40];
  // Enough digits to round-trip the precision (9 for float, 17 for double).
  const int digits = std::numeric_limits<T>::max_digits10;
  for (size_t i = 0; i < d.size(); ++i) {
    net.RunScaled(d.input(i), y);
    for (size_t k = 0; k < y.size(); ++k) {
      std::snprintf(buf, sizeof buf, "%s%.*g", k ? " " : "", digits, static_cast<double>(y[k]));
      f.stream() << buf;
    }
    f.stream() << '\n';
  }
  f.Commit();
}

}  // namespace

void RegisterNnCommands(CLI::App& app) {
  CLI::App* nn = app.add_subcommand("nn", "train, test and run FANN-compatible networks");
  nn->require_subcommand(1);

  auto args = std::make_shared<TrainArgs>();
  CLI::App* train = nn->add_subcommand("train", "train a network on a FANN .data file");
  train->add_option("data", args->data, "training data (FANN .data)")->required();
  train->add_option("-o,--output", args->output, "network to write (FANN .net)")->required();
  train->add_option("--layers", args->layers, "sizes, e.g. 360,30,3 (default inputs,30,outputs)");
  train->add_option("--hidden-activation", args->hidden, "FANN activation name");
  train->add_option("--output-activation", args->out_act, "FANN activation name");
  train->add_option("--steepness", args->steepness, "hidden and output steepness");
  train->add_option("--algorithm", args->algorithm,
                    "rprop|irprop-|irprop+|quickprop|sarprop|batch|incremental|adam");
  train->add_option("--epochs", args->epochs, "maximum epochs (0: just save)");
  train->add_option("--batch-size", args->batch_size,
                    "adam only: samples per update (mini-batch Adam; 0: one update per epoch)");
  train->add_option("--learning-rate", args->learning_rate,
                    "learning rate of incremental, batch, quickprop and adam (default: FANN's "
                    "0.7, adam 0.001)");
  train->add_option("--desired-error", args->desired_error, "stop at this FANN MSE");
  train->add_option("--test-data", args->test_data, "validation data (FANN .data)");
  train->add_option("--seed", args->seed, "random seed");
  train->add_option("--threads", args->threads, "worker threads");
  train->add_option("--init", args->init, "start from this network (FANN .net)");
  train->add_option("--resume", args->resume, "trainer state saved by --save-state");
  train->add_flag("--save-state", args->save_state, "also write NET.state for exact resume");
  train->add_option("--precision", args->precision,
                    "float (default, like libfann) or double (like libdoublefann)");
  train->callback([args] {
    Require(args->epochs >= 0, "--epochs: must be >= 0");
    if (IsDouble(args->precision)) {
      RunTrain<double>(*args);
    } else {
      RunTrain<float>(*args);
    }
  });

  auto net_path = std::make_shared<std::string>();
  auto data_path = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  auto test_precision = std::make_shared<std::string>("float");
  CLI::App* test = nn->add_subcommand("test", "error of a network on a data set");
  test->add_option("net", *net_path, "network (FANN .net)")->required();
  test->add_option("data", *data_path, "data (FANN .data)")->required();
  test->add_flag("--json", *json, "print JSON");
  test->add_option("--precision", *test_precision, "float (default) or double");
  test->callback([net_path, data_path, json, test_precision] {
    if (IsDouble(*test_precision)) {
      RunTest<double>(*net_path, *data_path, *json);
    } else {
      RunTest<float>(*net_path, *data_path, *json);
    }
  });

  auto run_net = std::make_shared<std::string>();
  auto run_data = std::make_shared<std::string>();
  auto run_out = std::make_shared<std::string>();
  auto run_precision = std::make_shared<std::string>("float");
  CLI::App* run = nn->add_subcommand("run", "outputs of a network, one line per sample");
  run->add_option("net", *run_net, "network (FANN .net)")->required();
  run->add_option("data", *run_data, "inputs (FANN .data)")->required();
  run->add_option("-o,--output", *run_out, "output file")->required();
  run->add_option("--precision", *run_precision,
                  "float (default, %.9g outputs) or double (%.17g outputs)");
  run->callback([run_net, run_data, run_out, run_precision] {
    if (IsDouble(*run_precision)) {
      RunRun<double>(*run_net, *run_data, *run_out);
    } else {
      RunRun<float>(*run_net, *run_data, *run_out);
    }
  });

  auto info_net = std::make_shared<std::string>();
  CLI::App* info = nn->add_subcommand("info", "describe a network");
  info->add_option("net", *info_net, "network (FANN .net)")->required();
  info->callback([info_net] { std::printf("%s", io::ReadFannNet(*info_net).Describe().c_str()); });
}

}  // namespace annloc::cli
