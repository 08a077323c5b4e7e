#ifndef ANNLOC_NN_NETWORK_H_
#define ANNLOC_NN_NETWORK_H_

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "annloc/common/random.h"
#include "annloc/nn/activation.h"
#include "annloc/nn/train_data.h"

namespace annloc::nn {

template <typename T>
class BasicTrainer;

// Row-major matrices; a layer's weights are rows = neurons (FANN order).
template <typename T>
using MatrixRMT = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using MatrixRM = MatrixRMT<float>;
using MatrixRMd = MatrixRMT<double>;

// FANN network types (fann_nettype_enum). A sparse net is kLayered with a
// connection rate below 1.
enum class Topology : int {
  kLayered = 0,   // FANN_NETTYPE_LAYER: layer i -> layer i+1.
  kShortcut = 1,  // FANN_NETTYPE_SHORTCUT: every layer -> all later layers.
};

enum class WeightInit : int {
  kUniform = 0,       // U[init_min, init_max] (FANN's creation default +-0.1).
  kNguyenWidrow = 1,  // Nguyen & Widrow (1990): per-neuron norm 0.7 H^(1/N).
};

// Shared by both precisions; a double network takes these (float) values
// exactly.
struct NetworkOptions {
  // Neurons per layer without bias, input first, output last; >= 2 entries,
  // each in [1, 100000].
  std::vector<int> layers = {2, 3, 1};
  // FANN's default for new networks is SIGMOID_STEPWISE, steepness 0.5.
  Activation hidden_activation = Activation::kSigmoidStepwise;
  Activation output_activation = Activation::kSigmoidStepwise;
  float hidden_steepness = 0.5f;  // (0, 1000]
  float output_steepness = 0.5f;  // (0, 1000]
  Topology topology = Topology::kLayered;
  // Fraction of possible connections, (0, 1]; < 1 only for kLayered
  // (FANN's fann_create_sparse).
  float connection_rate = 1.0f;
  WeightInit init = WeightInit::kUniform;
  float init_min = -0.1f;  // uniform range, init_min < init_max
  float init_max = 0.1f;
  // Throws InputError naming the offending field.
  void Validate() const;
};

// The scalar header lines of a FANN_FLO_2.1 .net file that are not part of
// the structure; kept so that files round-trip byte-identically. Defaults
// are FANN 2.2's (fann_allocate_structure). FANN stores the fann_type ones
// (bit_fail_limit, cascade_candidate_limit, cascade_weight_multiplier, the
// cascade steepnesses) in the network's precision; they are double here so
// that float and double files both round-trip (a float file's values are
// floats widened exactly).
struct FannParams {
  float learning_rate = 0.7f;
  float learning_momentum = 0.0f;
  int training_algorithm = 2;    // fann_train_enum: 2 = RPROP
  int train_error_function = 1;  // 1 = TANH
  int train_stop_function = 0;   // 0 = MSE
  float cascade_output_change_fraction = 0.01f;
  float quickprop_decay = -0.0001f;
  float quickprop_mu = 1.75f;
  float rprop_increase_factor = 1.2f;
  float rprop_decrease_factor = 0.5f;
  float rprop_delta_min = 0.0f;
  float rprop_delta_max = 50.0f;
  float rprop_delta_zero = 0.1f;
  int cascade_output_stagnation_epochs = 12;
  float cascade_candidate_change_fraction = 0.01f;
  int cascade_candidate_stagnation_epochs = 12;
  int cascade_max_out_epochs = 150;
  int cascade_min_out_epochs = 50;
  int cascade_max_cand_epochs = 150;
  int cascade_min_cand_epochs = 50;
  int cascade_num_candidate_groups = 2;
  double bit_fail_limit = 0.35f;  // float build's value; double nets use 0.35
  double cascade_candidate_limit = 1000.0;
  double cascade_weight_multiplier = 0.4f;  // double nets: 0.4
  std::vector<int> cascade_activation_functions = {3, 5, 7, 8, 10, 11, 14, 15, 16, 17};
  std::vector<double> cascade_activation_steepnesses = {0.25, 0.5, 0.75, 1.0};
};

// A network in FANN's flat file terms: what a .net file holds. Weights and
// steepnesses are double, which holds float and double networks exactly.
struct FannNeuron {
  int num_inputs = 0;
  int activation = 0;
  double steepness = 0.0;
};
struct FannConnection {
  int from = 0;  // global neuron index (biases included, FANN numbering)
  double weight = 0.0;
};
struct FannLayout {
  FannParams params;
  float connection_rate = 1.0f;
  int network_type = 0;
  std::vector<int> layer_sizes;  // including bias neurons, as in the file
  bool scale_included = false;
  Scaling scaling;
  std::vector<FannNeuron> neurons;
  std::vector<FannConnection> connections;
  // annloc extension: the output layer is SOFTMAX. The file then lists its
  // neurons as LINEAR (0), so libfann, which ignores the extension line,
  // loads the net and outputs the logits u = s * net (same argmax).
  bool softmax_output = false;
  // Source lines for error messages (0 = unknown).
  int neurons_line = 0, connections_line = 0;
};

// A multi-layer perceptron (layered, shortcut or sparse) with FANN 2.2's
// numerics, in scalar type T: Network (float, the default, like FANN's
// floatfann) or NetworkD (double, like doublefann). Once built it is
// immutable for Run(): Run() is const, allocation-free after the first call
// on a thread, and safe to call from many threads at once. Training happens
// in a Trainer that owns a copy.
template <typename T>
class BasicNetwork {
 public:
  using Scalar = T;
  using Matrix = MatrixRMT<T>;
  using Data = BasicTrainData<T>;

  // One non-input layer. Sources are acts[src_offset, src_offset+src_count)
  // of the concatenated neuron values (inputs first); the bias weight is the
  // last column of 'weights'.
  struct Layer {
    int size = 0;
    int offset = 0;  // index of this layer's first neuron in the values
    int src_offset = 0;
    int src_count = 0;
    Matrix weights;                      // size x (src_count + 1)
    Matrix mask;                         // same shape, 1 = connection exists; empty if dense
    std::vector<Activation> activation;  // per neuron
    std::vector<T> steepness;            // per neuron
    bool uniform = true;                 // one activation and one steepness for the layer
    // File fidelity: the bias neuron's (activation, steepness) triple and,
    // per neuron, its connections' internal columns in file order.
    int bias_activation = 0;
    T bias_steepness = 0;
    std::vector<int> file_count;  // connections per neuron
    std::vector<int> file_cols;   // concatenated column indices
  };

  BasicNetwork() = default;
  // A copy is always ready for the fast Run() path (see mutable_weights).
  BasicNetwork(const BasicNetwork& other);
  BasicNetwork& operator=(const BasicNetwork& other);
  BasicNetwork(BasicNetwork&&) noexcept = default;
  BasicNetwork& operator=(BasicNetwork&&) noexcept = default;
  // Builds and initialises a network; weights drawn from 'rng' (a double
  // network draws the same numbers as a float one with the same seed,
  // unrounded).
  static BasicNetwork Create(const NetworkOptions& options, Rng& rng);
  // Builds a network from FANN's flat description; throws InputError
  // ("<origin>: ...") if it is inconsistent (wrong counts, a neuron wired to
  // itself or to a later neuron, non-finite weights, ...). A double layout
  // read into a float network is rounded to float.
  static BasicNetwork FromFannLayout(const FannLayout& layout,
                                     const std::string& origin = "network");
  FannLayout ToFannLayout() const;
  // The same network in another precision (weights and steepnesses
  // converted; float -> double is exact).
  template <typename U>
  BasicNetwork<U> Cast() const;

  // Forward pass without scaling (like fann_run): in.size() == num_inputs(),
  // out.size() == num_outputs().
  void Run(std::span<const T> in, std::span<T> out) const;
  // Scales the input and descales the output with the stored scaling
  // parameters (identity where none are stored).
  void RunScaled(std::span<const T> in, std::span<T> out) const;
  // Forward pass of 'rows' row-major samples (blocked matrix products);
  // 'out' has rows * num_outputs() values.
  void RunBatch(std::span<const T> in, size_t rows, std::span<T> out) const;

  int num_inputs() const { return num_inputs_; }
  int num_outputs() const { return layers_.empty() ? 0 : layers_.back().size; }
  int num_layers() const { return static_cast<int>(layers_.size()) + 1; }
  // Sizes without bias, input first.
  std::vector<int> layer_sizes() const;
  Topology topology() const { return topology_; }
  float connection_rate() const { return connection_rate_; }
  bool sparse() const;
  // Number of real connections (biases included), like
  // fann_get_total_connections.
  size_t num_connections() const;
  // Bytes of weight storage (the weight matrices; Run() keeps a packed copy
  // of about the same size).
  size_t ByteSize() const;
  const std::vector<Layer>& layers() const { return layers_; }
  Activation output_activation() const;

  const FannParams& fann_params() const { return params_; }
  FannParams& mutable_fann_params() { return params_; }
  const Scaling& scaling() const { return scaling_; }
  // Stores FANN-style per-column scaling fitted on 'data' (both directions).
  void SetScaling(const Data& data, float new_input_min, float new_input_max, float new_output_min,
                  float new_output_max);
  void SetScaling(Scaling s) { scaling_ = std::move(s); }
  void ClearScaling() { scaling_ = {}; }

  // --- Mutators for building and initialisation (not thread-safe). ---
  // Every weight U[min, max] (fann_randomize_weights).
  void RandomizeWeights(T min, T max, Rng& rng);
  // FANN 2.2's fann_init_weights: scale = (0.7 H)^(1/N_in) / (max_in - min_in)
  // over all input values of 'data'; bias weights U[-scale, scale], all other
  // weights U[0, scale]. (Not the true Nguyen-Widrow; see below.)
  void InitWeightsFann(const Data& data, Rng& rng);
  // Nguyen & Widrow (1990): every neuron's non-bias weights U[-1, 1] rescaled
  // to norm beta = 0.7 H^(1/N) (H neurons in the layer, N sources); bias
  // U[-beta, beta]. Assumes inputs roughly in [-1, 1].
  void InitNguyenWidrow(Rng& rng);
  void SetActivation(int layer, Activation a);  // layer >= 1
  void SetSteepness(int layer, T s);            // layer >= 1
  void SetNeuronActivation(int layer, int neuron, Activation a);
  void SetNeuronSteepness(int layer, int neuron, T s);
  // Replaces layer 'layer' (>= 1)'s weights (same shape; the bias weight is
  // the last column; masked-out connections of a sparse net are set to 0).
  void SetWeights(int layer, const Matrix& weights);
  // One weight: neuron 'neuron' of layer 'layer' (>= 1), source column 'col'
  // (the bias is column src_count). Ignored for a masked-out connection.
  void SetWeight(int layer, int neuron, int col, T w);
  // Direct access to a layer's weights (>= 1). Run() cannot see writes
  // through the reference, so after this call it uses a slower path on the
  // weight matrices (still correct) until the network is copied or a mutator
  // above (SetWeights, SetWeight, RandomizeWeights, Init*) repacks it. Prefer
  // SetWeights. Keep masked-out connections of a sparse net at 0.
  Matrix& mutable_weights(int layer) {
    packed_current_ = false;
    return layers_.at(layer - 1).weights;
  }

  // Human-readable multi-line description (annloc nn info).
  std::string Describe() const;

 private:
  template <typename>
  friend class BasicNetwork;
  template <typename>
  friend class BasicTrainer;
  void RefreshUniform(Layer& l);
  void ApplyMask();
  // Rebuilds the packed copies Run() uses; called by every mutator of the
  // weights (and by the Trainer after each epoch).
  void Pack();

  // Per non-input layer, the weights as Run() reads them: transposed to
  // source-major rows of 'stride' values (the layer's neurons contiguous,
  // zero-padded to a multiple of the SIMD packet width 'width'), the bias
  // row last. Run() is then a sequence of broadcast-multiply-adds over
  // contiguous aligned rows; RunBatch and the batch trainers use the same
  // copy (kernels.h).
  struct Packed {
    int width = 0;
    int stride = 0;
    Eigen::Matrix<T, Eigen::Dynamic, 1> w;  // (src_count + 1) * stride
  };

  int num_inputs_ = 0;
  int total_values_ = 0;  // inputs + all layer neurons (no biases)
  Topology topology_ = Topology::kLayered;
  float connection_rate_ = 1.0f;
  std::vector<Layer> layers_;
  std::vector<Packed> packed_;
  int run_scratch_ = 0;          // values of scratch Run() needs
  bool packed_current_ = false;  // packed_ equals the weights
  int input_activation_ = 0;     // file fidelity for the input neurons' triples
  T input_steepness_ = 0;
  int input_bias_activation_ = 0;
  T input_bias_steepness_ = 0;
  FannParams params_;
  Scaling scaling_;
};

using Network = BasicNetwork<float>;
using NetworkD = BasicNetwork<double>;
extern template class BasicNetwork<float>;
extern template class BasicNetwork<double>;
extern template BasicNetwork<double> BasicNetwork<float>::Cast<double>() const;
extern template BasicNetwork<float> BasicNetwork<double>::Cast<float>() const;
extern template BasicNetwork<float> BasicNetwork<float>::Cast<float>() const;
extern template BasicNetwork<double> BasicNetwork<double>::Cast<double>() const;

}  // namespace annloc::nn

#endif  // ANNLOC_NN_NETWORK_H_
