#ifndef ANNLOC_IO_LEARNED_IO_H_
#define ANNLOC_IO_LEARNED_IO_H_

// Files of the learned localizers.
//
// Responsible networks: <dir>/responsible.json (format
// "annloc-responsible-nets", version 1: regions with their centres and
// codecs, the options the estimates use), <dir>/classifier.net (FANN_FLO_2.1;
// its output layer is LINEAR and holds the softmax logits, since FANN 2.2
// files cannot hold SOFTMAX; only for K > 1) and <dir>/region_<k>.net (k =
// 0..K-1), each written atomically.
//
// A room classifier: one FANN .net file, a softmax output layer stored as
// LINEAR (the logits).

#include <filesystem>
#include <string>
#include <vector>

#include "annloc/learned/responsible_nets.h"
#include "annloc/learned/room_classifier.h"
#include "annloc/learned/scan_net.h"
#include "annloc/sensor/laser.h"
#include "nlohmann/json.hpp"

namespace annloc::io {

// A codec's input encoding and position box as a JSON object (min, max,
// max_range, beams, scan_scale, features, fourier_terms, angle_min,
// angle_increment, input_mean / input_inv_std when standardised).
nlohmann::json CodecJson(const ScanNetCodec& c);
// The input part of a codec from CodecJson's object, with 'spec' as its
// targets (the box is read, and checked, only with 'with_box'). Throws
// InputError "<where>..." for a bad value.
ScanNetCodec CodecFromJson(const nlohmann::json& r, const TargetSpec& spec,
                           const std::string& where, bool with_box);

// Writes the directory (created if missing); throws InputError when 'nets'
// is not trained or a file cannot be written.
void WriteResponsibleNets(const std::filesystem::path& dir, const ResponsibleNets& nets);
// Reads what WriteResponsibleNets wrote; throws InputError "<file>: ..."
// when a file is missing or inconsistent (counts, widths).
ResponsibleNets ReadResponsibleNets(const std::filesystem::path& dir);

// Writes the classifier's network (atomically).
void WriteRoomClassifier(const std::filesystem::path& path, const RoomClassifier& classifier);
// Reads WriteRoomClassifier's file for the given rooms, laser and options;
// throws InputError if the network does not fit them.
RoomClassifier ReadRoomClassifier(const std::filesystem::path& path,
                                  std::vector<std::string> room_names, const LaserOptions& laser,
                                  RoomClassifierOptions options);

}  // namespace annloc::io

#endif  // ANNLOC_IO_LEARNED_IO_H_
