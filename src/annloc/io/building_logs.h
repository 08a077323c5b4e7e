#ifndef ANNLOC_IO_BUILDING_LOGS_H_
#define ANNLOC_IO_BUILDING_LOGS_H_

// A building's CARMEN logs: a corrected log (scans at reference poses, e.g.
// GMapping-corrected) and, optionally, a raw log with the robot's own
// odometry and the pairing of its scans with the corrected log's
// (io/csail_pairing.h), read into a ReferenceLog (learned/log_evaluation.h).
// The shipped buildings (intel-lab, aces, mit-csail) are folders of the
// datasets directory (io/datasets.h), each with its PROVENANCE.md.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "annloc/learned/log_evaluation.h"

namespace annloc::io {

// Where a building's logs are.
struct BuildingSource {
  std::string name;                    // metrics key: the shipped name, else the log's stem
  std::filesystem::path log;           // the corrected log
  std::filesystem::path raw, pairing;  // both or neither
  uint64_t seed_index = 0;             // the shipped buildings: their place in
                                       // ShippedBuildings(); others: from 3 on
};

// A log file's stem without a compression suffix ("a/b.log.gz" -> "b").
std::string LogStem(const std::filesystem::path& p);

// The shipped buildings, in seed order: intel-lab, aces, mit-csail.
const std::vector<std::string>& ShippedBuildings();

// A shipped building's files in the datasets folder 'root' (root/<name>/:
// intel-corrected.log.gz; aces-corrected.log.gz; csail-corrected.log.gz with
// mit-csail.clf.gz and csail-corrected-to-raw.txt). 'name' must be one of
// ShippedBuildings(); the files are not opened.
BuildingSource ShippedBuilding(const std::filesystem::path& root, const std::string& name);

// The building's logs through the io readers: the first 'max_scans' front
// laser scans of the corrected log at their laser poses and, with a raw
// log, only the scans the pairing names (pairs beyond the corrected log
// dropped), at the pairing's corrected poses, with the raw log's scans,
// odometry and logger times, plus every raw scan from the first to the
// last paired one. Malformed lines of the corrected log are skipped and
// counted in *skipped (the first one's error in *first_error); a missing
// or malformed raw log or pairing, fewer than 2 usable pairs or a raw log
// shorter than the pairing throws InputError naming the file.
ReferenceLog ReadBuildingLogs(const BuildingSource& source, size_t max_scans, int* skipped,
                              std::string* first_error);

}  // namespace annloc::io

#endif  // ANNLOC_IO_BUILDING_LOGS_H_
