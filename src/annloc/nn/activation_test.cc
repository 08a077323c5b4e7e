#include "annloc/nn/activation.h"

#include <cmath>
#include <set>
#include <string>

#include "gtest/gtest.h"

namespace annloc::nn {
namespace {

TEST(ActivationTest, NamesRoundTripAndAreUnique) {
  std::set<std::string> names;
  for (Activation a : AllActivations()) {
    const std::string name(ActivationName(a));
    EXPECT_TRUE(names.insert(name).second) << name;
    EXPECT_EQ(ActivationFromName(name), a);
    EXPECT_EQ(ActivationFromName("FANN_" + name), a);
  }
  EXPECT_EQ(names.size(), 21u);
  EXPECT_EQ(ActivationFromName("sigmoid_symmetric"), Activation::kSigmoidSymmetric);
  EXPECT_EQ(ActivationFromName("relu"), Activation::kRelu);
  EXPECT_EQ(static_cast<int>(*ActivationFromName("FANN_COS")), 17);
  EXPECT_FALSE(ActivationFromName("NOPE").has_value());
}

TEST(ActivationTest, TrainableAndSymmetricSets) {
  EXPECT_FALSE(IsTrainable(Activation::kThreshold));
  EXPECT_FALSE(IsTrainable(Activation::kThresholdSymmetric));
  EXPECT_FALSE(IsTrainable(Activation::kGaussianStepwise));
  EXPECT_TRUE(IsTrainable(Activation::kSigmoidStepwise));
  int symmetric = 0;
  for (Activation a : AllActivations()) symmetric += IsFannSymmetric(a);
  EXPECT_EQ(symmetric, 8);
  EXPECT_FALSE(IsFannSymmetric(Activation::kLinear));
  EXPECT_TRUE(IsFannSymmetric(Activation::kCosSymmetric));
}

TEST(ActivationTest, KnownValues) {
  // With FANN's default steepness 0.5, SIGMOID is the logistic of x and
  // SIGMOID_SYMMETRIC is tanh(x / 2); here u = s x is passed directly.
  EXPECT_NEAR(ActivationValue(Activation::kSigmoid, 0.5f), 1 / (1 + std::exp(-1.0)), 1e-7);
  EXPECT_NEAR(ActivationValue(Activation::kSigmoidSymmetric, 0.5f), std::tanh(0.5), 1e-7);
  EXPECT_FLOAT_EQ(ActivationValue(Activation::kSigmoidStepwise, 0.549306154f), 0.75f);
  EXPECT_FLOAT_EQ(ActivationValue(Activation::kSigmoidSymmetricStepwise, 10.0f), 1.0f);
  EXPECT_FLOAT_EQ(ActivationValue(Activation::kGaussianStepwise, 0.3f), 0.0f);
  EXPECT_FLOAT_EQ(ActivationValue(Activation::kLeakyRelu, -2.0f), -0.02f);
  EXPECT_FLOAT_EQ(ActivationValue(Activation::kElliotSymmetric, 1.0f), 0.5f);
  EXPECT_FLOAT_EQ(ActivationValue(Activation::kCos, 0.0f), 1.0f);
}

// d/dx g(s x) numerically against the training derivative. FANN's
// derivatives of GAUSSIAN*, SIN* and COS* carry an extra factor s (a FANN
// quirk kept for agreement), so those are checked at s = 1 only; the
// sigmoid family is checked away from FANN's flat-spot clipping.
TEST(ActivationTest, DerivativesMatchNumericGradient) {
  const float xs[] = {-1.3f, -0.4f, 0.25f, 0.9f, 1.7f};
  for (Activation a : AllActivations()) {
    if (!IsTrainable(a) || a == Activation::kSoftmax || a == Activation::kSigmoidStepwise ||
        a == Activation::kSigmoidSymmetricStepwise) {
      continue;
    }
    const bool extra_s = a == Activation::kGaussian || a == Activation::kGaussianSymmetric ||
                         a == Activation::kSin || a == Activation::kCos ||
                         a == Activation::kSinSymmetric || a == Activation::kCosSymmetric;
    for (float s : {1.0f, 0.5f, 0.8f}) {
      if (extra_s && s != 1.0f) continue;
      for (float x : xs) {
        auto g = [&](double xx) {
          return static_cast<double>(ActivationValue(a, static_cast<float>(s * xx)));
        };
        const double h = 1e-3;
        const double numeric = (g(x + h) - g(x - h)) / (2 * h);
        const float u = s * x, y = ActivationValue(a, u);
        if ((a == Activation::kSigmoid || a == Activation::kElliot) && (y < 0.01f || y > 0.99f))
          continue;
        if ((a == Activation::kSigmoidSymmetric || a == Activation::kElliotSymmetric) &&
            std::fabs(y) > 0.98f)
          continue;
        if ((a == Activation::kLinearPiece && (u < 0 || u > 1)) ||
            (a == Activation::kLinearPieceSymmetric && std::fabs(u) > 1)) {
          continue;  // FANN uses s also where the function is clipped
        }
        EXPECT_NEAR(ActivationDerivative(a, s, y, u), numeric, 2e-3)
            << ActivationName(a) << " s=" << s << " x=" << x;
      }
    }
  }
}

TEST(ActivationTest, FannDerivativeQuirks) {
  // Flat-spot clip: y = 0.999 is treated as 0.98.
  EXPECT_FLOAT_EQ(ActivationDerivative(Activation::kSigmoidSymmetric, 0.5f, 0.999f, 5.0f),
                  0.5f * (1 - 0.98f * 0.98f));
  // LINEAR_PIECE keeps slope s where it is clipped.
  EXPECT_FLOAT_EQ(ActivationDerivative(Activation::kLinearPiece, 0.5f, 1.0f, 3.0f), 0.5f);
  // GAUSSIAN: -2 u y s^2 (doc says -2 x s y s).
  EXPECT_FLOAT_EQ(ActivationDerivative(Activation::kGaussian, 2.0f, 0.5f, 1.0f), -4.0f);
}

}  // namespace
}  // namespace annloc::nn
