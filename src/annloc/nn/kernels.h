#ifndef ANNLOC_NN_KERNELS_H_
#define ANNLOC_NN_KERNELS_H_

// Internal to the nn layer (network.cc, trainer.cc): the SIMD kernels shared
// by Network::Run / RunBatch and the trainers. Not part of the API.
//
// Two layouts:
// - Packed (Run, RunBatch, batch training): a layer's weights transposed to
//   source-major rows of 'stride' values (its neurons contiguous, padded to
//   the packet width; the bias row last), and a block of samples' values
//   sample-major, one padded row per sample. The products are broadcast
//   multiply-adds over whole rows with register tiles of samples x packets
//   (PackedForward, PackedSlopes), with no packing of the operands (Eigen's
//   GEMM repacks both operands on every call, which costs more than the
//   arithmetic for these small layers).
// - Column-major (incremental training, one sample at a time): the values of
//   all non-input neurons in one column-major matrix (ForwardLayer).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <type_traits>

#include "annloc/nn/activation.h"
#include "annloc/nn/network.h"

namespace annloc::nn::kernels {

namespace ei = Eigen::internal;

// Eigen's packet types are vector types with alignment attributes, which GCC
// warns about when they are template arguments (harmless: only their size
// and operations are used; Eigen silences the same warning internally).
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wignored-attributes"
#endif

// The widest SIMD packet of T and its halves (Eigen's packet types for the
// compile target, e.g. 16, 8 and 4 floats or 8, 4 and 2 doubles with
// AVX-512; without AVX some coincide).
template <typename T>
struct Packets {
  using P1 = typename ei::packet_traits<T>::type;
  using P2 = typename ei::unpacket_traits<P1>::half;
  using P3 = typename ei::unpacket_traits<P2>::half;
};
template <typename P>
constexpr int kWidth = ei::unpacket_traits<P>::size;

// Calls f(P{}) with the packet type of width 'width' (one of Packets<T>).
template <typename T, typename F>
void WithPacket(int width, F&& f) {
  using Q = Packets<T>;
  if (width == kWidth<typename Q::P1>) {
    f(typename Q::P1{});
  } else if (width == kWidth<typename Q::P2>) {
    f(typename Q::P2{});
  } else {
    f(typename Q::P3{});
  }
}

// One contiguous run of a layer's sources in a block, sample-major: sample
// r's 'count' values start at data + r * ld; they are rows [row, row +
// count) of the layer's packed weights.
template <typename T>
struct SourceRun {
  const T* data = nullptr;
  int ld = 0;
  int count = 0;
  int row = 0;
};

// z rows r0 .. r0+M-1, packets [col0, col0 + C*W) of 'stride'-wide rows:
// bias row + sum over the runs of x[r][k] * w[k]. M x C accumulators.
template <typename P, int C, int M, typename T>
inline void ForwardTile(const SourceRun<T>* runs, int num_runs, const T* w, int stride,
                        int bias_row, int r0, int col0, T* z, int ldz) {
  constexpr int W = kWidth<P>;
  P acc[M][C];
  for (int c = 0; c < C; ++c) {
    const P b = ei::pload<P>(w + static_cast<size_t>(bias_row) * stride + col0 + c * W);
    for (int m = 0; m < M; ++m) acc[m][c] = b;
  }
  for (int q = 0; q < num_runs; ++q) {
    const SourceRun<T>& s = runs[q];
    const T* x = s.data + static_cast<size_t>(r0) * s.ld;
    const T* wk = w + static_cast<size_t>(s.row) * stride + col0;
    for (int k = 0; k < s.count; ++k, wk += stride) {
      P wv[C];
      for (int c = 0; c < C; ++c) wv[c] = ei::pload<P>(wk + c * W);
      for (int m = 0; m < M; ++m) {
        const P xb = ei::pset1<P>(x[static_cast<size_t>(m) * s.ld + k]);
        for (int c = 0; c < C; ++c) acc[m][c] = ei::pmadd(wv[c], xb, acc[m][c]);
      }
    }
  }
  for (int m = 0; m < M; ++m) {
    for (int c = 0; c < C; ++c) {
      ei::pstore(z + static_cast<size_t>(r0 + m) * ldz + col0 + c * W, acc[m][c]);
    }
  }
}

// z (n x stride, row stride ldz) = the layer's pre-activations (bias
// included) for n samples: tiles of 8 samples x 2 packets.
template <typename T>
void PackedForward(const SourceRun<T>* runs, int num_runs, const T* w, int width, int stride,
                   int bias_row, int n, T* z, int ldz) {
  WithPacket<T>(width, [&](auto packet) {
    using P = decltype(packet);
    constexpr int W = kWidth<P>;
    const int packets = stride / W;
    for (int p = 0; p < packets; p += 2) {
      const int col0 = p * W;
      const bool two = p + 1 < packets;
      int r = 0;
      for (; r + 8 <= n; r += 8) {
        if (two) {
          ForwardTile<P, 2, 8>(runs, num_runs, w, stride, bias_row, r, col0, z, ldz);
        } else {
          ForwardTile<P, 1, 8>(runs, num_runs, w, stride, bias_row, r, col0, z, ldz);
        }
      }
      for (; r + 4 <= n; r += 4) {
        if (two) {
          ForwardTile<P, 2, 4>(runs, num_runs, w, stride, bias_row, r, col0, z, ldz);
        } else {
          ForwardTile<P, 1, 4>(runs, num_runs, w, stride, bias_row, r, col0, z, ldz);
        }
      }
      for (; r < n; ++r) {
        if (two) {
          ForwardTile<P, 2, 1>(runs, num_runs, w, stride, bias_row, r, col0, z, ldz);
        } else {
          ForwardTile<P, 1, 1>(runs, num_runs, w, stride, bias_row, r, col0, z, ldz);
        }
      }
    }
  });
}

// Slope rows s.row + k0 .. + M-1, packets [col0, col0 + C*W):
// += sum over the n samples of x[r][k] * d[r]. M x C accumulators.
template <typename P, int C, int M, typename T>
inline void SlopeTile(const SourceRun<T>& s, int k0, const T* d, int ldd, int n, T* g, int stride,
                      int col0) {
  constexpr int W = kWidth<P>;
  P acc[M][C];
  T* g0 = g + static_cast<size_t>(s.row + k0) * stride + col0;
  for (int m = 0; m < M; ++m) {
    for (int c = 0; c < C; ++c)
      acc[m][c] = ei::pload<P>(g0 + static_cast<size_t>(m) * stride + c * W);
  }
  for (int r = 0; r < n; ++r) {
    P dv[C];
    for (int c = 0; c < C; ++c)
      dv[c] = ei::pload<P>(d + static_cast<size_t>(r) * ldd + col0 + c * W);
    const T* x = s.data + static_cast<size_t>(r) * s.ld + k0;
    for (int m = 0; m < M; ++m) {
      const P xb = ei::pset1<P>(x[m]);
      for (int c = 0; c < C; ++c) acc[m][c] = ei::pmadd(dv[c], xb, acc[m][c]);
    }
  }
  for (int m = 0; m < M; ++m) {
    for (int c = 0; c < C; ++c) ei::pstore(g0 + static_cast<size_t>(m) * stride + c * W, acc[m][c]);
  }
}

// g (packed like the weights: source rows of 'stride', bias row last) +=
// the slopes d^T [sources] of n samples whose deltas are d (n x stride, row
// stride ldd): tiles of 8 sources x 2 packets; the bias row += sum of d.
template <typename T>
void PackedSlopes(const SourceRun<T>* runs, int num_runs, const T* d, int ldd, int width,
                  int stride, int bias_row, int n, T* g) {
  WithPacket<T>(width, [&](auto packet) {
    using P = decltype(packet);
    constexpr int W = kWidth<P>;
    const int packets = stride / W;
    for (int p = 0; p < packets; p += 2) {
      const int col0 = p * W;
      const bool two = p + 1 < packets;
      // Tiles of 8 sources, the rest in tiles of 4, 2, 1 (independent
      // accumulator chains, whose latency a single chain would expose).
      auto tiles = [&](auto c_tag) {
        constexpr int C = decltype(c_tag)::value;
        for (int q = 0; q < num_runs; ++q) {
          const SourceRun<T>& s = runs[q];
          int k = 0;
          for (; k + 8 <= s.count; k += 8) SlopeTile<P, C, 8>(s, k, d, ldd, n, g, stride, col0);
          if (k + 4 <= s.count) {
            SlopeTile<P, C, 4>(s, k, d, ldd, n, g, stride, col0);
            k += 4;
          }
          if (k + 2 <= s.count) {
            SlopeTile<P, C, 2>(s, k, d, ldd, n, g, stride, col0);
            k += 2;
          }
          if (k < s.count) SlopeTile<P, C, 1>(s, k, d, ldd, n, g, stride, col0);
        }
      };
      if (two) {
        tiles(std::integral_constant<int, 2>{});
      } else {
        tiles(std::integral_constant<int, 1>{});
      }
    }
  });
  T* bias = g + static_cast<size_t>(bias_row) * stride;
  for (int r = 0; r < n; ++r) {
    const T* dr = d + static_cast<size_t>(r) * ldd;
    for (int j = 0; j < stride; ++j) bias[j] += dr[j];
  }
}

#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

// Layer 'li''s sources as runs over the block's inputs x (ld num_inputs) and
// the earlier layers' sample-major values (values[m] with row stride
// strides[m]); returns the number of runs written to 'runs' (at most li + 1).
template <typename T, typename Layer>
int LayerRuns(const std::vector<Layer>& layers, size_t li, int num_inputs, const T* x,
              const T* const* values, const int* strides, SourceRun<T>* runs) {
  const Layer& l = layers[li];
  const int lo = l.src_offset, hi = l.src_offset + l.src_count;
  int n = 0;
  auto add = [&](const T* data, int ld, int first, int count) {
    const int a = std::max(lo, first), b = std::min(hi, first + count);
    if (a < b) runs[n++] = {data + (a - first), ld, b - a, a - lo};
  };
  add(x, num_inputs, 0, num_inputs);
  for (size_t m = 0; m < li; ++m) add(values[m], strides[m], layers[m].offset, layers[m].size);
  return n;
}

template <typename T>
using MatrixCM = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor>;
template <typename T>
using BlockRef = Eigen::Ref<MatrixCM<T>>;
template <typename T>
using ConstRowMap = Eigen::Map<const MatrixRMT<T>>;

// True if the training derivative of 'a' needs the clamped sum u.
inline bool DerivativeNeedsSum(Activation a) {
  return NeedsSum(a) || a == Activation::kRelu || a == Activation::kLeakyRelu;
}
template <typename Layer>
bool LayerNeedsSum(const Layer& l) {
  for (Activation a : l.activation) {
    if (DerivativeNeedsSum(a)) return true;
  }
  return false;
}

// Where a layer's sources are: the first 'inputs' are network inputs
// (columns [src_offset, src_offset + inputs) of the data), the remaining
// 'hidden' are value columns [hidden_offset, hidden_offset + hidden).
struct Sources {
  int inputs = 0, hidden = 0, hidden_offset = 0;
};
template <typename Layer>
Sources SourcesOf(const Layer& l, int num_inputs) {
  Sources s;
  s.inputs = std::clamp(num_inputs - l.src_offset, 0, l.src_count);
  s.hidden = l.src_count - s.inputs;
  s.hidden_offset = std::max(0, l.src_offset - num_inputs);
  return s;
}

// True for the element-wise functions the kernels vectorise.
inline bool IsVectorised(Activation a) {
  return a == Activation::kLinear || a == Activation::kSigmoidSymmetric ||
         a == Activation::kSigmoid || a == Activation::kRelu;
}

// y = g(u) on 'count' contiguous values, for IsVectorised(a).
template <typename T>
void ActivateFlat(Activation a, T* p, Eigen::Index count) {
  Eigen::Map<Eigen::Array<T, Eigen::Dynamic, 1>> y(p, count);
  switch (a) {
    case Activation::kSigmoidSymmetric:
      if constexpr (std::is_same_v<T, float>) {
        y = y.tanh();  // Eigen's vectorised rational tanh
      } else {
        y = T(2) / (T(1) + (y * T(-2)).exp()) - T(1);  // FANN's formula
      }
      return;
    case Activation::kSigmoid:
      y = ((y * T(-2)).exp() + T(1)).inverse();
      return;
    case Activation::kRelu:
      y = y.cwiseMax(T(0));
      return;
    default:
      return;
  }
}

// y = g(s z) on a sample-major block z (n rows of 'ld' values, the layer's
// size first; the bias is already in z) and, if 'u' is non-null (same
// shape), the clamped s z there (FANN's "sum"). Uniform vectorised functions
// run over whole rows including the padding (which stays finite: z = 0
// there); softmax normalises each row's first size values.
template <typename T, typename Layer>
void ActivateRows(const Layer& l, T* z, int ld, Eigen::Index n, T* u) {
  if (l.uniform && IsVectorised(l.activation[0])) {
    const T s = l.steepness[0];
    const T m = T(150) / s;
    Eigen::Map<Eigen::Array<T, Eigen::Dynamic, 1>> y(z, n * ld);
    y = (y * s).cwiseMax(-m).cwiseMin(m);
    if (u) std::copy(z, z + n * ld, u);
    ActivateFlat(l.activation[0], z, n * ld);
    return;
  }
  if (l.uniform && l.activation[0] == Activation::kSoftmax) {
    // Vectorised per row (Eigen's exp, as the sigmoids): a classifier's
    // output layer is most of its training time (willow's 256 regions).
    const T s = l.steepness[0];
    const T m = T(150) / s;
    for (Eigen::Index r = 0; r < n; ++r) {
      Eigen::Map<Eigen::Array<T, Eigen::Dynamic, 1>> v(z + r * ld, l.size);
      v = (v * s).cwiseMax(-m).cwiseMin(m);
      if (u) std::copy_n(v.data(), l.size, u + r * ld);
      v = (v - v.maxCoeff()).exp();
      v /= v.sum();
    }
    return;
  }
  for (Eigen::Index r = 0; r < n; ++r) {
    T* zr = z + r * ld;
    for (int j = 0; j < l.size; ++j) {
      const T s = l.steepness[j];
      const T m = T(150) / s;
      const T v = std::clamp(zr[j] * s, -m, m);
      if (u) u[r * ld + j] = v;
      zr[j] = l.activation[j] == Activation::kSoftmax ? v : ActivationValue(l.activation[j], v);
    }
    if (l.activation[0] == Activation::kSoftmax) {
      T mx = zr[0];
      for (int j = 1; j < l.size; ++j) mx = std::max(mx, zr[j]);
      T sum = 0;
      for (int j = 0; j < l.size; ++j) sum += zr[j] = std::exp(zr[j] - mx);
      for (int j = 0; j < l.size; ++j) zr[j] /= sum;
    }
  }
}

// Column-major variant for ForwardLayer: z (n x size) holds W x without the
// bias; makes it y = g(s (z + b)) column by column (b the layer's bias
// weights) and, if 'u' is non-null, stores the clamped s (z + b) there.
template <typename T, typename Layer>
void ActivateColumns(const Layer& l, BlockRef<T> z, BlockRef<T>* u) {
  const Eigen::Index n = z.rows();
  if (l.uniform && IsVectorised(l.activation[0]) && z.outerStride() == n &&
      (!u || u->outerStride() == n)) {
    // Contiguous block (full blocks; single samples): one pass over all.
    T* p = z.data();
    for (int j = 0; j < l.size; ++j) {
      const T b = l.weights(j, l.src_count);
      for (Eigen::Index r = 0; r < n; ++r) p[j * n + r] += b;
    }
    const T s = l.steepness[0];
    const T m = T(150) / s;
    Eigen::Map<Eigen::Array<T, Eigen::Dynamic, 1>> y(p, n * l.size);
    y = (y * s).cwiseMax(-m).cwiseMin(m);
    if (u) std::copy(p, p + n * l.size, u->data());
    ActivateFlat(l.activation[0], p, n * l.size);
    return;
  }
  for (int j = 0; j < l.size; ++j) {
    const T s = l.steepness[j];
    const T m = T(150) / s;
    const T b = l.weights(j, l.src_count);
    auto zc = z.col(j).array();
    zc = ((zc + b) * s).cwiseMax(-m).cwiseMin(m);
    if (u) u->col(j) = zc.matrix();
    const Activation a = l.activation[j];
    if (IsVectorised(a)) {
      ActivateFlat(a, z.col(j).data(), n);
    } else if (a != Activation::kSoftmax) {
      for (Eigen::Index r = 0; r < n; ++r) zc(r) = ActivationValue(a, zc(r));
    }
  }
  if (l.activation[0] == Activation::kSoftmax) {
    for (Eigen::Index r = 0; r < n; ++r) {
      T mx = z(r, 0);
      for (int j = 1; j < l.size; ++j) mx = std::max(mx, z(r, j));
      T sum = 0;
      for (int j = 0; j < l.size; ++j) sum += z(r, j) = std::exp(z(r, j) - mx);
      for (int j = 0; j < l.size; ++j) z(r, j) /= sum;
    }
  }
}

// Forward pass of one layer over a block: the layer's value columns of
// 'values' (n rows) from the block's inputs 'x' (n x num_inputs, row-major)
// and the earlier layers' values. 'sums' (same shape as 'values') receives u
// for layers whose derivative needs it, if non-null.
template <typename T, typename Layer>
void ForwardLayer(const Layer& l, int num_inputs, const ConstRowMap<T>& x, BlockRef<T> values,
                  BlockRef<T>* sums) {
  const Eigen::Index n = x.rows();
  const Sources src = SourcesOf(l, num_inputs);
  auto z = values.block(0, l.offset - num_inputs, n, l.size);
  if (src.inputs > 0) {
    z.noalias() =
        x.middleCols(l.src_offset, src.inputs) * l.weights.leftCols(src.inputs).transpose();
  }
  if (src.hidden > 0) {
    const auto h = values.block(0, src.hidden_offset, n, src.hidden);
    const auto w = l.weights.middleCols(src.inputs, src.hidden).transpose();
    if (src.inputs > 0) {
      z.noalias() += h * w;
    } else {
      z.noalias() = h * w;
    }
  }
  BlockRef<T> zr(z);
  if (sums && LayerNeedsSum(l)) {
    BlockRef<T> u(sums->block(0, l.offset - num_inputs, n, l.size));
    ActivateColumns<T>(l, zr, &u);
  } else {
    ActivateColumns<T>(l, zr, nullptr);
  }
}

}  // namespace annloc::nn::kernels

#endif  // ANNLOC_NN_KERNELS_H_
