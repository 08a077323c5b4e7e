#ifndef ANNLOC_EXPERIMENTS_NETWORK_REPORT_H_
#define ANNLOC_EXPERIMENTS_NETWORK_REPORT_H_

// Reports of trained scan networks: training-curve figures and the
// thesis-style network table (Tables 4.1-4.3).

#include <filesystem>
#include <string>
#include <vector>

#include "annloc/io/plot.h"
#include "annloc/io/report.h"
#include "annloc/learned/scan_net.h"
#include "annloc/nn/network.h"
#include "annloc/nn/trainer.h"

namespace annloc {

// One training curve for a figure.
struct NamedCurve {
  std::string name;  // legend prefix, e.g. "arena"
  const std::vector<nn::EpochStats>* curve = nullptr;
};
// Writes <png stem>.csv/.gp/.png: FANN MSE (log y) over epochs, "train" and
// "test" per curve (test omitted where NaN); the CSV has columns epoch,
// <name>_train, <name>_test. Returns the files.
io::FigureFiles WriteTrainingCurves(const std::vector<NamedCurve>& curves, const std::string& title,
                                    const std::filesystem::path& png_path);

// ---------------------------------------------------------------------------
// Network table (thesis Tables 4.1-4.3)

struct NetworkInfo {
  std::string name;  // column header, e.g. "arena-items heading"
  const nn::Network* network = nullptr;
  const TrainedScanNet* trained = nullptr;  // may be null (no training info)
  std::string outputs;                      // TargetSpec::Describe()
  std::string input;                        // e.g. "360 ranges / 8 m -> [-1, 1]"
};
// Rows: layers, neurons per layer, connections, hidden / output activation
// and steepness, outputs, input normalisation, training algorithm, error
// function, epochs, best epoch, train/test samples, final train/test MSE
// (FANN), training time; one value column per network. Also printed to
// stdout (as Markdown) when 'print' is true.
io::ReportTable NetworkInfoTable(const std::string& caption,
                                 const std::vector<NetworkInfo>& networks, bool print = true);

}  // namespace annloc

#endif  // ANNLOC_EXPERIMENTS_NETWORK_REPORT_H_
