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

// FANN's fann_linear_func / fann_stepwise macros, evaluated in float.
inline float LinearFunc(float v1, float r1, float v2, float r2, float sum) {
  return (((r2 - r1) * (sum - v1)) / (v2 - v1)) + r1;
}
inline float Stepwise(float v1, float v2, float v3, float v4, float v5,
                      float v6, float r1, float r2, float r3, float r4,
                      float r5, float r6, float min, float max, float sum) {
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

float ActivationValue(Activation a, float u) {
  switch (a) {
    case Activation::kLinear:
      return u;
    case Activation::kThreshold:
      return u < 0 ? 0.0f : 1.0f;
    case Activation::kThresholdSymmetric:
      return u < 0 ? -1.0f : 1.0f;
    case Activation::kSigmoid:
      return static_cast<float>(1.0f / (1.0f + std::exp(-2.0 * u)));
    case Activation::kSigmoidStepwise:
      return Stepwise(-2.64665246009826660156e+00f, -1.47221946716308593750e+00f,
                      -5.49306154251098632812e-01f, 5.49306154251098632812e-01f,
                      1.47221934795379638672e+00f, 2.64665293693542480469e+00f,
                      4.99999988824129104614e-03f, 5.00000007450580596924e-02f,
                      2.50000000000000000000e-01f, 7.50000000000000000000e-01f,
                      9.49999988079071044922e-01f, 9.95000004768371582031e-01f,
                      0.0f, 1.0f, u);
    case Activation::kSigmoidSymmetric:
      return static_cast<float>(2.0f / (1.0f + std::exp(-2.0 * u)) - 1.0f);
    case Activation::kSigmoidSymmetricStepwise:
      return Stepwise(-2.64665293693542480469e+00f, -1.47221934795379638672e+00f,
                      -5.49306154251098632812e-01f, 5.49306154251098632812e-01f,
                      1.47221934795379638672e+00f, 2.64665293693542480469e+00f,
                      -9.90000009536743164062e-01f, -8.99999976158142089844e-01f,
                      -5.00000000000000000000e-01f, 5.00000000000000000000e-01f,
                      8.99999976158142089844e-01f, 9.90000009536743164062e-01f,
                      -1.0f, 1.0f, u);
    case Activation::kGaussian:
      return static_cast<float>(std::exp(static_cast<double>(-u * u)));
    case Activation::kGaussianSymmetric:
      return static_cast<float>(std::exp(static_cast<double>(-u * u)) * 2.0f - 1.0f);
    case Activation::kGaussianStepwise:
      return 0.0f;
    case Activation::kElliot:
      return ((u) / 2.0f) / (1.0f + std::fabs(u)) + 0.5f;
    case Activation::kElliotSymmetric:
      return u / (1.0f + std::fabs(u));
    case Activation::kLinearPiece:
      return u < 0 ? 0.0f : (u > 1 ? 1.0f : u);
    case Activation::kLinearPieceSymmetric:
      return u < -1 ? -1.0f : (u > 1 ? 1.0f : u);
    case Activation::kSinSymmetric:
      return static_cast<float>(std::sin(static_cast<double>(u)));
    case Activation::kCosSymmetric:
      return static_cast<float>(std::cos(static_cast<double>(u)));
    case Activation::kSin:
      return static_cast<float>(std::sin(static_cast<double>(u)) / 2.0f + 0.5f);
    case Activation::kCos:
      return static_cast<float>(std::cos(static_cast<double>(u)) / 2.0f + 0.5f);
    case Activation::kRelu:
      return u < 0 ? 0.0f : u;
    case Activation::kLeakyRelu:
      return u < 0 ? static_cast<float>(u * 0.01) : u;
    case Activation::kSoftmax:
      return std::exp(u);
  }
  return 0.0f;
}

float ActivationDerivative(Activation a, float s, float y, float u) {
  switch (a) {
    case Activation::kLinear:
    case Activation::kLinearPiece:
    case Activation::kLinearPieceSymmetric:
      return s;
    case Activation::kLeakyRelu:
      return u < 0 ? static_cast<float>(s * 0.01) : s;
    case Activation::kRelu:
      // FANN master tests y < 0, which never holds for y = max(0, u), so its
      // ReLU derivative is s everywhere; annloc uses the true one.
      return u < 0 ? 0.0f : s;
    case Activation::kSigmoid:
    case Activation::kSigmoidStepwise: {
      const float v = std::clamp(y, 0.01f, 0.99f);
      return 2.0f * s * v * (1.0f - v);
    }
    case Activation::kSigmoidSymmetric:
    case Activation::kSigmoidSymmetricStepwise: {
      const float v = std::clamp(y, -0.98f, 0.98f);
      return s * (1.0f - (v * v));
    }
    case Activation::kGaussian:
      return -2.0f * u * y * s * s;
    case Activation::kGaussianSymmetric:
      return -2.0f * u * (y + 1.0f) * s * s;
    case Activation::kElliot:
      return s * 1.0f / (2.0f * (1.0f + std::fabs(u)) * (1.0f + std::fabs(u)));
    case Activation::kElliotSymmetric:
      return s * 1.0f / ((1.0f + std::fabs(u)) * (1.0f + std::fabs(u)));
    case Activation::kSinSymmetric:
      return static_cast<float>(s * std::cos(static_cast<double>(s * u)));
    case Activation::kCosSymmetric:
      return static_cast<float>(s * -std::sin(static_cast<double>(s * u)));
    case Activation::kSin:
      return static_cast<float>(s * std::cos(static_cast<double>(s * u)) / 2.0f);
    case Activation::kCos:
      return static_cast<float>(s * -std::sin(static_cast<double>(s * u)) / 2.0f);
    case Activation::kSoftmax:
      return 1.0f;  // Softmax + cross-entropy: delta = t - y directly.
    case Activation::kThreshold:
    case Activation::kThresholdSymmetric:
    case Activation::kGaussianStepwise:
      return 0.0f;
  }
  return 0.0f;
}

}  // namespace annloc::nn
