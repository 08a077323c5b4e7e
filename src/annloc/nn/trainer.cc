#include "annloc/nn/trainer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <locale>
#include <sstream>
#include <thread>
#include <type_traits>

#include "annloc/common/error.h"
#include "annloc/common/parallel.h"
#include "annloc/nn/kernels.h"

namespace annloc::nn {
namespace {

// Samples per blocked matrix product: a block's inputs (256 x 360 floats,
// 360 KB) and values stay in L2 between the forward and backward products.
constexpr int kBlockRows = 256;
// Multiply-adds per epoch that make a second thread worth its start and
// join (about 0.2 ms of one core's work): the least work of a chunk.
constexpr double kMinThreadWork = 1 << 21;
// The most chunks a batch gradient is split into (so at most this many
// threads share one): each chunk keeps its own copy of the slopes.
constexpr size_t kMaxChunks = 16;

constexpr std::array<std::string_view, kNumAlgorithms> kAlgoNames = {
    "incremental", "batch", "rprop", "quickprop", "sarprop", "irprop-", "irprop+", "adam"};

constexpr std::array<Algorithm, kNumAlgorithms> kAllAlgos = [] {
  std::array<Algorithm, kNumAlgorithms> a{};
  for (int i = 0; i < kNumAlgorithms; ++i) a[i] = static_cast<Algorithm>(i);
  return a;
}();

// FANN writes some constants as (fann_type) of a double literal; in the float
// build those are exactly the float literals the float code used before.
static_assert(static_cast<float>(0.0001) == 0.0001f);
static_assert(static_cast<float>(0.000001) == 0.000001f);
static_assert(static_cast<float>(-.9999999) == -.9999999f);

template <typename T>
using MatrixCM = kernels::MatrixCM<T>;
template <typename T>
using BlockRef = kernels::BlockRef<T>;

// FANN's TANH error function (fann_compute_MSE), in double as FANN does.
template <typename T>
inline T TanhError(T d) {
  if (d < -.9999999) return T(-17);
  if (d > .9999999) return T(17);
  return static_cast<T>(std::log((1.0 + d) / (1.0 - d)));
}

// e *= f'(y, u) (fann_activation_derived) on a block's column-major values
// y, sums u and errors e: whole packets for the sigmoid and linear families,
// over the whole block at once if it is contiguous and the layer uniform,
// else column by column.
template <typename T, typename EA, typename YA>
bool MultiplyDerivativeVectorised(Activation a, T s, EA&& ec, const YA& yc) {
  switch (a) {
    case Activation::kSigmoidSymmetric:
    case Activation::kSigmoidSymmetricStepwise:
      ec *= s * (T(1) - yc.cwiseMax(T(-0.98f)).cwiseMin(T(0.98f)).square());
      return true;
    case Activation::kSigmoid:
    case Activation::kSigmoidStepwise: {
      const auto v = yc.cwiseMax(T(0.01f)).cwiseMin(T(0.99f));
      ec *= T(2) * s * v * (T(1) - v);
      return true;
    }
    case Activation::kLinear:
    case Activation::kLinearPiece:
    case Activation::kLinearPieceSymmetric:
      ec *= s;
      return true;
    case Activation::kSoftmax:
      return true;
    default:
      return false;
  }
}

template <typename T, typename Layer, typename Y, typename U, typename E>
void MultiplyDerivative(const Layer& l, const Y& y, const U& u, E e) {
  using Array = Eigen::Array<T, Eigen::Dynamic, 1>;
  const Eigen::Index n = e.rows();
  if (l.uniform && e.outerStride() == n && y.outerStride() == n) {
    Eigen::Map<Array> ef(e.data(), n * l.size);
    const Eigen::Map<const Array> yf(y.data(), n * l.size);
    if (MultiplyDerivativeVectorised<T>(l.activation[0], l.steepness[0], ef, yf)) return;
  }
  for (int j = 0; j < l.size; ++j) {
    const T s = l.steepness[j];
    const Activation a = l.activation[j];
    auto ec = e.col(j).array();
    const auto yc = y.col(j).array();
    if (MultiplyDerivativeVectorised<T>(a, s, ec, yc)) continue;
    for (Eigen::Index r = 0; r < n; ++r) ec(r) *= ActivationDerivative(a, s, yc(r), u(r, j));
  }
}

// The same on sample-major blocks (n rows of 'ld' values, the layer's size
// first): whole rows for uniform vectorised functions (the padding of e is 0
// and stays 0), else the layer's columns.
template <typename T, typename Layer>
void MultiplyDerivativeRows(const Layer& l, const T* y, const T* u, T* e, int ld, Eigen::Index n) {
  using Array = Eigen::Array<T, Eigen::Dynamic, 1>;
  if (l.uniform) {
    Eigen::Map<Array> ef(e, n * ld);
    const Eigen::Map<const Array> yf(y, n * ld);
    if (MultiplyDerivativeVectorised<T>(l.activation[0], l.steepness[0], ef, yf)) return;
  }
  for (Eigen::Index r = 0; r < n; ++r) {
    for (int j = 0; j < l.size; ++j) {
      const size_t i = static_cast<size_t>(r) * ld + j;
      e[i] *= ActivationDerivative(l.activation[j], l.steepness[j], y[i], u ? u[i] : T(0));
    }
  }
}

template <typename T>
void PutArray(std::ostream& os, const char* name, const std::vector<MatrixRMT<T>>& m) {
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
  Require(learning_momentum >= 0 && learning_momentum < 1, "learning_momentum: must be in [0, 1)");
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
  Require(batch_size >= 0, "batch_size: must be >= 0");
  Require(batch_size == 0 || algorithm == Algorithm::kAdam,
          "batch_size: mini-batches need algorithm adam");
  Require(batch_size == 0 || !fann_order, "batch_size: not available in FANN-exact mode");
  Require(threads >= 1 && threads <= 256, "threads: must be in [1, 256]");
}

TrainerOptions TrainerOptions::FromFannParams(const FannParams& p) {
  TrainerOptions o;
  if (p.training_algorithm >= 0 && p.training_algorithm <= 4) {
    o.algorithm = static_cast<Algorithm>(p.training_algorithm);
  }
  o.error_function = p.train_error_function == 0 ? ErrorFunction::kLinear : ErrorFunction::kTanh;
  o.stop_function = p.train_stop_function == 1 ? StopFunction::kBit : StopFunction::kMse;
  o.bit_fail_limit = static_cast<float>(p.bit_fail_limit);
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

// Per-thread buffers, allocated once: the values, sums and deltas of the
// non-input neurons for a block of samples (column-major, kernels.h).
template <typename T>
struct BasicTrainer<T>::Workspace {
  using Buffer = std::vector<T, Eigen::aligned_allocator<T>>;
  // Incremental training (BlockPass): one sample, column-major.
  MatrixCM<T> values, sums, deltas;
  // Batch training (PackedBlockPass): per layer, sample-major values, sums
  // (layers whose derivative needs them) and deltas for a block.
  std::vector<Buffer> vals, sums_p, dels;
  std::vector<const T*> val_ptrs;
  std::vector<int> strides;
  std::vector<kernels::SourceRun<T>> runs;
  Eigen::ArrayXd err_scratch;  // rows x outputs, the TANH error in double
  double mse_fann = 0, mse = 0;
  long bit_fail = 0;
};

// One chunk of a batch gradient's rows: its slopes per layer in the packed
// weights' layout and its error sums, added up over its blocks in order.
template <typename T>
struct BasicTrainer<T>::ChunkSums {
  std::vector<typename Workspace::Buffer> pslopes;
  double mse_fann = 0, mse = 0;
  long bit_fail = 0;
};

template <typename T>
BasicTrainer<T>::BasicTrainer(Net net, TrainerOptions options)
    : net_(std::move(net)), options_(options), rng_(options.seed) {
  options_.Validate();
  Require(!net_.layers_.empty(), "trainer: empty network");
  for (const auto& l : net_.layers_) {
    for (Activation a : l.activation) {
      Require(IsTrainable(a),
              "trainer: activation " + std::string(ActivationName(a)) + " cannot be trained");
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
    slopes_.push_back(Matrix::Zero(r, c));
    prev_slopes_.push_back(Matrix::Zero(r, c));
    // fann_clear_train_arrays: delta_zero for RPROP, 0 otherwise.
    prev_steps_.push_back(rprop_like ? Matrix::Constant(r, c, T(options_.rprop_delta_zero))
                                     : Matrix::Zero(r, c));
    moment2_.push_back(Matrix::Zero(r, c));
    if (options_.algorithm == Algorithm::kSarprop)
      sarprop_kind_.resize(std::max<size_t>(sarprop_kind_.size(), static_cast<size_t>(r * c)));
  }
  for (Activation a : out_activations()) halve_.push_back(IsFannSymmetric(a) ? T(0.5) : T(1));
  workspaces_.resize(options_.threads);
  const bool incremental = options_.algorithm == Algorithm::kIncremental;
  const int rows = incremental ? 1 : kBlockRows;
  const int values = net_.total_values_ - net_.num_inputs_;
  if (!net_.packed_current_) net_.Pack();
  const size_t nl = net_.layers_.size();
  for (int t = 0; t < options_.threads; ++t) {
    Workspace& w = workspaces_[t];
    w.err_scratch = Eigen::ArrayXd::Zero(static_cast<Eigen::Index>(rows) * net_.num_outputs());
    if (incremental) {
      w.values = MatrixCM<T>::Zero(rows, values);
      w.sums = MatrixCM<T>::Zero(rows, values);
      w.deltas = MatrixCM<T>::Zero(rows, values);
      continue;
    }
    w.vals.resize(nl);
    w.sums_p.resize(nl);
    w.dels.resize(nl);
    for (size_t li = 0; li < nl; ++li) {
      const auto& l = net_.layers_[li];
      const int stride = net_.packed_[li].stride;
      w.vals[li].assign(static_cast<size_t>(rows) * stride, T(0));
      if (kernels::LayerNeedsSum(l)) w.sums_p[li].assign(static_cast<size_t>(rows) * stride, T(0));
      w.dels[li].assign(static_cast<size_t>(rows) * stride, T(0));
      w.val_ptrs.push_back(w.vals[li].data());
      w.strides.push_back(stride);
    }
    w.runs.resize(nl + 1);
  }
  if (options_.threads > 1 && !options_.fann_order &&
      options_.algorithm != Algorithm::kIncremental) {
    pool_ = std::make_unique<ThreadPool>(options_.threads);
  }
}

template <typename T>
BasicTrainer<T>::~BasicTrainer() = default;
template <typename T>
BasicTrainer<T>::BasicTrainer(BasicTrainer&&) noexcept = default;
template <typename T>
BasicTrainer<T>& BasicTrainer<T>::operator=(BasicTrainer&&) noexcept = default;

template <typename T>
void BasicTrainer<T>::CheckData(const Data& data) const {
  Require(data.num_inputs == net_.num_inputs() && data.num_outputs == net_.num_outputs(),
          "training data has " + std::to_string(data.num_inputs) + " inputs and " +
              std::to_string(data.num_outputs) + " outputs, the network " +
              std::to_string(net_.num_inputs()) + " and " + std::to_string(net_.num_outputs()));
  Require(data.size() > 0, "training data is empty");
}

// Incremental training's forward + backward over one sample (r1 = r0 + 1),
// column-major (kernels::ForwardLayer): assigns
// the slopes to 'slopes' (kAssign) or adds apply_rate times them straight
// to the weights (kApply: incremental training without momentum), and adds
// the errors to the workspace.
template <typename T>
void BasicTrainer<T>::BlockPass(const Data& data, size_t r0, size_t r1, Workspace& w,
                                std::vector<Matrix>& slopes, SlopeUse use, T apply_rate) {
  const int nin = net_.num_inputs_;
  const auto& layers = net_.layers_;
  const auto& out = layers.back();
  const int nout = out.size;
  const int out_col = out.offset - nin;
  const bool softmax = out.activation[0] == Activation::kSoftmax;
  const bool tanh_error = !softmax && options_.error_function == ErrorFunction::kTanh;
  const bool shortcut = net_.topology_ == Topology::kShortcut;
  const T bit_fail_limit = static_cast<T>(options_.bit_fail_limit);
  for (size_t b0 = r0; b0 < r1; b0 += w.values.rows()) {
    const Eigen::Index n = static_cast<Eigen::Index>(std::min<size_t>(w.values.rows(), r1 - b0));
    const kernels::ConstRowMap<T> x(data.inputs.data() + b0 * nin, n, nin);
    const kernels::ConstRowMap<T> t(data.outputs.data() + b0 * nout, n, nout);
    BlockRef<T> v(w.values.topRows(n)), u(w.sums.topRows(n)), d(w.deltas.topRows(n));
    for (const auto& l : layers) kernels::ForwardLayer<T>(l, nin, x, v, &u);
    // Output error (fann_compute_MSE).
    const auto y = v.middleCols(out_col, nout);
    auto e = d.middleCols(out_col, nout);
    e = t - y;
    w.mse += e.squaredNorm();
    for (int c = 0; c < nout; ++c) {
      if (halve_[c] != T(1)) e.col(c) *= halve_[c];
    }
    w.mse_fann += e.squaredNorm();
    w.bit_fail += (e.array().abs() >= bit_fail_limit).count();
    if (tanh_error) {
      // FANN's TANH error function, vectorised; in double like FANN (a float
      // log changes RPROP's sign decisions enough to drift from libfann).
      auto ea = e.array();
      Eigen::Map<Eigen::ArrayXXd> dd(w.err_scratch.data(), n, nout);
      dd = ea.template cast<double>();
      dd = ((1.0 + dd) / (1.0 - dd)).log();
      ea = (ea < T(-.9999999))
               .select(T(-17), (ea > T(.9999999)).select(T(17), dd.template cast<T>()));
    }
    MultiplyDerivative<T>(out, y, u.middleCols(out_col, nout), e);
    // Backward, last layer first: a layer's deltas are complete (and get its
    // derivative) once every later layer has added its share.
    const int hidden_values = out_col;
    if (shortcut && hidden_values > 0) d.leftCols(hidden_values).setZero();
    for (size_t li = layers.size(); li-- > 0;) {
      auto& l = net_.layers_[li];
      const int col = l.offset - nin;
      auto dl = d.middleCols(col, l.size);
      if (li + 1 < layers.size()) {
        MultiplyDerivative<T>(l, v.middleCols(col, l.size), u.middleCols(col, l.size), dl);
      }
      const kernels::Sources src = kernels::SourcesOf(l, nin);
      // Deltas of the earlier layers (inputs need none), with this layer's
      // weights before any update (FANN backpropagates before updating).
      if (src.hidden > 0) {
        auto dh = d.middleCols(src.hidden_offset, src.hidden);
        const auto wh = l.weights.middleCols(src.inputs, src.hidden);
        if (shortcut) {
          dh.noalias() += dl * wh;
        } else {
          dh.noalias() = dl * wh;  // the only layer fed by it
        }
      }
      // Slopes dl^T [inputs | values] and the bias column, into the
      // accumulators or (kApply) rate * them straight into the weights.
      Matrix& s = use == SlopeUse::kApply ? l.weights : slopes[li];
      const bool add = use != SlopeUse::kAssign;
      const T rate = use == SlopeUse::kApply ? apply_rate : T(1);
      auto product = [&](auto&& dst, const auto& from) {
        if (n == 1) {  // one sample: an outer product, row by row
          for (int i = 0; i < l.size; ++i) {
            const T a = rate * dl(0, i);
            if (add) {
              dst.row(i) += a * from.row(0);
            } else {
              dst.row(i) = a * from.row(0);
            }
          }
        } else if (add) {
          dst.noalias() += dl.transpose() * from;
        } else {
          dst.noalias() = dl.transpose() * from;
        }
      };
      if (src.inputs > 0) product(s.leftCols(src.inputs), x.middleCols(l.src_offset, src.inputs));
      if (src.hidden > 0) {
        product(s.middleCols(src.inputs, src.hidden), v.middleCols(src.hidden_offset, src.hidden));
      }
      if (n == 1) {
        if (add) {
          s.col(l.src_count) += rate * dl.row(0).transpose();
        } else {
          s.col(l.src_count) = dl.row(0).transpose();
        }
      } else if (add) {
        s.col(l.src_count) += dl.colwise().sum().transpose();
      } else {
        s.col(l.src_count) = dl.colwise().sum().transpose();
      }
      if (use == SlopeUse::kApply && l.mask.size() > 0) l.weights.array() *= l.mask.array();
    }
  }
}

// The batch trainers' pass over rows [r0, r1), in blocks of kBlockRows, in
// the packed layout (kernels.h): per layer and block one PackedForward
// (inputs x W^T, bias included) and one PackedSlopes (deltas^T x sources,
// into the workspace's packed slopes), the activation and derivative passes
// over whole rows, and a small product for the deltas of earlier layers.
template <typename T>
void BasicTrainer<T>::PackedBlockPass(const Data& data, size_t r0, size_t r1, Workspace& w,
                                      ChunkSums& acc) {
  using MapRM = Eigen::Map<Matrix, 0, Eigen::OuterStride<>>;
  using ConstMapRM = Eigen::Map<const Matrix, 0, Eigen::OuterStride<>>;
  const int nin = net_.num_inputs_;
  const auto& layers = net_.layers_;
  const size_t nl = layers.size();
  const auto& out = layers.back();
  const int nout = out.size;
  const int ldo = w.strides[nl - 1];
  const bool softmax = out.activation[0] == Activation::kSoftmax;
  const bool tanh_error = !softmax && options_.error_function == ErrorFunction::kTanh;
  const bool shortcut = net_.topology_ == Topology::kShortcut;
  const double bit_fail_limit = options_.bit_fail_limit;
  for (size_t b0 = r0; b0 < r1; b0 += kBlockRows) {
    const int n = static_cast<int>(std::min<size_t>(kBlockRows, r1 - b0));
    const T* x = data.inputs.data() + b0 * nin;
    const T* t = data.outputs.data() + b0 * nout;
    for (size_t li = 0; li < nl; ++li) {
      const auto& l = layers[li];
      const auto& p = net_.packed_[li];
      const int nr = kernels::LayerRuns(layers, li, nin, x, w.val_ptrs.data(), w.strides.data(),
                                        w.runs.data());
      kernels::PackedForward(w.runs.data(), nr, p.w.data(), p.width, p.stride, l.src_count, n,
                             w.vals[li].data(), p.stride);
      kernels::ActivateRows(l, w.vals[li].data(), p.stride, n,
                            w.sums_p[li].empty() ? nullptr : w.sums_p[li].data());
    }
    // Output error (fann_compute_MSE); the padding of e stays 0.
    const T* y = w.vals[nl - 1].data();
    T* e = w.dels[nl - 1].data();
    for (int r = 0; r < n; ++r) {
      for (int c = 0; c < nout; ++c) {
        const size_t i = static_cast<size_t>(r) * ldo + c;
        T diff = t[static_cast<size_t>(r) * nout + c] - y[i];
        acc.mse += static_cast<double>(diff) * diff;
        diff *= halve_[c];
        acc.mse_fann += static_cast<double>(diff) * diff;
        if (std::fabs(diff) >= bit_fail_limit) ++acc.bit_fail;
        e[i] = diff;
      }
    }
    if (tanh_error) {
      // FANN's TANH error function, vectorised; in double like FANN (a float
      // log changes RPROP's sign decisions enough to drift from libfann).
      Eigen::Map<Eigen::ArrayXd> dd(w.err_scratch.data(), static_cast<Eigen::Index>(n) * nout);
      for (int r = 0; r < n; ++r) {
        for (int c = 0; c < nout; ++c) dd[r * nout + c] = e[static_cast<size_t>(r) * ldo + c];
      }
      dd = ((1.0 + dd) / (1.0 - dd)).log();  // vectorised; |d| ~ 1 fixed below
      for (int r = 0; r < n; ++r) {
        for (int c = 0; c < nout; ++c) {
          T& ei = e[static_cast<size_t>(r) * ldo + c];
          ei = ei < -.9999999 ? T(-17) : (ei > .9999999 ? T(17) : static_cast<T>(dd[r * nout + c]));
        }
      }
    }
    MultiplyDerivativeRows(out, y, w.sums_p[nl - 1].empty() ? nullptr : w.sums_p[nl - 1].data(), e,
                           ldo, n);
    // Backward, last layer first: a layer's deltas are complete (and get its
    // derivative) once every later layer has added its share.
    if (shortcut) {
      for (size_t li = 0; li + 1 < nl; ++li) std::fill(w.dels[li].begin(), w.dels[li].end(), T(0));
    }
    for (size_t li = nl; li-- > 0;) {
      const auto& l = layers[li];
      const auto& p = net_.packed_[li];
      T* dl = w.dels[li].data();
      if (li + 1 < nl) {
        MultiplyDerivativeRows(l, w.vals[li].data(),
                               w.sums_p[li].empty() ? nullptr : w.sums_p[li].data(), dl, p.stride,
                               n);
      }
      // Deltas of the earlier (non-input) layers this one reads.
      const ConstMapRM dmat(dl, n, l.size, Eigen::OuterStride<>(p.stride));
      for (size_t m = 0; m < li; ++m) {
        const auto& lm = layers[m];
        const int col = lm.offset - l.src_offset;
        if (col < 0 || col + lm.size > l.src_count) continue;
        MapRM dm(w.dels[m].data(), n, lm.size, Eigen::OuterStride<>(w.strides[m]));
        const auto wm = l.weights.middleCols(col, lm.size);
        if (l.size <= 16) {  // few neurons: row updates beat GEMM's packing
          for (int r = 0; r < n; ++r) {
            auto dr = dm.row(r);
            if (!shortcut) dr.setZero();
            for (int k = 0; k < l.size; ++k) dr.noalias() += dmat(r, k) * wm.row(k);
          }
        } else if (shortcut) {
          dm.noalias() += dmat * wm;
        } else {
          dm.noalias() = dmat * wm;
        }
      }
      const int nr = kernels::LayerRuns(layers, li, nin, x, w.val_ptrs.data(), w.strides.data(),
                                        w.runs.data());
      kernels::PackedSlopes(w.runs.data(), nr, dl, p.stride, p.width, p.stride, l.src_count, n,
                            acc.pslopes[li].data());
    }
  }
}

// The rows are split into chunks of whole blocks by the data and network
// sizes alone; each chunk sums its blocks in order into its own slopes and
// errors, and the chunks are added in order. Threads take whole chunks, so
// the result is the same, bit for bit, whatever the thread count.
template <typename T>
void BasicTrainer<T>::BatchGradient(const Data& data, EpochStats& stats) {
  const size_t rows = data.size();
  const size_t blocks = (rows + kBlockRows - 1) / kBlockRows;
  const double work = static_cast<double>(rows) * static_cast<double>(net_.num_connections());
  const size_t chunks = std::max<size_t>(
      1, std::min({blocks, kMaxChunks, static_cast<size_t>(work / kMinThreadWork)}));
  const int threads = static_cast<int>(std::min(static_cast<size_t>(options_.threads), chunks));
  if (!net_.packed_current_) net_.Pack();
  const size_t nl = net_.layers_.size();
  if (chunk_sums_.size() < chunks) {
    chunk_sums_.resize(chunks);
    for (auto& cs : chunk_sums_) {
      cs.pslopes.resize(nl);
      for (size_t li = 0; li < nl; ++li) {
        cs.pslopes[li].resize(static_cast<size_t>(net_.layers_[li].src_count + 1) *
                              net_.packed_[li].stride);
      }
    }
  }
  for (size_t c = 0; c < chunks; ++c) {
    ChunkSums& cs = chunk_sums_[c];
    cs.mse_fann = cs.mse = 0;
    cs.bit_fail = 0;
    for (auto& g : cs.pslopes) std::fill(g.begin(), g.end(), T(0));
  }
  auto run = [&](int t) {
    // Contiguous chunks per thread; contiguous blocks per chunk.
    const size_t c0 = chunks * t / threads, c1 = chunks * (t + 1) / threads;
    for (size_t c = c0; c < c1; ++c) {
      const size_t b0 = blocks * c / chunks, b1 = blocks * (c + 1) / chunks;
      const size_t r0 = b0 * kBlockRows, r1 = std::min(rows, b1 * kBlockRows);
      PackedBlockPass(data, r0, r1, workspaces_[t], chunk_sums_[c]);
    }
  };
  if (threads <= 1 || !pool_) {
    for (int t = 0; t < threads; ++t) run(t);
  } else {
    pool_->Run(threads, run);
  }
  double mf = 0, m = 0;
  long bf = 0;
  for (size_t c = 0; c < chunks; ++c) {
    mf += chunk_sums_[c].mse_fann;
    m += chunk_sums_[c].mse;
    bf += chunk_sums_[c].bit_fail;
  }
  // Sum the chunks' packed slopes and store them in the weights' layout.
  for (size_t li = 0; li < nl; ++li) {
    auto& g = chunk_sums_[0].pslopes[li];
    for (size_t c = 1; c < chunks; ++c) {
      const auto& gc = chunk_sums_[c].pslopes[li];
      for (size_t i = 0; i < g.size(); ++i) g[i] += gc[i];
    }
    const int stride = net_.packed_[li].stride;
    Matrix& s = slopes_[li];
    for (Eigen::Index c = 0; c < s.cols(); ++c) {
      const T* row = g.data() + static_cast<size_t>(c) * stride;
      for (Eigen::Index j = 0; j < s.rows(); ++j) s(j, c) = row[j];
    }
  }
  const double count = static_cast<double>(rows) * net_.num_outputs();
  stats.mse_fann = mf / count;
  stats.mse = m / count;
  stats.bit_fail = bf;
}

template <typename T>
void BasicTrainer<T>::MiniBatchEpoch(const Data& data, EpochStats& stats) {
  const size_t rows = data.size(), bs = static_cast<size_t>(options_.batch_size);
  const int nin = data.num_inputs, nout = data.num_outputs;
  order_.resize(rows);
  for (size_t i = 0; i < rows; ++i) order_[i] = static_cast<uint32_t>(i);
  for (size_t i = rows; i > 1; --i) std::swap(order_[i - 1], order_[UniformIndex(rng_, i)]);
  batch_.num_inputs = nin;
  batch_.num_outputs = nout;
  double mse_fann = 0, mse = 0;
  long bit_fail = 0;
  for (size_t b0 = 0; b0 < rows; b0 += bs) {
    const size_t n = std::min(bs, rows - b0);
    batch_.inputs.resize(n * nin);
    batch_.outputs.resize(n * nout);
    for (size_t k = 0; k < n; ++k) {
      const size_t i = order_[b0 + k];
      std::copy_n(data.inputs.data() + i * nin, nin, batch_.inputs.data() + k * nin);
      std::copy_n(data.outputs.data() + i * nout, nout, batch_.outputs.data() + k * nout);
    }
    EpochStats b;
    BatchGradient(batch_, b);
    mse_fann += b.mse_fann * static_cast<double>(n);
    mse += b.mse * static_cast<double>(n);
    bit_fail += b.bit_fail;
    UpdateWeights(n, b.mse_fann);
    net_.Pack();  // the next batch's forward pass reads the packed weights
  }
  stats.mse_fann = mse_fann / static_cast<double>(rows);
  stats.mse = mse / static_cast<double>(rows);
  stats.bit_fail = bit_fail;
}

// Incremental training (fann_train per sample): forward, backward, and a
// weight update after every sample, with Eigen kernels.
template <typename T>
void BasicTrainer<T>::SampleGradient(const Data& data, EpochStats& stats) {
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
  const T lr = options_.learning_rate, mom = options_.learning_momentum;
  for (size_t k = 0; k < rows; ++k) {
    const size_t i = order_[k];
    // fann_update_weights: delta_w = lr * delta * y_prev + momentum * prev.
    if (mom == 0) {
      BlockPass(data, i, i + 1, w, slopes_, SlopeUse::kApply, lr);
      continue;
    }
    BlockPass(data, i, i + 1, w, slopes_, SlopeUse::kAssign);
    for (size_t li = 0; li < net_.layers_.size(); ++li) {
      auto& l = net_.layers_[li];
      prev_steps_[li] = lr * slopes_[li] + mom * prev_steps_[li];
      if (l.mask.size() > 0) prev_steps_[li].array() *= l.mask.array();
      l.weights += prev_steps_[li];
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
template <typename T>
void BasicTrainer<T>::FannExactEpoch(const Data& data, EpochStats& stats, bool update) {
  const size_t rows = data.size();
  order_.resize(rows);
  for (size_t i = 0; i < rows; ++i) order_[i] = static_cast<uint32_t>(i);
  if (options_.shuffle) {
    for (size_t i = rows; i > 1; --i) std::swap(order_[i - 1], order_[UniformIndex(rng_, i)]);
  }
  const int nin = net_.num_inputs_;
  std::vector<T>& val = exact_values_;
  std::vector<T>& sum = exact_sums_;
  std::vector<T>& err = exact_errors_;
  val.assign(net_.total_values_ + 1, T(0));
  sum.assign(net_.total_values_, T(0));
  err.assign(net_.total_values_ + 1, T(0));
  const int kBias = net_.total_values_;  // index of the constant 1
  val[kBias] = T(1);
  auto src_index = [](const typename Net::Layer& l, int col, int bias) {
    return col == l.src_count ? bias : l.src_offset + col;
  };
  float mse_value = 0;  // a float in both FANN builds
  double conventional = 0;
  long bit_fail = 0;
  const float lr = options_.learning_rate, mom = options_.learning_momentum;
  for (size_t k = 0; k < rows; ++k) {
    const size_t r = order_[k];
    const T* x = data.inputs.data() + r * nin;
    const T* t = data.outputs.data() + r * data.num_outputs;
    std::copy(x, x + nin, val.begin());
    for (auto& l : net_.layers_) {
      size_t c0 = 0;
      for (int j = 0; j < l.size; ++j) {
        const int n = l.file_count[j];
        const int* cols = l.file_cols.data() + c0;
        const T* wrow = &l.weights(j, 0);
        auto term = [&](int i) { return wrow[cols[i]] * val[src_index(l, cols[i], kBias)]; };
        T acc = 0;
        int i = n & 3;
        switch (i) {
          case 3:
            acc += term(2);
            [[fallthrough]];
          case 2:
            acc += term(1);
            [[fallthrough]];
          case 1:
            acc += term(0);
            [[fallthrough]];
          default:
            break;
        }
        for (; i != n; i += 4) acc += term(i) + term(i + 1) + term(i + 2) + term(i + 3);
        const T s = l.steepness[j];
        acc = s * acc;
        const T max_sum = 150 / s;
        if (acc > max_sum)
          acc = max_sum;
        else if (acc < -max_sum)
          acc = -max_sum;
        sum[l.offset + j] = acc;
        val[l.offset + j] = ActivationValue(l.activation[j], acc);
        c0 += n;
      }
    }
    std::fill(err.begin(), err.end(), T(0));
    const auto& out = net_.layers_.back();
    for (int j = 0; j < out.size; ++j) {
      const int g = out.offset + j;
      T diff = t[j] - val[g];
      conventional += static_cast<double>(diff) * diff;
      if (IsFannSymmetric(out.activation[j])) diff /= T(2);
      mse_value += static_cast<float>(diff * diff);
      if (std::fabs(diff) >= options_.bit_fail_limit) ++bit_fail;
      if (options_.error_function == ErrorFunction::kTanh &&
          out.activation[j] != Activation::kSoftmax) {
        diff = TanhError(diff);
      }
      err[g] = ActivationDerivative(out.activation[j], out.steepness[j], val[g], sum[g]) * diff;
    }
    for (size_t li = net_.layers_.size(); li-- > 1;) {
      const auto& l = net_.layers_[li];
      size_t c0 = 0;
      for (int j = 0; j < l.size; ++j) {
        const T te = err[l.offset + j];
        const int n = l.file_count[j];
        for (int i = n; i--;) {
          const int col = l.file_cols[c0 + i];
          err[src_index(l, col, kBias)] += te * l.weights(j, col);
        }
        c0 += n;
      }
      const auto& p = net_.layers_[li - 1];
      for (int j = 0; j < p.size; ++j) {
        const int g = p.offset + j;
        err[g] *= ActivationDerivative(p.activation[j], p.steepness[j], val[g], sum[g]);
      }
    }
    for (size_t li = 0; li < net_.layers_.size(); ++li) {
      auto& l = net_.layers_[li];
      size_t c0 = 0;
      for (int j = 0; j < l.size; ++j) {
        const int n = l.file_count[j];
        if (update) {
          const T te = err[l.offset + j] * lr;
          for (int i = 0; i < n; ++i) {
            const int col = l.file_cols[c0 + i];
            T& pd = prev_steps_[li](j, col);
            const T dw = te * val[src_index(l, col, kBias)] + mom * pd;
            l.weights(j, col) += dw;
            pd = dw;
          }
        } else {
          const T te = err[l.offset + j];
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

template <typename T>
void BasicTrainer<T>::UpdateWeights(size_t num_data, double mse_fann) {
  const TrainerOptions& o = options_;
  // SARPROP's next_step is carried from one weight to the next, across
  // layers too, exactly as in fann_update_weights_sarprop.
  T sarprop_next_step = 0;
  for (size_t li = 0; li < net_.layers_.size(); ++li) {
    auto& l = net_.layers_[li];
    T* w = l.weights.data();
    T* g = slopes_[li].data();
    T* pg = prev_slopes_[li].data();
    T* ps = prev_steps_[li].data();
    T* m2 = moment2_[li].data();
    const Eigen::Index n = l.weights.size();
    switch (o.algorithm) {
      case Algorithm::kIncremental:
        break;
      case Algorithm::kBatch: {
        const float eps = o.learning_rate / static_cast<float>(num_data);
        for (Eigen::Index i = 0; i < n; ++i) w[i] += g[i] * eps;
        break;
      }
      case Algorithm::kRprop: {  // fann_update_weights_irpropm, branch-free
        const T inc = o.rprop_increase_factor, dec = o.rprop_decrease_factor;
        const T dmin = o.rprop_delta_min, dmax = o.rprop_delta_max;
        for (Eigen::Index i = 0; i < n; ++i) {
          const T prev_step = std::max(ps[i], static_cast<T>(0.0001));
          const bool same = pg[i] * g[i] >= T(0);
          const T next_step =
              same ? std::min(prev_step * inc, dmax) : std::max(prev_step * dec, dmin);
          const T slope = same ? g[i] : T(0);
          const T wi = w[i];
          w[i] = slope < 0 ? std::max(wi - next_step, T(-1500)) : std::min(wi + next_step, T(1500));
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
          T slope = g[i];
          const T prod = pg[i] * slope;
          T step = ps[i];
          if (prod > 0) {
            step = std::min(step * o.rprop_increase_factor, T(o.rprop_delta_max));
            m2[i] = slope > 0 ? step : -step;
            w[i] += m2[i];
          } else if (prod < 0) {
            step = std::max(step * o.rprop_decrease_factor, T(o.rprop_delta_min));
            if (plus && worse) w[i] -= m2[i];
            m2[i] = 0;
            slope = 0;
          } else {
            m2[i] = slope > 0 ? step : (slope < 0 ? -step : T(0));
            w[i] += m2[i];
          }
          w[i] = std::clamp(w[i], T(-1500), T(1500));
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
          T wi = w[i];
          const T prev_step = ps[i];
          const T slope = g[i] + decay * wi;
          const T prev_slope = pg[i];
          T next_step = 0;
          if (prev_step > 0.001) {  // double comparison, as in FANN
            if (slope > 0.0f) next_step += epsilon * slope;
            if (slope > shrink * prev_slope)
              next_step += mu * prev_step;
            else
              next_step += prev_step * slope / (prev_slope - slope);
          } else if (prev_step < -0.001) {
            if (slope < 0.0f) next_step += epsilon * slope;
            if (slope < shrink * prev_slope)
              next_step += mu * prev_step;
            else
              next_step += prev_step * slope / (prev_slope - slope);
          } else {
            next_step += epsilon * slope;
          }
          ps[i] = next_step;
          wi += next_step;
          w[i] = std::clamp(wi, T(-1500), T(1500));
          pg[i] = slope;
        }
        break;
      }
      case Algorithm::kSarprop: {  // fann_update_weights_sarprop
        const float mse = static_cast<float>(mse_fann);
        const float rmse = std::sqrt(mse);
        const float t = o.sarprop_temperature;
        const float ep = static_cast<float>(sarprop_epoch_);
        // (fann_type) fann_exp2(x) = exp(ln 2 * x) in double, rounded to T.
        auto exp2t = [](float x) { return static_cast<T>(std::exp(0.69314718055994530942 * x)); };
        const T decay = exp2t(-t * ep + o.sarprop_weight_decay_shift);
        const T step_err = exp2t(-t * ep + o.sarprop_step_error_shift);
        const T threshold = o.sarprop_step_error_threshold_factor * mse;
        // Two passes. The first, vectorisable, does everything except the
        // two sequential parts of FANN's loop: the random step (drawn in
        // weight order) and next_step carried over from the previous weight
        // when the slope product is exactly zero. It leaves in kind[i]
        // 0 (carry), 1 (step final) or 2 (add the random term). The second
        // pass does those two in order.
        T* kind = sarprop_kind_.data();
        const T inc = o.rprop_increase_factor, dec = o.rprop_decrease_factor;
        const T dmax = o.rprop_delta_max;
        for (Eigen::Index i = 0; i < n; ++i) {
          const T prev_step = std::max(ps[i], static_cast<T>(0.000001));
          const T slope = -g[i] - w[i] * decay;
          const T same = pg[i] * slope;
          const bool grow = same > 0, shrink = same < 0;
          const bool random = shrink && prev_step < threshold;
          const T grown = std::min(prev_step * inc, dmax);
          const T shrunk = random ? prev_step * dec : std::max(prev_step * dec, T(0.000001f));
          ps[i] = grow ? grown : shrunk;
          kind[i] = random ? T(2) : (grow || shrink ? T(1) : T(0));
          const T move = grow ? grown : prev_step;  // same == 0 moves by prev_step
          const T wi = w[i];
          w[i] = shrink ? wi : (slope < 0 ? wi + move : wi - move);
          pg[i] = shrink ? T(0) : slope;
        }
        for (Eigen::Index i = 0; i < n; ++i) {
          if (kind[i] == T(2)) {
            const float u =
                o.sarprop_uniform ? o.sarprop_uniform() : static_cast<float>(UniformUnit(rng_));
            ps[i] += u * rmse * step_err;
          }
          sarprop_next_step = kind[i] != T(0) ? ps[i] : sarprop_next_step;
          ps[i] = sarprop_next_step;
        }
        break;
      }
      case Algorithm::kAdam: {
        const double b1 = o.adam_beta1, b2 = o.adam_beta2;
        const double t = static_cast<double>(adam_step_ + 1);
        const double c1 = 1 - std::pow(b1, t), c2 = 1 - std::pow(b2, t);
        const float inv_n = 1.0f / static_cast<float>(num_data);
        for (Eigen::Index i = 0; i < n; ++i) {
          const T grad = -g[i] * inv_n;  // dE/dw (slopes are -dE/dw)
          pg[i] = static_cast<T>(b1 * pg[i] + (1 - b1) * grad);
          m2[i] = static_cast<T>(b2 * m2[i] + (1 - b2) * grad * grad);
          const double mhat = pg[i] / c1, vhat = m2[i] / c2;
          w[i] -= static_cast<T>(o.adam_learning_rate * mhat / (std::sqrt(vhat) + o.adam_epsilon));
        }
        break;
      }
    }
    slopes_[li].setZero();
    if (l.mask.size() > 0) l.weights.array() *= l.mask.array();
  }
  if (o.algorithm == Algorithm::kSarprop) ++sarprop_epoch_;
  if (o.algorithm == Algorithm::kAdam) ++adam_step_;
  prev_mse_ = mse_fann;
}

template <typename T>
std::vector<MatrixRMT<T>> BasicTrainer<T>::Slopes(const Data& data) {
  CheckData(data);
  EpochStats stats;
  if (options_.fann_order) {
    FannExactEpoch(data, stats, /*update=*/false);
  } else {
    BatchGradient(data, stats);
  }
  std::vector<Matrix> out = slopes_;
  for (auto& s : slopes_) s.setZero();
  return out;
}

template <typename T>
EpochStats BasicTrainer<T>::TrainEpoch(const Data& data) {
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
  } else if (options_.batch_size > 0 && static_cast<size_t>(options_.batch_size) < data.size()) {
    MiniBatchEpoch(data, stats);
  } else {
    if (options_.fann_order) {
      FannExactEpoch(data, stats, /*update=*/false);
    } else {
      BatchGradient(data, stats);
    }
    UpdateWeights(data.size(), stats.mse_fann);
  }
  net_.Pack();  // Run()'s copy of the weights
  return stats;
}

template <typename T>
BasicTrainResult<T> BasicTrainer<T>::Train(const Data& data, const Data* validation,
                                           const Callback& callback) {
  Result result;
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

template <typename T>
std::string BasicTrainer<T>::SaveState() const {
  std::ostringstream os;
  os.imbue(std::locale::classic());
  os << "annloc-trainer-state 2\n";
  os << "algorithm " << AlgorithmName(options_.algorithm) << '\n';
  os << "epoch " << epoch_ << '\n';
  os << "sarprop_epoch " << sarprop_epoch_ << '\n';
  os << "adam_step " << adam_step_ << '\n';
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

template <typename T>
void BasicTrainer<T>::LoadState(const std::string& state) {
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
  // Version 1 (no adam_step line) came before mini-batches: one Adam
  // update per epoch.
  int version = 0;
  {
    Require(static_cast<bool>(std::getline(is, line)), "trainer state: bad header");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    version = line == "annloc-trainer-state 1" ? 1 : (line == "annloc-trainer-state 2" ? 2 : 0);
    Require(version != 0, "trainer state: bad header");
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
  int64_t adam_step = epoch;
  if (version >= 2) {
    Require(static_cast<bool>(next("adam_step") >> adam_step) && adam_step >= 0,
            "trainer state: bad adam_step");
  }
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
  auto read = [&](const char* key, std::vector<Matrix>& dst) {
    auto ls = next(key);
    std::vector<Matrix> tmp = dst;
    std::string tok;
    for (auto& m : tmp) {
      for (Eigen::Index i = 0; i < m.size(); ++i) {
        Require(static_cast<bool>(ls >> tok), std::string("trainer state: short ") + key);
        char* end = nullptr;
        const double v = std::strtod(tok.c_str(), &end);
        Require(end && *end == 0 && std::isfinite(v),
                std::string("trainer state: bad number in ") + key);
        m.data()[i] = static_cast<T>(v);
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
  adam_step_ = adam_step;
  prev_mse_ = prev_mse;
  rng_ = rng;
}

template <typename T>
TestResult Evaluate(const BasicNetwork<T>& net, const BasicTrainData<T>& data,
                    float bit_fail_limit) {
  Require(data.num_inputs == net.num_inputs() && data.num_outputs == net.num_outputs(),
          "test data has " + std::to_string(data.num_inputs) + " inputs and " +
              std::to_string(data.num_outputs) + " outputs, the network " +
              std::to_string(net.num_inputs()) + " and " + std::to_string(net.num_outputs()));
  TestResult r;
  const size_t rows = data.size();
  if (rows == 0) return r;
  const int nout = net.num_outputs();
  std::vector<T> out(rows * nout);
  net.RunBatch(data.inputs, rows, out);
  const auto& last = net.layers().back();
  for (size_t i = 0; i < rows; ++i) {
    for (int c = 0; c < nout; ++c) {
      const T diff = data.outputs[i * nout + c] - out[i * nout + c];
      const T d = IsFannSymmetric(last.activation[c]) ? diff / T(2) : diff;
      r.mse += static_cast<double>(diff) * diff;
      r.mse_fann += static_cast<double>(d) * d;
      if (std::fabs(d) >= bit_fail_limit) ++r.bit_fail;
    }
  }
  r.mse /= static_cast<double>(rows) * nout;
  r.mse_fann /= static_cast<double>(rows) * nout;
  return r;
}

template TestResult Evaluate(const Network&, const TrainData&, float);
template TestResult Evaluate(const NetworkD&, const TrainDataD&, float);
template class BasicTrainer<float>;
template class BasicTrainer<double>;

}  // namespace annloc::nn
