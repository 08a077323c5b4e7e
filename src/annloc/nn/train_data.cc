#include "annloc/nn/train_data.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace annloc::nn {

size_t TrainData::size() const {
  return num_inputs > 0 ? inputs.size() / num_inputs
                        : (num_outputs > 0 ? outputs.size() / num_outputs : 0);
}

void TrainData::Add(std::span<const float> in, std::span<const float> out) {
  if (inputs.empty() && outputs.empty() && num_inputs == 0 && num_outputs == 0) {
    num_inputs = static_cast<int>(in.size());
    num_outputs = static_cast<int>(out.size());
  }
  if (static_cast<int>(in.size()) != num_inputs ||
      static_cast<int>(out.size()) != num_outputs) {
    throw std::invalid_argument("TrainData::Add: expected " +
                                std::to_string(num_inputs) + " inputs and " +
                                std::to_string(num_outputs) + " outputs");
  }
  inputs.insert(inputs.end(), in.begin(), in.end());
  outputs.insert(outputs.end(), out.begin(), out.end());
}

TrainData TrainData::Subset(size_t pos, size_t length) const {
  if (pos + length > size()) throw std::out_of_range("TrainData::Subset");
  TrainData d;
  d.num_inputs = num_inputs;
  d.num_outputs = num_outputs;
  d.inputs.assign(inputs.begin() + pos * num_inputs,
                  inputs.begin() + (pos + length) * num_inputs);
  d.outputs.assign(outputs.begin() + pos * num_outputs,
                   outputs.begin() + (pos + length) * num_outputs);
  return d;
}

ColumnScaling ColumnScaling::Fit(std::span<const float> values, int cols,
                                 float new_min, float new_max) {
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
    // FANN 2.2 divides by 0 here (issue #99); a constant column maps to new_min + factor.
    s.deviation[c] = dev > 0 && std::isfinite(dev) ? static_cast<float>(dev) : 1.0f;
  }
  return s;
}

void ColumnScaling::Scale(std::span<float> row) const {
  for (size_t c = 0; c < row.size() && c < mean.size(); ++c) {
    row[c] = ((row[c] - mean[c]) / deviation[c] + 1.0f) * factor[c] + new_min[c];
  }
}

void ColumnScaling::Descale(std::span<float> row) const {
  for (size_t c = 0; c < row.size() && c < mean.size(); ++c) {
    row[c] = ((row[c] - new_min[c]) / factor[c] - 1.0f) * deviation[c] + mean[c];
  }
}

}  // namespace annloc::nn
