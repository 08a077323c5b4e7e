#ifndef ANNLOC_NN_FIXED_POINT_H_
#define ANNLOC_NN_FIXED_POINT_H_

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "annloc/nn/network.h"
#include "annloc/nn/train_data.h"

namespace annloc::nn {

// FANN 2.2's fixed-point networks (libfixedfann, FANN_FIX_2.0 files): every
// value is an int holding v * 2^decimal_point; a product is (x * y) >>
// decimal_point in 32-bit integer arithmetic. Execution only.
//
// 'layout' is the network in FANN's flat terms with the fixed-point integers
// in its double fields (weights, steepnesses, bit_fail_limit,
// cascade_candidate_limit, cascade_weight_multiplier, cascade steepnesses);
// the float parameters (learning rate, ...) stay as they are, as in the file.
// layout.scaling is unused (fixed-point files store none).
struct FixedNetwork {
  int decimal_point = 0;  // [0, 30]
  FannLayout layout;
};

// Activations libfixedfann can run: THRESHOLD(_SYMMETRIC), SIGMOID(_STEPWISE)
// and SIGMOID_SYMMETRIC(_STEPWISE) (both always as FANN's stepwise linear
// approximation), LINEAR (which ignores the steepness in fixed point, as
// fann_run does) and LINEAR_PIECE(_SYMMETRIC). Every other function makes
// fann_run raise FANN_E_CANT_USE_ACTIVATION or leave the neuron unset.
bool FixedPointRunnable(Activation a);

// The decimal point fann_save_to_fixed computes for 'net' (its return
// value): (30 - bits) / 2, bits the number of binary digits of the largest
// sum of |w| into one neuron (summed in float, in FANN's connection order).
// Negative for huge weights; the file then says 0.
int FannFixedDecimalPoint(const Network& net);

// The network fann_save_to_fixed writes for 'net': weights, steepnesses and
// the fann_type parameters as (int) floor(v * 2^dp + 0.5). Throws InputError
// naming the neuron and the function if an activation is not
// FixedPointRunnable, or if the net has a SOFTMAX output.
FixedNetwork ToFixed(const Network& net);

// Fixed-point training data: the integers fann_save_train_to_fixed writes,
// (int) (v * 2^decimal_point) (truncated toward zero, as FANN does).
struct FixedData {
  int num_inputs = 0, num_outputs = 0;
  std::vector<int32_t> inputs, outputs;  // row-major
  size_t size() const { return num_inputs ? inputs.size() / num_inputs : 0; }
  std::span<const int32_t> input(size_t i) const {
    return {inputs.data() + i * num_inputs, static_cast<size_t>(num_inputs)};
  }
  std::span<const int32_t> output(size_t i) const {
    return {outputs.data() + i * num_outputs, static_cast<size_t>(num_outputs)};
  }
};
// decimal_point in [0, 30]; throws InputError if a value does not fit an int.
FixedData ToFixedData(const TrainData& data, int decimal_point);

// FANN's fixed-point step tables for multiplier 2^dp (fann_update_stepwise):
// sigmoid outputs near 0.005, 0.05, 0.25, 0.75, 0.95, 0.995 and the net
// sums where they are reached (scaled by multiplier^2); the symmetric ones
// for -0.99 ... 0.99.
struct FixedStepTables {
  int32_t sigmoid_results[6], sigmoid_values[6];
  int32_t symmetric_results[6], symmetric_values[6];
  static FixedStepTables For(int decimal_point);
};

struct FixedTestResult {
  double mse = 0;     // FANN's MSE (float accumulation, symmetric errors halved)
  long bit_fail = 0;  // |error| >= the file's bit_fail_limit
};

// Runs a FixedNetwork bit for bit as libfixedfann's fann_run does
// (including the stepwise sigmoids, integer division in their linear pieces
// and 32-bit wrap-around on overflow). Construction validates the layout and
// throws InputError ("<origin>: ...") for inconsistent files or functions
// that are not FixedPointRunnable. Run() is const and thread-safe.
class FixedRunner {
 public:
  FixedRunner(const FixedNetwork& net, const std::string& origin);

  int num_inputs() const { return num_inputs_; }
  int num_outputs() const { return num_outputs_; }
  int decimal_point() const { return decimal_point_; }
  int32_t multiplier() const { return multiplier_; }

  // in.size() == num_inputs(), out.size() == num_outputs(). Inputs beyond
  // +-multiplier may overflow (FANN prints a warning for them).
  void Run(std::span<const int32_t> in, std::span<int32_t> out) const;
  // fann_test_data: MSE and bit fails over 'data'.
  FixedTestResult Test(const FixedData& data) const;

 private:
  struct Neuron {
    int first_con = 0, last_con = 0;
    int activation = 0;
    int32_t steepness = 0;
  };
  int num_inputs_ = 0, num_outputs_ = 0, output_begin_ = 0;
  int decimal_point_ = 0;
  int32_t multiplier_ = 1;
  int32_t bit_fail_limit_ = 0;
  FixedStepTables tables_{};
  std::vector<Neuron> neurons_;
  std::vector<int> sources_;
  std::vector<int32_t> weights_;
};

}  // namespace annloc::nn

#endif  // ANNLOC_NN_FIXED_POINT_H_
