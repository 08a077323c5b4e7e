#include "annloc/nn/network.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "annloc/common/error.h"

namespace annloc::nn {
namespace {

std::string At(const std::string& origin, int line) {
  return line > 0 ? origin + ":" + std::to_string(line) + ": " : origin + ": ";
}

// Uniform float in [lo, hi) from the portable draw.
float UniformF(Rng& rng, float lo, float hi) {
  return static_cast<float>(Uniform(rng, lo, hi));
}

}  // namespace

void NetworkOptions::Validate() const {
  Require(layers.size() >= 2, "layers: need at least an input and an output layer");
  for (int n : layers) {
    Require(n >= 1 && n <= 100000, "layers: every size must be in [1, 100000]");
  }
  Require(std::isfinite(hidden_steepness) && hidden_steepness > 0 &&
              hidden_steepness <= 1000,
          "hidden_steepness: must be in (0, 1000]");
  Require(std::isfinite(output_steepness) && output_steepness > 0 &&
              output_steepness <= 1000,
          "output_steepness: must be in (0, 1000]");
  Require(connection_rate > 0 && connection_rate <= 1,
          "connection_rate: must be in (0, 1]");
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

Network Network::Create(const NetworkOptions& options, Rng& rng) {
  options.Validate();
  Network net;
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
    l.steepness.assign(l.size, out ? options.output_steepness : options.hidden_steepness);
    l.bias_activation = static_cast<int>(a == Activation::kSoftmax
                                             ? Activation::kLinear : a);
    l.weights = MatrixRM::Zero(l.size, l.src_count + 1);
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
      const int total = std::min(
          n_in * n_out,
          std::max(std::max(n_in, n_out),
                   static_cast<int>(std::lround(options.connection_rate * n_in * n_out))));
      l.mask = MatrixRM::Zero(l.size, l.src_count + 1);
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
  if (options.init == WeightInit::kNguyenWidrow) {
    net.InitNguyenWidrow(rng);
  } else {
    net.RandomizeWeights(options.init_min, options.init_max, rng);
  }
  return net;
}

void Network::RefreshUniform(Layer& l) {
  l.uniform = true;
  for (int j = 1; j < l.size; ++j) {
    if (l.activation[j] != l.activation[0] || l.steepness[j] != l.steepness[0]) {
      l.uniform = false;
    }
  }
}

void Network::ApplyMask() {
  for (auto& l : layers_) {
    if (l.mask.size() > 0) l.weights = l.weights.cwiseProduct(l.mask);
  }
}

void Network::RandomizeWeights(float min, float max, Rng& rng) {
  for (auto& l : layers_) {
    size_t k = 0;
    for (int j = 0; j < l.size; ++j) {
      for (int c = 0; c < l.file_count[j]; ++c) {
        l.weights(j, l.file_cols[k++]) = UniformF(rng, min, max);
      }
    }
  }
}

void Network::InitWeightsFann(const TrainData& data, Rng& rng) {
  float lo = 0, hi = 0;
  if (!data.inputs.empty()) {
    lo = *std::min_element(data.inputs.begin(), data.inputs.end());
    hi = *std::max_element(data.inputs.begin(), data.inputs.end());
  }
  int hidden = 0;
  for (size_t li = 0; li + 1 < layers_.size(); ++li) hidden += layers_[li].size;
  const float range = hi - lo > 0 ? hi - lo : 1.0f;  // FANN divides by 0 here
  const float scale = static_cast<float>(
      std::pow(0.7 * hidden, 1.0 / num_inputs_) / range);
  for (auto& l : layers_) {
    for (int j = 0; j < l.size; ++j) {
      for (int c = 0; c < l.src_count; ++c) l.weights(j, c) = UniformF(rng, 0, scale);
      l.weights(j, l.src_count) = UniformF(rng, -scale, scale);
    }
  }
  ApplyMask();
}

void Network::InitNguyenWidrow(Rng& rng) {
  for (auto& l : layers_) {
    const double beta = 0.7 * std::pow(static_cast<double>(l.size), 1.0 / l.src_count);
    for (int j = 0; j < l.size; ++j) {
      double norm2 = 0;
      for (int c = 0; c < l.src_count; ++c) {
        if (l.mask.size() > 0 && l.mask(j, c) == 0) continue;
        const float w = UniformF(rng, -1, 1);
        l.weights(j, c) = w;
        norm2 += static_cast<double>(w) * w;
      }
      const double f = norm2 > 0 ? beta / std::sqrt(norm2) : 0.0;
      for (int c = 0; c < l.src_count; ++c) {
        l.weights(j, c) = static_cast<float>(l.weights(j, c) * f);
      }
      l.weights(j, l.src_count) = UniformF(rng, static_cast<float>(-beta),
                                           static_cast<float>(beta));
    }
  }
  ApplyMask();
}

void Network::SetActivation(int layer, Activation a) {
  Layer& l = layers_.at(layer - 1);
  std::fill(l.activation.begin(), l.activation.end(), a);
  RefreshUniform(l);
}
void Network::SetSteepness(int layer, float s) {
  Layer& l = layers_.at(layer - 1);
  std::fill(l.steepness.begin(), l.steepness.end(), s);
  RefreshUniform(l);
}
void Network::SetNeuronActivation(int layer, int neuron, Activation a) {
  Layer& l = layers_.at(layer - 1);
  l.activation.at(neuron) = a;
  RefreshUniform(l);
}
void Network::SetNeuronSteepness(int layer, int neuron, float s) {
  Layer& l = layers_.at(layer - 1);
  l.steepness.at(neuron) = s;
  RefreshUniform(l);
}

std::vector<int> Network::layer_sizes() const {
  std::vector<int> s{num_inputs_};
  for (const auto& l : layers_) s.push_back(l.size);
  return s;
}

bool Network::sparse() const {
  for (const auto& l : layers_) {
    if (l.mask.size() > 0) return true;
  }
  return false;
}

size_t Network::num_connections() const {
  size_t n = 0;
  for (const auto& l : layers_) n += l.file_cols.size();
  return n;
}

size_t Network::ByteSize() const {
  size_t n = 0;
  for (const auto& l : layers_) n += l.weights.size() * sizeof(float);
  return n;
}

Activation Network::output_activation() const {
  return layers_.back().activation[0];
}

void Network::SetScaling(const TrainData& data, float new_input_min,
                         float new_input_max, float new_output_min,
                         float new_output_max) {
  scaling_.input = ColumnScaling::Fit(data.inputs, data.num_inputs,
                                      new_input_min, new_input_max);
  scaling_.output = ColumnScaling::Fit(data.outputs, data.num_outputs,
                                       new_output_min, new_output_max);
}

void ActivateBlock(const Network::Layer& layer, Eigen::Ref<MatrixRM> z,
                   Eigen::Ref<MatrixRM> u) {
  if (layer.uniform) {
    const float s = layer.steepness[0];
    const float m = 150.0f / s;
    const Activation a = layer.activation[0];
    u.array() = (z.array() * s).cwiseMax(-m).cwiseMin(m);
    switch (a) {
      case Activation::kLinear:
        z = u;
        return;
      case Activation::kSigmoidSymmetric:
        z.array() = u.array().tanh();
        return;
      case Activation::kSigmoid:
        z.array() = ((u.array() * -2.0f).exp() + 1.0f).inverse();
        return;
      case Activation::kRelu:
        z.array() = u.array().cwiseMax(0.0f);
        return;
      case Activation::kSoftmax:
        for (Eigen::Index r = 0; r < z.rows(); ++r) {
          const float mx = u.row(r).maxCoeff();
          z.row(r).array() = (u.row(r).array() - mx).exp();
          z.row(r) /= z.row(r).sum();
        }
        return;
      default: {
        const Eigen::Index n = z.size();
        float* zp = z.data();
        const float* up = u.data();
        if (z.outerStride() == z.cols() && u.outerStride() == u.cols()) {
          for (Eigen::Index i = 0; i < n; ++i) zp[i] = ActivationValue(a, up[i]);
        } else {
          for (Eigen::Index r = 0; r < z.rows(); ++r) {
            for (Eigen::Index c = 0; c < z.cols(); ++c) z(r, c) = ActivationValue(a, u(r, c));
          }
        }
        return;
      }
    }
  }
  for (Eigen::Index r = 0; r < z.rows(); ++r) {
    for (Eigen::Index c = 0; c < z.cols(); ++c) {
      const float s = layer.steepness[c];
      const float m = 150.0f / s;
      const float v = std::clamp(z(r, c) * s, -m, m);
      u(r, c) = v;
      z(r, c) = ActivationValue(layer.activation[c], v);
    }
  }
}

namespace {

// y = g(s * z) in place on one sample's layer values (no stored sums).
// Uniform layers take a vectorised path; softmax normalises the vector.
inline void ActivateVector(const Network::Layer& l, float* zp) {
  const int n = l.size;
  Eigen::Map<Eigen::ArrayXf> z(zp, n);
  if (l.uniform) {
    const float s = l.steepness[0];
    const float m = 150.0f / s;
    const Activation a = l.activation[0];
    switch (a) {
      case Activation::kLinear:
        z = (z * s).cwiseMax(-m).cwiseMin(m);
        return;
      case Activation::kSigmoidSymmetric:
        z = (z * s).cwiseMax(-m).cwiseMin(m).tanh();
        return;
      case Activation::kSigmoid:
        z = (((z * s).cwiseMax(-m).cwiseMin(m) * -2.0f).exp() + 1.0f).inverse();
        return;
      case Activation::kRelu:
        z = (z * s).cwiseMax(0.0f).cwiseMin(m);
        return;
      case Activation::kSoftmax: {
        z = (z * s).cwiseMax(-m).cwiseMin(m);
        z = (z - z.maxCoeff()).exp();
        z /= z.sum();
        return;
      }
      default:
        for (int i = 0; i < n; ++i) zp[i] = ActivationValue(a, std::clamp(zp[i] * s, -m, m));
        return;
    }
  }
  for (int i = 0; i < n; ++i) {
    const float s = l.steepness[i];
    const float m = 150.0f / s;
    zp[i] = ActivationValue(l.activation[i], std::clamp(zp[i] * s, -m, m));
  }
}

}  // namespace

void Network::Run(std::span<const float> in, std::span<float> out) const {
  // Layered nets (dense or sparse): one matrix-vector product per layer on
  // the contiguous row-major weights, ping-ponging between two stack
  // buffers; the last layer writes straight into 'out'. Shortcut nets keep
  // all values (every layer reads all earlier ones).
  constexpr int kStack = 2048;
  int max_size = 0;
  for (const auto& l : layers_) max_size = std::max(max_size, l.size);
  const bool layered = topology_ == Topology::kLayered;
  const int need = layered ? 2 * max_size : total_values_;
  float stack_buf[kStack];
  float* buf = stack_buf;
  if (need > kStack) {
    thread_local std::vector<float> heap;
    if (static_cast<int>(heap.size()) < need) heap.resize(need);
    buf = heap.data();
  }
  if (layered) {
    const float* src = in.data();
    for (size_t li = 0; li < layers_.size(); ++li) {
      const Layer& l = layers_[li];
      float* dst = li + 1 == layers_.size() ? out.data()
                                             : buf + (li % 2 == 0 ? 0 : max_size);
      Eigen::Map<Eigen::VectorXf> z(dst, l.size);
      z.noalias() = l.weights.leftCols(l.src_count) *
                    Eigen::Map<const Eigen::VectorXf>(src, l.src_count);
      z += l.weights.col(l.src_count);
      ActivateVector(l, dst);
      src = dst;
    }
    return;
  }
  std::copy(in.begin(), in.begin() + num_inputs_, buf);
  for (const auto& l : layers_) {
    Eigen::Map<const Eigen::VectorXf> src(buf + l.src_offset, l.src_count);
    Eigen::Map<Eigen::VectorXf> z(buf + l.offset, l.size);
    z.noalias() = l.weights.leftCols(l.src_count) * src;
    z += l.weights.col(l.src_count);
    ActivateVector(l, buf + l.offset);
  }
  const Layer& last = layers_.back();
  std::copy(buf + last.offset, buf + last.offset + last.size, out.begin());
}

void Network::RunScaled(std::span<const float> in, std::span<float> out) const {
  thread_local std::vector<float> scaled;
  scaled.assign(in.begin(), in.end());
  scaling_.input.Scale(scaled);
  Run(scaled, out);
  scaling_.output.Descale(out);
}

void Network::RunBatch(std::span<const float> in, size_t rows,
                       std::span<float> out) const {
  constexpr size_t kBlock = 256;
  MatrixRM values(std::min(rows, kBlock), total_values_);
  MatrixRM sums(values.rows(), total_values_);
  for (size_t r0 = 0; r0 < rows; r0 += kBlock) {
    const Eigen::Index n = static_cast<Eigen::Index>(std::min(kBlock, rows - r0));
    values.topLeftCorner(n, num_inputs_) = Eigen::Map<const MatrixRM>(
        in.data() + r0 * num_inputs_, n, num_inputs_);
    for (const auto& l : layers_) {
      auto z = values.block(0, l.offset, n, l.size);
      z.noalias() = values.block(0, l.src_offset, n, l.src_count) *
                    l.weights.leftCols(l.src_count).transpose();
      z.rowwise() += l.weights.col(l.src_count).transpose();
      ActivateBlock(l, z, sums.block(0, l.offset, n, l.size));
    }
    const Layer& last = layers_.back();
    Eigen::Map<MatrixRM>(out.data() + r0 * last.size, n, last.size) =
        values.block(0, last.offset, n, last.size);
  }
}

// ---------------------------------------------------------------------------
// FANN flat layout <-> layers.

Network Network::FromFannLayout(const FannLayout& f, const std::string& origin) {
  const std::string ls = At(origin, 0);
  Require(f.network_type == 0 || f.network_type == 1,
          ls + "network_type must be 0 (layer) or 1 (shortcut), got " +
              std::to_string(f.network_type));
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
  Require(static_cast<int>(f.neurons.size()) == total,
          nline + "expected " + std::to_string(total) + " neurons, got " +
              std::to_string(f.neurons.size()));
  size_t want_conn = 0;
  for (const auto& nr : f.neurons) {
    Require(nr.num_inputs >= 0, nline + "negative number of inputs");
    want_conn += nr.num_inputs;
  }
  Require(f.connections.size() == want_conn,
          cline + "expected " + std::to_string(want_conn) + " connections, got " +
              std::to_string(f.connections.size()));

  Network net;
  net.params_ = f.params;
  net.topology_ = shortcut ? Topology::kShortcut : Topology::kLayered;
  net.connection_rate_ = f.connection_rate;
  net.num_inputs_ = n[0];
  const FannNeuron& in0 = f.neurons[0];
  net.input_activation_ = in0.activation;
  net.input_steepness_ = in0.steepness;
  net.input_bias_activation_ = f.neurons[start[0] + n[0]].activation;
  net.input_bias_steepness_ = f.neurons[start[0] + n[0]].steepness;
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
    l.weights = MatrixRM::Zero(l.size, l.src_count + 1);
    MatrixRM present = MatrixRM::Zero(l.size, l.src_count + 1);
    bool dense = true;
    for (int j = 0; j < l.size; ++j) {
      const int g = start[li] + j;
      const FannNeuron& nr = f.neurons[g];
      const std::string who = "neuron " + std::to_string(g);
      Require(IsValidActivation(nr.activation) && nr.activation != static_cast<int>(Activation::kSoftmax),
              nline + who + " has unknown activation function " +
                  std::to_string(nr.activation));
      Require(std::isfinite(nr.steepness) && nr.steepness > 0,
              nline + who + " has invalid steepness");
      Require(nr.num_inputs >= 1, nline + who + " has no inputs");
      l.activation.push_back(static_cast<Activation>(nr.activation));
      l.steepness.push_back(nr.steepness);
      l.file_count.push_back(nr.num_inputs);
      for (int c = 0; c < nr.num_inputs; ++c, ++conn) {
        const FannConnection& fc = f.connections[conn];
        Require(fc.from != g, cline + who + " is connected to itself");
        Require(fc.from >= 0 && fc.from < total,
                cline + "connection " + std::to_string(conn) + " from neuron " +
                    std::to_string(fc.from) + " out of range");
        Require(std::isfinite(fc.weight),
                cline + "connection " + std::to_string(conn) + " has a non-finite weight");
        int col = -1;
        if (shortcut) {
          if (fc.from < n[0]) col = fc.from;
          else if (fc.from == n[0]) col = l.src_count;
          else if (fc.from < start[li]) col = fc.from - 1;
        } else {
          const int p = static_cast<int>(li) - 1;
          if (fc.from >= start[p] && fc.from <= start[p] + n[p]) col = fc.from - start[p];
        }
        Require(col >= 0, cline + who + " is connected to neuron " +
                              std::to_string(fc.from) +
                              ", which is not in an earlier layer it may use");
        Require(present(j, col) == 0,
                cline + who + " has two connections from neuron " +
                    std::to_string(fc.from));
        present(j, col) = 1;
        l.weights(j, col) = fc.weight;
        l.file_cols.push_back(col);
      }
      if (nr.num_inputs != l.src_count + 1) dense = false;
    }
    if (!shortcut) {
      const int bias_g = start[li] + n[li];
      const FannNeuron& b = f.neurons[bias_g];
      Require(b.num_inputs == 0,
              nline + "bias neuron " + std::to_string(bias_g) + " has inputs");
      l.bias_activation = b.activation;
      l.bias_steepness = b.steepness;
    }
    if (!dense) l.mask = present;
    net.RefreshUniform(l);
    offset += l.size;
    net.layers_.push_back(std::move(l));
  }
  net.total_values_ = offset;
  if (f.softmax_output) {
    Layer& last = net.layers_.back();
    for (int j = 0; j < last.size; ++j) {
      Require(last.activation[j] == Activation::kLinear && last.steepness[j] == last.steepness[0],
              nline + "annloc_output_activation=SOFTMAX needs every output neuron LINEAR "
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
                    std::isfinite(s.new_min[i]) && std::isfinite(s.factor[i]) &&
                    s.factor[i] != 0,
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

FannLayout Network::ToFannLayout() const {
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
      f.neurons.push_back({l.file_count[j],
                           soft ? static_cast<int>(Activation::kLinear)
                                : static_cast<int>(l.activation[j]),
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

std::string Network::Describe() const {
  std::ostringstream os;
  os << "type: " << (topology_ == Topology::kShortcut ? "shortcut" : "layered")
     << (sparse() ? " (sparse, connection rate " + std::to_string(connection_rate_) + ")" : "")
     << "\nlayers:";
  for (int s : layer_sizes()) os << ' ' << s;
  os << "\nconnections: " << num_connections() << " (" << ByteSize()
     << " bytes of weights)\n";
  for (size_t li = 0; li < layers_.size(); ++li) {
    const Layer& l = layers_[li];
    os << "layer " << li + 1 << ": " << l.size << " neurons, ";
    if (l.uniform) {
      os << ActivationName(l.activation[0]) << " steepness " << l.steepness[0];
    } else {
      os << "mixed activations/steepness";
    }
    os << ", weights in [" << l.weights.minCoeff() << ", " << l.weights.maxCoeff()
       << "]\n";
  }
  os << "scaling: " << (scaling_.empty() ? "none" : "stored") << "\n";
  return os.str();
}

}  // namespace annloc::nn
