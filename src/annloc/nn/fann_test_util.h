#ifndef ANNLOC_NN_FANN_TEST_UTIL_H_
#define ANNLOC_NN_FANN_TEST_UTIL_H_

// Test-only functions that move networks and data between libfann and annloc
// in memory, reading FANN's structures the way fann_save does. Never
// included by library code. The FANN build is whichever header the includer
// chose first (floatfann.h by default, or doublefann.h): Scalar is its
// fann_type, and the networks and data are annloc's of that precision.

#if !defined(__doublefann_h__) && !defined(__floatfann_h__)
#include <floatfann.h>
#endif

#include <cstdlib>
#include <vector>

#include "annloc/nn/network.h"
#include "annloc/nn/train_data.h"

namespace annloc::nn::fann_test {

using Scalar = fann_type;
using Net = BasicNetwork<Scalar>;
using Data = BasicTrainData<Scalar>;

inline FannLayout LayoutFromFann(struct fann* ann) {
  FannLayout f;
  f.connection_rate = ann->connection_rate;
  f.network_type = static_cast<int>(ann->network_type);
  f.params.learning_rate = ann->learning_rate;
  f.params.training_algorithm = static_cast<int>(ann->training_algorithm);
  f.params.train_error_function = static_cast<int>(ann->train_error_function);
  struct fann_neuron* first = ann->first_layer->first_neuron;
  for (struct fann_layer* l = ann->first_layer; l != ann->last_layer; ++l) {
    f.layer_sizes.push_back(static_cast<int>(l->last_neuron - l->first_neuron));
    for (struct fann_neuron* n = l->first_neuron; n != l->last_neuron; ++n) {
      f.neurons.push_back({static_cast<int>(n->last_con - n->first_con),
                           static_cast<int>(n->activation_function), n->activation_steepness});
    }
  }
  for (unsigned i = 0; i < ann->total_connections; ++i) {
    f.connections.push_back({static_cast<int>(ann->connections[i] - first), ann->weights[i]});
  }
  return f;
}

inline Net NetworkFromFann(struct fann* ann) {
  return Net::FromFannLayout(LayoutFromFann(ann), "fann");
}

// FANN's weights in its own order.
inline std::vector<Scalar> FannWeights(struct fann* ann) {
  return std::vector<Scalar>(ann->weights, ann->weights + ann->total_connections);
}
inline std::vector<Scalar> AnnlocWeights(const Net& net) {
  std::vector<Scalar> w;
  for (const auto& c : net.ToFannLayout().connections) w.push_back(static_cast<Scalar>(c.weight));
  return w;
}

// Owns a fann_train_data copy of 'd'.
struct FannData {
  struct fann_train_data* d = nullptr;
  explicit FannData(const Data& src) {
    d = fann_create_train(static_cast<unsigned>(src.size()), src.num_inputs, src.num_outputs);
    for (size_t i = 0; i < src.size(); ++i) {
      for (int j = 0; j < src.num_inputs; ++j) d->input[i][j] = src.input(i)[j];
      for (int j = 0; j < src.num_outputs; ++j) d->output[i][j] = src.output(i)[j];
    }
  }
  ~FannData() { fann_destroy_train(d); }
  FannData(const FannData&) = delete;
  FannData& operator=(const FannData&) = delete;
};

// Random data in [-1, 1] from glibc rand() after srand(seed).
inline Data RandomData(unsigned seed, size_t rows, int nin, int nout, float out_lo = -1.0f,
                       float out_hi = 1.0f) {
  srand(seed);
  Data d;
  d.num_inputs = nin;
  d.num_outputs = nout;
  for (size_t i = 0; i < rows; ++i) {
    for (int j = 0; j < nin; ++j) d.inputs.push_back(2.0f * rand() / RAND_MAX - 1.0f);
    for (int j = 0; j < nout; ++j) {
      d.outputs.push_back(out_lo + (out_hi - out_lo) * static_cast<float>(rand()) / RAND_MAX);
    }
  }
  return d;
}

}  // namespace annloc::nn::fann_test

#endif  // ANNLOC_NN_FANN_TEST_UTIL_H_
