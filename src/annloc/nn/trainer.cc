#include "annloc/nn/trainer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <locale>
#include <sstream>
#include <thread>

#include "annloc/common/error.h"
#include "annloc/nn/thread_pool.h"

namespace annloc::nn {
namespace {

constexpr int kBlockRows = 512;  // samples per blocked matrix product

constexpr std::array<std::string_view, kNumAlgorithms> kAlgoNames = {
    "incremental", "batch", "rprop", "quickprop",
    "sarprop",     "irprop-", "irprop+", "adam"};

constexpr std::array<Algorithm, kNumAlgorithms> kAllAlgos = [] {
  std::array<Algorithm, kNumAlgorithms> a{};
  for (int i = 0; i < kNumAlgorithms; ++i) a[i] = static_cast<Algorithm>(i);
  return a;
}();

using ConstRef = Eigen::Ref<const MatrixRM, 0, Eigen::OuterStride<>>;

// FANN's TANH error function (fann_compute_MSE).
inline float TanhError(float d) {
  if (d < -.9999999) return -17.0f;
  if (d > .9999999) return 17.0f;
  return static_cast<float>(std::log((1.0 + d) / (1.0 - d)));
}

// e *= f'(y, u) column-wise for the layer (fann_activation_derived).
void MultiplyDerivative(const Network::Layer& l, const ConstRef& y,
                        const ConstRef& u, Eigen::Ref<MatrixRM> e) {
  if (l.uniform) {
    const float s = l.steepness[0];
    switch (l.activation[0]) {
      case Activation::kSigmoidSymmetric:
      case Activation::kSigmoidSymmetricStepwise:
        e.array() *= s * (1.0f - y.array().cwiseMax(-0.98f).cwiseMin(0.98f).square());
        return;
      case Activation::kSigmoid:
      case Activation::kSigmoidStepwise: {
        auto v = y.array().cwiseMax(0.01f).cwiseMin(0.99f);
        e.array() *= 2.0f * s * v * (1.0f - v);
        return;
      }
      case Activation::kLinear:
      case Activation::kLinearPiece:
      case Activation::kLinearPieceSymmetric:
        e *= s;
        return;
      case Activation::kSoftmax:
        return;
      default:
        break;
    }
  }
  for (Eigen::Index r = 0; r < e.rows(); ++r) {
    for (Eigen::Index c = 0; c < e.cols(); ++c) {
      e(r, c) *= ActivationDerivative(l.activation[c], l.steepness[c], y(r, c), u(r, c));
    }
  }
}

void PutArray(std::ostream& os, const char* name, const std::vector<MatrixRM>& m) {
  os << name;
  for (const auto& x : m) {
    for (Eigen::Index i = 0; i < x.size(); ++i) {
      char buf[40];
      std::snprintf(buf, sizeof buf, " %a", static_cast<double>(x.data()[i]));
      os << buf;
    }
  }
  os << '\n';
}

}  // namespace

std::string_view AlgorithmName(Algorithm a) {
  const int i = static_cast<int>(a);
  return i >= 0 && i < kNumAlgorithms ? kAlgoNames[i] : std::string_view("?");
}

std::optional<Algorithm> AlgorithmFromName(std::string_view name) {
  std::string low;
  for (char c : name) low.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
  if (low.rfind("fann_train_", 0) == 0) low = low.substr(11);
  if (low == "irpropm" || low == "irprop_minus") low = "irprop-";
  if (low == "irpropp" || low == "irprop_plus") low = "irprop+";
  for (int i = 0; i < kNumAlgorithms; ++i) {
    if (kAlgoNames[i] == low) return static_cast<Algorithm>(i);
  }
  return std::nullopt;
}

std::span<const Algorithm> AllAlgorithms() { return kAllAlgos; }

void TrainerOptions::Validate() const {
  Require(static_cast<int>(algorithm) >= 0 && static_cast<int>(algorithm) < kNumAlgorithms,
          "algorithm: unknown");
  Require(max_epochs >= 0, "max_epochs: must be >= 0");
  Require(desired_error >= 0 && std::isfinite(desired_error), "desired_error: must be >= 0");
  Require(bit_fail_limit > 0, "bit_fail_limit: must be > 0");
  Require(learning_rate > 0 && std::isfinite(learning_rate), "learning_rate: must be > 0");
  Require(learning_momentum >= 0 && learning_momentum < 1,
          "learning_momentum: must be in [0, 1)");
  Require(rprop_increase_factor > 1, "rprop_increase_factor: must be > 1");
  Require(rprop_decrease_factor > 0 && rprop_decrease_factor < 1,
          "rprop_decrease_factor: must be in (0, 1)");
  Require(rprop_delta_min >= 0 && rprop_delta_max > rprop_delta_min,
          "rprop_delta_min/max: need 0 <= delta_min < delta_max");
  Require(rprop_delta_zero > 0, "rprop_delta_zero: must be > 0");
  Require(quickprop_mu > 0, "quickprop_mu: must be > 0");
  Require(adam_learning_rate > 0, "adam_learning_rate: must be > 0");
  Require(adam_beta1 >= 0 && adam_beta1 < 1, "adam_beta1: must be in [0, 1)");
  Require(adam_beta2 >= 0 && adam_beta2 < 1, "adam_beta2: must be in [0, 1)");
  Require(adam_epsilon > 0, "adam_epsilon: must be > 0");
  Require(threads >= 1 && threads <= 256, "threads: must be in [1, 256]");
}

TrainerOptions TrainerOptions::FromFannParams(const FannParams& p) {
  TrainerOptions o;
  if (p.training_algorithm >= 0 && p.training_algorithm <= 4) {
    o.algorithm = static_cast<Algorithm>(p.training_algorithm);
  }
  o.error_function = p.train_error_function == 0 ? ErrorFunction::kLinear : ErrorFunction::kTanh;
  o.stop_function = p.train_stop_function == 1 ? StopFunction::kBit : StopFunction::kMse;
  o.bit_fail_limit = p.bit_fail_limit;
  o.learning_rate = p.learning_rate;
  o.learning_momentum = p.learning_momentum;
  o.rprop_increase_factor = p.rprop_increase_factor;
  o.rprop_decrease_factor = p.rprop_decrease_factor;
  o.rprop_delta_min = p.rprop_delta_min;
  o.rprop_delta_max = p.rprop_delta_max;
  o.rprop_delta_zero = p.rprop_delta_zero;
  o.quickprop_decay = p.quickprop_decay;
  o.quickprop_mu = p.quickprop_mu;
  return o;
}

// Per-thread buffers, allocated once: neuron values, sums and deltas for a
// block of samples, and slope accumulators.
struct Trainer::Workspace {
  MatrixRM values, sums, deltas;
  std::vector<MatrixRM> slopes;
  Eigen::ArrayXd err_scratch;  // rows x outputs, the TANH error in double
  double mse_fann = 0, mse = 0;
  long bit_fail = 0;
};

Trainer::Trainer(Network net, TrainerOptions options)
    : net_(std::move(net)), options_(options), rng_(options.seed) {
  options_.Validate();
  Require(!net_.layers_.empty(), "trainer: empty network");
  for (const auto& l : net_.layers_) {
    for (Activation a : l.activation) {
      Require(IsTrainable(a), "trainer: activation " + std::string(ActivationName(a)) +
                                  " cannot be trained");
    }
  }
  for (size_t li = 0; li < net_.layers_.size(); ++li) {
    for (Activation a : net_.layers_[li].activation) {
      Require(a != Activation::kSoftmax || li + 1 == net_.layers_.size(),
              "trainer: SOFTMAX only in the output layer");
      Require(a != Activation::kSoftmax || !options_.fann_order,
              "trainer: FANN-exact mode does not support SOFTMAX");
    }
  }
  const bool rprop_like = options_.algorithm == Algorithm::kRprop ||
                          options_.algorithm == Algorithm::kIrpropMinus ||
                          options_.algorithm == Algorithm::kIrpropPlus;
  for (const auto& l : net_.layers_) {
    const auto r = l.weights.rows(), c = l.weights.cols();
    slopes_.push_back(MatrixRM::Zero(r, c));
    prev_slopes_.push_back(MatrixRM::Zero(r, c));
    // fann_clear_train_arrays: delta_zero for RPROP, 0 otherwise.
    prev_steps_.push_back(rprop_like ? MatrixRM::Constant(r, c, options_.rprop_delta_zero)
                                     : MatrixRM::Zero(r, c));
    moment2_.push_back(MatrixRM::Zero(r, c));
  }
  workspaces_.resize(options_.threads);
  const int rows = options_.algorithm == Algorithm::kIncremental ? 1 : kBlockRows;
  for (int t = 0; t < options_.threads; ++t) {
    Workspace& w = workspaces_[t];
    w.values = MatrixRM::Zero(rows, net_.total_values_);
    w.sums = MatrixRM::Zero(rows, net_.total_values_);
    w.deltas = MatrixRM::Zero(rows, net_.total_values_);
    w.err_scratch = Eigen::ArrayXd::Zero(static_cast<Eigen::Index>(rows) * net_.num_outputs());
    if (t > 0) {
      for (const auto& s : slopes_) w.slopes.push_back(MatrixRM::Zero(s.rows(), s.cols()));
    }
  }
  if (options_.threads > 1 && !options_.fann_order &&
      options_.algorithm != Algorithm::kIncremental) {
    pool_ = std::make_unique<ThreadPool>(options_.threads);
  }
}

Trainer::~Trainer() = default;
Trainer::Trainer(Trainer&&) noexcept = default;
Trainer& Trainer::operator=(Trainer&&) noexcept = default;

void Trainer::CheckData(const TrainData& data) const {
  Require(data.num_inputs == net_.num_inputs() && data.num_outputs == net_.num_outputs(),
          "training data has " + std::to_string(data.num_inputs) + " inputs and " +
              std::to_string(data.num_outputs) + " outputs, the network " +
              std::to_string(net_.num_inputs()) + " and " +
              std::to_string(net_.num_outputs()));
  Require(data.size() > 0, "training data is empty");
}

// Forward + backward over rows [r0, r1) in blocks; adds slopes and errors to
// the workspace. 'slopes' is the accumulator to use.
static void BlockPass(const Network& net, const std::vector<Network::Layer>& layers,
                      const TrainerOptions& opt, const TrainData& data, size_t r0,
                      size_t r1, MatrixRM& values, MatrixRM& sums, MatrixRM& deltas,
                      std::vector<MatrixRM>& slopes, Eigen::ArrayXd& err_scratch,
                      double& mse_fann, double& mse, long& bit_fail,
                      bool accumulate = true) {
  const int nin = net.num_inputs();
  const Network::Layer& out = layers.back();
  const int nout = out.size;
  const bool copy_inputs = net.topology() == Topology::kShortcut;
  const Eigen::Index total = values.cols();
  Eigen::RowVectorXf halve(nout);
  for (int c = 0; c < nout; ++c) halve[c] = IsFannSymmetric(out.activation[c]) ? 0.5f : 1.0f;
  const bool softmax = out.activation[0] == Activation::kSoftmax;
  for (size_t b0 = r0; b0 < r1; b0 += values.rows()) {
    const Eigen::Index n = static_cast<Eigen::Index>(std::min<size_t>(values.rows(), r1 - b0));
    Eigen::Map<const MatrixRM> x(data.inputs.data() + b0 * nin, n, nin);
    Eigen::Map<const MatrixRM> t(data.outputs.data() + b0 * nout, n, nout);
    if (copy_inputs) values.topLeftCorner(n, nin) = x;
    auto source = [&](const Network::Layer& l) -> ConstRef {
      if (!copy_inputs && l.src_offset == 0) return ConstRef(x);
      return ConstRef(values.block(0, l.src_offset, n, l.src_count));
    };
    for (const auto& l : layers) {
      auto z = values.block(0, l.offset, n, l.size);
      z.noalias() = source(l) * l.weights.leftCols(l.src_count).transpose();
      z.rowwise() += l.weights.col(l.src_count).transpose();
      ActivateBlock(l, z, sums.block(0, l.offset, n, l.size));
    }
    // Output error (fann_compute_MSE).
    auto y = values.block(0, out.offset, n, nout);
    auto e = deltas.block(0, out.offset, n, nout);
    e = t - y;
    mse += e.squaredNorm();
    e.array().rowwise() *= halve.array();
    mse_fann += e.squaredNorm();
    bit_fail += (e.array().abs() >= opt.bit_fail_limit).count();
    if (!softmax && opt.error_function == ErrorFunction::kTanh) {
      // FANN's TANH error function, vectorised; in double like FANN (a float
      // log changes RPROP's sign decisions enough to drift from libfann).
      auto ea = e.array();
      Eigen::Map<Eigen::ArrayXXd> dd(err_scratch.data(), n, nout);
      dd = ea.cast<double>();
      dd = ((1.0 + dd) / (1.0 - dd)).log();
      ea = (ea < -.9999999f)
               .select(-17.0f, (ea > .9999999f).select(17.0f, dd.cast<float>()));
    }
    if (total > nin + nout) deltas.block(0, nin, n, total - nin - nout).setZero();
    for (size_t li = layers.size(); li-- > 0;) {
      const Network::Layer& l = layers[li];
      auto d = deltas.block(0, l.offset, n, l.size);
      MultiplyDerivative(l, values.block(0, l.offset, n, l.size),
                         sums.block(0, l.offset, n, l.size), d);
      MatrixRM& s = slopes[li];
      if (accumulate) {
        s.leftCols(l.src_count).noalias() += d.transpose() * source(l);
        s.col(l.src_count) += d.colwise().sum().transpose();
      } else {
        s.leftCols(l.src_count).noalias() = d.transpose() * source(l);
        s.col(l.src_count) = d.colwise().sum().transpose();
      }
      const int c0 = std::max(0, nin - l.src_offset);
      const int cnt = l.src_count - c0;
      if (cnt > 0) {
        deltas.block(0, l.src_offset + c0, n, cnt).noalias() +=
            d * l.weights.block(0, c0, l.size, cnt);
      }
    }
  }
}

void Trainer::BatchGradient(const TrainData& data, EpochStats& stats) {
  const size_t rows = data.size();
  const int threads = std::min<int>(options_.threads,
                                    static_cast<int>((rows + kBlockRows - 1) / kBlockRows));
  for (auto& w : workspaces_) {
    w.mse_fann = w.mse = 0;
    w.bit_fail = 0;
    for (auto& s : w.slopes) s.setZero();
  }
  auto run = [&](int t) {
    Workspace& w = workspaces_[t];
    // Contiguous ranges aligned to blocks.
    const size_t blocks = (rows + kBlockRows - 1) / kBlockRows;
    const size_t b0 = blocks * t / threads, b1 = blocks * (t + 1) / threads;
    const size_t r0 = b0 * kBlockRows, r1 = std::min(rows, b1 * kBlockRows);
    BlockPass(net_, net_.layers_, options_, data, r0, r1, w.values, w.sums, w.deltas,
              t == 0 ? slopes_ : w.slopes, w.err_scratch, w.mse_fann, w.mse, w.bit_fail);
  };
  if (threads <= 1 || !pool_) {
    for (int t = 0; t < threads; ++t) run(t);
  } else {
    pool_->Run(threads, run);
  }
  double mf = 0, m = 0;
  long bf = 0;
  for (int t = 0; t < threads; ++t) {
    mf += workspaces_[t].mse_fann;
    m += workspaces_[t].mse;
    bf += workspaces_[t].bit_fail;
    if (t > 0) {
      for (size_t li = 0; li < slopes_.size(); ++li) slopes_[li] += workspaces_[t].slopes[li];
    }
  }
  const double count = static_cast<double>(rows) * net_.num_outputs();
  stats.mse_fann = mf / count;
  stats.mse = m / count;
  stats.bit_fail = bf;
}

// Incremental training (fann_train per sample): forward, backward, and a
// weight update after every sample, with Eigen kernels.
void Trainer::SampleGradient(const TrainData& data, EpochStats& stats) {
  const size_t rows = data.size();
  order_.resize(rows);
  for (size_t i = 0; i < rows; ++i) order_[i] = static_cast<uint32_t>(i);
  if (options_.shuffle) {
    for (size_t i = rows; i > 1; --i) {
      std::swap(order_[i - 1], order_[UniformIndex(rng_, i)]);
    }
  }
  Workspace& w = workspaces_[0];
  w.mse_fann = w.mse = 0;
  w.bit_fail = 0;
  const float lr = options_.learning_rate, mom = options_.learning_momentum;
  for (size_t k = 0; k < rows; ++k) {
    const size_t i = order_[k];
    BlockPass(net_, net_.layers_, options_, data, i, i + 1, w.values, w.sums, w.deltas,
              slopes_, w.err_scratch, w.mse_fann, w.mse, w.bit_fail, /*accumulate=*/false);
    // fann_update_weights: delta_w = lr * delta * y_prev + momentum * prev.
    for (size_t li = 0; li < net_.layers_.size(); ++li) {
      auto& l = net_.layers_[li];
      if (mom == 0) {
        l.weights.noalias() += lr * slopes_[li];
        if (l.mask.size() > 0) l.weights.array() *= l.mask.array();
      } else {
        prev_steps_[li] = lr * slopes_[li] + mom * prev_steps_[li];
        if (l.mask.size() > 0) prev_steps_[li].array() *= l.mask.array();
        l.weights += prev_steps_[li];
      }
    }
  }
  for (auto& s : slopes_) s.setZero();
  const double count = static_cast<double>(rows) * net_.num_outputs();
  stats.mse_fann = w.mse_fann / count;
  stats.mse = w.mse / count;
  stats.bit_fail = w.bit_fail;
}

// FANN's exact per-sample arithmetic (fann_run, fann_compute_MSE,
// fann_backpropagate_MSE, fann_update_slopes_batch / fann_update_weights):
// float throughout, each neuron's sum over its connections in file order
// with FANN's 4-way unrolled association, errors accumulated in reverse
// connection order, the MSE accumulated in a float. Used when
// options.fann_order is set; bit-identical to libfann on an FMA-free build.
void Trainer::FannExactEpoch(const TrainData& data, EpochStats& stats, bool update) {
  const size_t rows = data.size();
  order_.resize(rows);
  for (size_t i = 0; i < rows; ++i) order_[i] = static_cast<uint32_t>(i);
  if (options_.shuffle) {
    for (size_t i = rows; i > 1; --i) std::swap(order_[i - 1], order_[UniformIndex(rng_, i)]);
  }
  const int nin = net_.num_inputs_;
  std::vector<float>& val = exact_values_;
  std::vector<float>& sum = exact_sums_;
  std::vector<float>& err = exact_errors_;
  val.assign(net_.total_values_ + 1, 0.0f);
  sum.assign(net_.total_values_, 0.0f);
  err.assign(net_.total_values_ + 1, 0.0f);
  const int kBias = net_.total_values_;  // index of the constant 1
  val[kBias] = 1.0f;
  auto src_index = [](const Network::Layer& l, int col, int bias) {
    return col == l.src_count ? bias : l.src_offset + col;
  };
  float mse_value = 0;
  double conventional = 0;
  long bit_fail = 0;
  const float lr = options_.learning_rate, mom = options_.learning_momentum;
  for (size_t k = 0; k < rows; ++k) {
    const size_t r = order_[k];
    const float* x = data.inputs.data() + r * nin;
    const float* t = data.outputs.data() + r * data.num_outputs;
    std::copy(x, x + nin, val.begin());
    for (auto& l : net_.layers_) {
      size_t c0 = 0;
      for (int j = 0; j < l.size; ++j) {
        const int n = l.file_count[j];
        const int* cols = l.file_cols.data() + c0;
        const float* wrow = &l.weights(j, 0);
        auto term = [&](int i) { return wrow[cols[i]] * val[src_index(l, cols[i], kBias)]; };
        float acc = 0;
        int i = n & 3;
        switch (i) {
          case 3: acc += term(2); [[fallthrough]];
          case 2: acc += term(1); [[fallthrough]];
          case 1: acc += term(0); [[fallthrough]];
          default: break;
        }
        for (; i != n; i += 4) acc += term(i) + term(i + 1) + term(i + 2) + term(i + 3);
        const float s = l.steepness[j];
        acc = s * acc;
        const float max_sum = 150 / s;
        if (acc > max_sum) acc = max_sum;
        else if (acc < -max_sum) acc = -max_sum;
        sum[l.offset + j] = acc;
        val[l.offset + j] = ActivationValue(l.activation[j], acc);
        c0 += n;
      }
    }
    std::fill(err.begin(), err.end(), 0.0f);
    const Network::Layer& out = net_.layers_.back();
    for (int j = 0; j < out.size; ++j) {
      const int g = out.offset + j;
      float diff = t[j] - val[g];
      conventional += static_cast<double>(diff) * diff;
      if (IsFannSymmetric(out.activation[j])) diff /= 2.0f;
      mse_value += diff * diff;
      if (std::fabs(diff) >= options_.bit_fail_limit) ++bit_fail;
      if (options_.error_function == ErrorFunction::kTanh &&
          out.activation[j] != Activation::kSoftmax) {
        diff = TanhError(diff);
      }
      err[g] = ActivationDerivative(out.activation[j], out.steepness[j], val[g], sum[g]) * diff;
    }
    for (size_t li = net_.layers_.size(); li-- > 1;) {
      const Network::Layer& l = net_.layers_[li];
      size_t c0 = 0;
      for (int j = 0; j < l.size; ++j) {
        const float te = err[l.offset + j];
        const int n = l.file_count[j];
        for (int i = n; i--;) {
          const int col = l.file_cols[c0 + i];
          err[src_index(l, col, kBias)] += te * l.weights(j, col);
        }
        c0 += n;
      }
      const Network::Layer& p = net_.layers_[li - 1];
      for (int j = 0; j < p.size; ++j) {
        const int g = p.offset + j;
        err[g] *= ActivationDerivative(p.activation[j], p.steepness[j], val[g], sum[g]);
      }
    }
    for (size_t li = 0; li < net_.layers_.size(); ++li) {
      Network::Layer& l = net_.layers_[li];
      size_t c0 = 0;
      for (int j = 0; j < l.size; ++j) {
        const int n = l.file_count[j];
        if (update) {
          const float te = err[l.offset + j] * lr;
          for (int i = 0; i < n; ++i) {
            const int col = l.file_cols[c0 + i];
            float& pd = prev_steps_[li](j, col);
            const float dw = te * val[src_index(l, col, kBias)] + mom * pd;
            l.weights(j, col) += dw;
            pd = dw;
          }
        } else {
          const float te = err[l.offset + j];
          for (int i = 0; i < n; ++i) {
            const int col = l.file_cols[c0 + i];
            slopes_[li](j, col) += te * val[src_index(l, col, kBias)];
          }
        }
        c0 += n;
      }
    }
  }
  const float count = static_cast<float>(rows * net_.num_outputs());
  stats.mse_fann = mse_value / count;  // fann_get_MSE: float division
  stats.mse = conventional / count;
  stats.bit_fail = bit_fail;
}

void Trainer::UpdateWeights(size_t num_data, double mse_fann) {
  const TrainerOptions& o = options_;
  // SARPROP's next_step is carried from one weight to the next, across
  // layers too, exactly as in fann_update_weights_sarprop.
  float sarprop_next_step = 0;
  for (size_t li = 0; li < net_.layers_.size(); ++li) {
    Network::Layer& l = net_.layers_[li];
    float* w = l.weights.data();
    float* g = slopes_[li].data();
    float* pg = prev_slopes_[li].data();
    float* ps = prev_steps_[li].data();
    float* m2 = moment2_[li].data();
    const Eigen::Index n = l.weights.size();
    switch (o.algorithm) {
      case Algorithm::kIncremental:
        break;
      case Algorithm::kBatch: {
        const float eps = o.learning_rate / static_cast<float>(num_data);
        for (Eigen::Index i = 0; i < n; ++i) w[i] += g[i] * eps;
        break;
      }
      case Algorithm::kRprop: {  // fann_update_weights_irpropm
        for (Eigen::Index i = 0; i < n; ++i) {
          const float prev_step = std::max(ps[i], 0.0001f);
          float slope = g[i];
          float next_step;
          if (pg[i] * slope >= 0.0f) {
            next_step = std::min(prev_step * o.rprop_increase_factor, o.rprop_delta_max);
          } else {
            next_step = std::max(prev_step * o.rprop_decrease_factor, o.rprop_delta_min);
            slope = 0;
          }
          if (slope < 0) {
            w[i] -= next_step;
            if (w[i] < -1500) w[i] = -1500;
          } else {
            w[i] += next_step;
            if (w[i] > 1500) w[i] = 1500;
          }
          ps[i] = next_step;
          pg[i] = slope;
        }
        break;
      }
      case Algorithm::kIrpropMinus:
      case Algorithm::kIrpropPlus: {
        const bool plus = o.algorithm == Algorithm::kIrpropPlus;
        const bool worse = mse_fann > prev_mse_;
        for (Eigen::Index i = 0; i < n; ++i) {
          float slope = g[i];
          const float prod = pg[i] * slope;
          float step = ps[i];
          if (prod > 0) {
            step = std::min(step * o.rprop_increase_factor, o.rprop_delta_max);
            m2[i] = slope > 0 ? step : -step;
            w[i] += m2[i];
          } else if (prod < 0) {
            step = std::max(step * o.rprop_decrease_factor, o.rprop_delta_min);
            if (plus && worse) w[i] -= m2[i];
            m2[i] = 0;
            slope = 0;
          } else {
            m2[i] = slope > 0 ? step : (slope < 0 ? -step : 0.0f);
            w[i] += m2[i];
          }
          w[i] = std::clamp(w[i], -1500.0f, 1500.0f);
          ps[i] = step;
          pg[i] = slope;
        }
        break;
      }
      case Algorithm::kQuickprop: {  // fann_update_weights_quickprop
        const float epsilon = o.learning_rate / static_cast<float>(num_data);
        const float decay = o.quickprop_decay, mu = o.quickprop_mu;
        const float shrink = static_cast<float>(mu / (1.0 + mu));
        for (Eigen::Index i = 0; i < n; ++i) {
          float wi = w[i];
          const float prev_step = ps[i];
          const float slope = g[i] + decay * wi;
          const float prev_slope = pg[i];
          float next_step = 0;
          if (prev_step > 0.001) {  // double comparison, as in FANN
            if (slope > 0.0f) next_step += epsilon * slope;
            if (slope > shrink * prev_slope) next_step += mu * prev_step;
            else next_step += prev_step * slope / (prev_slope - slope);
          } else if (prev_step < -0.001) {
            if (slope < 0.0f) next_step += epsilon * slope;
            if (slope < shrink * prev_slope) next_step += mu * prev_step;
            else next_step += prev_step * slope / (prev_slope - slope);
          } else {
            next_step += epsilon * slope;
          }
          ps[i] = next_step;
          wi += next_step;
          w[i] = std::clamp(wi, -1500.0f, 1500.0f);
          pg[i] = slope;
        }
        break;
      }
      case Algorithm::kSarprop: {  // fann_update_weights_sarprop
        const float mse = static_cast<float>(mse_fann);
        const float rmse = std::sqrt(mse);
        const float t = o.sarprop_temperature;
        const float ep = static_cast<float>(sarprop_epoch_);
        // fann_exp2(x) = exp(ln 2 * x) in double, rounded to float.
        auto exp2f = [](float x) {
          return static_cast<float>(std::exp(0.69314718055994530942 * x));
        };
        const float decay = exp2f(-t * ep + o.sarprop_weight_decay_shift);
        const float step_err = exp2f(-t * ep + o.sarprop_step_error_shift);
        for (Eigen::Index i = 0; i < n; ++i) {
          const float prev_step = std::max(ps[i], 0.000001f);
          float slope = -g[i] - w[i] * decay;
          const float same = pg[i] * slope;
          if (same > 0) {
            sarprop_next_step = std::min(prev_step * o.rprop_increase_factor, o.rprop_delta_max);
            if (slope < 0) w[i] += sarprop_next_step;
            else w[i] -= sarprop_next_step;
          } else if (same < 0) {
            if (prev_step < o.sarprop_step_error_threshold_factor * mse) {
              sarprop_next_step = prev_step * o.rprop_decrease_factor +
                          (o.sarprop_uniform ? o.sarprop_uniform()
                                             : static_cast<float>(UniformUnit(rng_))) *
                              rmse * step_err;
            } else {
              sarprop_next_step = std::max(prev_step * o.rprop_decrease_factor, 0.000001f);
            }
            slope = 0;
          } else {
            if (slope < 0) w[i] += prev_step;
            else w[i] -= prev_step;
          }
          ps[i] = sarprop_next_step;
          pg[i] = slope;
        }
        break;
      }
      case Algorithm::kAdam: {
        const double b1 = o.adam_beta1, b2 = o.adam_beta2;
        const double c1 = 1 - std::pow(b1, epoch_), c2 = 1 - std::pow(b2, epoch_);
        const float inv_n = 1.0f / static_cast<float>(num_data);
        for (Eigen::Index i = 0; i < n; ++i) {
          const float grad = -g[i] * inv_n;  // dE/dw (slopes are -dE/dw)
          pg[i] = static_cast<float>(b1 * pg[i] + (1 - b1) * grad);
          m2[i] = static_cast<float>(b2 * m2[i] + (1 - b2) * grad * grad);
          const double mhat = pg[i] / c1, vhat = m2[i] / c2;
          w[i] -= static_cast<float>(o.adam_learning_rate * mhat / (std::sqrt(vhat) + o.adam_epsilon));
        }
        break;
      }
    }
    slopes_[li].setZero();
    if (l.mask.size() > 0) l.weights.array() *= l.mask.array();
  }
  if (o.algorithm == Algorithm::kSarprop) ++sarprop_epoch_;
  prev_mse_ = mse_fann;
}

std::vector<MatrixRM> Trainer::Slopes(const TrainData& data) {
  CheckData(data);
  EpochStats stats;
  if (options_.fann_order) {
    FannExactEpoch(data, stats, /*update=*/false);
  } else {
    BatchGradient(data, stats);
  }
  std::vector<MatrixRM> out = slopes_;
  for (auto& s : slopes_) s.setZero();
  return out;
}

EpochStats Trainer::TrainEpoch(const TrainData& data) {
  CheckData(data);
  ++epoch_;
  EpochStats stats;
  stats.epoch = epoch_;
  if (options_.algorithm == Algorithm::kIncremental) {
    if (options_.fann_order) {
      FannExactEpoch(data, stats, /*update=*/true);
    } else {
      SampleGradient(data, stats);
    }
  } else {
    if (options_.fann_order) {
      FannExactEpoch(data, stats, /*update=*/false);
    } else {
      BatchGradient(data, stats);
    }
    UpdateWeights(data.size(), stats.mse_fann);
  }
  return stats;
}

TrainResult Trainer::Train(const TrainData& data, const TrainData* validation,
                           const Callback& callback) {
  TrainResult result;
  if (validation) {
    Require(validation->num_inputs == net_.num_inputs() &&
                validation->num_outputs == net_.num_outputs() && validation->size() > 0,
            "validation data does not match the network or is empty");
  }
  for (int e = 0; e < options_.max_epochs; ++e) {
    EpochStats s = TrainEpoch(data);
    double score = s.mse_fann;
    if (validation) {
      const TestResult t = Evaluate(net_, *validation, options_.bit_fail_limit);
      s.test_mse_fann = t.mse_fann;
      s.test_mse = t.mse;
      score = t.mse_fann;
    }
    result.curve.push_back(s);
    if (score < result.best_mse_fann) {
      result.best_mse_fann = score;
      result.best_epoch = s.epoch;
      if (validation) result.best_network = net_;
    }
    const bool reached = options_.stop_function == StopFunction::kMse
                             ? s.mse_fann <= options_.desired_error
                             : s.bit_fail <= static_cast<long>(options_.desired_error);
    if (callback && !callback(s)) {
      result.stopped_by_callback = true;
      break;
    }
    if (reached) {
      result.reached_desired_error = true;
      break;
    }
  }
  return result;
}

std::string Trainer::SaveState() const {
  std::ostringstream os;
  os.imbue(std::locale::classic());
  os << "annloc-trainer-state 1\n";
  os << "algorithm " << AlgorithmName(options_.algorithm) << '\n';
  os << "epoch " << epoch_ << '\n';
  os << "sarprop_epoch " << sarprop_epoch_ << '\n';
  char buf[40];
  std::snprintf(buf, sizeof buf, "%a", prev_mse_);
  os << "prev_mse " << buf << '\n';
  os << "shape";
  for (const auto& s : slopes_) os << ' ' << s.rows() << 'x' << s.cols();
  os << '\n';
  PutArray(os, "prev_slopes", prev_slopes_);
  PutArray(os, "prev_steps", prev_steps_);
  PutArray(os, "moment2", moment2_);
  os << "rng " << rng_ << '\n';
  return os.str();
}

void Trainer::LoadState(const std::string& state) {
  std::istringstream is(state);
  is.imbue(std::locale::classic());
  std::string line;
  auto next = [&](const std::string& key) -> std::istringstream {
    Require(static_cast<bool>(std::getline(is, line)), "trainer state: missing '" + key + "'");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    Require(line.rfind(key, 0) == 0 && (line.size() == key.size() || line[key.size()] == ' '),
            "trainer state: expected '" + key + "', got '" + line.substr(0, 40) + "'");
    std::istringstream ls(line.substr(key.size()));
    ls.imbue(std::locale::classic());
    return ls;
  };
  {
    Require(static_cast<bool>(std::getline(is, line)) &&
                line.rfind("annloc-trainer-state 1", 0) == 0,
            "trainer state: bad header");
  }
  std::string algo;
  next("algorithm") >> algo;
  Require(algo == AlgorithmName(options_.algorithm),
          "trainer state: saved for algorithm '" + algo + "', trainer uses '" +
              std::string(AlgorithmName(options_.algorithm)) + "'");
  int epoch = 0, sep = 0;
  Require(static_cast<bool>(next("epoch") >> epoch) && epoch >= 0, "trainer state: bad epoch");
  Require(static_cast<bool>(next("sarprop_epoch") >> sep) && sep >= 0,
          "trainer state: bad sarprop_epoch");
  std::string pm;
  next("prev_mse") >> pm;
  const double prev_mse = std::strtod(pm.c_str(), nullptr);
  {
    auto ls = next("shape");
    std::string expect, got;
    for (const auto& s : slopes_) {
      expect += std::to_string(s.rows()) + "x" + std::to_string(s.cols()) + " ";
    }
    std::string tok;
    while (ls >> tok) got += tok + " ";
    Require(expect == got, "trainer state: network shape " + got + "does not match " + expect);
  }
  auto read = [&](const char* key, std::vector<MatrixRM>& dst) {
    auto ls = next(key);
    std::vector<MatrixRM> tmp = dst;
    std::string tok;
    for (auto& m : tmp) {
      for (Eigen::Index i = 0; i < m.size(); ++i) {
        Require(static_cast<bool>(ls >> tok), std::string("trainer state: short ") + key);
        char* end = nullptr;
        const double v = std::strtod(tok.c_str(), &end);
        Require(end && *end == 0 && std::isfinite(v),
                std::string("trainer state: bad number in ") + key);
        m.data()[i] = static_cast<float>(v);
      }
    }
    Require(!(ls >> tok), std::string("trainer state: too many values in ") + key);
    return tmp;
  };
  auto ps = read("prev_slopes", prev_slopes_);
  auto st = read("prev_steps", prev_steps_);
  auto m2 = read("moment2", moment2_);
  Rng rng;
  Require(static_cast<bool>(next("rng") >> rng), "trainer state: bad rng");
  prev_slopes_ = std::move(ps);
  prev_steps_ = std::move(st);
  moment2_ = std::move(m2);
  epoch_ = epoch;
  sarprop_epoch_ = sep;
  prev_mse_ = prev_mse;
  rng_ = rng;
}

TestResult Evaluate(const Network& net, const TrainData& data, float bit_fail_limit) {
  Require(data.num_inputs == net.num_inputs() && data.num_outputs == net.num_outputs(),
          "test data has " + std::to_string(data.num_inputs) + " inputs and " +
              std::to_string(data.num_outputs) + " outputs, the network " +
              std::to_string(net.num_inputs()) + " and " + std::to_string(net.num_outputs()));
  TestResult r;
  const size_t rows = data.size();
  if (rows == 0) return r;
  const int nout = net.num_outputs();
  std::vector<float> out(rows * nout);
  net.RunBatch(data.inputs, rows, out);
  const auto& last = net.layers().back();
  for (size_t i = 0; i < rows; ++i) {
    for (int c = 0; c < nout; ++c) {
      const float diff = data.outputs[i * nout + c] - out[i * nout + c];
      const float d = IsFannSymmetric(last.activation[c]) ? diff / 2.0f : diff;
      r.mse += static_cast<double>(diff) * diff;
      r.mse_fann += static_cast<double>(d) * d;
      if (std::fabs(d) >= bit_fail_limit) ++r.bit_fail;
    }
  }
  r.mse /= static_cast<double>(rows) * nout;
  r.mse_fann /= static_cast<double>(rows) * nout;
  return r;
}

}  // namespace annloc::nn
