#include "annloc/nn/network.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <type_traits>

#include "annloc/common/error.h"
#include "annloc/nn/kernels.h"

namespace annloc::nn {
namespace {

std::string At(const std::string& origin, int line) {
  return line > 0 ? origin + ":" + std::to_string(line) + ": " : origin + ": ";
}

// Uniform T in [lo, hi) from the portable draw (a double network gets the
// unrounded values of the float network's draws).
template <typename T>
T UniformT(Rng& rng, double lo, double hi) {
  return static_cast<T>(Uniform(rng, lo, hi));
}

}  // namespace

void NetworkOptions::Validate() const {
  Require(layers.size() >= 2, "layers: need at least an input and an output layer");
  for (int n : layers) {
    Require(n >= 1 && n <= 100000, "layers: every size must be in [1, 100000]");
  }
  Require(std::isfinite(hidden_steepness) && hidden_steepness > 0 && hidden_steepness <= 1000,
          "hidden_steepness: must be in (0, 1000]");
  Require(std::isfinite(output_steepness) && output_steepness > 0 && output_steepness <= 1000,
          "output_steepness: must be in (0, 1000]");
  Require(connection_rate > 0 && connection_rate <= 1, "connection_rate: must be in (0, 1]");
  Require(topology == Topology::kLayered || connection_rate >= 1,
          "connection_rate: shortcut networks are always fully connected");
  Require(hidden_activation != Activation::kSoftmax,
          "hidden_activation: SOFTMAX is only allowed for the output layer");
  Require(IsValidActivation(static_cast<int>(hidden_activation)),
          "hidden_activation: unknown activation");
  Require(IsValidActivation(static_cast<int>(output_activation)),
          "output_activation: unknown activation");
  Require(std::isfinite(init_min) && std::isfinite(init_max) && init_min < init_max,
          "init_min/init_max: need init_min < init_max");
}

template <typename T>
BasicNetwork<T> BasicNetwork<T>::Create(const NetworkOptions& options, Rng& rng) {
  options.Validate();
  BasicNetwork net;
  net.num_inputs_ = options.layers[0];
  net.topology_ = options.topology;
  net.connection_rate_ = options.connection_rate;
  const bool shortcut = options.topology == Topology::kShortcut;
  int offset = options.layers[0];
  for (size_t li = 1; li < options.layers.size(); ++li) {
    Layer l;
    l.size = options.layers[li];
    l.offset = offset;
    l.src_offset = shortcut ? 0 : offset - options.layers[li - 1];
    l.src_count = shortcut ? offset : options.layers[li - 1];
    const bool out = li + 1 == options.layers.size();
    const Activation a = out ? options.output_activation : options.hidden_activation;
    l.activation.assign(l.size, a);
    l.steepness.assign(l.size,
                       static_cast<T>(out ? options.output_steepness : options.hidden_steepness));
    l.bias_activation = static_cast<int>(a == Activation::kSoftmax ? Activation::kLinear : a);
    l.weights = Matrix::Zero(l.size, l.src_count + 1);
    // Connections in FANN's order.
    if (options.connection_rate >= 1) {
      for (int j = 0; j < l.size; ++j) {
        l.file_count.push_back(l.src_count + 1);
        if (shortcut) {
          for (int c = 0; c < net.num_inputs_; ++c) l.file_cols.push_back(c);
          l.file_cols.push_back(l.src_count);
          for (int c = net.num_inputs_; c < l.src_count; ++c) l.file_cols.push_back(c);
        } else {
          for (int c = 0; c <= l.src_count; ++c) l.file_cols.push_back(c);
        }
      }
    } else {
      // fann_create_sparse: max(max(n_in, n_out), round(rate n_in n_out))
      // non-bias connections spread evenly; every source used at least once;
      // bias listed first.
      const int n_in = l.src_count, n_out = l.size;
      const int total =
          std::min(n_in * n_out,
                   std::max(std::max(n_in, n_out),
                            static_cast<int>(std::lround(options.connection_rate * n_in * n_out))));
      l.mask = Matrix::Zero(l.size, l.src_count + 1);
      std::vector<std::vector<int>> cols(n_out);
      for (int c = 0; c < n_in; ++c) cols[c % n_out].push_back(c);  // if n_in > n_out
      for (int j = 0; j < n_out; ++j) {
        if (cols[j].empty()) cols[j].push_back(static_cast<int>(j % n_in));
      }
      int have = 0;
      for (auto& c : cols) have += static_cast<int>(c.size());
      int j = 0;
      while (have < total) {
        if (static_cast<int>(cols[j].size()) < n_in) {
          int c;
          do {
            c = static_cast<int>(UniformIndex(rng, n_in));
          } while (std::find(cols[j].begin(), cols[j].end(), c) != cols[j].end());
          cols[j].push_back(c);
          ++have;
        }
        j = (j + 1) % n_out;
      }
      for (int k = 0; k < n_out; ++k) {
        l.file_count.push_back(static_cast<int>(cols[k].size()) + 1);
        l.file_cols.push_back(l.src_count);
        l.mask(k, l.src_count) = 1;
        for (int c : cols[k]) {
          l.file_cols.push_back(c);
          l.mask(k, c) = 1;
        }
      }
    }
    offset += l.size;
    net.RefreshUniform(l);
    net.layers_.push_back(std::move(l));
  }
  net.total_values_ = offset;
  if constexpr (std::is_same_v<T, double>) {
    // libdoublefann's defaults for its fann_type parameters.
    net.params_.bit_fail_limit = 0.35;
    net.params_.cascade_weight_multiplier = 0.4;
  }
  if (options.init == WeightInit::kNguyenWidrow) {
    net.InitNguyenWidrow(rng);
  } else {
    net.RandomizeWeights(static_cast<T>(options.init_min), static_cast<T>(options.init_max), rng);
  }
  return net;
}

template <typename T>
void BasicNetwork<T>::RefreshUniform(Layer& l) {
  l.uniform = true;
  for (int j = 1; j < l.size; ++j) {
    if (l.activation[j] != l.activation[0] || l.steepness[j] != l.steepness[0]) {
      l.uniform = false;
    }
  }
}

template <typename T>
void BasicNetwork<T>::ApplyMask() {
  for (auto& l : layers_) {
    if (l.mask.size() > 0) l.weights = l.weights.cwiseProduct(l.mask);
  }
}

template <typename T>
void BasicNetwork<T>::RandomizeWeights(T min, T max, Rng& rng) {
  for (auto& l : layers_) {
    size_t k = 0;
    for (int j = 0; j < l.size; ++j) {
      for (int c = 0; c < l.file_count[j]; ++c) {
        l.weights(j, l.file_cols[k++]) = UniformT<T>(rng, min, max);
      }
    }
  }
  Pack();
}

template <typename T>
void BasicNetwork<T>::InitWeightsFann(const Data& data, Rng& rng) {
  T lo = 0, hi = 0;
  if (!data.inputs.empty()) {
    lo = *std::min_element(data.inputs.begin(), data.inputs.end());
    hi = *std::max_element(data.inputs.begin(), data.inputs.end());
  }
  int hidden = 0;
  for (size_t li = 0; li + 1 < layers_.size(); ++li) hidden += layers_[li].size;
  const T range = hi - lo > 0 ? hi - lo : T(1);  // FANN divides by 0 here
  const T scale = static_cast<T>(std::pow(0.7 * hidden, 1.0 / num_inputs_) / range);
  for (auto& l : layers_) {
    for (int j = 0; j < l.size; ++j) {
      for (int c = 0; c < l.src_count; ++c) l.weights(j, c) = UniformT<T>(rng, 0, scale);
      l.weights(j, l.src_count) = UniformT<T>(rng, -scale, scale);
    }
  }
  ApplyMask();
  Pack();
}

template <typename T>
void BasicNetwork<T>::InitNguyenWidrow(Rng& rng) {
  for (auto& l : layers_) {
    const double beta = 0.7 * std::pow(static_cast<double>(l.size), 1.0 / l.src_count);
    for (int j = 0; j < l.size; ++j) {
      double norm2 = 0;
      for (int c = 0; c < l.src_count; ++c) {
        if (l.mask.size() > 0 && l.mask(j, c) == 0) continue;
        const T w = UniformT<T>(rng, -1, 1);
        l.weights(j, c) = w;
        norm2 += static_cast<double>(w) * w;
      }
      const double f = norm2 > 0 ? beta / std::sqrt(norm2) : 0.0;
      for (int c = 0; c < l.src_count; ++c) {
        l.weights(j, c) = static_cast<T>(l.weights(j, c) * f);
      }
      l.weights(j, l.src_count) = UniformT<T>(rng, static_cast<T>(-beta), static_cast<T>(beta));
    }
  }
  ApplyMask();
  Pack();
}

template <typename T>
void BasicNetwork<T>::SetWeights(int layer, const Matrix& weights) {
  Layer& l = layers_.at(layer - 1);
  Require(weights.rows() == l.weights.rows() && weights.cols() == l.weights.cols(),
          "SetWeights: layer " + std::to_string(layer) + " needs a " +
              std::to_string(l.weights.rows()) + "x" + std::to_string(l.weights.cols()) +
              " matrix");
  l.weights = weights;
  if (l.mask.size() > 0) l.weights.array() *= l.mask.array();
  Pack();
}

template <typename T>
void BasicNetwork<T>::SetWeight(int layer, int neuron, int col, T w) {
  Layer& l = layers_.at(layer - 1);
  Require(neuron >= 0 && neuron < l.size && col >= 0 && col <= l.src_count,
          "SetWeight: index out of range");
  if (l.mask.size() > 0 && l.mask(neuron, col) == 0) return;
  l.weights(neuron, col) = w;
  if (!packed_current_) {
    Pack();
    return;
  }
  Packed& p = packed_[layer - 1];
  p.w[static_cast<Eigen::Index>(col) * p.stride + neuron] = w;
}

template <typename T>
BasicNetwork<T>::BasicNetwork(const BasicNetwork& o)
    : num_inputs_(o.num_inputs_),
      total_values_(o.total_values_),
      topology_(o.topology_),
      connection_rate_(o.connection_rate_),
      layers_(o.layers_),
      packed_(o.packed_),
      run_scratch_(o.run_scratch_),
      packed_current_(o.packed_current_),
      input_activation_(o.input_activation_),
      input_steepness_(o.input_steepness_),
      input_bias_activation_(o.input_bias_activation_),
      input_bias_steepness_(o.input_bias_steepness_),
      params_(o.params_),
      scaling_(o.scaling_) {
  if (!packed_current_ && !layers_.empty()) Pack();
}

template <typename T>
BasicNetwork<T>& BasicNetwork<T>::operator=(const BasicNetwork& o) {
  if (this != &o) *this = BasicNetwork(o);
  return *this;
}

template <typename T>
void BasicNetwork<T>::SetActivation(int layer, Activation a) {
  Layer& l = layers_.at(layer - 1);
  std::fill(l.activation.begin(), l.activation.end(), a);
  RefreshUniform(l);
}
template <typename T>
void BasicNetwork<T>::SetSteepness(int layer, T s) {
  Layer& l = layers_.at(layer - 1);
  std::fill(l.steepness.begin(), l.steepness.end(), s);
  RefreshUniform(l);
}
template <typename T>
void BasicNetwork<T>::SetNeuronActivation(int layer, int neuron, Activation a) {
  Layer& l = layers_.at(layer - 1);
  l.activation.at(neuron) = a;
  RefreshUniform(l);
}
template <typename T>
void BasicNetwork<T>::SetNeuronSteepness(int layer, int neuron, T s) {
  Layer& l = layers_.at(layer - 1);
  l.steepness.at(neuron) = s;
  RefreshUniform(l);
}

template <typename T>
std::vector<int> BasicNetwork<T>::layer_sizes() const {
  std::vector<int> s{num_inputs_};
  for (const auto& l : layers_) s.push_back(l.size);
  return s;
}

template <typename T>
bool BasicNetwork<T>::sparse() const {
  for (const auto& l : layers_) {
    if (l.mask.size() > 0) return true;
  }
  return false;
}

template <typename T>
size_t BasicNetwork<T>::num_connections() const {
  size_t n = 0;
  for (const auto& l : layers_) n += l.file_cols.size();
  return n;
}

template <typename T>
size_t BasicNetwork<T>::ByteSize() const {
  size_t n = 0;
  for (const auto& l : layers_) n += l.weights.size() * sizeof(T);
  return n;
}

template <typename T>
Activation BasicNetwork<T>::output_activation() const {
  return layers_.back().activation[0];
}

template <typename T>
void BasicNetwork<T>::SetScaling(const Data& data, float new_input_min, float new_input_max,
                                 float new_output_min, float new_output_max) {
  scaling_.input = ColumnScaling::Fit(data.inputs, data.num_inputs, new_input_min, new_input_max);
  scaling_.output =
      ColumnScaling::Fit(data.outputs, data.num_outputs, new_output_min, new_output_max);
}

namespace {

namespace ei = Eigen::internal;
using kernels::kWidth;
using kernels::Packets;

// Eigen's packet types as template arguments (see kernels.h).
#if defined(__GNUC__)
#pragma GCC diagnostic ignored "-Wignored-attributes"
#endif

// z[0, K packets) = bias row + sum_i x[i] * w[i][0, K packets) over 'count'
// source rows of 'stride' scalars (the bias row follows the last source).
// U independent sets of accumulators hide the multiply-add latency.
template <typename P, int K, typename T>
inline void PackedChunk(const T* w, int count, int stride, const T* x, T* z) {
  constexpr int W = kWidth<P>;
  constexpr int U = K >= 3 ? 2 : 8 / K;
  P acc[U][K];
  const T* bias = w + static_cast<size_t>(count) * stride;
  for (int k = 0; k < K; ++k) acc[0][k] = ei::pload<P>(bias + k * W);
  for (int u = 1; u < U; ++u) {
    for (int k = 0; k < K; ++k) acc[u][k] = ei::pset1<P>(T(0));
  }
  int i = 0;
  for (; i + U <= count; i += U) {
    for (int u = 0; u < U; ++u) {
      const P xb = ei::pset1<P>(x[i + u]);
      const T* r = w + static_cast<size_t>(i + u) * stride;
      for (int k = 0; k < K; ++k) acc[u][k] = ei::pmadd(ei::pload<P>(r + k * W), xb, acc[u][k]);
    }
  }
  for (; i < count; ++i) {
    const P xb = ei::pset1<P>(x[i]);
    const T* r = w + static_cast<size_t>(i) * stride;
    for (int k = 0; k < K; ++k) acc[0][k] = ei::pmadd(ei::pload<P>(r + k * W), xb, acc[0][k]);
  }
  for (int k = 0; k < K; ++k) {
    P sum = acc[0][k];
    for (int u = 1; u < U; ++u) sum = ei::padd(sum, acc[u][k]);
    ei::pstore(z + k * W, sum);
  }
}

// z[0, stride) = W^T x + b for one packed layer, in chunks of <= 4 packets.
template <typename P, typename T>
void PackedProduct(const T* w, int count, int stride, const T* x, T* z) {
  constexpr int W = kWidth<P>;
  const int packets = stride / W;
  int p = 0;
  for (; p + 4 <= packets; p += 4) PackedChunk<P, 4>(w + p * W, count, stride, x, z + p * W);
  switch (packets - p) {
    case 3:
      PackedChunk<P, 3>(w + p * W, count, stride, x, z + p * W);
      break;
    case 2:
      PackedChunk<P, 2>(w + p * W, count, stride, x, z + p * W);
      break;
    case 1:
      PackedChunk<P, 1>(w + p * W, count, stride, x, z + p * W);
      break;
    default:
      break;
  }
}

// y = g(s * z) in place on one sample's layer values z[0, n); 'padded' >= n
// values are writable and aligned, so that uniform element-wise functions run
// on whole packets (the padding is never read). Softmax normalises z[0, n).
template <typename T, typename Layer>
void ActivateVector(const Layer& l, T* zp, int padded) {
  using Array = Eigen::Array<T, Eigen::Dynamic, 1>;
  const int n = l.size;
  if (l.uniform) {
    const T s = l.steepness[0];
    const T m = T(150) / s;
    const Activation a = l.activation[0];
    Eigen::Map<Array, Eigen::AlignedMax> z(zp, padded);
    switch (a) {
      case Activation::kLinear:
        z = (z * s).cwiseMax(-m).cwiseMin(m);
        return;
      case Activation::kSigmoidSymmetric:
        if constexpr (std::is_same_v<T, float>) {
          z = (z * s).cwiseMax(-m).cwiseMin(m).tanh();
        } else {
          z = T(2) / (T(1) + ((z * s).cwiseMax(-m).cwiseMin(m) * T(-2)).exp()) - T(1);
        }
        return;
      case Activation::kSigmoid:
        z = (((z * s).cwiseMax(-m).cwiseMin(m) * T(-2)).exp() + T(1)).inverse();
        return;
      case Activation::kRelu:
        z = (z * s).cwiseMax(T(0)).cwiseMin(m);
        return;
      case Activation::kSoftmax: {
        auto zn = z.head(n);
        zn = (zn * s).cwiseMax(-m).cwiseMin(m);
        zn = (zn - zn.maxCoeff()).exp();
        zn /= zn.sum();
        return;
      }
      default:
        for (int i = 0; i < n; ++i) zp[i] = ActivationValue(a, std::clamp(zp[i] * s, -m, m));
        return;
    }
  }
  for (int i = 0; i < n; ++i) {
    const T s = l.steepness[i];
    const T m = T(150) / s;
    zp[i] = ActivationValue(l.activation[i], std::clamp(zp[i] * s, -m, m));
  }
}

int RoundUp(int n, int w) { return (n + w - 1) / w * w; }
// Scalars per EIGEN_MAX_ALIGN_BYTES: Run()'s scratch vectors start there.
template <typename T>
constexpr int kAlign = std::max<int>(1, EIGEN_MAX_ALIGN_BYTES / sizeof(T));

}  // namespace

template <typename T>
void BasicNetwork<T>::Pack() {
  using P = Packets<T>;
  packed_.resize(layers_.size());
  int max_stride = 0;
  for (size_t li = 0; li < layers_.size(); ++li) {
    const Layer& l = layers_[li];
    Packed& p = packed_[li];
    // The widest packet whose padding wastes at most a quarter over the
    // tightest fit (floats, AVX-512: 30 neurons 16-wide, stride 32; 3
    // neurons 4-wide).
    const int widths[3] = {kWidth<typename P::P1>, kWidth<typename P::P2>, kWidth<typename P::P3>};
    const int tight = RoundUp(l.size, widths[2]);
    const int limit = std::max(tight, (5 * l.size + 3) / 4);
    p.width = widths[2];
    for (int w : widths) {
      if (RoundUp(l.size, w) <= limit) {
        p.width = w;
        break;
      }
    }
    p.stride = RoundUp(l.size, p.width);
    p.w.setZero(static_cast<Eigen::Index>(l.src_count + 1) * p.stride);
    for (int c = 0; c <= l.src_count; ++c) {
      for (int j = 0; j < l.size; ++j) {
        p.w[static_cast<Eigen::Index>(c) * p.stride + j] = l.weights(j, c);
      }
    }
    max_stride = std::max(max_stride, p.stride);
  }
  // Layered: two ping-pong vectors; shortcut: all values plus one layer.
  max_stride = RoundUp(max_stride, kAlign<T>);
  run_scratch_ = topology_ == Topology::kLayered ? 2 * max_stride
                                                 : RoundUp(total_values_, kAlign<T>) + max_stride;
  packed_current_ = true;
}

template <typename T>
void BasicNetwork<T>::Run(std::span<const T> in, std::span<T> out) const {
  // Per layer one packed product (PackedProduct) into an aligned scratch
  // vector and the activation on whole packets. Layered nets ping-pong
  // between two scratch vectors and read their sources there; shortcut nets
  // keep all values (every layer reads all earlier ones) and copy each
  // layer's outputs behind the earlier ones.
  using P = Packets<T>;
  constexpr int kStack = 16384 / sizeof(T);
  alignas(EIGEN_MAX_ALIGN_BYTES) T stack_buf[kStack];
  T* buf = stack_buf;
  if (run_scratch_ > kStack) {
    thread_local std::vector<T, Eigen::aligned_allocator<T>> heap;
    if (static_cast<int>(heap.size()) < run_scratch_) heap.resize(run_scratch_);
    buf = heap.data();
  }
  const bool layered = topology_ == Topology::kLayered;
  T* scratch[2] = {buf, buf + run_scratch_ / 2};
  if (!layered) {
    std::copy(in.begin(), in.begin() + num_inputs_, buf);
    scratch[0] = scratch[1] = buf + RoundUp(total_values_, kAlign<T>);
  }
  const T* src = layered ? in.data() : buf;
  for (size_t li = 0; li < layers_.size(); ++li) {
    const Layer& l = layers_[li];
    const Packed& p = packed_[li];
    T* z = scratch[li % 2];
    if (!packed_current_) {  // after mutable_weights(): the same on the
      // matrices, in a fixed order (an Eigen product would peel loops by
      // the pointers' alignment and change the last bits from call to call)
      for (int j = 0; j < l.size; ++j) {
        T acc = T(0);
        for (int k = 0; k < l.src_count; ++k) acc += l.weights(j, k) * src[k];
        z[j] = acc + l.weights(j, l.src_count);
      }
      std::fill(z + l.size, z + p.stride, T(0));
    } else if (p.width == kWidth<typename P::P1>) {
      PackedProduct<typename P::P1>(p.w.data(), l.src_count, p.stride, src, z);
    } else if (p.width == kWidth<typename P::P2>) {
      PackedProduct<typename P::P2>(p.w.data(), l.src_count, p.stride, src, z);
    } else {
      PackedProduct<typename P::P3>(p.w.data(), l.src_count, p.stride, src, z);
    }
    ActivateVector(l, z, p.stride);
    if (li + 1 == layers_.size()) {
      std::copy(z, z + l.size, out.begin());
    } else if (layered) {
      src = z;
    } else {
      std::copy(z, z + l.size, buf + l.offset);
    }
  }
}

template <typename T>
void BasicNetwork<T>::RunScaled(std::span<const T> in, std::span<T> out) const {
  thread_local std::vector<T> scaled;
  scaled.assign(in.begin(), in.end());
  scaling_.input.Scale(std::span<T>(scaled));
  Run(scaled, out);
  scaling_.output.Descale(out);
}

template <typename T>
void BasicNetwork<T>::RunBatch(std::span<const T> in, size_t rows, std::span<T> out) const {
  if (!packed_current_) {  // after mutable_weights(): a packed copy
    BasicNetwork(*this).RunBatch(in, rows, out);
    return;
  }
  // Blocks of samples, sample-major values per layer (kernels.h).
  constexpr size_t kBlock = 256;
  const size_t block = std::min(rows, kBlock);
  const size_t nl = layers_.size();
  std::vector<std::vector<T, Eigen::aligned_allocator<T>>> values(nl);
  std::vector<const T*> ptrs(nl);
  std::vector<int> strides(nl);
  std::vector<kernels::SourceRun<T>> runs(nl + 1);
  for (size_t li = 0; li < nl; ++li) {
    values[li].assign(block * packed_[li].stride, T(0));
    ptrs[li] = values[li].data();
    strides[li] = packed_[li].stride;
  }
  const Layer& last = layers_.back();
  for (size_t r0 = 0; r0 < rows; r0 += kBlock) {
    const int n = static_cast<int>(std::min(kBlock, rows - r0));
    const T* x = in.data() + r0 * num_inputs_;
    for (size_t li = 0; li < nl; ++li) {
      const Layer& l = layers_[li];
      const Packed& p = packed_[li];
      const int nr =
          kernels::LayerRuns(layers_, li, num_inputs_, x, ptrs.data(), strides.data(), runs.data());
      kernels::PackedForward(runs.data(), nr, p.w.data(), p.width, p.stride, l.src_count, n,
                             values[li].data(), p.stride);
      kernels::ActivateRows(l, values[li].data(), p.stride, n, static_cast<T*>(nullptr));
    }
    const T* y = values[nl - 1].data();
    for (int r = 0; r < n; ++r) {
      std::copy(y + static_cast<size_t>(r) * strides[nl - 1],
                y + static_cast<size_t>(r) * strides[nl - 1] + last.size,
                out.begin() + (r0 + r) * last.size);
    }
  }
}

// ---------------------------------------------------------------------------
// FANN flat layout <-> layers.

template <typename T>
BasicNetwork<T> BasicNetwork<T>::FromFannLayout(const FannLayout& f, const std::string& origin) {
  const std::string ls = At(origin, 0);
  Require(
      f.network_type == 0 || f.network_type == 1,
      ls + "network_type must be 0 (layer) or 1 (shortcut), got " + std::to_string(f.network_type));
  Require(f.connection_rate > 0 && f.connection_rate <= 1,
          ls + "connection_rate must be in (0, 1]");
  const bool shortcut = f.network_type == 1;
  const size_t nl = f.layer_sizes.size();
  Require(nl >= 2, ls + "need at least 2 layers");
  // Real neurons per layer and global start index.
  std::vector<int> n(nl), start(nl);
  int total = 0;
  for (size_t i = 0; i < nl; ++i) {
    const bool has_bias = !shortcut || i == 0;
    Require(f.layer_sizes[i] >= (has_bias ? 2 : 1) && f.layer_sizes[i] <= 1000001,
            ls + "layer " + std::to_string(i) + " has invalid size " +
                std::to_string(f.layer_sizes[i]));
    n[i] = f.layer_sizes[i] - (has_bias ? 1 : 0);
    start[i] = total;
    total += f.layer_sizes[i];
  }
  const std::string nline = At(origin, f.neurons_line);
  const std::string cline = At(origin, f.connections_line);
  Require(static_cast<int>(f.neurons.size()) == total, nline + "expected " + std::to_string(total) +
                                                           " neurons, got " +
                                                           std::to_string(f.neurons.size()));
  size_t want_conn = 0;
  for (const auto& nr : f.neurons) {
    Require(nr.num_inputs >= 0, nline + "negative number of inputs");
    want_conn += nr.num_inputs;
  }
  Require(f.connections.size() == want_conn, cline + "expected " + std::to_string(want_conn) +
                                                 " connections, got " +
                                                 std::to_string(f.connections.size()));

  BasicNetwork net;
  net.params_ = f.params;
  net.topology_ = shortcut ? Topology::kShortcut : Topology::kLayered;
  net.connection_rate_ = f.connection_rate;
  net.num_inputs_ = n[0];
  const FannNeuron& in0 = f.neurons[0];
  net.input_activation_ = in0.activation;
  net.input_steepness_ = static_cast<T>(in0.steepness);
  net.input_bias_activation_ = f.neurons[start[0] + n[0]].activation;
  net.input_bias_steepness_ = static_cast<T>(f.neurons[start[0] + n[0]].steepness);
  for (int g = 0; g < f.layer_sizes[0]; ++g) {
    Require(f.neurons[g].num_inputs == 0,
            nline + "input neuron " + std::to_string(g) + " has inputs");
  }
  int offset = n[0];
  size_t conn = 0;
  for (size_t li = 1; li < nl; ++li) {
    Layer l;
    l.size = n[li];
    l.offset = offset;
    l.src_offset = shortcut ? 0 : offset - n[li - 1];
    l.src_count = shortcut ? offset : n[li - 1];
    l.weights = Matrix::Zero(l.size, l.src_count + 1);
    Matrix present = Matrix::Zero(l.size, l.src_count + 1);
    bool dense = true;
    for (int j = 0; j < l.size; ++j) {
      const int g = start[li] + j;
      const FannNeuron& nr = f.neurons[g];
      const std::string who = "neuron " + std::to_string(g);
      Require(IsValidActivation(nr.activation) &&
                  nr.activation != static_cast<int>(Activation::kSoftmax),
              nline + who + " has unknown activation function " + std::to_string(nr.activation));
      Require(std::isfinite(static_cast<T>(nr.steepness)) && nr.steepness > 0,
              nline + who + " has invalid steepness");
      Require(nr.num_inputs >= 1, nline + who + " has no inputs");
      l.activation.push_back(static_cast<Activation>(nr.activation));
      l.steepness.push_back(static_cast<T>(nr.steepness));
      l.file_count.push_back(nr.num_inputs);
      for (int c = 0; c < nr.num_inputs; ++c, ++conn) {
        const FannConnection& fc = f.connections[conn];
        Require(fc.from != g, cline + who + " is connected to itself");
        Require(fc.from >= 0 && fc.from < total, cline + "connection " + std::to_string(conn) +
                                                     " from neuron " + std::to_string(fc.from) +
                                                     " out of range");
        Require(std::isfinite(static_cast<T>(fc.weight)),
                cline + "connection " + std::to_string(conn) + " has a non-finite weight");
        int col = -1;
        if (shortcut) {
          if (fc.from < n[0])
            col = fc.from;
          else if (fc.from == n[0])
            col = l.src_count;
          else if (fc.from < start[li])
            col = fc.from - 1;
        } else {
          const int p = static_cast<int>(li) - 1;
          if (fc.from >= start[p] && fc.from <= start[p] + n[p]) col = fc.from - start[p];
        }
        Require(col >= 0, cline + who + " is connected to neuron " + std::to_string(fc.from) +
                              ", which is not in an earlier layer it may use");
        Require(present(j, col) == 0,
                cline + who + " has two connections from neuron " + std::to_string(fc.from));
        present(j, col) = 1;
        l.weights(j, col) = static_cast<T>(fc.weight);
        l.file_cols.push_back(col);
      }
      if (nr.num_inputs != l.src_count + 1) dense = false;
    }
    if (!shortcut) {
      const int bias_g = start[li] + n[li];
      const FannNeuron& b = f.neurons[bias_g];
      Require(b.num_inputs == 0, nline + "bias neuron " + std::to_string(bias_g) + " has inputs");
      l.bias_activation = b.activation;
      l.bias_steepness = static_cast<T>(b.steepness);
    }
    if (!dense) l.mask = present;
    net.RefreshUniform(l);
    offset += l.size;
    net.layers_.push_back(std::move(l));
  }
  net.total_values_ = offset;
  net.Pack();
  if (f.softmax_output) {
    Layer& last = net.layers_.back();
    for (int j = 0; j < last.size; ++j) {
      Require(last.activation[j] == Activation::kLinear && last.steepness[j] == last.steepness[0],
              nline +
                  "annloc_output_activation=SOFTMAX needs every output neuron "
                  "LINEAR "
                  "(0) with one steepness");
    }
    std::fill(last.activation.begin(), last.activation.end(), Activation::kSoftmax);
    net.RefreshUniform(last);
  }
  if (f.scale_included) {
    auto check = [&](const ColumnScaling& s, int want, const char* what) {
      Require(static_cast<int>(s.mean.size()) == want &&
                  static_cast<int>(s.deviation.size()) == want &&
                  static_cast<int>(s.new_min.size()) == want &&
                  static_cast<int>(s.factor.size()) == want,
              ls + std::string(what) + " scaling must have " + std::to_string(want) +
                  " values per line");
      for (int i = 0; i < want; ++i) {
        Require(std::isfinite(s.mean[i]) && std::isfinite(s.deviation[i]) &&
                    std::isfinite(s.new_min[i]) && std::isfinite(s.factor[i]) && s.factor[i] != 0,
                ls + std::string(what) + " scaling value " + std::to_string(i) +
                    " is not finite or has factor 0");
      }
    };
    check(f.scaling.input, net.num_inputs(), "input");
    check(f.scaling.output, net.num_outputs(), "output");
    net.scaling_ = f.scaling;
  }
  return net;
}

template <typename T>
FannLayout BasicNetwork<T>::ToFannLayout() const {
  FannLayout f;
  f.params = params_;
  f.connection_rate = connection_rate_;
  const bool shortcut = topology_ == Topology::kShortcut;
  f.network_type = shortcut ? 1 : 0;
  const std::vector<int> n = layer_sizes();
  std::vector<int> start(n.size());
  int total = 0;
  for (size_t i = 0; i < n.size(); ++i) {
    const int sz = n[i] + ((!shortcut || i == 0) ? 1 : 0);
    f.layer_sizes.push_back(sz);
    start[i] = total;
    total += sz;
  }
  for (int i = 0; i < num_inputs_; ++i) {
    f.neurons.push_back({0, input_activation_, input_steepness_});
  }
  f.neurons.push_back({0, input_bias_activation_, input_bias_steepness_});
  for (size_t li = 1; li < n.size(); ++li) {
    const Layer& l = layers_[li - 1];
    size_t k = 0;
    for (int j = 0; j < l.size; ++j) {
      // SOFTMAX (output layer only) is stored as LINEAR plus the extension.
      const bool soft = l.activation[j] == Activation::kSoftmax;
      if (soft) f.softmax_output = true;
      f.neurons.push_back(
          {l.file_count[j],
           soft ? static_cast<int>(Activation::kLinear) : static_cast<int>(l.activation[j]),
           l.steepness[j]});
      for (int c = 0; c < l.file_count[j]; ++c, ++k) {
        const int col = l.file_cols[k];
        int g;
        if (shortcut) {
          g = col == l.src_count ? num_inputs_ : (col < num_inputs_ ? col : col + 1);
        } else {
          g = start[li - 1] + col;
        }
        f.connections.push_back({g, l.weights(j, col)});
      }
    }
    if (!shortcut) f.neurons.push_back({0, l.bias_activation, l.bias_steepness});
  }
  f.scale_included = !scaling_.empty();
  f.scaling = scaling_;
  if (f.scale_included) {
    // FANN always writes both directions; fill an absent one with identity.
    auto fill = [](ColumnScaling& s, int count) {
      if (!s.empty()) return;
      s.mean.assign(count, 0.0f);
      s.deviation.assign(count, 1.0f);
      s.new_min.assign(count, -1.0f);
      s.factor.assign(count, 1.0f);
    };
    fill(f.scaling.input, num_inputs_);
    fill(f.scaling.output, num_outputs());
  }
  return f;
}

template <typename T>
std::string BasicNetwork<T>::Describe() const {
  std::ostringstream os;
  os << "type: " << (topology_ == Topology::kShortcut ? "shortcut" : "layered")
     << (sparse() ? " (sparse, connection rate " + std::to_string(connection_rate_) + ")" : "")
     << "\nlayers:";
  for (int s : layer_sizes()) os << ' ' << s;
  os << "\nconnections: " << num_connections() << " (" << ByteSize() << " bytes of weights)\n";
  for (size_t li = 0; li < layers_.size(); ++li) {
    const Layer& l = layers_[li];
    os << "layer " << li + 1 << ": " << l.size << " neurons, ";
    if (l.uniform) {
      os << ActivationName(l.activation[0]) << " steepness " << l.steepness[0];
    } else {
      os << "mixed activations/steepness";
    }
    os << ", weights in [" << l.weights.minCoeff() << ", " << l.weights.maxCoeff() << "]\n";
  }
  os << "scaling: " << (scaling_.empty() ? "none" : "stored") << "\n";
  if constexpr (std::is_same_v<T, double>) os << "precision: double\n";
  return os.str();
}

template <typename T>
template <typename U>
BasicNetwork<U> BasicNetwork<T>::Cast() const {
  BasicNetwork<U> n;
  n.num_inputs_ = num_inputs_;
  n.total_values_ = total_values_;
  n.topology_ = topology_;
  n.connection_rate_ = connection_rate_;
  for (const Layer& l : layers_) {
    typename BasicNetwork<U>::Layer c;
    c.size = l.size;
    c.offset = l.offset;
    c.src_offset = l.src_offset;
    c.src_count = l.src_count;
    c.weights = l.weights.template cast<U>();
    c.mask = l.mask.template cast<U>();
    c.activation = l.activation;
    c.steepness.assign(l.steepness.begin(), l.steepness.end());
    c.uniform = l.uniform;
    c.bias_activation = l.bias_activation;
    c.bias_steepness = static_cast<U>(l.bias_steepness);
    c.file_count = l.file_count;
    c.file_cols = l.file_cols;
    n.layers_.push_back(std::move(c));
  }
  n.input_activation_ = input_activation_;
  n.input_steepness_ = static_cast<U>(input_steepness_);
  n.input_bias_activation_ = input_bias_activation_;
  n.input_bias_steepness_ = static_cast<U>(input_bias_steepness_);
  n.params_ = params_;
  n.scaling_ = scaling_;
  n.Pack();
  return n;
}

template class BasicNetwork<float>;
template class BasicNetwork<double>;
template BasicNetwork<double> BasicNetwork<float>::Cast<double>() const;
template BasicNetwork<float> BasicNetwork<double>::Cast<float>() const;
template BasicNetwork<float> BasicNetwork<float>::Cast<float>() const;
template BasicNetwork<double> BasicNetwork<double>::Cast<double>() const;

}  // namespace annloc::nn
