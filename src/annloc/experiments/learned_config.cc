#include "annloc/experiments/learned_config.h"

#include <string>

#include "annloc/common/error.h"
#include "annloc/common/random.h"
#include "annloc/nn/activation.h"
#include "annloc/nn/trainer.h"

namespace annloc {

ScanNetOptions ReadScanNetOptions(ConfigReader& c, const ScanNetOptions& defaults, uint64_t seed,
                                  int threads) {
  ScanNetOptions o = defaults;
  o.hidden = c.Get("hidden", defaults.hidden);
  for (int h : o.hidden) {
    if (h < 1 || h > 10000) {
      throw InputError(c.Where("hidden") + "key '" + c.KeyName("hidden") +
                       "' sizes must be in [1, 10000]");
    }
  }
  auto activation = [&](const std::string& key, nn::Activation def) {
    const std::string name = c.Get(key, std::string(nn::ActivationName(def)));
    const auto a = nn::ActivationFromName(name);
    if (!a || !nn::IsTrainable(*a)) {
      throw InputError(c.Where(key) + "key '" + c.KeyName(key) + "': '" + name +
                       "' is not a trainable activation (valid: " + nn::ActivationNameList() + ")");
    }
    return *a;
  };
  o.hidden_activation = activation("hidden_activation", defaults.hidden_activation);
  o.output_activation = activation("output_activation", defaults.output_activation);
  o.hidden_steepness = static_cast<float>(
      c.Get("hidden_steepness", static_cast<double>(defaults.hidden_steepness), 1e-6, 1000.0));
  o.output_steepness = static_cast<float>(
      c.Get("output_steepness", static_cast<double>(defaults.output_steepness), 1e-6, 1000.0));
  const std::string init = c.GetChoice(
      "init", defaults.init == nn::WeightInit::kNguyenWidrow ? "nguyen-widrow" : "uniform",
      {"uniform", "nguyen-widrow"});
  o.init = init == "uniform" ? nn::WeightInit::kUniform : nn::WeightInit::kNguyenWidrow;
  const std::string alg =
      c.Get("algorithm", std::string(nn::AlgorithmName(defaults.trainer.algorithm)));
  const auto a = nn::AlgorithmFromName(alg);
  if (!a) {
    throw InputError(c.Where("algorithm") + "key '" + c.KeyName("algorithm") + "': '" + alg +
                     "' is not a training algorithm (valid: incremental, batch, rprop, "
                     "quickprop, sarprop, irprop-, irprop+, adam)");
  }
  o.trainer.algorithm = *a;
  o.trainer.max_epochs = c.Get("epochs", defaults.trainer.max_epochs, 0, 10000000);
  o.trainer.batch_size = c.Get("batch_size", defaults.trainer.batch_size, 0, 1 << 30);
  o.trainer.adam_learning_rate = static_cast<float>(c.Get(
      "adam_learning_rate", static_cast<double>(defaults.trainer.adam_learning_rate), 1e-9, 10.0));
  if (o.trainer.batch_size > 0 && o.trainer.algorithm != nn::Algorithm::kAdam) {
    throw InputError(c.Where("batch_size") + "key '" + c.KeyName("batch_size") +
                     "': mini-batches need algorithm adam");
  }
  o.keep_best = c.Get("keep_best", defaults.keep_best);
  o.seed = DeriveSeed(seed, c.Get("seed_offset", uint64_t{0}));
  o.trainer.seed = o.seed;
  o.trainer.threads = c.Get("threads", threads, 1, 256);
  return o;
}

RoomClassifierOptions ReadRoomClassifierOptions(ConfigReader& c,
                                                const RoomClassifierOptions& defaults,
                                                uint64_t seed, int threads) {
  RoomClassifierOptions o = defaults;
  o.output = RoomOutputFromName(
      c.GetChoice("output", RoomOutputName(defaults.output), {"softmax", "sigmoid"}));
  o.features = RoomFeaturesFromName(
      c.GetChoice("features", RoomFeaturesName(defaults.features), {"shape", "fourier", "ranges"}),
      c.Where("features"));
  o.fourier_terms = c.Get("fourier_terms", defaults.fourier_terms, 1, 100000);
  o.unknown_threshold = c.Get("unknown_threshold", defaults.unknown_threshold, 0.0, 1.0);
  ScanNetOptions net = defaults.network;
  net.output_activation =
      o.output == RoomOutput::kSoftmax ? nn::Activation::kSoftmax : nn::Activation::kSigmoid;
  o.network = ReadScanNetOptions(c, net, seed, threads);
  return o;
}

SteeringOptions ReadSteeringOptions(ConfigReader& c, const SteeringOptions& d) {
  SteeringOptions o = d;
  o.sectors = c.Get("sectors", d.sectors, 1, 100000);
  o.frame = SteeringFrameFromName(
      c.GetChoice("frame", SteeringFrameName(d.frame), {"robot", "harmonic", "walls"}));
  o.edges = c.Get("edges", d.edges);
  o.bins = c.Get("bins", d.bins, 4, 3600);
  o.lookahead_m = c.Get("lookahead_m", d.lookahead_m, 1e-3, 100.0);
  o.planner_margin_m = c.Get("planner_margin_m", d.planner_margin_m, 0.0, 10.0);
  o.preferred_clearance_m = c.Get("preferred_clearance_m", d.preferred_clearance_m, 1e-3, 100.0);
  o.clearance_weight = c.Get("clearance_weight", d.clearance_weight, 0.0, 1000.0);
  o.goal_depth_m = c.Get("goal_depth_m", d.goal_depth_m, 0.0, 100.0);
  o.max_speed = c.Get("max_speed", d.max_speed, 1e-3, 10.0);
  o.max_omega = c.Get("max_omega", d.max_omega, 1e-3, 10.0);
  o.heading_gain = c.Get("heading_gain", d.heading_gain, 1e-3, 100.0);
  o.turn_in_place_deg = c.Get("turn_in_place_deg", d.turn_in_place_deg, 1e-3, 180.0);
  o.mode_hysteresis = c.Get("mode_hysteresis", d.mode_hysteresis, 0.0, 1.0);
  o.smoothing = c.Get("smoothing", d.smoothing, 0.0, 0.99);
  o.safety = c.Get("safety", d.safety);
  o.safety_margin_m = c.Get("safety_margin_m", d.safety_margin_m, 0.0, 10.0);
  o.safety_horizon_s = c.Get("safety_horizon_s", d.safety_horizon_s, 1e-3, 100.0);
  o.Validate();
  return o;
}

}  // namespace annloc
