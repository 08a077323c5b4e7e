#include "annloc/nn/cascade.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <string>

#include "annloc/common/error.h"

namespace annloc::nn {
namespace {

using MatrixF = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic>;  // column-major
using MatrixR = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// SARPROP's state across one weight update (fann_update_weights_sarprop
// over a range of weights): the epoch's constants and next_step, which FANN
// carries from one weight to the next (a weight whose slope product is
// exactly zero takes the previous weight's next step as its own).
struct SarpropPass {
  float increase, decrease, delta_max, threshold, rmse;
  float decay, step_error;  // 2^(-T epoch + shift), rounded to float
  const std::function<float()>* draw;
  float next_step = 0;

  SarpropPass(const FannParams& p, const CascadeOptions& o, int epoch, float mse,
              const std::function<float()>& u)
      : increase(p.rprop_increase_factor),
        decrease(p.rprop_decrease_factor),
        delta_max(p.rprop_delta_max),
        threshold(o.sarprop_step_error_threshold_factor * mse),
        rmse(std::sqrt(mse)),
        draw(&u) {
    const float e = -o.sarprop_temperature * static_cast<float>(epoch);
    // fann_exp2(x) = exp(ln 2 * x) in double.
    decay =
        static_cast<float>(std::exp(0.69314718055994530942 * (e + o.sarprop_weight_decay_shift)));
    step_error =
        static_cast<float>(std::exp(0.69314718055994530942 * (e + o.sarprop_step_error_shift)));
  }
  // One weight: FANN's three cases on the product of the previous and the
  // current SARPROP slope (no clamping, as in FANN).
  void Step(float& w, float train_slope, float& prev_step, float& prev_slope) {
    const float ps = std::max(prev_step, 0.000001f);
    float slope = -train_slope - w * decay;
    const float same = prev_slope * slope;
    if (same > 0) {
      next_step = std::min(ps * increase, delta_max);
      w = slope < 0 ? w + next_step : w - next_step;
    } else if (same < 0) {
      next_step = ps < threshold ? ps * decrease + (*draw)() * rmse * step_error
                                 : std::max(ps * decrease, 0.000001f);
      slope = 0;
    } else {
      w = slope < 0 ? w + ps : w - ps;
    }
    prev_step = next_step;
    prev_slope = slope;
  }
};

// The weight update of one block of weights with FANN's rules: iRPROP-
// (fann_update_weights_irpropm: a weight with a zeroed slope still moves by
// +step, the previous step is floored at 0.0001) or QuickProp
// (fann_update_weights_quickprop, epsilon = learning_rate / num_data);
// weights clamped to +-1500. 'slope' is FANN's slope (the ascent direction).
// SARPROP goes through SarpropPass, in FANN's weight order.
struct WeightUpdate {
  MatrixR prev_step, prev_slope;
  // fann_clear_train_arrays: RPROP starts at delta_zero, QuickProp and
  // SARPROP at 0.
  void Reset(Eigen::Index rows, Eigen::Index cols, const FannParams& p) {
    prev_step = MatrixR::Constant(rows, cols, p.training_algorithm == 2 ? p.rprop_delta_zero : 0);
    prev_slope = MatrixR::Zero(rows, cols);
  }
  // Row r of the block through a SARPROP pass.
  void Sarprop(SarpropPass& pass, MatrixR& w, const MatrixR& slope, Eigen::Index r) {
    for (Eigen::Index j = 0; j < w.cols(); ++j) {
      pass.Step(w(r, j), slope(r, j), prev_step(r, j), prev_slope(r, j));
    }
  }
  void Update(MatrixR& w, const MatrixR& slope, const FannParams& p, size_t num_data) {
    if (p.training_algorithm == 3) {
      Quickprop(w, slope, p, num_data);
      return;
    }
    for (Eigen::Index i = 0; i < w.size(); ++i) {
      const float step = std::max(prev_step.data()[i], 0.0001f);
      float s = slope.data()[i];
      float next;
      if (prev_slope.data()[i] * s >= 0) {
        next = std::min(step * p.rprop_increase_factor, p.rprop_delta_max);
      } else {
        next = std::max(step * p.rprop_decrease_factor, p.rprop_delta_min);
        s = 0;
      }
      float& wi = w.data()[i];
      wi = s < 0 ? std::max(wi - next, -1500.0f) : std::min(wi + next, 1500.0f);
      prev_step.data()[i] = next;
      prev_slope.data()[i] = s;
    }
  }
  void Quickprop(MatrixR& w, const MatrixR& slope, const FannParams& p, size_t num_data) {
    const float epsilon = p.learning_rate / static_cast<float>(num_data);
    const float mu = p.quickprop_mu, shrink = static_cast<float>(mu / (1.0 + mu));
    for (Eigen::Index i = 0; i < w.size(); ++i) {
      float& wi = w.data()[i];
      const float ps = prev_step.data()[i], pg = prev_slope.data()[i];
      const float g = slope.data()[i] + p.quickprop_decay * wi;
      float next = 0;
      if (ps > 0.001) {  // double comparisons, as in FANN
        if (g > 0) next += epsilon * g;
        next += g > shrink * pg ? mu * ps : ps * g / (pg - g);
      } else if (ps < -0.001) {
        if (g < 0) next += epsilon * g;
        next += g < shrink * pg ? mu * ps : ps * g / (pg - g);
      } else {
        next += epsilon * g;
      }
      prev_step.data()[i] = next;
      wi = std::clamp(wi + next, -1500.0f, 1500.0f);
      prev_slope.data()[i] = g;
    }
  }
};

std::string CascadeAlgorithmName(int code) {
  static const char* const kNames[] = {"INCREMENTAL", "BATCH", "RPROP", "QUICKPROP", "SARPROP"};
  if (code >= 0 && code <= 4) return std::string("FANN_TRAIN_") + kNames[code];
  return std::to_string(code) + " (not a FANN training algorithm)";
}

float ErrorTerm(float d, bool tanh_error) {
  if (!tanh_error) return d;
  if (d < -.9999999) return -17.0f;
  if (d > .9999999) return 17.0f;
  return static_cast<float>(std::log((1.0 + d) / (1.0 - d)));
}

// y = g(u), u = s * net clamped to |u| <= 150 / s, as fann_run computes it.
float Activate(Activation a, float s, float net, float* u_out = nullptr) {
  const float max_u = 150 / s;
  const float u = std::clamp(s * net, -max_u, max_u);
  if (u_out) *u_out = u;
  return ActivationValue(a, u);
}

// A candidate's values y = g(s x) and training derivatives over all samples
// at once: x the raw sums (clamped to +-150/s), which FANN's candidate code
// also passes as the derivative's sum. Float SIMD (Eigen's exp/sin/cos) for
// the cascade functions; other functions element by element.
void CandidateColumn(Activation a, float s, Eigen::Ref<Eigen::ArrayXf> x,
                     Eigen::Ref<Eigen::ArrayXf> d) {
  const float max_sum = 150 / s;
  x = x.max(-max_sum).min(max_sum);
  const Eigen::ArrayXf u = s * x;
  switch (a) {
    case Activation::kSigmoid: {
      const Eigen::ArrayXf y = 1.0f / (1.0f + (-2.0f * u).exp());
      const Eigen::ArrayXf v = y.max(0.01f).min(0.99f);
      d = 2.0f * s * v * (1.0f - v);
      x = y;
      return;
    }
    case Activation::kSigmoidSymmetric: {
      const Eigen::ArrayXf y = 2.0f / (1.0f + (-2.0f * u).exp()) - 1.0f;
      const Eigen::ArrayXf v = y.max(-0.98f).min(0.98f);
      d = s * (1.0f - v * v);
      x = y;
      return;
    }
    case Activation::kGaussian: {
      const Eigen::ArrayXf y = (-u * u).exp();
      d = -2.0f * x * y * s * s;
      x = y;
      return;
    }
    case Activation::kGaussianSymmetric: {
      const Eigen::ArrayXf y = 2.0f * (-u * u).exp() - 1.0f;
      d = -2.0f * x * (y + 1.0f) * s * s;
      x = y;
      return;
    }
    case Activation::kElliot:
    case Activation::kElliotSymmetric: {
      const Eigen::ArrayXf q = 1.0f + x.abs();
      const bool sym = a == Activation::kElliotSymmetric;
      d = sym ? Eigen::ArrayXf(s / (q * q)) : Eigen::ArrayXf(s / (2.0f * q * q));
      const Eigen::ArrayXf y = u / (1.0f + u.abs());
      x = sym ? y : Eigen::ArrayXf(0.5f * y + 0.5f);
      return;
    }
    case Activation::kSinSymmetric:
    case Activation::kSin:
    case Activation::kCosSymmetric:
    case Activation::kCos: {
      const bool is_sin = a == Activation::kSinSymmetric || a == Activation::kSin;
      const bool half = a == Activation::kSin || a == Activation::kCos;
      const Eigen::ArrayXf y = is_sin ? Eigen::ArrayXf(u.sin()) : Eigen::ArrayXf(u.cos());
      const Eigen::ArrayXf su = s * x;  // FANN's derivative: s * cos(s * sum)
      Eigen::ArrayXf dd = is_sin ? Eigen::ArrayXf(s * su.cos()) : Eigen::ArrayXf(-s * su.sin());
      if (half) {
        x = 0.5f * y + 0.5f;
        d = 0.5f * dd;
      } else {
        x = y;
        d = dd;
      }
      return;
    }
    default:
      for (Eigen::Index i = 0; i < x.size(); ++i) {
        const float y = ActivationValue(a, u(i));
        d(i) = ActivationDerivative(a, s, y, x(i));
        x(i) = y;
      }
  }
}

class Cascade {
 public:
  Cascade(const Network& start, const TrainData& data, const CascadeOptions& o, Rng& rng)
      : p_(start.fann_params()), data_(data), o_(o), rng_(rng) {
    Require(start.topology() == Topology::kShortcut,
            "cascade training needs a shortcut network (FANN's fann_create_shortcut)");
    Require(p_.training_algorithm >= 2 && p_.training_algorithm <= 4,
            "cascade training cannot use the training algorithm " +
                CascadeAlgorithmName(p_.training_algorithm) +
                " (FANN_E_CANT_USE_TRAIN_ALG); it needs RPROP, QUICKPROP or SARPROP");
    Require(data.num_inputs == start.num_inputs() && data.num_outputs == start.num_outputs(),
            "cascade training: the data's widths do not match the network");
    Require(data.size() > 0, "cascade training: no training data");
    Require(!p_.cascade_activation_functions.empty() &&
                !p_.cascade_activation_steepnesses.empty() && p_.cascade_num_candidate_groups > 0,
            "cascade training: no candidates (cascade functions, steepnesses or groups empty)");
    for (int f : p_.cascade_activation_functions) {
      Require(IsValidActivation(f) && f < kNumFann22Activations &&
                  IsTrainable(static_cast<Activation>(f)),
              "cascade training: cascade activation function " + std::to_string(f) +
                  " cannot be trained");
    }
    for (double s : p_.cascade_activation_steepnesses) {
      Require(s > 0 && std::isfinite(s), "cascade training: cascade steepnesses must be > 0");
    }
    nin_ = start.num_inputs();
    nout_ = start.num_outputs();
    const FannLayout l = start.ToFannLayout();
    input_neurons_.assign(l.neurons.begin(), l.neurons.begin() + nin_ + 1);
    const auto& layers = start.layers();
    const size_t n = data.size();
    // Room for a few neurons; AddHiddenColumn grows it as they come.
    H_ = MatrixF::Zero(static_cast<Eigen::Index>(n),
                       nin_ + 1 + std::min(o.max_neurons, 16) + static_cast<int>(layers.size()));
    for (size_t i = 0; i < n; ++i) {
      for (int j = 0; j < nin_; ++j) H_(i, j) = data.input(i)[j];
      H_(i, nin_) = 1.0f;
    }
    features_ = nin_ + 1;
    // Existing hidden neurons (one per layer) and their values.
    size_t conn = 0;
    for (size_t g = 0; g < static_cast<size_t>(nin_ + 1); ++g) conn += l.neurons[g].num_inputs;
    for (size_t li = 0; li + 1 < layers.size(); ++li) {
      Require(layers[li].size == 1, "cascade training: hidden layers must have one neuron each");
      const FannNeuron& fn = l.neurons[nin_ + 1 + li];
      Hidden h;
      h.activation = static_cast<Activation>(fn.activation);
      h.steepness = static_cast<float>(fn.steepness);
      h.w = Eigen::VectorXf::Zero(features_);
      for (int k = 0; k < fn.num_inputs; ++k, ++conn) {
        h.w(l.connections[conn].from) = static_cast<float>(l.connections[conn].weight);
      }
      AddHiddenColumn(h);
      hidden_.push_back(std::move(h));
    }
    const auto& out = layers.back();
    out_act_ = out.activation;
    out_steep_.assign(out.steepness.begin(), out.steepness.end());
    Wout_ = MatrixR::Zero(nout_, features_);
    for (int k = 0; k < nout_; ++k) {
      const FannNeuron& fn = l.neurons[l.neurons.size() - nout_ + k];
      for (int j = 0; j < fn.num_inputs; ++j, ++conn) {
        Wout_(k, l.connections[conn].from) = static_cast<float>(l.connections[conn].weight);
      }
    }
    T_ = MatrixF(static_cast<Eigen::Index>(n), nout_);
    for (size_t i = 0; i < n; ++i) {
      for (int k = 0; k < nout_; ++k) T_(i, k) = data.output(i)[k];
    }
    for (int k = 0; k < nout_; ++k) halve_.push_back(IsFannSymmetric(out_act_[k]) ? 0.5f : 1.0f);
    draw_ = o.sarprop_uniform
                ? o.sarprop_uniform
                : std::function<float()>([this] { return static_cast<float>(UniformUnit(rng_)); });
  }

  CascadeResult Run(const CascadeCallback& callback) {
    CascadeResult r;
    int total_epochs = 0;
    for (int i = 1; i <= o_.max_neurons; ++i) {
      total_epochs += TrainOutputs(o_.desired_error);
      const bool reached = DesiredErrorReached(o_.desired_error);
      const int k = o_.neurons_between_reports;
      if (k > 0 && (i % k == 0 || i == o_.max_neurons || i == 1 || reached)) {
        CascadeReport rep = Report(total_epochs);
        rep.reached = reached;
        r.reports.push_back(rep);
        if (callback && !callback(rep, BuildNetwork())) {
          r.stopped_by_callback = true;
          break;
        }
      }
      if (reached) {
        r.reached_desired_error = true;
        break;
      }
      InitializeCandidates();
      total_epochs += TrainCandidates();
      InstallCandidate();
    }
    total_epochs += TrainOutputs(0.0f);
    if (!r.reached_desired_error) r.reached_desired_error = DesiredErrorReached(o_.desired_error);
    r.total_epochs = total_epochs;
    r.network = BuildNetwork();
    if (k_reports()) {
      r.reports.push_back(Report(total_epochs));
      r.reports.back().final = true;
      r.reports.back().reached = r.reached_desired_error;
      if (callback) callback(r.reports.back(), r.network);
    }
    return r;
  }

 private:
  struct Hidden {
    Activation activation = Activation::kSigmoid;
    float steepness = 0.5f;
    Eigen::VectorXf w;  // one weight per earlier neuron (inputs, bias, hidden)
  };

  bool k_reports() const { return o_.neurons_between_reports > 0; }

  CascadeReport Report(int total_epochs) const {
    CascadeReport rep;
    rep.neurons = static_cast<int>(hidden_.size());
    rep.total_epochs = total_epochs;
    rep.mse_fann = mse_;
    rep.bit_fail = bit_fail_;
    if (!hidden_.empty()) {
      rep.activation = hidden_.back().activation;
      rep.steepness = hidden_.back().steepness;
    }
    return rep;
  }

  // fann_desired_error_reached: MSE <= desired, or bit fails <= (unsigned)
  // desired for the BIT stop function.
  bool DesiredErrorReached(float desired) const {
    if (p_.train_stop_function == 1) return bit_fail_ <= static_cast<long>(desired);
    return static_cast<float>(mse_) <= desired;
  }

  // Appends the column of hidden neuron h's values for every sample.
  void AddHiddenColumn(const Hidden& h) {
    if (features_ == H_.cols()) H_.conservativeResize(Eigen::NoChange, 2 * H_.cols());
    const Eigen::VectorXf net = H_.leftCols(features_) * h.w;
    for (Eigen::Index i = 0; i < net.size(); ++i) {
      H_(i, features_) = Activate(h.activation, h.steepness, net(i));
    }
    ++features_;
  }

  // Output k's errors d (halved if symmetric) and deltas f'(u) e(d) for all
  // samples at once, for the output functions FANN's cascade examples use
  // (LINEAR, SIGMOID, SIGMOID_SYMMETRIC): the same arithmetic as Activate,
  // ActivationDerivative and ErrorTerm (the exponential and the logarithm in
  // double, as libfann's float build computes them), vectorised. False for
  // other functions (the caller goes element by element).
  bool OutputColumn(int k, const Eigen::ArrayXf& z, Eigen::Ref<Eigen::ArrayXf> d,
                    Eigen::Ref<Eigen::ArrayXf> delta) const {
    const Activation a = out_act_[k];
    if (a != Activation::kLinear && a != Activation::kSigmoid &&
        a != Activation::kSigmoidSymmetric) {
      return false;
    }
    const float s = out_steep_[k], max_u = 150 / s;
    const Eigen::ArrayXf u = (s * z).max(-max_u).min(max_u);
    Eigen::ArrayXf y, deriv;
    if (a == Activation::kLinear) {
      y = u;
      deriv = Eigen::ArrayXf::Constant(u.size(), s);
    } else {
      const Eigen::ArrayXd ex = (-2.0 * u.cast<double>()).exp();
      if (a == Activation::kSigmoid) {
        y = (1.0 / (1.0 + ex)).cast<float>();
        const Eigen::ArrayXf v = y.max(0.01f).min(0.99f);
        deriv = 2.0f * s * v * (1.0f - v);
      } else {
        y = (2.0 / (1.0 + ex) - 1.0).cast<float>();
        const Eigen::ArrayXf v = y.max(-0.98f).min(0.98f);
        deriv = s * (1.0f - v * v);
      }
    }
    d = (T_.col(k).array() - y) * halve_[k];
    if (p_.train_error_function != 1) {
      delta = deriv * d;
      return true;
    }
    const Eigen::ArrayXd dd = d.cast<double>();
    const Eigen::ArrayXf e = ((1.0 + dd) / (1.0 - dd)).log().cast<float>();
    delta = deriv * (dd < -.9999999).select(-17.0f, (dd > .9999999).select(17.0f, e));
    return true;
  }

  // One epoch of output training (fann_train_outputs_epoch): errors and
  // slopes with the current weights, then one RPROP step.
  float OutputEpoch() {
    const auto H = H_.leftCols(features_);
    const MatrixF Z = H * Wout_.transpose();
    MatrixF delta(Z.rows(), nout_), diff(Z.rows(), nout_);
    const bool tanh_error = p_.train_error_function == 1;
    const float bfl = static_cast<float>(p_.bit_fail_limit);
    for (int k = 0; k < nout_; ++k) {
      if (!OutputColumn(k, Z.col(k).array(), diff.col(k).array(), delta.col(k).array())) {
        for (Eigen::Index i = 0; i < Z.rows(); ++i) {
          float u;
          const float y = Activate(out_act_[k], out_steep_[k], Z(i, k), &u);
          const float d = (T_(i, k) - y) * halve_[k];
          diff(i, k) = d;
          delta(i, k) =
              ActivationDerivative(out_act_[k], out_steep_[k], y, u) * ErrorTerm(d, tanh_error);
        }
      }
    }
    // FANN's MSE_value: summed sample by sample, output by output.
    float mse_sum = 0;
    long bits = 0;
    for (Eigen::Index i = 0; i < Z.rows(); ++i) {
      for (int k = 0; k < nout_; ++k) {
        const float d = diff(i, k);
        mse_sum += d * d;
        if (std::fabs(d) >= bfl) ++bits;
      }
    }
    const MatrixR slopes = delta.transpose() * H;
    mse_value_ = mse_sum;
    mse_ = mse_sum / static_cast<float>(Z.rows() * nout_);
    bit_fail_ = bits;
    if (p_.training_algorithm == 4) {
      // fann_train_outputs_epoch: SARPROP with this epoch's MSE; the
      // SARPROP epoch counts output epochs only.
      SarpropPass pass(p_, o_, sarprop_epoch_, static_cast<float>(mse_), draw_);
      for (int k = 0; k < nout_; ++k) out_update_.Sarprop(pass, Wout_, slopes, k);
      ++sarprop_epoch_;
    } else {
      out_update_.Update(Wout_, slopes, p_, data_.size());
    }
    return static_cast<float>(mse_);
  }

  // fann_train_outputs: the stagnation rule on the error improvement.
  int TrainOutputs(float desired) {
    out_update_.Reset(nout_, features_, p_);
    const float initial = OutputEpoch();
    if (DesiredErrorReached(desired)) return 1;
    const int max_epochs = p_.cascade_max_out_epochs, min_epochs = p_.cascade_min_out_epochs;
    float target = 0.0f, backslide = -1.0e20f;
    int stagnation = max_epochs;
    for (int i = 1; i < max_epochs; ++i) {
      const float error = OutputEpoch();
      if (DesiredErrorReached(desired)) return i + 1;
      const float improvement = initial - error;
      if ((target >= 0 && (improvement > target || improvement < backslide)) ||
          (target < 0 && (improvement < target || improvement > backslide))) {
        target = improvement * (1.0f + p_.cascade_output_change_fraction);
        backslide = improvement * (1.0f - p_.cascade_output_change_fraction);
        stagnation = i + p_.cascade_output_stagnation_epochs;
      }
      if (i >= stagnation && i >= min_epochs) return i + 1;
    }
    return max_epochs;
  }

  float Uniform(float lo, float hi) {
    if (o_.uniform) return o_.uniform(lo, hi);
    return static_cast<float>(annloc::Uniform(rng_, lo, hi));
  }

  // fann_initialize_candidates: functions x steepnesses x groups, input
  // weights U[0, scale] (the bias U[-scale, scale]), output weights
  // U[0, scale], scale = 2 (0.7 H)^(1/inputs) clamped to [0.5, 8].
  void InitializeCandidates() {
    const int nf = static_cast<int>(p_.cascade_activation_functions.size());
    const int ns = static_cast<int>(p_.cascade_activation_steepnesses.size());
    const int ng = p_.cascade_num_candidate_groups;
    const int nc = nf * ns * ng;
    const float hidden_plus_bias = static_cast<float>(hidden_.size() + 1);
    float scale = static_cast<float>(
        2.0 * std::pow(0.7f * hidden_plus_bias, 1.0f / static_cast<float>(nin_)));
    scale = std::clamp(scale, 0.5f, 8.0f);
    cand_act_.clear();
    cand_steep_.clear();
    Wc_ = MatrixR(nc, features_);
    Vc_ = MatrixR(nc, nout_);
    int c = 0;
    for (int f = 0; f < nf; ++f) {
      for (int s = 0; s < ns; ++s) {
        for (int g = 0; g < ng; ++g, ++c) {
          cand_act_.push_back(static_cast<Activation>(p_.cascade_activation_functions[f]));
          cand_steep_.push_back(static_cast<float>(p_.cascade_activation_steepnesses[s]));
          for (int j = 0; j < features_; ++j) {
            Wc_(c, j) = j == nin_ ? Uniform(-scale, scale) : Uniform(0, scale);
          }
          for (int k = 0; k < nout_; ++k) Vc_(c, k) = Uniform(0, scale);
        }
      }
    }
    w_update_.Reset(nc, features_, p_);
    v_update_.Reset(nc, nout_, p_);
  }

  // One candidate epoch (fann_train_candidates_epoch): scores and slopes of
  // Cascade2's objective, score = SSE - sum (a v - e)^2, then one RPROP step;
  // returns the best score (before the step) and sets best_.
  float CandidateEpoch(const MatrixF& E, float ee) {
    const auto H = H_.leftCols(features_);
    const Eigen::Index n = H.rows(), nc = Wc_.rows();
    // Workspaces kept across epochs (no allocation in the loop).
    A_.resize(n, nc);
    D_.resize(n, nc);
    EV_.resize(n, nc);
    A_.noalias() = H * Wc_.transpose();  // raw sums, then activations
    for (Eigen::Index c = 0; c < nc; ++c) {
      CandidateColumn(cand_act_[c], cand_steep_[c], A_.col(c).array(), D_.col(c).array());
    }
    EV_.noalias() = E * Vc_.transpose();                       // n x nc
    const Eigen::VectorXf vv = Vc_.rowwise().squaredNorm();    // nc
    const Eigen::RowVectorXf aa = A_.colwise().squaredNorm();  // nc
    AtE_.noalias() = A_.transpose() * E;                       // nc x nout
    // FANN's error_value per sample and candidate: derived * sum_k diff v_k.
    EV_.array() = (A_.array().rowwise() * vv.transpose().array() - EV_.array()) * D_.array();
    in_slopes_.resize(nc, features_);
    in_slopes_.noalias() = -(EV_.transpose() * H);
    out_slopes_.resize(nc, nout_);
    const MatrixR& AtE = AtE_;
    MatrixR& out_slopes = out_slopes_;
    best_ = 0;
    float best_score = 0;
    for (Eigen::Index c = 0; c < nc; ++c) {
      float sq = aa(c) * vv(c) + ee;
      for (int k = 0; k < nout_; ++k) {
        sq -= 2 * Vc_(c, k) * AtE(c, k);
        out_slopes(c, k) = -2 * (Vc_(c, k) * aa(c) - AtE(c, k));
      }
      const float score = mse_value_ - sq;
      if (c == 0 || score > best_score) {
        best_score = score;
        best_ = static_cast<int>(c);
      }
    }
    if (p_.training_algorithm == 4) {
      // fann_update_candidate_weights: one pass over each candidate's input
      // then output weights, at the current SARPROP epoch and the last
      // output epoch's MSE.
      SarpropPass pass(p_, o_, sarprop_epoch_, static_cast<float>(mse_), draw_);
      for (Eigen::Index c = 0; c < nc; ++c) {
        w_update_.Sarprop(pass, Wc_, in_slopes_, c);
        v_update_.Sarprop(pass, Vc_, out_slopes_, c);
      }
    } else {
      w_update_.Update(Wc_, in_slopes_, p_, data_.size());
      v_update_.Update(Vc_, out_slopes_, p_, data_.size());
    }
    return best_score;
  }

  // fann_train_candidates: stop above the candidate limit, or when the
  // best score stagnates (bounded by the min/max candidate epochs).
  int TrainCandidates() {
    // The output errors the candidates learn (halved for symmetric outputs),
    // with the current output weights; they stay fixed meanwhile.
    const auto H = H_.leftCols(features_);
    const MatrixF Z = H * Wout_.transpose();
    MatrixF E(Z.rows(), nout_);
    for (Eigen::Index i = 0; i < Z.rows(); ++i) {
      for (int k = 0; k < nout_; ++k) {
        E(i, k) = (T_(i, k) - Activate(out_act_[k], out_steep_[k], Z(i, k))) * halve_[k];
      }
    }
    const float ee = E.squaredNorm();
    const int max_epochs = p_.cascade_max_cand_epochs, min_epochs = p_.cascade_min_cand_epochs;
    float target = 0.0f, backslide = -1.0e20f;
    int stagnation = max_epochs;
    const float limit = static_cast<float>(p_.cascade_candidate_limit);
    for (int i = 0; i < max_epochs; ++i) {
      const float best = CandidateEpoch(E, ee);
      if (best / mse_value_ > limit) return i + 1;
      if (best > target || best < backslide) {
        target = best * (1.0f + p_.cascade_candidate_change_fraction);
        backslide = best * (1.0f - p_.cascade_candidate_change_fraction);
        stagnation = i + p_.cascade_candidate_stagnation_epochs;
      }
      if (i >= stagnation && i >= min_epochs) return i + 1;
    }
    return max_epochs;
  }

  // fann_install_candidate: the best candidate becomes the last hidden
  // neuron; its output weights, times cascade_weight_multiplier, become the
  // output neurons' last connections in reverse order, as
  // fann_add_candidate_neuron assigns them (it walks the outputs from the
  // last while reading the candidate's weights from the first): output k
  // starts from the weight trained for output nout - 1 - k. The output
  // training that follows starts from these weights, so a multi-output
  // cascade only follows FANN's trajectory with the same assignment.
  void InstallCandidate() {
    Hidden h;
    h.activation = cand_act_[best_];
    h.steepness = cand_steep_[best_];
    h.w = Wc_.row(best_).transpose();
    AddHiddenColumn(h);
    hidden_.push_back(std::move(h));
    MatrixR w = MatrixR::Zero(nout_, features_);
    w.leftCols(features_ - 1) = Wout_;
    const float mult = static_cast<float>(p_.cascade_weight_multiplier);
    for (int k = 0; k < nout_; ++k) w(k, features_ - 1) = Vc_(best_, nout_ - 1 - k) * mult;
    Wout_ = std::move(w);
  }

  Network BuildNetwork() const {
    FannLayout l;
    l.params = p_;
    l.network_type = 1;
    l.connection_rate = 1.0f;
    l.layer_sizes.push_back(nin_ + 1);
    l.neurons = input_neurons_;
    auto add = [&](int count, Activation a, float s, const float* w) {
      l.neurons.push_back({count, static_cast<int>(a), s});
      for (int j = 0; j < count; ++j) l.connections.push_back({j, w[j]});
    };
    for (size_t j = 0; j < hidden_.size(); ++j) {
      l.layer_sizes.push_back(1);
      add(static_cast<int>(hidden_[j].w.size()), hidden_[j].activation, hidden_[j].steepness,
          hidden_[j].w.data());
    }
    l.layer_sizes.push_back(nout_);
    for (int k = 0; k < nout_; ++k) {
      const Eigen::VectorXf row = Wout_.row(k).transpose();
      add(features_, out_act_[k], out_steep_[k], row.data());
    }
    return Network::FromFannLayout(l, "cascade");
  }

  FannParams p_;
  const TrainData& data_;
  const CascadeOptions& o_;
  Rng& rng_;
  int nin_ = 0, nout_ = 0, features_ = 0;
  std::vector<FannNeuron> input_neurons_;
  MatrixF H_, T_;  // neuron values (inputs, bias, hidden) and targets per sample
  std::vector<Hidden> hidden_;
  std::vector<Activation> out_act_;
  std::vector<float> out_steep_, halve_;
  MatrixR Wout_;
  WeightUpdate out_update_, w_update_, v_update_;
  double mse_ = 0;
  float mse_value_ = 0;  // FANN's MSE_value: the last output epoch's sum of squared errors
  long bit_fail_ = 0;
  std::vector<Activation> cand_act_;
  std::vector<float> cand_steep_;
  MatrixR Wc_, Vc_;
  int best_ = 0;
  int sarprop_epoch_ = 0;        // FANN's sarprop_epoch: output epochs so far
  std::function<float()> draw_;  // U[0, 1] for SARPROP's random steps
  MatrixF A_, D_, EV_;           // CandidateEpoch's workspaces
  MatrixR AtE_, in_slopes_, out_slopes_;
};

}  // namespace

void CascadeOptions::Validate() const {
  Require(max_neurons >= 0 && max_neurons <= 100000, "max_neurons must be in [0, 100000]");
  Require(desired_error >= 0 && std::isfinite(desired_error), "desired_error must be >= 0");
  Require(neurons_between_reports >= 0, "neurons_between_reports must be >= 0");
  Require(std::isfinite(sarprop_weight_decay_shift) && std::isfinite(sarprop_step_error_shift),
          "sarprop shifts must be finite");
  Require(sarprop_step_error_threshold_factor >= 0 &&
              std::isfinite(sarprop_step_error_threshold_factor),
          "sarprop_step_error_threshold_factor must be >= 0");
  Require(sarprop_temperature >= 0 && std::isfinite(sarprop_temperature),
          "sarprop_temperature must be >= 0");
}

CascadeResult CascadeTrain(const Network& start, const TrainData& data,
                           const CascadeOptions& options, Rng& rng,
                           const CascadeCallback& callback) {
  options.Validate();
  Cascade c(start, data, options, rng);
  return c.Run(callback);
}

}  // namespace annloc::nn
