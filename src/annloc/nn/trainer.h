#ifndef ANNLOC_NN_TRAINER_H_
#define ANNLOC_NN_TRAINER_H_

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "annloc/common/random.h"
#include "annloc/nn/network.h"
#include "annloc/nn/train_data.h"

namespace annloc {
class ThreadPool;  // common/parallel.h
}  // namespace annloc

namespace annloc::nn {

// Training algorithms. 0..4 are FANN's (fann_train_enum) with FANN's update
// rules; 5..7 are annloc's.
enum class Algorithm : int {
  kIncremental = 0,  // per-sample back-propagation with momentum
  kBatch = 1,        // full-batch gradient step, lr / num_data
  kRprop = 2,        // FANN's iRPROP- (moves +step on a zeroed slope; libfann/fann #85)
  kQuickprop = 3,    // Fahlman (1988), as fann_update_weights_quickprop
  kSarprop = 4,      // Treadgold & Gedeon (1998), as fann_update_weights_sarprop
  kIrpropMinus = 5,  // iRPROP- (Igel & Huesken 2000): no step on a sign change
  kIrpropPlus = 6,   // iRPROP+ (Igel & Huesken 2000): weight backtracking
  kAdam = 7,         // Kingma & Ba (2015) on the mean gradient
};
inline constexpr int kNumAlgorithms = 8;

// CLI names: incremental, batch, rprop, quickprop, sarprop, irprop-, irprop+,
// adam.
std::string_view AlgorithmName(Algorithm a);
std::optional<Algorithm> AlgorithmFromName(std::string_view name);
std::span<const Algorithm> AllAlgorithms();

// fann_errorfunc_enum and fann_stopfunc_enum.
enum class ErrorFunction : int { kLinear = 0, kTanh = 1 };
enum class StopFunction : int { kMse = 0, kBit = 1 };

// Shared by both precisions: the rates and factors are float, as in FANN's
// double build (struct fann keeps them float there too).
struct TrainerOptions {
  Algorithm algorithm = Algorithm::kRprop;
  // FANN's default TANH error function e = ln((1+d)/(1-d)), d the (halved
  // for symmetric outputs) difference; ignored for SOFTMAX outputs, which
  // always use cross-entropy.
  ErrorFunction error_function = ErrorFunction::kTanh;
  StopFunction stop_function = StopFunction::kMse;
  int max_epochs = 1000;               // epochs per Train() call, >= 0
  float desired_error = 0.0f;          // FANN MSE (or bit-fail count) to stop at, >= 0
  float bit_fail_limit = 0.35f;        // |d| at or above this is a failed bit, > 0
  float learning_rate = 0.7f;          // incremental, batch, quickprop; > 0
  float learning_momentum = 0.0f;      // incremental only; [0, 1)
  float rprop_increase_factor = 1.2f;  // > 1
  float rprop_decrease_factor = 0.5f;  // (0, 1)
  float rprop_delta_min = 0.0f;        // >= 0
  float rprop_delta_max = 50.0f;       // > delta_min
  float rprop_delta_zero = 0.1f;       // initial step, > 0
  float quickprop_decay = -0.0001f;    // <= 0
  float quickprop_mu = 1.75f;          // > 0
  float sarprop_weight_decay_shift = -6.644f;
  float sarprop_step_error_threshold_factor = 0.1f;
  float sarprop_step_error_shift = 1.385f;
  float sarprop_temperature = 0.015f;
  float adam_learning_rate = 0.001f;  // > 0
  float adam_beta1 = 0.9f;            // [0, 1)
  float adam_beta2 = 0.999f;          // [0, 1)
  float adam_epsilon = 1e-8f;         // > 0
  // Samples per Adam update, [0, 2^31). 0 (default): one update per epoch on
  // the mean gradient of all samples. B > 0: mini-batch Adam (Kingma & Ba
  // 2015, Algorithm 1): each epoch visits the samples in a fresh order drawn
  // from 'seed' and updates after every B of them (the last batch may be
  // smaller), so an epoch of N samples makes ceil(N / B) updates. Far fewer
  // epochs then reach a given error on large sets (a 256-region classifier
  // on 140k scans). Adam only.
  int batch_size = 0;
  // Shuffle the sample order each epoch (incremental training and FANN-order
  // mode; the batch gradient does not depend on the order).
  bool shuffle = false;
  uint64_t seed = 1;  // shuffling and SARPROP's random steps
  // Optional source of U[0, 1] draws for SARPROP's random step (FANN uses
  // rand() / RAND_MAX; a test can pass exactly that to reproduce libfann).
  // Empty: draws from the trainer's own Rng seeded with 'seed'.
  std::function<float()> sarprop_uniform;
  // Worker threads over chunks of sample blocks, [1, 256]; the trained
  // weights are the same, bit for bit, whatever the count.
  int threads = 1;
  // FANN-exact mode: every sample processed in order with FANN's own
  // arithmetic and summation order (float for Trainer, double for TrainerD,
  // as libfann / libdoublefann; slow, for verification against them).
  // The default fast path uses blocked matrix products, whose different
  // rounding makes trajectories close but not bit-identical.
  bool fann_order = false;

  void Validate() const;
  // FANN's parameters as stored in a .net file.
  static TrainerOptions FromFannParams(const FannParams& p);
};

// Error of a network on a data set. mse_fann is FANN's MSE (errors of
// symmetric outputs halved before squaring, so 1/4 of the usual for tanh);
// mse is the conventional mean over all outputs of (target - output)^2.
struct TestResult {
  double mse_fann = 0;
  double mse = 0;
  long bit_fail = 0;
};
template <typename T>
TestResult Evaluate(const BasicNetwork<T>& net, const BasicTrainData<T>& data,
                    float bit_fail_limit = 0.35f);
extern template TestResult Evaluate(const Network&, const TrainData&, float);
extern template TestResult Evaluate(const NetworkD&, const TrainDataD&, float);

struct EpochStats {
  int epoch = 0;  // 1-based, counted over the trainer's life
  // Training error measured during the epoch with the weights from before
  // its update (what fann_train_epoch returns).
  double mse_fann = 0, mse = 0;
  long bit_fail = 0;
  // Error on the validation set after the update (NaN without one).
  double test_mse_fann = std::numeric_limits<double>::quiet_NaN();
  double test_mse = std::numeric_limits<double>::quiet_NaN();
};

template <typename T>
struct BasicTrainResult {
  std::vector<EpochStats> curve;
  // Lowest validation FANN MSE (training MSE without validation).
  int best_epoch = 0;
  double best_mse_fann = std::numeric_limits<double>::infinity();
  // Weights at best_epoch (only when a validation set was given).
  std::optional<BasicNetwork<T>> best_network;
  bool reached_desired_error = false;
  bool stopped_by_callback = false;
};
using TrainResult = BasicTrainResult<float>;
using TrainResultD = BasicTrainResult<double>;

// Trains a copy of a network. A Trainer owns all of its state (weights,
// steps, previous slopes, epoch counters, random engine); different Trainers
// may run concurrently. Results are deterministic for given options (seed,
// threads) and data. Trainer trains float networks (Network), TrainerD
// double ones (NetworkD) with the same algorithms in double arithmetic, as
// libdoublefann does (whose MSE accumulator stays a float).

template <typename T>
class BasicTrainer {
 public:
  using Scalar = T;
  using Net = BasicNetwork<T>;
  using Data = BasicTrainData<T>;
  using Matrix = MatrixRMT<T>;
  using Result = BasicTrainResult<T>;
  using Callback = std::function<bool(const EpochStats&)>;  // false stops

  BasicTrainer(Net net, TrainerOptions options);
  ~BasicTrainer();
  BasicTrainer(BasicTrainer&&) noexcept;
  BasicTrainer& operator=(BasicTrainer&&) noexcept;

  // One epoch over 'data' (like fann_train_epoch). Throws InputError if the
  // data's widths do not match the network or it is empty.
  EpochStats TrainEpoch(const Data& data);
  // Up to options.max_epochs epochs; stops at the desired error, or when the
  // callback returns false. 'validation' may be null.
  Result Train(const Data& data, const Data* validation = nullptr, const Callback& callback = {});

  // FANN's slopes (-dE/dw summed over the data, E the training error
  // function) at the current weights, without training; for gradient checks.
  std::vector<Matrix> Slopes(const Data& data);

  const Net& network() const { return net_; }
  Net TakeNetwork() { return std::move(net_); }
  const TrainerOptions& options() const { return options_; }
  int epoch() const { return epoch_; }

  // Training state (steps, previous slopes/steps, Adam moments, epoch
  // counters, random engine) as text. Saving after epoch k, then loading it
  // into a Trainer built from the network saved at epoch k, continues
  // exactly as the uninterrupted run would.
  std::string SaveState() const;
  // Throws InputError if the state does not fit this network/algorithm.
  void LoadState(const std::string& state);

 private:
  struct Workspace;
  struct ChunkSums;
  enum class SlopeUse { kAssign, kApply };
  void CheckData(const Data& data) const;
  void BlockPass(const Data& data, size_t r0, size_t r1, Workspace& w, std::vector<Matrix>& slopes,
                 SlopeUse use, T apply_rate = T(0));
  void PackedBlockPass(const Data& data, size_t r0, size_t r1, Workspace& w, ChunkSums& acc);
  void BatchGradient(const Data& data, EpochStats& stats);
  // One epoch of mini-batch Adam (batch_size > 0): gradient and update per
  // batch of shuffled rows, the epoch's statistics summed over the batches
  // (each taken before its update).
  void MiniBatchEpoch(const Data& data, EpochStats& stats);
  void SampleGradient(const Data& data, EpochStats& stats);
  void FannExactEpoch(const Data& data, EpochStats& stats, bool update);
  void UpdateWeights(size_t num_data, double mse_fann);
  const std::vector<Activation>& out_activations() const { return net_.layers_.back().activation; }

  Net net_;
  TrainerOptions options_;
  int epoch_ = 0;
  int sarprop_epoch_ = 0;
  int64_t adam_step_ = 0;  // Adam updates made (the t of its bias correction)
  double prev_mse_ = std::numeric_limits<double>::infinity();  // iRPROP+
  Rng rng_;
  // Per layer, shaped like the weights.
  std::vector<Matrix> slopes_, prev_slopes_, prev_steps_, moment2_;
  // Per output: 1/2 for FANN's symmetric functions, else 1.
  std::vector<T> halve_;
  std::vector<Workspace> workspaces_;
  // BatchGradient's per-chunk sums, grown to the most chunks it has used.
  std::vector<ChunkSums> chunk_sums_;
  // Workers for BatchGradient (threads > 1), created once per Trainer.
  std::unique_ptr<ThreadPool> pool_;
  std::vector<uint32_t> order_;
  Data batch_;  // MiniBatchEpoch's gathered rows
  std::vector<T> exact_values_, exact_sums_, exact_errors_;
  // SARPROP's per-weight step kind of the current layer (see UpdateWeights).
  std::vector<T> sarprop_kind_;
};

using Trainer = BasicTrainer<float>;
using TrainerD = BasicTrainer<double>;
extern template class BasicTrainer<float>;
extern template class BasicTrainer<double>;

}  // namespace annloc::nn

#endif  // ANNLOC_NN_TRAINER_H_
