#ifndef ANNLOC_NN_TRAIN_DATA_H_
#define ANNLOC_NN_TRAIN_DATA_H_

#include <cstddef>
#include <span>
#include <vector>

namespace annloc::nn {

// FANN's training data (struct fann_train_data): rows of inputs and targets,
// in the network's scalar type T (float by default, double for double
// networks; see TrainData and TrainDataD).
template <typename T>
struct BasicTrainData {
  using Scalar = T;
  int num_inputs = 0, num_outputs = 0;
  std::vector<T> inputs;   // row-major, size() * num_inputs
  std::vector<T> outputs;  // row-major, size() * num_outputs

  size_t size() const;
  // Appends one sample; the spans must have num_inputs / num_outputs values
  // (throws std::invalid_argument otherwise). On an empty set with zero
  // widths, the first Add() sets the widths.
  void Add(std::span<const T> in, std::span<const T> out);
  std::span<const T> input(size_t i) const {
    return {inputs.data() + i * num_inputs, static_cast<size_t>(num_inputs)};
  }
  std::span<const T> output(size_t i) const {
    return {outputs.data() + i * num_outputs, static_cast<size_t>(num_outputs)};
  }
  // Rows [pos, pos + length) as a new set (fann_subset_train_data).
  BasicTrainData Subset(size_t pos, size_t length) const;
  // The same rows in another scalar type (values converted one by one).
  template <typename U>
  BasicTrainData<U> Cast() const {
    BasicTrainData<U> d;
    d.num_inputs = num_inputs;
    d.num_outputs = num_outputs;
    d.inputs.assign(inputs.begin(), inputs.end());
    d.outputs.assign(outputs.begin(), outputs.end());
    return d;
  }
};

using TrainData = BasicTrainData<float>;
using TrainDataD = BasicTrainData<double>;
extern template struct BasicTrainData<float>;
extern template struct BasicTrainData<double>;

// Per-column linear scaling stored with a network (FANN >= 2.1's
// fann_set_scaling_params): x' = ((x - mean) / deviation + 1) * factor +
// new_min, i.e. mean +- 1 deviation maps to [new_min, new_max], no clipping.
// Unlike FANN 2.2 (libfann/fann #99), a constant column gets deviation 1, never 0.
// The parameters are float in both precisions, as in FANN's double build.
struct ColumnScaling {
  std::vector<float> mean, deviation, new_min, factor;
  size_t size() const { return mean.size(); }
  bool empty() const { return mean.empty(); }
  // Computes the parameters of every column of the row-major 'values'
  // (rows x cols) to map onto [new_min, new_max].
  static ColumnScaling Fit(std::span<const float> values, int cols, float new_min, float new_max);
  static ColumnScaling Fit(std::span<const double> values, int cols, float new_min, float new_max);
  void Scale(std::span<float> row) const;
  void Scale(std::span<double> row) const;
  void Descale(std::span<float> row) const;
  void Descale(std::span<double> row) const;
};

struct Scaling {
  ColumnScaling input, output;
  bool empty() const { return input.empty() && output.empty(); }
};

}  // namespace annloc::nn

#endif  // ANNLOC_NN_TRAIN_DATA_H_
