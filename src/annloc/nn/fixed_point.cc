#include "annloc/nn/fixed_point.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdlib>

#include "annloc/common/error.h"

namespace annloc::nn {
namespace {

// C's (int) conversion of a double as x86-64 performs it: out of range (and
// NaN) gives INT_MIN (cvttsd2si), which is what libfixedfann computes.
int32_t ToIntX86(double v) {
  if (!(v > -2147483649.0 && v < 2147483648.0)) return INT32_MIN;
  return static_cast<int32_t>(v);
}

// 32-bit wrap-around arithmetic, as the C int operations in fann_run
// compile on x86-64.
int32_t WrapAdd(int32_t a, int32_t b) {
  return static_cast<int32_t>(static_cast<uint32_t>(a) + static_cast<uint32_t>(b));
}
int32_t WrapSub(int32_t a, int32_t b) {
  return static_cast<int32_t>(static_cast<uint32_t>(a) - static_cast<uint32_t>(b));
}
int32_t WrapMul(int32_t a, int32_t b) {
  return static_cast<int32_t>(static_cast<uint32_t>(a) * static_cast<uint32_t>(b));
}
// Integer division that does not trap: FANN would raise SIGFPE on a zero
// divisor (or INT_MIN / -1); annloc answers 0 there.
int32_t SafeDiv(int32_t a, int32_t b) {
  if (b == 0 || (a == INT32_MIN && b == -1)) return 0;
  return a / b;
}

// fann_linear_func in int: (((r2 - r1) * (sum - v1)) / (v2 - v1)) + r1.
int32_t LinearPiece(int32_t v1, int32_t r1, int32_t v2, int32_t r2, int32_t sum) {
  return WrapAdd(SafeDiv(WrapMul(WrapSub(r2, r1), WrapSub(sum, v1)), WrapSub(v2, v1)), r1);
}

// fann_stepwise: six breakpoints v (ascending), values r, constant min below
// v1 and max from v6 on.
int32_t Stepwise(const int32_t* v, const int32_t* r, int32_t min, int32_t max, int32_t sum) {
  if (sum < v[4]) {
    if (sum < v[2]) {
      if (sum < v[1]) {
        return sum < v[0] ? min : LinearPiece(v[0], r[0], v[1], r[1], sum);
      }
      return LinearPiece(v[1], r[1], v[2], r[2], sum);
    }
    return sum < v[3] ? LinearPiece(v[2], r[2], v[3], r[3], sum)
                      : LinearPiece(v[3], r[3], v[4], r[4], sum);
  }
  return sum < v[5] ? LinearPiece(v[4], r[4], v[5], r[5], sum) : max;
}

// (int) floor(v * multiplier + 0.5) with v * multiplier in float, as
// fann_save_internal_fd converts a float value.
int32_t FixedRound(double value, uint32_t multiplier) {
  const float p = static_cast<float>(value) * static_cast<float>(multiplier);
  return ToIntX86(std::floor(static_cast<double>(p) + 0.5));
}

}  // namespace

bool FixedPointRunnable(Activation a) {
  switch (a) {
    case Activation::kLinear:
    case Activation::kThreshold:
    case Activation::kThresholdSymmetric:
    case Activation::kSigmoid:
    case Activation::kSigmoidStepwise:
    case Activation::kSigmoidSymmetric:
    case Activation::kSigmoidSymmetricStepwise:
    case Activation::kLinearPiece:
    case Activation::kLinearPieceSymmetric:
      return true;
    default:
      return false;
  }
}

int FannFixedDecimalPoint(const Network& net) {
  const FannLayout l = net.ToFannLayout();
  float max_possible = 0;
  size_t c = 0;
  // Every neuron after the input layer, bias neurons (no connections)
  // included, in file order; the sums are float as in floatfann.
  for (size_t g = 0; g < l.neurons.size(); ++g) {
    float current = 0;
    for (int k = 0; k < l.neurons[g].num_inputs; ++k, ++c) {
      current += std::fabs(static_cast<float>(l.connections[c].weight));
    }
    if (current > max_possible) max_possible = current;
  }
  unsigned bits = 0;
  for (; max_possible >= 1; ++bits) {
    max_possible = static_cast<float>(max_possible / 2.0);
  }
  // (sizeof(int) * 8 - 2 - bits) / 2 in size_t, converted to int.
  const uint64_t q = (uint64_t{32} - 2 - bits) / 2;
  return static_cast<int32_t>(static_cast<uint32_t>(q));
}

FixedNetwork ToFixed(const Network& net) {
  for (size_t li = 0; li < net.layers().size(); ++li) {
    const auto& layer = net.layers()[li];
    for (size_t j = 0; j < layer.activation.size(); ++j) {
      Require(FixedPointRunnable(layer.activation[j]),
              "layer " + std::to_string(li + 1) + " neuron " + std::to_string(j) + ": " +
                  std::string(ActivationName(layer.activation[j])) +
                  " cannot run in FANN fixed point (only THRESHOLD(_SYMMETRIC), "
                  "SIGMOID(_STEPWISE), SIGMOID_SYMMETRIC(_STEPWISE), LINEAR, "
                  "LINEAR_PIECE(_SYMMETRIC))");
    }
  }
  FixedNetwork f;
  const int calculated = FannFixedDecimalPoint(net);
  f.decimal_point = std::max(calculated, 0);
  const uint32_t m = 1u << f.decimal_point;
  f.layout = net.ToFannLayout();
  FannLayout& l = f.layout;
  l.scale_included = false;
  l.scaling = {};
  FannParams& p = l.params;
  p.bit_fail_limit = FixedRound(p.bit_fail_limit, m);
  p.cascade_candidate_limit = FixedRound(p.cascade_candidate_limit, m);
  p.cascade_weight_multiplier = FixedRound(p.cascade_weight_multiplier, m);
  for (double& s : p.cascade_activation_steepnesses) s = FixedRound(s, m);
  for (FannNeuron& n : l.neurons) n.steepness = FixedRound(n.steepness, m);
  for (FannConnection& c : l.connections) c.weight = FixedRound(c.weight, m);
  return f;
}

FixedData ToFixedData(const TrainData& data, int decimal_point) {
  Require(decimal_point >= 0 && decimal_point <= 30,
          "decimal point must be in [0, 30], got " + std::to_string(decimal_point));
  const float m = static_cast<float>(1u << decimal_point);
  auto convert = [&](const std::vector<float>& src, std::vector<int32_t>& dst, const char* what) {
    dst.reserve(src.size());
    for (size_t i = 0; i < src.size(); ++i) {
      const float v = src[i] * m;
      Require(v > -2147483649.0f && v < 2147483648.0f,
              std::string(what) + " value " + std::to_string(i) + " (" + std::to_string(src[i]) +
                  ") does not fit a 32-bit integer at decimal point " +
                  std::to_string(decimal_point));
      dst.push_back(static_cast<int32_t>(v));
    }
  };
  FixedData f;
  f.num_inputs = data.num_inputs;
  f.num_outputs = data.num_outputs;
  convert(data.inputs, f.inputs, "input");
  convert(data.outputs, f.outputs, "output");
  return f;
}

FixedStepTables FixedStepTables::For(int decimal_point) {
  FixedStepTables t{};
  const uint32_t m = 1u << decimal_point;
  const int32_t mi = static_cast<int32_t>(m);
  const double md = m;
  auto lo = [&](double d) { return std::max(ToIntX86(md / d + 0.5), 1); };
  auto hi = [&](double d, double add) { return std::min(mi - ToIntX86(md / d + add), mi - 1); };
  auto slo = [&](double d) { return std::max(ToIntX86(md / d - md - 0.5), 1 - mi); };
  // Lower results from m / d, upper ones from m - m / d (d as FANN has them).
  const double sig_d[3] = {200.0, 20.0, 4.0}, sym_d[3] = {100.0, 10.0, 2.0};
  const double sym_add[3] = {1.0, 0.5, 0.5};
  for (int i = 0; i < 3; ++i) {
    t.sigmoid_results[i] = lo(sig_d[i]);
    t.sigmoid_results[5 - i] = hi(sig_d[i], 0.5);
    t.symmetric_results[i] = slo(sym_d[i]);
    t.symmetric_results[5 - i] = hi(sym_d[i], sym_add[i]);
  }
  const float mf = static_cast<float>(m);
  for (int i = 0; i < 6; ++i) {
    // The inverse sigmoid at each result, in FANN's float/double mix.
    const float a = mf / static_cast<float>(t.sigmoid_results[i]) - 1.0f;
    t.sigmoid_values[i] = ToIntX86(((std::log(static_cast<double>(a)) * mf) / -2.0) * mf);
    const float rs = static_cast<float>(t.symmetric_results[i]);
    const float b = (mf - rs) / (rs + mf);
    t.symmetric_values[i] = ToIntX86(((std::log(static_cast<double>(b)) * mf) / -2.0) * mf);
  }
  return t;
}

FixedRunner::FixedRunner(const FixedNetwork& net, const std::string& origin) {
  const FannLayout& l = net.layout;
  const std::string at = origin + ": ";
  Require(net.decimal_point >= 0 && net.decimal_point <= 30,
          at + "decimal_point must be in [0, 30], got " + std::to_string(net.decimal_point));
  Require(l.network_type == 0 || l.network_type == 1, at + "network_type must be 0 or 1");
  Require(l.layer_sizes.size() >= 2, at + "need at least 2 layers");
  const bool shortcut = l.network_type == 1;
  size_t total = 0;
  for (size_t i = 0; i < l.layer_sizes.size(); ++i) {
    const int min_size = (!shortcut || i == 0) ? 2 : 1;
    Require(l.layer_sizes[i] >= min_size, at + "layer " + std::to_string(i) + " is too small");
    total += static_cast<size_t>(l.layer_sizes[i]);
  }
  Require(l.neurons.size() == total, at + "expected " + std::to_string(total) + " neurons, got " +
                                         std::to_string(l.neurons.size()));
  decimal_point_ = net.decimal_point;
  multiplier_ = static_cast<int32_t>(1u << decimal_point_);
  tables_ = FixedStepTables::For(decimal_point_);
  const double bfl = l.params.bit_fail_limit;
  Require(std::isfinite(bfl) && bfl >= INT32_MIN && bfl <= UINT32_MAX,
          at + "bit_fail_limit out of range");
  bit_fail_limit_ = static_cast<int32_t>(static_cast<int64_t>(bfl));
  num_inputs_ = l.layer_sizes[0] - 1;
  const int last = l.layer_sizes.back();
  num_outputs_ = shortcut ? last : last - 1;
  output_begin_ = static_cast<int>(total) - last;
  size_t c = 0;
  for (size_t g = 0; g < total; ++g) {
    const FannNeuron& fn = l.neurons[g];
    Neuron n;
    n.first_con = static_cast<int>(c);
    Require(fn.num_inputs >= 0 && c + fn.num_inputs <= l.connections.size(),
            at + "neuron " + std::to_string(g) + " has more connections than the file lists");
    for (int k = 0; k < fn.num_inputs; ++k, ++c) {
      const FannConnection& fc = l.connections[c];
      Require(fc.from >= 0 && static_cast<size_t>(fc.from) < g,
              at + "neuron " + std::to_string(g) + " is connected to neuron " +
                  std::to_string(fc.from) + ", which does not come before it");
      Require(std::isfinite(fc.weight) && fc.weight == std::floor(fc.weight) &&
                  fc.weight >= INT32_MIN && fc.weight <= INT32_MAX,
              at + "connection " + std::to_string(c) + ": weight is not a 32-bit integer");
      sources_.push_back(fc.from);
      weights_.push_back(static_cast<int32_t>(fc.weight));
    }
    n.last_con = static_cast<int>(c);
    n.activation = fn.activation;
    Require(std::isfinite(fn.steepness) && fn.steepness >= INT32_MIN && fn.steepness <= UINT32_MAX,
            at + "neuron " + std::to_string(g) + ": steepness out of range");
    n.steepness = static_cast<int32_t>(static_cast<int64_t>(fn.steepness));
    if (static_cast<int>(g) < l.layer_sizes[0]) {
      Require(fn.num_inputs == 0, at + "input neuron " + std::to_string(g) + " has inputs");
    } else if (fn.num_inputs > 0) {
      const bool known = IsValidActivation(fn.activation);
      Require(known && FixedPointRunnable(static_cast<Activation>(fn.activation)),
              at + "neuron " + std::to_string(g) + ": activation " +
                  (known ? std::string(ActivationName(static_cast<Activation>(fn.activation)))
                         : std::to_string(fn.activation)) +
                  " cannot run in FANN fixed point");
      Require(n.steepness != 0, at + "neuron " + std::to_string(g) + " has steepness 0");
    }
    neurons_.push_back(n);
  }
  Require(c == l.connections.size(), at + "expected " + std::to_string(c) + " connections, got " +
                                         std::to_string(l.connections.size()));
  for (int k = 0; k < num_outputs_; ++k) {
    Require(neurons_[output_begin_ + k].last_con > neurons_[output_begin_ + k].first_con,
            at + "output neuron " + std::to_string(output_begin_ + k) + " has no inputs");
  }
}

void FixedRunner::Run(std::span<const int32_t> in, std::span<int32_t> out) const {
  Require(
      static_cast<int>(in.size()) == num_inputs_ && static_cast<int>(out.size()) == num_outputs_,
      "fixed-point network: wrong input or output size");
  thread_local std::vector<int32_t> values;
  values.assign(neurons_.size(), 0);
  std::copy(in.begin(), in.end(), values.begin());
  values[num_inputs_] = multiplier_;  // the input layer's bias
  const int32_t m = multiplier_;
  const int dp = decimal_point_;
  for (size_t g = static_cast<size_t>(num_inputs_) + 1; g < neurons_.size(); ++g) {
    const Neuron& n = neurons_[g];
    if (n.first_con == n.last_con) {  // a bias neuron
      values[g] = m;
      continue;
    }
    int32_t sum = 0;
    for (int k = n.first_con; k < n.last_con; ++k) {
      sum = WrapAdd(sum, WrapMul(weights_[k], values[sources_[k]]) >> dp);
    }
    int32_t y = 0;
    const int32_t s = n.steepness;
    switch (static_cast<Activation>(n.activation)) {
      case Activation::kSigmoid:
      case Activation::kSigmoidStepwise:
      case Activation::kSigmoidSymmetric:
      case Activation::kSigmoidSymmetricStepwise: {
        const bool sym = n.activation >= static_cast<int>(Activation::kSigmoidSymmetric);
        const int32_t* r = sym ? tables_.symmetric_results : tables_.sigmoid_results;
        const int32_t* tv = sym ? tables_.symmetric_values : tables_.sigmoid_values;
        int32_t v[6];
        for (int i = 0; i < 6; ++i) v[i] = SafeDiv(tv[i], s);
        y = Stepwise(v, r, sym ? -m : 0, m, sum);
        break;
      }
      case Activation::kThreshold:
        y = sum < 0 ? 0 : m;
        break;
      case Activation::kThresholdSymmetric:
        y = sum < 0 ? -m : m;
        break;
      case Activation::kLinear:
        y = sum;
        break;
      case Activation::kLinearPiece:
        y = sum < 0 ? 0 : (sum > m ? m : sum);
        break;
      case Activation::kLinearPieceSymmetric:
        y = sum < -m ? -m : (sum > m ? m : sum);
        break;
      default:
        break;  // refused by the constructor
    }
    values[g] = y;
  }
  std::copy(values.begin() + output_begin_, values.begin() + output_begin_ + num_outputs_,
            out.begin());
}

FixedTestResult FixedRunner::Test(const FixedData& data) const {
  Require(data.num_inputs == num_inputs_ && data.num_outputs == num_outputs_,
          "fixed-point data has " + std::to_string(data.num_inputs) + " inputs and " +
              std::to_string(data.num_outputs) + " outputs, the network " +
              std::to_string(num_inputs_) + " and " + std::to_string(num_outputs_));
  std::vector<int32_t> y(num_outputs_);
  float mse_value = 0;
  long count = 0;
  FixedTestResult r;
  const float m = static_cast<float>(multiplier_);
  for (size_t i = 0; i < data.size(); ++i) {
    Run(data.input(i), y);
    for (int k = 0; k < num_outputs_; ++k) {
      int32_t diff = WrapSub(data.output(i)[k], y[k]);
      const auto a = static_cast<Activation>(neurons_[output_begin_ + k].activation);
      if (IsFannSymmetric(a)) diff /= 2;
      const float d = static_cast<float>(diff) / m;
      mse_value += d * d;
      const int32_t mag = diff > 0 ? diff : WrapSub(0, diff);
      if (mag >= bit_fail_limit_) ++r.bit_fail;
      ++count;
    }
  }
  r.mse = count ? mse_value / static_cast<float>(count) : 0.0f;
  return r;
}

}  // namespace annloc::nn
