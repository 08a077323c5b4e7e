#ifndef ANNLOC_EXPERIMENTS_LEARNED_CONFIG_H_
#define ANNLOC_EXPERIMENTS_LEARNED_CONFIG_H_

// Config sections of the learned localizers' options: each reader starts
// from the given defaults (the options structs' own unless the experiment
// says otherwise) and overrides the keys the section sets.

#include <cstdint>

#include "annloc/experiments/config.h"
#include "annloc/learned/room_classifier.h"
#include "annloc/learned/scan_net.h"
#include "annloc/learned/steering_net.h"

namespace annloc {

// Reads a "network" config section over 'defaults': hidden (list of ints),
// hidden_activation / output_activation (FANN names, e.g. SIGMOID_SYMMETRIC),
// hidden_steepness, output_steepness, init (uniform | nguyen-widrow),
// algorithm (rprop, irprop+, adam, ...; nn::AlgorithmFromName), epochs,
// keep_best, seed_offset (added to 'seed'), threads (default 'threads').
// Unknown values throw InputError naming the key.
ScanNetOptions ReadScanNetOptions(ConfigReader& section, const ScanNetOptions& defaults,
                                  uint64_t seed, int threads);

// Reads a "classifier" config section over 'defaults': output, features,
// fourier_terms, unknown_threshold and the network keys of
// ReadScanNetOptions (features: shape | fourier | ranges).
RoomClassifierOptions ReadRoomClassifierOptions(ConfigReader& section,
                                                const RoomClassifierOptions& defaults,
                                                uint64_t seed, int threads);

// Reads a 'steering' config section with the keys above.
SteeringOptions ReadSteeringOptions(ConfigReader& c, const SteeringOptions& d);

}  // namespace annloc

#endif  // ANNLOC_EXPERIMENTS_LEARNED_CONFIG_H_
