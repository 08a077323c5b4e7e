#ifndef ANNLOC_NN_ACTIVATION_H_
#define ANNLOC_NN_ACTIVATION_H_

#include <cmath>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace annloc::nn {

// FANN's activation functions with FANN's numbers (fann_activationfunc_enum in
// fann_data.h of FANN 2.2; 18 and 19 are from FANN master, commit 44bfcee).
// Every function is applied as y = g(u) with u = s * net, s the neuron's
// steepness, and u clamped to |u| <= 150 / s as fann_run does.
enum class Activation : int {
  kLinear = 0,
  kThreshold = 1,
  kThresholdSymmetric = 2,
  kSigmoid = 3,
  kSigmoidStepwise = 4,
  kSigmoidSymmetric = 5,
  kSigmoidSymmetricStepwise = 6,
  kGaussian = 7,
  kGaussianSymmetric = 8,
  kGaussianStepwise = 9,  // Not implemented by FANN 2.2: outputs 0.
  kElliot = 10,
  kElliotSymmetric = 11,
  kLinearPiece = 12,
  kLinearPieceSymmetric = 13,
  kSinSymmetric = 14,
  kCosSymmetric = 15,
  kSin = 16,
  kCos = 17,
  kRelu = 18,       // FANN master: FANN_LINEAR_PIECE_RECT.
  kLeakyRelu = 19,  // FANN master: FANN_LINEAR_PIECE_RECT_LEAKY (slope 0.01).
  kSoftmax = 20,    // annloc only: output layer only; trained with cross-entropy.
};

inline constexpr int kNumActivations = 21;
// Activations a FANN 2.2 .net file can hold (0..17).
inline constexpr int kNumFann22Activations = 18;

// FANN's name without the "FANN_" prefix, e.g. "SIGMOID_SYMMETRIC".
std::string_view ActivationName(Activation a);
// Accepts FANN's names with or without "FANN_", case-insensitive, plus the
// aliases RELU, LEAKY_RELU, TANH (= SIGMOID_SYMMETRIC). nullopt if unknown.
std::optional<Activation> ActivationFromName(std::string_view name);
// Every activation in numeric order (for grids that loop over all of them).
std::span<const Activation> AllActivations();
// Comma-separated list of all names (for help texts and error messages).
std::string ActivationNameList();

// False for THRESHOLD(_SYMMETRIC) (no derivative) and GAUSSIAN_STEPWISE
// (constant 0); FANN refuses or silently learns nothing with them.
bool IsTrainable(Activation a);
// FANN's "symmetric" list whose errors are halved in the MSE (fann_update_MSE):
// 2, 5, 6, 8, 11, 13, 14, 15. LINEAR is not in it.
bool IsFannSymmetric(Activation a);
// True if the function needs u (not only y) for its derivative.
bool NeedsSum(Activation a);
// Valid numeric activation id (0..20).
bool IsValidActivation(int id);

// y = g(u) exactly as FANN 2.2's fann_activation_switch computes it in float
// builds (double-precision exp/sin/cos, rounded to float), and in double
// builds for the double overload. kSoftmax is not an element-wise function;
// here it returns exp(u) (normalised by the caller).
float ActivationValue(Activation a, float u);
double ActivationValue(Activation a, double u);

// The derivative FANN's training uses (fann_activation_derived): from the
// output y, the clamped sum u and the steepness s, including FANN's flat-spot
// clipping of y for the sigmoid family and its extra factor s for Gaussian,
// sin and cos. kThreshold* and kGaussianStepwise give 0. ReLU uses the true
// derivative (0 for u < 0), not FANN master's (s everywhere, a bug).
// The double overload is FANN's double build (same constants, fann_type
// double).
float ActivationDerivative(Activation a, float s, float y, float u);
double ActivationDerivative(Activation a, double s, double y, double u);

}  // namespace annloc::nn

#endif  // ANNLOC_NN_ACTIVATION_H_
