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
// counts out of range. T = float (default) or double (values parsed directly
// in T, as libfann / libdoublefann read them).
template <typename T = float>
nn::BasicTrainData<T> ReadFannData(const std::filesystem::path& path);
template <typename T = float>
nn::BasicTrainData<T> ParseFannData(const std::string& text, const std::string& origin);

// Writes exactly what fann_save_train writes: integers (to 1e-6) as "%d ",
// others as "%f ", one line of inputs and one of outputs per pair. Unlike
// FANN, a near-integer is written rounded, not truncated (FANN writes
// 0.9999999 as 0). Atomic (io::AtomicFile).
template <typename T>
void WriteFannData(const std::filesystem::path& path, const nn::BasicTrainData<T>& data);
template <typename T>
std::string FormatFannData(const nn::BasicTrainData<T>& data);

extern template nn::TrainData ParseFannData<float>(const std::string&, const std::string&);
extern template nn::TrainDataD ParseFannData<double>(const std::string&, const std::string&);
extern template nn::TrainData ReadFannData<float>(const std::filesystem::path&);
extern template nn::TrainDataD ReadFannData<double>(const std::filesystem::path&);
extern template std::string FormatFannData(const nn::TrainData&);
extern template std::string FormatFannData(const nn::TrainDataD&);
extern template void WriteFannData(const std::filesystem::path&, const nn::TrainData&);
extern template void WriteFannData(const std::filesystem::path&, const nn::TrainDataD&);

}  // namespace annloc::io

#endif  // ANNLOC_IO_FANN_DATA_IO_H_
