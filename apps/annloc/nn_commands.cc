// annloc nn train|test|run|info: the neural-network engine on FANN files.
#include <chrono>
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
#include "annloc/common/log.h"
#include "annloc/common/progress.h"
#include "annloc/common/random.h"
#include "annloc/io/atomic_file.h"
#include "annloc/io/fann_data_io.h"
#include "annloc/io/fann_net_io.h"
#include "annloc/io/output_guard.h"
#include "annloc/io/plot.h"
#include "annloc/io/report.h"
#include "annloc/nn/cascade.h"
#include "annloc/nn/fixed_point.h"
#include "annloc/nn/trainer.h"
#include "apps/annloc/commands.h"
#include "nlohmann/json.hpp"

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
  // Cascade2 (--algorithm cascade).
  int max_neurons = 30;
  int neurons_between_reports = 1;
  std::string cascade_algorithm;  // empty: the network's (RPROP for a new one)
  // FANNTool's workflow.
  std::string stop_function;    // empty: the network's (MSE for a new one)
  float bit_fail_limit = 0.0f;  // 0: the network's (0.35 for a new one)
  int save_every = 0;
  std::string log, plot;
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

// NET.csv of the curve, always (cheap).
void WriteCurveCsv(const fs::path& net_path, const std::vector<nn::EpochStats>& curve) {
  io::CsvWriter csv(fs::path(net_path).replace_extension(".csv"),
                    {"epoch", "mse_fann", "mse", "bit_fail", "test_mse_fann", "test_mse"});
  for (const auto& s : curve) {
    csv.AddRow(std::vector<double>{static_cast<double>(s.epoch), s.mse_fann, s.mse,
                                   static_cast<double>(s.bit_fail), s.test_mse_fann, s.test_mse});
  }
  csv.Commit();
}

// The figure of the curve at 'png' (with its .csv and .gp beside it). It costs
// a gnuplot process (~50 ms, more than training a small net takes), so it is
// drawn only on request (--plot).
void WriteCurve(const fs::path& png, const std::vector<nn::EpochStats>& curve) {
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
  const io::FigureFiles files = io::WriteFigure(f, png);
  if (!files.rendered) {
    log::Warningf("no PNG of the MSE curve: %s", files.message.c_str());
  }
}

// --log: one row per epoch (FANN's MSE, as FANNTool shows it).
void WriteLog(const std::string& path, const std::vector<nn::EpochStats>& curve,
              const std::vector<double>& seconds) {
  io::AtomicFile f(path);
  f.stream() << "epoch,train_mse,test_mse,bit_fail,seconds\n";
  char buf[160];
  for (size_t i = 0; i < curve.size(); ++i) {
    const auto& s = curve[i];
    std::snprintf(buf, sizeof buf, "%d,%.9g,%.9g,%ld,%.6f\n", s.epoch, s.mse_fann, s.test_mse_fann,
                  s.bit_fail, i < seconds.size() ? seconds[i] : 0.0);
    f.stream() << buf;
  }
  f.Commit();
}

// The stop function and bit-fail limit: used by the trainer and stored in
// the network's parameters, as FANN stores them in the .net file.
// Options not given keep the network's values (an --init net's file).
void ApplyStopOptions(const TrainArgs& a, nn::FannParams& p) {
  if (!a.stop_function.empty()) {
    Require(a.stop_function == "mse" || a.stop_function == "bit",
            "--stop-function: must be 'mse' or 'bit', got '" + a.stop_function + "'");
    p.train_stop_function = a.stop_function == "bit" ? 1 : 0;
  }
  if (a.bit_fail_limit != 0) {
    Require(a.bit_fail_limit > 0 && std::isfinite(a.bit_fail_limit),
            "--bit-fail-limit: must be > 0");
    p.bit_fail_limit = a.bit_fail_limit;
  }
}

// Every file nn train writes, for io::CheckOutputs: the network, the
// curve beside it (NET.csv, not for cascade), the state, the log, and the
// plot with its data and script, so that no two of them collide.
std::vector<io::NamedPath> TrainOutputs(const TrainArgs& a, bool cascade) {
  auto beside = [](const std::string& path, const char* ext) {
    return path.empty() ? fs::path() : fs::path(path).replace_extension(ext);
  };
  std::vector<io::NamedPath> out = {{"-o", a.output}};
  // NET.csv and the plot's data hold the same table: they may coincide.
  if (!cascade && beside(a.output, ".csv") != beside(a.plot, ".csv")) {
    out.push_back({"-o's curve", beside(a.output, ".csv")});
  }
  if (a.save_state) out.push_back({"--save-state", beside(a.output, ".state")});
  out.push_back({"--log", a.log});
  out.push_back({"--plot", a.plot});
  out.push_back({"--plot's data", beside(a.plot, ".csv")});
  out.push_back({"--plot's script", beside(a.plot, ".gp")});
  return out;
}

// --training-algorithm: the cascade's trainer, a fann_train_enum code.
// Empty keeps the network's (an --init net's file; RPROP for a new one).
void ApplyCascadeAlgorithm(const TrainArgs& a, nn::FannParams& p) {
  if (a.cascade_algorithm.empty()) return;
  const std::string& n = a.cascade_algorithm;
  Require(n != "batch" && n != "incremental",
          "--training-algorithm: FANN's cascade cannot use '" + n +
              "' (FANN_E_CANT_USE_TRAIN_ALG); use rprop, quickprop or sarprop");
  Require(n == "rprop" || n == "quickprop" || n == "sarprop",
          "--training-algorithm: unknown '" + n + "' (rprop, quickprop or sarprop)");
  p.training_algorithm = n == "rprop" ? 2 : n == "quickprop" ? 3 : 4;
}

// One row of the cascade's --log and --plot: a report and the test error
// of the network at that point.
struct CascadeRow {
  nn::CascadeReport report;
  double test_mse = std::numeric_limits<double>::quiet_NaN();
  double seconds = 0;
};

// --log of a cascade run: one row per installed neuron and the final one.
void WriteCascadeLog(const std::string& path, const std::vector<CascadeRow>& rows) {
  io::AtomicFile f(path);
  f.stream() << "epoch,neurons,train_mse,test_mse,bit_fail,seconds\n";
  char buf[160];
  for (const CascadeRow& r : rows) {
    std::snprintf(buf, sizeof buf, "%d,%d,%.9g,%.9g,%ld,%.6f\n", r.report.total_epochs,
                  r.report.neurons, r.report.mse_fann, r.test_mse, r.report.bit_fail, r.seconds);
    f.stream() << buf;
  }
  f.Commit();
}

// --plot of a cascade run: train and test MSE against the hidden neurons.
void WriteCascadePlot(const fs::path& png, const std::vector<CascadeRow>& rows) {
  io::Figure f;
  f.title = "cascade training error";
  f.x_label = "hidden neurons";
  f.y_label = "MSE (FANN)";
  f.log_y = true;
  std::vector<double> neurons, train, test;
  for (const CascadeRow& r : rows) {
    neurons.push_back(r.report.neurons);
    train.push_back(r.report.mse_fann);
    test.push_back(r.test_mse);
  }
  f.AddColumn("neurons", neurons);
  f.AddColumn("train_mse", train);
  f.AddColumn("test_mse", test);
  f.series.push_back(
      {"neurons", "train_mse", "training MSE", io::SeriesStyle::kLinesPoints, "", {}});
  if (!rows.empty() && !std::isnan(rows.front().test_mse)) {
    f.series.push_back({"neurons", "test_mse", "test MSE", io::SeriesStyle::kLinesPoints, "", {}});
  }
  const io::FigureFiles files = io::WriteFigure(f, png);
  if (!files.rendered) log::Warningf("no PNG of the MSE curve: %s", files.message.c_str());
}

// --algorithm cascade: FANN's Cascade2 from a new shortcut network (or
// --init's), float only, with FANNTool's workflow: a test set, a log and a
// plot per neuron, snapshots every N neurons.
void RunCascade(const TrainArgs& a) {
  Require(a.precision == "float", "--algorithm cascade: float precision only");
  Require(a.layers.empty(), "--layers: cascade training grows its own hidden layers");
  Require(a.max_neurons >= 0, "--max-neurons: must be >= 0");
  Require(a.neurons_between_reports >= 0, "--neurons-between-reports: must be >= 0");
  Require(a.save_every >= 0, "--save-every: must be >= 0 (hidden neurons between snapshots)");
  Require(a.learning_rate >= 0 && std::isfinite(a.learning_rate),
          "--learning-rate: must be > 0 (or 0 for the network's)");
  io::CheckOutputs(TrainOutputs(a, true),
                   {{"data", a.data}, {"--test-data", a.test_data}, {"--init", a.init}});
  const nn::TrainData data = io::ReadFannData<float>(a.data);
  std::unique_ptr<nn::TrainData> test;
  if (!a.test_data.empty()) {
    test = std::make_unique<nn::TrainData>(io::ReadFannData<float>(a.test_data));
    Require(test->num_inputs == data.num_inputs && test->num_outputs == data.num_outputs,
            a.test_data + ": data widths differ from the training data's");
  }
  Rng rng(a.seed);
  nn::Network start;
  if (!a.init.empty()) {
    start = io::ReadFannNet<float>(a.init);
  } else {
    nn::NetworkOptions o;
    o.layers = {data.num_inputs, data.num_outputs};
    o.topology = nn::Topology::kShortcut;
    o.output_activation = ParseActivation(a.out_act, "--output-activation");
    o.output_steepness = a.steepness;
    start = nn::Network::Create(o, rng);
  }
  Require(start.num_inputs() == data.num_inputs && start.num_outputs() == data.num_outputs,
          a.data + ": data widths do not match the network");
  nn::FannParams& params = start.mutable_fann_params();
  ApplyStopOptions(a, params);
  ApplyCascadeAlgorithm(a, params);
  if (a.learning_rate > 0) params.learning_rate = a.learning_rate;
  nn::CascadeOptions c;
  c.max_neurons = a.max_neurons;
  c.desired_error = a.desired_error;
  c.neurons_between_reports = 1;  // every neuron; printed every K below
  const int k = a.neurons_between_reports;
  log::Infof("annloc nn train: seed %llu, cascade (%s), max %d neurons",
             static_cast<unsigned long long>(a.seed),
             nn::AlgorithmName(static_cast<nn::Algorithm>(params.training_algorithm)).data(),
             a.max_neurons);
  const fs::path out(a.output);
  std::vector<CascadeRow> rows;
  Progress progress("cascade", a.max_neurons);
  const auto t0 = std::chrono::steady_clock::now();
  const auto callback = [&](const nn::CascadeReport& s, const nn::Network& net) {
    CascadeRow row;
    row.report = s;
    row.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (test) row.test_mse = nn::Evaluate(net, *test).mse_fann;
    rows.push_back(row);
    // FANN's report rule (fann_cascadetrain_on_data), i = neurons + 1.
    const int i = s.neurons + 1;
    if (k > 0 && (s.final || i % k == 0 || i == a.max_neurons || i == 1 || s.reached)) {
      progress.Finish();
      std::printf("%sneurons %d  MSE(FANN) %.9g  bit_fail %ld  epochs %d", s.final ? "final  " : "",
                  s.neurons, s.mse_fann, s.bit_fail, s.total_epochs);
      if (test) std::printf("  test MSE(FANN) %.9g", row.test_mse);
      if (s.neurons > 0) {
        std::printf("  last %s steepness %g", std::string(nn::ActivationName(s.activation)).c_str(),
                    static_cast<double>(s.steepness));
      }
      std::printf("\n");
      std::fflush(stdout);
    }
    if (!s.final && a.save_every > 0 && s.neurons > 0 && s.neurons % a.save_every == 0) {
      io::WriteFannNet(out, net);  // atomic: a whole snapshot or none
    }
    if (progress.enabled() && !s.final) {
      char extra[96];
      std::snprintf(extra, sizeof extra, "MSE %.6g", s.mse_fann);
      progress.Update(s.neurons, extra);
    }
    return true;
  };
  const nn::CascadeResult r = [&] {
    try {
      return nn::CascadeTrain(start, data, c, rng, callback);
    } catch (const InputError& e) {
      throw InputError((a.init.empty() ? std::string() : a.init + ": ") + e.what());
    }
  }();
  progress.Finish();
  io::WriteFannNet(out, r.network);
  if (!a.log.empty()) WriteCascadeLog(a.log, rows);
  if (!a.plot.empty()) WriteCascadePlot(a.plot, rows);
  const nn::TestResult t =
      nn::Evaluate(r.network, data, static_cast<float>(r.network.fann_params().bit_fail_limit));
  std::printf("cascade: %d hidden neurons  epochs %d  MSE(FANN) %.9g  bit_fail %ld%s\n",
              r.network.num_layers() - 2, r.total_epochs, t.mse_fann, t.bit_fail,
              r.reached_desired_error ? "  (desired error reached)" : "");
}

// Training in precision T (float or double): data, network and arithmetic.
template <typename T>
void RunTrain(const TrainArgs& a) {
  using Data = nn::BasicTrainData<T>;
  io::CheckOutputs(TrainOutputs(a, false),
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
  ApplyStopOptions(a, net.mutable_fann_params());
  t.stop_function =
      net.fann_params().train_stop_function == 1 ? nn::StopFunction::kBit : nn::StopFunction::kMse;
  t.bit_fail_limit = static_cast<float>(net.fann_params().bit_fail_limit);
  Require(a.save_every >= 0, "--save-every: must be >= 0");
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
  log::Infof("annloc nn train: seed %llu, %s, %d epochs, %s precision",
             static_cast<unsigned long long>(a.seed), a.algorithm.c_str(), a.epochs,
             a.precision.c_str());
  nn::BasicTrainer<T> trainer(std::move(net), t);
  if (!a.resume.empty()) trainer.LoadState(io::ReadFile(a.resume));
  Progress progress("train", a.epochs);
  const int start_epoch = trainer.epoch();
  char extra[128];
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<double> seconds;
  const nn::BasicTrainResult<T> r = trainer.Train(data, test.get(), [&](const nn::EpochStats& s) {
    seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    if (a.save_every > 0 && (s.epoch - start_epoch) % a.save_every == 0) {
      io::WriteFannNet(out, trainer.network());  // atomic: a whole snapshot or none
    }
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
  if (!a.log.empty()) WriteLog(a.log, r.curve, seconds);
  if (!r.curve.empty()) {
    WriteCurveCsv(out, r.curve);
    if (!a.plot.empty()) WriteCurve(a.plot, r.curve);
    const auto& last = r.curve.back();
    std::printf("epochs %d  MSE %.9g  MSE(FANN) %.9g  bit_fail %ld%s\n", last.epoch, last.mse,
                last.mse_fann, last.bit_fail,
                r.reached_desired_error ? "  (desired error reached)" : "");
    if (test)
      std::printf("best test epoch %d  test MSE(FANN) %.9g\n", r.best_epoch, r.best_mse_fann);
  }
}

// A FANN_FIX_2.0 network file (run with libfixedfann's integer arithmetic).
bool IsFixedNetFile(const std::string& path) {
  return io::IsFixedFannNet(io::ReadFile(path).substr(0, 16));
}

nn::FixedRunner ReadFixedRunner(const std::string& path) {
  return nn::FixedRunner(io::ParseFixedFannNet(io::ReadFile(path), path), path);
}

void RunTestFixed(const std::string& net_path, const std::string& data_path, bool json) {
  const nn::FixedRunner net = ReadFixedRunner(net_path);
  const nn::FixedData d = io::ParseFixedFannData(io::ReadFile(data_path), data_path);
  Require(d.num_inputs == net.num_inputs() && d.num_outputs == net.num_outputs(),
          data_path + ": " + std::to_string(d.num_inputs) + " inputs and " +
              std::to_string(d.num_outputs) + " outputs, the network has " +
              std::to_string(net.num_inputs()) + " and " + std::to_string(net.num_outputs()));
  const nn::FixedTestResult r = net.Test(d);
  if (json) {
    std::printf("{\"mse_fann\": %.9g, \"bit_fail\": %ld, \"decimal_point\": %d}\n", r.mse,
                r.bit_fail, net.decimal_point());
  } else {
    std::printf(
        "fixed point, decimal point %d\nMSE (FANN, symmetric outputs halved): %.9g\n"
        "bit fails: %ld\n",
        net.decimal_point(), r.mse, r.bit_fail);
  }
}

template <typename T>
void RunTest(const std::string& net_path, const std::string& data_path, bool json) {
  if (IsFixedNetFile(net_path)) {
    RunTestFixed(net_path, data_path, json);
    return;
  }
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

void RunRunFixed(const std::string& net_path, const std::string& data_path,
                 const std::string& out) {
  const nn::FixedRunner net = ReadFixedRunner(net_path);
  const nn::FixedData d = io::ParseFixedFannData(io::ReadFile(data_path), data_path);
  Require(d.num_inputs == net.num_inputs(), data_path + ": " + std::to_string(d.num_inputs) +
                                                " inputs, network expects " +
                                                std::to_string(net.num_inputs()));
  bool warned = false;
  io::AtomicFile f(out);
  std::vector<int32_t> y(net.num_outputs());
  for (size_t i = 0; i < d.size(); ++i) {
    for (int32_t v : d.input(i)) {
      if (!warned && (v > net.multiplier() || v < -net.multiplier())) {
        log::Warningf(
            "%s: pair %zu has an input beyond +-%d (1.0 at decimal point %d); integer overflow may "
            "occur, as in libfixedfann",
            data_path.c_str(), i + 1, net.multiplier(), net.decimal_point());
        warned = true;
      }
    }
    net.Run(d.input(i), y);
    for (size_t k = 0; k < y.size(); ++k) f.stream() << (k ? " " : "") << y[k];
    f.stream() << '\n';
  }
  f.Commit();
}

// --scaling: auto applies the net's stored scaling (if any) around the run,
// off runs the raw network like fann_run.
bool UseScaling(const std::string& mode) {
  Require(mode == "auto" || mode == "off",
          "--scaling: must be 'auto' or 'off', got '" + mode + "'");
  return mode == "auto";
}

template <typename T>
void RunRun(const std::string& net_path, const std::string& data_path, const std::string& out,
            bool scaling) {
  io::CheckOutputs({{"-o", out}}, {{"net", net_path}, {"data", data_path}});
  if (IsFixedNetFile(net_path)) {
    RunRunFixed(net_path, data_path, out);
    return;
  }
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
    if (scaling) {
      net.RunScaled(d.input(i), y);
    } else {
      net.Run(d.input(i), y);
    }
    for (size_t k = 0; k < y.size(); ++k) {
      std::snprintf(buf, sizeof buf, "%s%.*g", k ? " " : "", digits, static_cast<double>(y[k]));
      f.stream() << buf;
    }
    f.stream() << '\n';
  }
  f.Commit();
}

// nn info on a fixed-point net: the structure, activations and
// steepnesses (as integers and as the values they stand for).
nlohmann::json FixedInfoJson(const std::string& path) {
  const nn::FixedNetwork f = io::ParseFixedFannNet(io::ReadFile(path), path);
  const nn::FixedRunner runner(f, path);  // validates the structure
  const nn::FannLayout& l = f.layout;
  const bool shortcut = l.network_type == 1;
  nlohmann::json j;
  j["type"] = shortcut ? "shortcut" : "layered";
  j["decimal_point"] = f.decimal_point;
  j["connections"] = l.connections.size();
  std::vector<int> sizes;
  nlohmann::json layers = nlohmann::json::array();
  size_t g = 0;
  for (size_t li = 0; li < l.layer_sizes.size(); ++li) {
    const int n = l.layer_sizes[li] - ((!shortcut || li == 0) ? 1 : 0);
    sizes.push_back(n);
    if (li > 0) {
      nlohmann::json layer, acts = nlohmann::json::array(), steep = nlohmann::json::array();
      layer["size"] = n;
      for (int k = 0; k < n; ++k) {
        const nn::FannNeuron& fn = l.neurons[g + k];
        acts.push_back(std::string(nn::ActivationName(static_cast<nn::Activation>(fn.activation))));
        steep.push_back(fn.steepness / runner.multiplier());
      }
      layer["activations"] = acts;
      layer["steepnesses"] = steep;
      layers.push_back(layer);
    }
    g += l.layer_sizes[li];
  }
  j["layers"] = sizes;
  j["neuron_layers"] = layers;
  j["bit_fail_limit"] = l.params.bit_fail_limit / runner.multiplier();
  return j;
}

// nn info --json.
nlohmann::json InfoJson(const nn::Network& net) {
  nlohmann::json j;
  j["type"] = net.topology() == nn::Topology::kShortcut ? "shortcut" : "layered";
  j["connection_rate"] = net.connection_rate();
  j["layers"] = net.layer_sizes();
  j["connections"] = net.num_connections();
  j["scaling"] = !net.scaling().empty();
  nlohmann::json layers = nlohmann::json::array();
  for (const auto& l : net.layers()) {
    nlohmann::json layer;
    layer["size"] = l.size;
    nlohmann::json acts = nlohmann::json::array(), steep = nlohmann::json::array();
    for (int k = 0; k < l.size; ++k) {
      acts.push_back(std::string(nn::ActivationName(l.activation[k])));
      steep.push_back(l.steepness[k]);
    }
    layer["activations"] = acts;
    layer["steepnesses"] = steep;
    layers.push_back(layer);
  }
  j["neuron_layers"] = layers;
  const nn::FannParams& p = net.fann_params();
  nlohmann::json q;
  q["learning_rate"] = p.learning_rate;
  q["learning_momentum"] = p.learning_momentum;
  q["training_algorithm"] = p.training_algorithm;
  q["training_algorithm_name"] =
      std::string(nn::AlgorithmName(static_cast<nn::Algorithm>(p.training_algorithm)));
  q["train_error_function"] = p.train_error_function;
  q["train_stop_function"] = p.train_stop_function;
  q["bit_fail_limit"] = p.bit_fail_limit;
  q["quickprop_decay"] = p.quickprop_decay;
  q["quickprop_mu"] = p.quickprop_mu;
  q["rprop_increase_factor"] = p.rprop_increase_factor;
  q["rprop_decrease_factor"] = p.rprop_decrease_factor;
  q["rprop_delta_min"] = p.rprop_delta_min;
  q["rprop_delta_max"] = p.rprop_delta_max;
  q["rprop_delta_zero"] = p.rprop_delta_zero;
  q["cascade_output_change_fraction"] = p.cascade_output_change_fraction;
  q["cascade_output_stagnation_epochs"] = p.cascade_output_stagnation_epochs;
  q["cascade_candidate_change_fraction"] = p.cascade_candidate_change_fraction;
  q["cascade_candidate_stagnation_epochs"] = p.cascade_candidate_stagnation_epochs;
  q["cascade_max_out_epochs"] = p.cascade_max_out_epochs;
  q["cascade_min_out_epochs"] = p.cascade_min_out_epochs;
  q["cascade_max_cand_epochs"] = p.cascade_max_cand_epochs;
  q["cascade_min_cand_epochs"] = p.cascade_min_cand_epochs;
  q["cascade_num_candidate_groups"] = p.cascade_num_candidate_groups;
  q["cascade_candidate_limit"] = p.cascade_candidate_limit;
  q["cascade_weight_multiplier"] = p.cascade_weight_multiplier;
  nlohmann::json funcs = nlohmann::json::array();
  for (int f : p.cascade_activation_functions) {
    funcs.push_back(nn::IsValidActivation(f)
                        ? std::string(nn::ActivationName(static_cast<nn::Activation>(f)))
                        : std::to_string(f));
  }
  q["cascade_activation_functions"] = funcs;
  q["cascade_activation_steepnesses"] = p.cascade_activation_steepnesses;
  j["parameters"] = q;
  return j;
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
                    "rprop|irprop-|irprop+|quickprop|sarprop|batch|incremental|adam|cascade "
                    "(FANN's Cascade2: grows a shortcut network, see --max-neurons)");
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
  train->add_option("--max-neurons", args->max_neurons,
                    "cascade: hidden neurons to add at most (default 30)");
  train->add_option("--neurons-between-reports", args->neurons_between_reports,
                    "cascade: print a report every K neurons (default 1; 0: none)");
  train->add_option("--training-algorithm", args->cascade_algorithm,
                    "cascade: rprop|quickprop|sarprop trains the outputs and candidates, stored "
                    "in the .net (default: the --init network's, else rprop; FANN's cascade "
                    "cannot use batch or incremental)");
  train->add_option("--stop-function", args->stop_function,
                    "mse: stop when the FANN MSE reaches --desired-error; bit: when the bit "
                    "fails are at most --desired-error (default: the --init network's, else mse)");
  train->add_option("--bit-fail-limit", args->bit_fail_limit,
                    "an output whose (FANN, halved if symmetric) error is at least this fails "
                    "(default: the --init network's, else 0.35)");
  train->add_option("--save-every", args->save_every,
                    "write the network to -o every N epochs (cascade: every N hidden neurons; "
                    "atomically; 0: only at the end)");
  train->add_option("--log", args->log,
                    "CSV per epoch: epoch, train MSE, test MSE (FANN's), bit fail, seconds "
                    "(cascade: per hidden neuron, with a neurons column)");
  train->add_option("--plot", args->plot, "PNG of the train and test MSE curves (gnuplot)");
  train->callback([args] {
    Require(args->epochs >= 0, "--epochs: must be >= 0");
    if (args->algorithm == "cascade") {
      RunCascade(*args);
      return;
    }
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
                  "float (default, %.9g outputs) or double (%.17g outputs); a fixed-point "
                  "(FANN_FIX) network always runs in libfixedfann's integer arithmetic on "
                  "fixed-point data and prints integers");
  auto run_scaling = std::make_shared<std::string>("auto");
  run->add_option("--scaling", *run_scaling,
                  "auto (default): if the network stores scaling parameters, scale the inputs "
                  "and descale the outputs with them (fann_scale_input / fann_descale_output); "
                  "off: the raw outputs, as fann_run gives them");
  run->callback([run_net, run_data, run_out, run_precision, run_scaling] {
    const bool scaling = UseScaling(*run_scaling);
    if (IsDouble(*run_precision)) {
      RunRun<double>(*run_net, *run_data, *run_out, scaling);
    } else {
      RunRun<float>(*run_net, *run_data, *run_out, scaling);
    }
  });

  auto ex_in = std::make_shared<std::string>();
  auto ex_out = std::make_shared<std::string>();
  auto ex_fixed = std::make_shared<bool>(false);
  auto ex_dp = std::make_shared<int>(-1);
  CLI::App* ex = nn->add_subcommand(
      "export", "convert a network or data set to FANN's fixed-point format (libfixedfann)");
  ex->add_option("input", *ex_in, "float network (FANN .net) or data (FANN .data)")->required();
  ex->add_option("-o,--output", *ex_out, "file to write")->required();
  ex->add_flag("--fixed", *ex_fixed,
               "write fixed point: a network as fann_save_to_fixed (the decimal point chosen "
               "as FANN chooses it, printed), data as fann_save_train_to_fixed");
  ex->add_option("--decimal-point", *ex_dp,
                 "data only: the decimal point, [0, 30] (use the network's, printed by the "
                 "network export)");
  ex->callback([ex_in, ex_out, ex_fixed, ex_dp] {
    Require(*ex_fixed, "nn export: only --fixed is supported (give --fixed)");
    const std::string text = io::ReadFile(*ex_in);
    if (text.rfind("FANN_", 0) == 0) {
      Require(*ex_dp < 0,
              "--decimal-point: only for data; fann_save_to_fixed chooses a network's own");
      Require(!io::IsFixedFannNet(text), *ex_in + ": already a fixed-point network");
      const nn::Network net = io::ParseFannNet<float>(text, *ex_in);
      nn::FixedNetwork fixed;
      try {
        fixed = nn::ToFixed(net);
      } catch (const InputError& e) {
        throw InputError(*ex_in + ": " + e.what());
      }
      io::WriteFileAtomic(*ex_out, io::FormatFixedFannNet(fixed));
      std::printf("decimal point %d\n", nn::FannFixedDecimalPoint(net));
    } else {
      Require(*ex_dp >= 0 && *ex_dp <= 30,
              "--decimal-point: a data file needs one in [0, 30] (the network's)");
      const nn::TrainData d = io::ParseFannData<float>(text, *ex_in);
      nn::FixedData fixed;
      try {
        fixed = nn::ToFixedData(d, *ex_dp);
      } catch (const InputError& e) {
        throw InputError(*ex_in + ": " + e.what());
      }
      io::WriteFileAtomic(*ex_out, io::FormatFixedFannData(fixed));
    }
  });

  auto info_net = std::make_shared<std::string>();
  auto info_json = std::make_shared<bool>(false);
  CLI::App* info = nn->add_subcommand("info", "describe a network");
  info->add_option("net", *info_net, "network (FANN .net)")->required();
  info->add_flag("--json", *info_json,
                 "print JSON: structure, activations and steepnesses per layer, parameters");
  info->callback([info_net, info_json] {
    if (IsFixedNetFile(*info_net)) {
      const nlohmann::json j = FixedInfoJson(*info_net);
      if (*info_json) {
        std::printf("%s\n", j.dump(2).c_str());
      } else {
        std::printf("type: %s, fixed point (decimal point %d)\nlayers:",
                    j["type"].get<std::string>().c_str(), j["decimal_point"].get<int>());
        for (int n : j["layers"]) std::printf(" %d", n);
        std::printf("\nconnections: %zu\n", j["connections"].get<size_t>());
      }
      return;
    }
    const nn::Network net = io::ReadFannNet(*info_net);
    if (*info_json) {
      std::printf("%s\n", InfoJson(net).dump(2).c_str());
    } else {
      std::printf("%s", net.Describe().c_str());
    }
  });
}

}  // namespace annloc::cli
