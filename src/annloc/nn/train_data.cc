#include "annloc/nn/train_data.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace annloc::nn {

template <typename T>
size_t BasicTrainData<T>::size() const {
  return num_inputs > 0 ? inputs.size() / num_inputs
                        : (num_outputs > 0 ? outputs.size() / num_outputs : 0);
}

template <typename T>
void BasicTrainData<T>::Add(std::span<const T> in, std::span<const T> out) {
  if (inputs.empty() && outputs.empty() && num_inputs == 0 && num_outputs == 0) {
    num_inputs = static_cast<int>(in.size());
    num_outputs = static_cast<int>(out.size());
  }
  if (static_cast<int>(in.size()) != num_inputs || static_cast<int>(out.size()) != num_outputs) {
    throw std::invalid_argument("TrainData::Add: expected " + std::to_string(num_inputs) +
                                " inputs and " + std::to_string(num_outputs) + " outputs");
  }
  inputs.insert(inputs.end(), in.begin(), in.end());
  outputs.insert(outputs.end(), out.begin(), out.end());
}

template <typename T>
BasicTrainData<T> BasicTrainData<T>::Subset(size_t pos, size_t length) const {
  if (pos + length > size()) throw std::out_of_range("TrainData::Subset");
  BasicTrainData d;
  d.num_inputs = num_inputs;
  d.num_outputs = num_outputs;
  d.inputs.assign(inputs.begin() + pos * num_inputs, inputs.begin() + (pos + length) * num_inputs);
  d.outputs.assign(outputs.begin() + pos * num_outputs,
                   outputs.begin() + (pos + length) * num_outputs);
  return d;
}

template struct BasicTrainData<float>;
template struct BasicTrainData<double>;

namespace {

template <typename T>
ColumnScaling FitColumns(std::span<const T> values, int cols, float new_min, float new_max) {
  ColumnScaling s;
  const size_t rows = cols > 0 ? values.size() / cols : 0;
  s.mean.assign(cols, 0.0f);
  s.deviation.assign(cols, 1.0f);
  s.new_min.assign(cols, new_min);
  s.factor.assign(cols, (new_max - new_min) / 2.0f);
  if (rows == 0) return s;
  for (int c = 0; c < cols; ++c) {
    double sum = 0;
    for (size_t r = 0; r < rows; ++r) sum += values[r * cols + c];
    const double mean = sum / rows;
    double var = 0;
    for (size_t r = 0; r < rows; ++r) {
      const double d = values[r * cols + c] - mean;
      var += d * d;
    }
    const double dev = std::sqrt(var / rows);
    s.mean[c] = static_cast<float>(mean);
    // FANN 2.2 divides by 0 here (libfann/fann #99); a constant column maps to new_min
    // + factor.
    s.deviation[c] = dev > 0 && std::isfinite(dev) ? static_cast<float>(dev) : 1.0f;
  }
  return s;
}

// FANN's fann_scale_input / fann_descale_output arithmetic in T.
template <typename T>
void ScaleRow(const ColumnScaling& s, std::span<T> row) {
  for (size_t c = 0; c < row.size() && c < s.mean.size(); ++c) {
    row[c] = ((row[c] - s.mean[c]) / s.deviation[c] + T(1)) * s.factor[c] + s.new_min[c];
  }
}
template <typename T>
void DescaleRow(const ColumnScaling& s, std::span<T> row) {
  for (size_t c = 0; c < row.size() && c < s.mean.size(); ++c) {
    row[c] = ((row[c] - s.new_min[c]) / s.factor[c] - T(1)) * s.deviation[c] + s.mean[c];
  }
}

}  // namespace

ColumnScaling ColumnScaling::Fit(std::span<const float> values, int cols, float new_min,
                                 float new_max) {
  return FitColumns(values, cols, new_min, new_max);
}
ColumnScaling ColumnScaling::Fit(std::span<const double> values, int cols, float new_min,
                                 float new_max) {
  return FitColumns(values, cols, new_min, new_max);
}
void ColumnScaling::Scale(std::span<float> row) const { ScaleRow(*this, row); }
void ColumnScaling::Scale(std::span<double> row) const { ScaleRow(*this, row); }
void ColumnScaling::Descale(std::span<float> row) const { DescaleRow(*this, row); }
void ColumnScaling::Descale(std::span<double> row) const { DescaleRow(*this, row); }

}  // namespace annloc::nn
