#ifndef ANNLOC_LEARNED_SELECTION_TEST_HELPERS_H_
#define ANNLOC_LEARNED_SELECTION_TEST_HELPERS_H_

// Tiny model-selection problems and grids for the tests of the selection
// and of its runner.

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "annloc/common/random.h"
#include "annloc/learned/selection.h"

namespace annloc::selection_testing {

// A smooth 2-input regression y = 0.5 sin(2 x0) + 0.3 x1 on [-1, 1]^2: 12
// training and 4 test samples.
inline SelectionProblem TinySelectionProblem(const std::string& name, uint64_t seed) {
  Rng rng(seed);
  SelectionProblem p;
  p.name = name;
  p.description = "tiny regression";
  for (int i = 0; i < 16; ++i) {
    const float x0 = static_cast<float>(Uniform(rng, -1, 1));
    const float x1 = static_cast<float>(Uniform(rng, -1, 1));
    const float in[2] = {x0, x1};
    const float out[1] = {static_cast<float>(0.5 * std::sin(2 * x0) + 0.3 * x1)};
    (i % 4 == 3 ? p.test : p.train).Add(in, out);
  }
  return p;
}

// 2 methods and 2 x 2 functions, 15 epochs, 2 seeds, 3 hidden neurons.
inline SelectionOptions TinySelectionOptions() {
  SelectionOptions o;
  o.methods = {nn::Algorithm::kRprop, nn::Algorithm::kBatch};
  o.hidden_activations = {nn::Activation::kSigmoidSymmetric, nn::Activation::kLinear};
  o.output_activations = {nn::Activation::kLinear, nn::Activation::kSigmoidSymmetric};
  o.epochs = 15;
  o.seeds = 2;
  o.hidden_neurons = 3;
  o.seed = 7;
  return o;
}

// Two problems whose single method cell (incremental, linear layers, 50
// epochs, 1 seed, divergence factor 1.05) goes wrong: "wild", inputs of size
// 1e3 with incremental steps of 0.7, ends above its untrained MSE (about
// 9.0e4 against 8.2e4): diverged; "broken" has one NaN input, so every
// forward pass over its training set is NaN.
struct FailingSelection {
  std::vector<SelectionProblem> problems;  // wild, broken
  SelectionOptions options;
};
inline FailingSelection FailingSelectionProblems() {
  FailingSelection f;
  SelectionProblem wild = TinySelectionProblem("wild", 3);
  for (float& v : wild.train.inputs) v *= 1000.0f;
  for (float& v : wild.test.inputs) v *= 1000.0f;
  SelectionProblem broken = TinySelectionProblem("broken", 4);
  broken.train.inputs[1] = std::numeric_limits<float>::quiet_NaN();
  f.problems = {wild, broken};
  f.options.methods = {nn::Algorithm::kIncremental};
  f.options.method_hidden = nn::Activation::kLinear;
  f.options.method_output = nn::Activation::kLinear;
  f.options.epochs = 50;
  f.options.seeds = 1;
  f.options.hidden_neurons = 4;
  f.options.divergence_factor = 1.05;
  return f;
}

}  // namespace annloc::selection_testing

#endif  // ANNLOC_LEARNED_SELECTION_TEST_HELPERS_H_
