#ifndef ANNLOC_NN_CASCADE_H_
#define ANNLOC_NN_CASCADE_H_

#include <functional>
#include <vector>

#include "annloc/common/random.h"
#include "annloc/nn/network.h"
#include "annloc/nn/train_data.h"

namespace annloc::nn {

// Cascade2 constructive training as FANN 2.2's fann_cascadetrain_on_data
// does it (Fahlman's Cascade-Correlation with Cascade2's candidate
// objective): train the output weights until their error stagnates, train a
// pool of candidate neurons (every cascade activation function x steepness x
// candidate group) to match the remaining output error, install the best
// one as a new one-neuron hidden layer with shortcut connections from all
// earlier neurons and its trained output weights scaled by
// cascade_weight_multiplier, and repeat until max_neurons or the desired
// error; finally train the outputs once more. Every cascade parameter
// (change fractions, stagnation epochs, min/max epochs, candidate groups,
// limit, weight multiplier, functions, steepnesses) and the RPROP
// parameters, error function, stop function and bit-fail limit are the
// network's FannParams, i.e. what its .net file stores (FANN's defaults for
// a new network).
struct CascadeOptions {
  int max_neurons = 30;             // hidden neurons to add at most, [0, 100000]
  float desired_error = 0.0f;       // stop at this FANN MSE (or bit-fail count), >= 0
  int neurons_between_reports = 1;  // report every K neurons (and the first, last, final); 0: none
  // Optional source of the candidates' initial weights, called as
  // uniform(lo, hi) in FANN's order (FANN uses fann_rand: lo + (hi - lo) *
  // rand() / (RAND_MAX + 1.0f); a test can pass exactly that). Empty: draws
  // U[lo, hi) from the Rng given to CascadeTrain.
  std::function<float(float, float)> uniform;
  // SARPROP (Treadgold & Gedeon 1998) as fann_update_weights_sarprop uses it;
  // FANN does not store these in the .net, so a loaded network has FANN's
  // defaults.
  float sarprop_weight_decay_shift = -6.644f;        // log2 of the decay, finite
  float sarprop_step_error_threshold_factor = 0.1f;  // random step below factor * MSE, >= 0
  float sarprop_step_error_shift = 1.385f;           // log2 of the random step's scale, finite
  float sarprop_temperature = 0.015f;                // annealing per output epoch, >= 0
  // Optional source of SARPROP's U[0, 1] draws (FANN: rand() / RAND_MAX,
  // from the same rand() sequence as the candidates' weights). Empty: the
  // Rng given to CascadeTrain.
  std::function<float()> sarprop_uniform;
  void Validate() const;
};

// The state after an output-training phase (what FANN prints per report).
struct CascadeReport {
  int neurons = 0;       // hidden neurons installed so far
  int total_epochs = 0;  // output and candidate epochs so far
  double mse_fann = 0;   // FANN's MSE of the last output epoch
  long bit_fail = 0;
  // The last installed neuron (kLinear / 0 before the first).
  Activation activation = Activation::kLinear;
  float steepness = 0;
  bool reached = false;  // the desired error is reached (FANN's stop function)
  bool final = false;    // after the last output training (the returned network)
};

struct CascadeResult {
  Network network;  // a shortcut network: inputs, one layer per added neuron, outputs
  std::vector<CascadeReport> reports;
  int total_epochs = 0;
  bool reached_desired_error = false;
  bool stopped_by_callback = false;
};

// Reports as FANN's callback sees them, with the network as it stands (the
// installed neurons and the just trained output weights); returning false
// stops the training (the outputs are still trained once more, as FANN does
// on -1). After the last output training the callback is called once more
// with the final report and the returned network (its answer is ignored).
using CascadeCallback = std::function<bool(const CascadeReport&, const Network&)>;

// Trains 'start', a shortcut network whose hidden layers (if any) have one
// neuron each (FANN's fann_create_shortcut(2, inputs, outputs) for a new
// one), on 'data'. The network's training_algorithm (stored in its .net)
// trains both the outputs and the candidates: RPROP (FANN's default),
// QUICKPROP or SARPROP, with its parameters from the network (SARPROP's from
// the options; its epoch counts output epochs from 0, as in a new FANN
// network); BATCH and INCREMENTAL, which FANN cannot use in cascade
// (FANN_E_CANT_USE_TRAIN_ALG), throw InputError naming them. The arithmetic is
// float, with the per-epoch sums as matrix products over all samples (FANN sums sample by sample:
// trajectories agree closely, not bit for bit). Deterministic for a given Rng seed (or uniform
// source).
CascadeResult CascadeTrain(const Network& start, const TrainData& data,
                           const CascadeOptions& options, Rng& rng,
                           const CascadeCallback& callback = {});

}  // namespace annloc::nn

#endif  // ANNLOC_NN_CASCADE_H_
