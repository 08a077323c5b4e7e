#include "annloc/nn/activation.h"

#include <algorithm>
#include <array>
#include <cctype>

namespace annloc::nn {
namespace {

constexpr std::array<std::string_view, kNumActivations> kNames = {
    "LINEAR",
    "THRESHOLD",
    "THRESHOLD_SYMMETRIC",
    "SIGMOID",
    "SIGMOID_STEPWISE",
    "SIGMOID_SYMMETRIC",
    "SIGMOID_SYMMETRIC_STEPWISE",
    "GAUSSIAN",
    "GAUSSIAN_SYMMETRIC",
    "GAUSSIAN_STEPWISE",
    "ELLIOT",
    "ELLIOT_SYMMETRIC",
    "LINEAR_PIECE",
    "LINEAR_PIECE_SYMMETRIC",
    "SIN_SYMMETRIC",
    "COS_SYMMETRIC",
    "SIN",
    "COS",
    "LINEAR_PIECE_RECT",
    "LINEAR_PIECE_RECT_LEAKY",
    "SOFTMAX",
};

constexpr std::array<Activation, kNumActivations> kAll = [] {
  std::array<Activation, kNumActivations> a{};
  for (int i = 0; i < kNumActivations; ++i) a[i] = static_cast<Activation>(i);
  return a;
}();

// FANN's fann_linear_func / fann_stepwise macros, evaluated in T (float in
// float networks; FANN's double build evaluates them in double).
template <typename T>
inline T LinearFunc(T v1, T r1, T v2, T r2, T sum) {
  return (((r2 - r1) * (sum - v1)) / (v2 - v1)) + r1;
}
template <typename T>
inline T Stepwise(T v1, T v2, T v3, T v4, T v5, T v6, T r1, T r2, T r3, T r4, T r5, T r6, T min,
                  T max, T sum) {
  if (sum < v5) {
    if (sum < v3) {
      if (sum < v2) {
        if (sum < v1) return min;
        return LinearFunc(v1, r1, v2, r2, sum);
      }
      return LinearFunc(v2, r2, v3, r3, sum);
    }
    if (sum < v4) return LinearFunc(v3, r3, v4, r4, sum);
    return LinearFunc(v4, r4, v5, r5, sum);
  }
  if (sum < v6) return LinearFunc(v5, r5, v6, r6, sum);
  return max;
}

}  // namespace

std::string_view ActivationName(Activation a) {
  const int i = static_cast<int>(a);
  return IsValidActivation(i) ? kNames[i] : std::string_view("?");
}

std::optional<Activation> ActivationFromName(std::string_view name) {
  std::string up;
  for (char c : name) {
    up.push_back(static_cast<char>(std::toupper(static_cast<unsigned char>(c))));
  }
  if (up.rfind("FANN_", 0) == 0) up = up.substr(5);
  if (up == "RELU") return Activation::kRelu;
  if (up == "LEAKY_RELU") return Activation::kLeakyRelu;
  if (up == "TANH") return Activation::kSigmoidSymmetric;
  for (int i = 0; i < kNumActivations; ++i) {
    if (kNames[i] == up) return static_cast<Activation>(i);
  }
  return std::nullopt;
}

std::span<const Activation> AllActivations() { return kAll; }

std::string ActivationNameList() {
  std::string s;
  for (auto n : kNames) {
    if (!s.empty()) s += ", ";
    s += n;
  }
  return s;
}

bool IsValidActivation(int id) { return id >= 0 && id < kNumActivations; }

bool IsTrainable(Activation a) {
  return a != Activation::kThreshold && a != Activation::kThresholdSymmetric &&
         a != Activation::kGaussianStepwise;
}

bool IsFannSymmetric(Activation a) {
  switch (a) {
    case Activation::kThresholdSymmetric:
    case Activation::kSigmoidSymmetric:
    case Activation::kSigmoidSymmetricStepwise:
    case Activation::kGaussianSymmetric:
    case Activation::kElliotSymmetric:
    case Activation::kLinearPieceSymmetric:
    case Activation::kSinSymmetric:
    case Activation::kCosSymmetric:
      return true;
    default:
      return false;
  }
}

bool NeedsSum(Activation a) {
  switch (a) {
    case Activation::kGaussian:
    case Activation::kGaussianSymmetric:
    case Activation::kElliot:
    case Activation::kElliotSymmetric:
    case Activation::kSinSymmetric:
    case Activation::kCosSymmetric:
    case Activation::kSin:
    case Activation::kCos:
      return true;
    default:
      return false;
  }
}

namespace {

// One implementation for both precisions. The literals follow FANN's source:
// where FANN writes a float literal (0.01f, 2.0f) that value is used in T;
// exp/sin/cos are evaluated in double as in both FANN builds.
template <typename T>
T Value(Activation a, T u) {
  switch (a) {
    case Activation::kLinear:
      return u;
    case Activation::kThreshold:
      return u < 0 ? T(0) : T(1);
    case Activation::kThresholdSymmetric:
      return u < 0 ? T(-1) : T(1);
    case Activation::kSigmoid:
      return static_cast<T>(1.0 / (1.0 + std::exp(-2.0 * u)));
    case Activation::kSigmoidStepwise:
      return Stepwise<T>(T(-2.64665246009826660156e+00), T(-1.47221946716308593750e+00),
                         T(-5.49306154251098632812e-01), T(5.49306154251098632812e-01),
                         T(1.47221934795379638672e+00), T(2.64665293693542480469e+00),
                         T(4.99999988824129104614e-03), T(5.00000007450580596924e-02),
                         T(2.50000000000000000000e-01), T(7.50000000000000000000e-01),
                         T(9.49999988079071044922e-01), T(9.95000004768371582031e-01), T(0), T(1),
                         u);
    case Activation::kSigmoidSymmetric:
      return static_cast<T>(2.0 / (1.0 + std::exp(-2.0 * u)) - 1.0);
    case Activation::kSigmoidSymmetricStepwise:
      return Stepwise<T>(T(-2.64665293693542480469e+00), T(-1.47221934795379638672e+00),
                         T(-5.49306154251098632812e-01), T(5.49306154251098632812e-01),
                         T(1.47221934795379638672e+00), T(2.64665293693542480469e+00),
                         T(-9.90000009536743164062e-01), T(-8.99999976158142089844e-01),
                         T(-5.00000000000000000000e-01), T(5.00000000000000000000e-01),
                         T(8.99999976158142089844e-01), T(9.90000009536743164062e-01), T(-1), T(1),
                         u);
    case Activation::kGaussian:
      return static_cast<T>(std::exp(static_cast<double>(-u * u)));
    case Activation::kGaussianSymmetric:
      return static_cast<T>(std::exp(static_cast<double>(-u * u)) * 2.0 - 1.0);
    case Activation::kGaussianStepwise:
      return T(0);
    case Activation::kElliot:
      return (u / T(2)) / (T(1) + std::fabs(u)) + T(0.5);
    case Activation::kElliotSymmetric:
      return u / (T(1) + std::fabs(u));
    case Activation::kLinearPiece:
      return u < 0 ? T(0) : (u > 1 ? T(1) : u);
    case Activation::kLinearPieceSymmetric:
      return u < -1 ? T(-1) : (u > 1 ? T(1) : u);
    case Activation::kSinSymmetric:
      return static_cast<T>(std::sin(static_cast<double>(u)));
    case Activation::kCosSymmetric:
      return static_cast<T>(std::cos(static_cast<double>(u)));
    case Activation::kSin:
      return static_cast<T>(std::sin(static_cast<double>(u)) / 2.0 + 0.5);
    case Activation::kCos:
      return static_cast<T>(std::cos(static_cast<double>(u)) / 2.0 + 0.5);
    case Activation::kRelu:
      return u < 0 ? T(0) : u;
    case Activation::kLeakyRelu:
      return u < 0 ? static_cast<T>(u * 0.01) : u;
    case Activation::kSoftmax:
      return std::exp(u);
  }
  return T(0);
}

template <typename T>
T Derivative(Activation a, T s, T y, T u) {
  switch (a) {
    case Activation::kLinear:
    case Activation::kLinearPiece:
    case Activation::kLinearPieceSymmetric:
      return s;
    case Activation::kLeakyRelu:
      return u < 0 ? static_cast<T>(s * 0.01) : s;
    case Activation::kRelu:
      // FANN master tests y < 0, which never holds for y = max(0, u), so its
      // ReLU derivative is s everywhere; annloc uses the true one.
      return u < 0 ? T(0) : s;
    case Activation::kSigmoid:
    case Activation::kSigmoidStepwise: {
      const T v = std::clamp(y, T(0.01f), T(0.99f));
      return T(2) * s * v * (T(1) - v);
    }
    case Activation::kSigmoidSymmetric:
    case Activation::kSigmoidSymmetricStepwise: {
      const T v = std::clamp(y, T(-0.98f), T(0.98f));
      return s * (T(1) - (v * v));
    }
    case Activation::kGaussian:
      return T(-2) * u * y * s * s;
    case Activation::kGaussianSymmetric:
      return T(-2) * u * (y + T(1)) * s * s;
    case Activation::kElliot:
      return s * T(1) / (T(2) * (T(1) + std::fabs(u)) * (T(1) + std::fabs(u)));
    case Activation::kElliotSymmetric:
      return s * T(1) / ((T(1) + std::fabs(u)) * (T(1) + std::fabs(u)));
    case Activation::kSinSymmetric:
      return static_cast<T>(s * std::cos(static_cast<double>(s * u)));
    case Activation::kCosSymmetric:
      return static_cast<T>(s * -std::sin(static_cast<double>(s * u)));
    case Activation::kSin:
      return static_cast<T>(s * std::cos(static_cast<double>(s * u)) / 2.0);
    case Activation::kCos:
      return static_cast<T>(s * -std::sin(static_cast<double>(s * u)) / 2.0);
    case Activation::kSoftmax:
      return T(1);  // Softmax + cross-entropy: delta = t - y directly.
    case Activation::kThreshold:
    case Activation::kThresholdSymmetric:
    case Activation::kGaussianStepwise:
      return T(0);
  }
  return T(0);
}

}  // namespace

float ActivationValue(Activation a, float u) { return Value(a, u); }
double ActivationValue(Activation a, double u) { return Value(a, u); }
float ActivationDerivative(Activation a, float s, float y, float u) {
  return Derivative(a, s, y, u);
}
double ActivationDerivative(Activation a, double s, double y, double u) {
  return Derivative(a, s, y, u);
}

}  // namespace annloc::nn
