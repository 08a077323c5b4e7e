#ifndef ANNLOC_IO_FANN_NET_IO_H_
#define ANNLOC_IO_FANN_NET_IO_H_

#include <filesystem>
#include <string>

#include "annloc/nn/fixed_point.h"
#include "annloc/nn/network.h"

namespace annloc::io {

// FANN_FLO_2.1 .net files (what libfann 2.2's fann_save writes): layered,
// shortcut and sparse networks, with or without scaling parameters. The
// reader accepts keys in any order, CRLF line ends and extra whitespace, is
// locale-independent, and rejects malformed, truncated or inconsistent files
// (wrong counts, non-numbers, NaN/Inf, a neuron wired to itself or to a
// later neuron, unknown activation numbers) with InputError "file:line: ...".
// Fixed-point files (FANN_FIX_2.0) are rejected here; see ParseFixedFannNet.
// T = float (the default) reads like libfann, T = double like libdoublefann
// (both builds write the same format): ReadFannNet<double>(path) gives an
// nn::NetworkD with the file's values unrounded. Weights and steepnesses are
// parsed as double and rounded to float for a float network (exact for the
// float values FANN's %.20e writes).
template <typename T = float>
nn::BasicNetwork<T> ReadFannNet(const std::filesystem::path& path);
template <typename T = float>
nn::BasicNetwork<T> ParseFannNet(const std::string& text, const std::string& origin);
nn::FannLayout ParseFannLayout(const std::string& text, const std::string& origin);

// Writes byte for byte what fann_save writes for the same network (libfann
// for a Network, libdoublefann for a NetworkD; weights and steepnesses as
// %.20e, lossless for float and round-trip exact for double), atomically.
//
// SOFTMAX output layers (which FANN 2.2 does not have) are written as
// FANN_FLO_2.1 with the output neurons LINEAR (0) and one extra last line,
//   annloc_output_activation=SOFTMAX
// after the connections. annloc reads it back as SOFTMAX; libfann 2.2
// stops reading after the connections, so it loads the file unchanged as a
// LINEAR-output net whose outputs are the logits s * net (the same argmax;
// checked with fann_create_from_file / fann_run). Throws InputError for
// SOFTMAX anywhere else (hidden layers, or mixed with other activations or
// steepnesses in the output layer).
template <typename T>
void WriteFannNet(const std::filesystem::path& path, const nn::BasicNetwork<T>& net);
template <typename T>
std::string FormatFannNet(const nn::BasicNetwork<T>& net);
std::string FormatFannLayout(const nn::FannLayout& layout);

// Fixed-point networks (FANN_FIX_2.0, what fann_save_to_fixed writes and
// libfixedfann reads). IsFixedFannNet: the text starts with "FANN_FIX".
// ParseFixedFannNet reads the format with the same tolerance and errors as
// the float reader (keys in any order, CRLF, "file:line: ..."); it checks
// the syntax, nn::FixedRunner the structure. FormatFixedFannNet writes it
// byte for byte as FANN does: the float header lines as %f, the fann_type
// values as integers, no scale lines.
bool IsFixedFannNet(const std::string& text);
nn::FixedNetwork ParseFixedFannNet(const std::string& text, const std::string& origin);
std::string FormatFixedFannNet(const nn::FixedNetwork& net);

// fann_save_train_to_fixed's file: the header line, then per pair one line
// of "%d " inputs and one of "%d " outputs.
std::string FormatFixedFannData(const nn::FixedData& data);
// Reads a fixed-point data file (integers only; InputError "file:line: ..."
// otherwise).
nn::FixedData ParseFixedFannData(const std::string& text, const std::string& origin);

extern template nn::Network ParseFannNet<float>(const std::string&, const std::string&);
extern template nn::NetworkD ParseFannNet<double>(const std::string&, const std::string&);
extern template nn::Network ReadFannNet<float>(const std::filesystem::path&);
extern template nn::NetworkD ReadFannNet<double>(const std::filesystem::path&);
extern template std::string FormatFannNet(const nn::Network&);
extern template std::string FormatFannNet(const nn::NetworkD&);
extern template void WriteFannNet(const std::filesystem::path&, const nn::Network&);
extern template void WriteFannNet(const std::filesystem::path&, const nn::NetworkD&);

}  // namespace annloc::io

#endif  // ANNLOC_IO_FANN_NET_IO_H_
