#ifndef ANNLOC_LEARNED_SELECTION_H_
#define ANNLOC_LEARNED_SELECTION_H_

// Model selection over training settings: the training-method and
// activation-function grids of the thesis' Appendix A (Swords 2012, Tables
// A.1-A.7), for any set of regression problems:
//
//   grid "method":     every training method x problem, with the other
//                      settings fixed (Tables A.1-A.3);
//   grid "activation": every trainable hidden-layer function x every
//                      trainable output-layer function x problem, trained
//                      with RPROP (Tables A.4-A.7).
//
// MakeSelectionPlan() enumerates the grid's cells; ComputeSelectionCell()
// trains one cell: an inputs-H-outputs network (H = hidden_neurons) for
// 'epochs' epochs from K seeds, recording the final training MSE (FANN's
// and conventional), the final test MSE, and the epoch of the lowest test
// MSE, as medians over the seeds; a seed whose MSE becomes NaN/inf or ends
// above divergence_factor x its first-epoch MSE is counted and marked, not
// dropped. A plan and a cell's result are JSON records (format strings
// "annloc-selection-plan 1", "annloc-selection-cell 1") whose fingerprints
// tie a result to its settings and data, so a stored result can be reused.
//
// Determinism: seed k (0-based) of every cell initialises the weights from
// Rng(DeriveSeed(seed, k)) and gives the trainer DeriveSeed(DeriveSeed(seed,
// k), 1), so all cells of a problem start from the same weights per seed
// (common random numbers: differences between cells come from the method or
// function, not from the draw). Every training is single-threaded; a cell's
// result does not depend on which thread or in which order it is computed.

#include <cstdint>
#include <string>
#include <vector>

#include "annloc/nn/activation.h"
#include "annloc/nn/train_data.h"
#include "annloc/nn/trainer.h"
#include "nlohmann/json.hpp"

namespace annloc {

enum class SelectionGrid { kMethod = 0, kActivation = 1 };
// "method" / "activation".
std::string SelectionGridName(SelectionGrid g);

// One problem of the grids: a training and a test set of equal widths.
struct SelectionProblem {
  std::string name;         // [a-z0-9_-]+, unique within a run; part of cell ids
  std::string description;  // one line, for the reports (sizes, source)
  nn::TrainData train;      // non-empty
  nn::TrainData test;       // non-empty, same widths as 'train'
};

// A function that is not in the activation grid, and why.
struct SkippedActivation {
  nn::Activation activation;
  std::string reason;
};

// The functions of the activation grid after parsing the user's list.
struct ActivationChoice {
  std::vector<nn::Activation> hidden;  // rows, in the order given
  std::vector<nn::Activation> output;  // columns, in the order given
  std::vector<SkippedActivation> skipped;
};

// Parses training-method names (nn::AlgorithmFromName, plus "all"); an
// empty list means all. Throws InputError "unknown training method 'x'
// (valid: incremental, batch, ...)". Duplicates are removed.
std::vector<nn::Algorithm> ParseSelectionMethods(const std::vector<std::string>& names);
// Parses activation names (nn::ActivationFromName: FANN's names with or
// without FANN_, case-insensitive, or the numeric FANN index, plus "all");
// an empty list or "all" means every function but SOFTMAX. Unknown names
// throw InputError listing the valid ones. Non-trainable functions (THRESHOLD, THRESHOLD_SYMMETRIC:
// no derivative; GAUSSIAN_STEPWISE: FANN 2.2 outputs 0) are skipped with
// the reason; SOFTMAX is used only as an output function, and only when
// named explicitly (it needs class-probability targets, which the thesis'
// regression problems do not have).
ActivationChoice ParseSelectionActivations(const std::vector<std::string>& names);

// Settings shared by every cell (they enter every cell's fingerprint).
struct SelectionOptions {
  // Rows of the method grid; empty = no method grid.
  std::vector<nn::Algorithm> methods;
  // Rows / columns of the activation grid; either empty = no activation grid.
  std::vector<nn::Activation> hidden_activations;
  std::vector<nn::Activation> output_activations;
  int epochs = 2000;        // training epochs per seed, [1, 1000000]
  int seeds = 3;            // seeds per cell (K), [1, 1000]
  uint64_t seed = 1;        // base seed; seed k = DeriveSeed(seed, k)
  int hidden_neurons = 16;  // one hidden layer, [1, 10000]
  float steepness = 0.5f;   // hidden and output steepness, (0, 1000]
  // The fixed functions of the method grid (FANN's symmetric sigmoid = tanh,
  // matching targets in [-1, 1]).
  nn::Activation method_hidden = nn::Activation::kSigmoidSymmetric;
  nn::Activation method_output = nn::Activation::kSigmoidSymmetric;
  // The training method of the activation grid.
  nn::Algorithm activation_algorithm = nn::Algorithm::kRprop;
  // A seed "diverged" when its final conventional training MSE exceeds this
  // factor times its first-epoch MSE, (1, 1e9].
  double divergence_factor = 2.0;
  // Everything else is nn::TrainerOptions' default (FANN's: TANH error
  // function, learning rate 0.7, RPROP steps 0.1/1.2/0.5/50, no shuffling)
  // and nn::NetworkOptions' (weights U[-0.1, 0.1], layered, fully connected).

  // Throws InputError naming the bad field.
  void Validate() const;
};

// One cell of the plan.
struct SelectionCellSpec {
  int index = 0;   // position in the plan (the sharding index)
  std::string id;  // file name stem, e.g. "method-line-rprop",
                   // "activation-line-SIGMOID_SYMMETRIC-LINEAR"
  SelectionGrid grid = SelectionGrid::kMethod;
  int problem = 0;  // index into SelectionPlan::problems
  nn::Algorithm algorithm = nn::Algorithm::kRprop;
  nn::Activation hidden = nn::Activation::kSigmoidSymmetric;
  nn::Activation output = nn::Activation::kSigmoidSymmetric;
  std::string fingerprint;  // 16 hex digits over settings, cell and data
};

struct SelectionProblemInfo {
  std::string name, description;
  int inputs = 0, outputs = 0;
  long train_size = 0, test_size = 0;
  std::string data_fingerprint;  // 16 hex digits over both sets' values
};

// The grid: enumerated in a fixed order (method grid: problem-major, then
// method; activation grid: problem, hidden, output), independent of threads
// and shards.
struct SelectionPlan {
  SelectionOptions options;
  std::vector<SelectionProblemInfo> problems;
  std::vector<SkippedActivation> skipped;
  std::vector<SelectionCellSpec> cells;

  nlohmann::json ToJson() const;
  // Throws InputError "<origin>: ..." if the JSON is not a plan.
  static SelectionPlan FromJson(const nlohmann::json& j, const std::string& origin);
};

// Builds the plan. Throws InputError for bad options, an empty problem
// list, a bad or duplicate problem name, or mismatching train/test widths.
SelectionPlan MakeSelectionPlan(const std::vector<SelectionProblem>& problems,
                                const SelectionOptions& options,
                                const std::vector<SkippedActivation>& skipped = {});

// Trains one cell (all its seeds) and returns its result JSON:
// {id, grid, problem, method | hidden+output, fingerprint, status,
//  train_mse_fann, train_mse, test_mse_fann, test_mse, best_epoch,
//  best_test_mse, seeds_ok, seeds_nan, seeds_diverged, per_seed: [...]}.
// status is "ok", "diverged" (some seed diverged, none NaN) or "nan" (some
// seed became non-finite); medians are over the seeds with finite results
// (null when there are none). 'problem' must be the plan's problem of the
// cell. Single-threaded; deterministic.
nlohmann::json ComputeSelectionCell(const SelectionPlan& plan, const SelectionCellSpec& cell,
                                    const SelectionProblem& problem);
// The fingerprint of a problem's data (16 hex digits over both sets'
// widths, sizes and values): SelectionProblemInfo::data_fingerprint.
std::string SelectionDataFingerprint(const nn::TrainData& train, const nn::TrainData& test);

// The key fields of a cell's records: {id, index, grid, problem, method,
// hidden, output, fingerprint}.
nlohmann::json SelectionCellKeyJson(const SelectionPlan& plan, const SelectionCellSpec& cell);

// True when 'j' is a ComputeSelectionCell() result of this very cell: the
// cell format, the cell's id and fingerprint, and a status.
bool IsSelectionCellResult(const nlohmann::json& j, const SelectionCellSpec& cell);

// FNV-1a 64 of a byte string as 16 hex digits (the fingerprints).
std::string SelectionHash(const std::string& bytes);

}  // namespace annloc

#endif  // ANNLOC_LEARNED_SELECTION_H_
