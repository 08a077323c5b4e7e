#ifndef ANNLOC_IO_FANN_DATA_IO_H_
#define ANNLOC_IO_FANN_DATA_IO_H_

#include <filesystem>
#include <string>

#include "annloc/nn/train_data.h"

namespace annloc::io {

// FANN's training-data text format: "num_pairs num_inputs num_outputs", then
// per pair the inputs and the outputs, whitespace separated (line breaks are
// not significant; CRLF accepted; locale-independent). Throws InputError
// "file:line: ..." for missing or extra values, non-numbers, NaN/Inf, or
// counts out of range.
nn::TrainData ReadFannData(const std::filesystem::path& path);
nn::TrainData ParseFannData(const std::string& text, const std::string& origin);

// Writes exactly what fann_save_train writes: integers (to 1e-6) as "%d ",
// others as "%f ", one line of inputs and one of outputs per pair. Unlike
// FANN, a near-integer is written rounded, not truncated (FANN writes
// 0.9999999 as 0). Atomic (io::AtomicFile).
void WriteFannData(const std::filesystem::path& path, const nn::TrainData& data);
std::string FormatFannData(const nn::TrainData& data);

}  // namespace annloc::io

#endif  // ANNLOC_IO_FANN_DATA_IO_H_
