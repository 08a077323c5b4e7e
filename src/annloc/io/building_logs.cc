#include "annloc/io/building_logs.h"

#include <algorithm>
#include <optional>
#include <utility>

#include "annloc/common/error.h"
#include "annloc/io/carmen.h"
#include "annloc/io/csail_pairing.h"
#include "annloc/io/posed_scans.h"

namespace annloc::io {

// A log file's stem without a compression suffix ("a/b.log.gz" -> "b").
std::string LogStem(const std::filesystem::path& p) {
  std::filesystem::path q = p.filename();
  if (q.extension() == ".gz") q = q.stem();
  return q.stem().string();
}

// The shipped buildings, in seed order.
const std::vector<std::string>& ShippedBuildings() {
  static const std::vector<std::string> kNames = {"intel-lab", "aces", "mit-csail"};
  return kNames;
}

// A shipped building's files in the datasets folder 'root'.
BuildingSource ShippedBuilding(const std::filesystem::path& root, const std::string& name) {
  BuildingSource s;
  s.name = name;
  const std::filesystem::path dir = root / name;
  const auto& all = ShippedBuildings();
  s.seed_index = static_cast<uint64_t>(std::find(all.begin(), all.end(), name) - all.begin());
  if (name == "intel-lab") {
    s.log = dir / "intel-corrected.log.gz";
  } else if (name == "aces") {
    s.log = dir / "aces-corrected.log.gz";
  } else {
    s.log = dir / "csail-corrected.log.gz";
    s.raw = dir / "mit-csail.clf.gz";
    s.pairing = dir / "csail-corrected-to-raw.txt";
  }
  return s;
}

// A building's log through the io readers: the corrected log's scans at
// their reference poses and, with a raw log, the raw odometry and scans
// through the pairing. Malformed lines of the corrected log are skipped and
// counted in *skipped (the first one's error in *first_error).
ReferenceLog ReadBuildingLogs(const BuildingSource& source, size_t max_scans, int* skipped,
                              std::string* first_error) {
  ReferenceLog b;
  b.name = source.name;
  CarmenReadOptions ro;
  ro.max_lasers = max_scans;
  ro.skip_bad_lines = true;
  const CarmenLog log = ReadCarmenLog(source.log, ro);
  *skipped = log.skipped_lines;
  *first_error = log.first_error;
  b.scans = PosedScansFromCarmen(log, source.log.string(), MapPoseSource::kLaserPose);
  for (const PosedScan& s : b.scans) b.times.push_back(s.time);
  if (source.raw.empty()) return b;
  std::vector<CsailPair> pairs = ReadCsailPairing(source.pairing);
  while (!pairs.empty() && static_cast<size_t>(pairs.back().corrected_index) >= b.scans.size()) {
    pairs.pop_back();
  }
  if (pairs.size() < 2) throw InputError(source.pairing.string() + ": fewer than 2 usable pairs");
  CarmenReadOptions raw_ro;
  raw_ro.max_lasers = static_cast<size_t>(pairs.back().raw_index) + 1;
  b.raw_name = source.raw.filename().string();
  const CarmenLog raw = ReadCarmenLog(source.raw, raw_ro);
  if (raw.lasers.size() < raw_ro.max_lasers) {
    throw InputError(source.raw.string() + ": has " + std::to_string(raw.lasers.size()) +
                     " scans, the pairing needs " + std::to_string(raw_ro.max_lasers));
  }
  std::vector<PosedScan> paired;
  b.times.clear();
  for (const CsailPair& p : pairs) {
    PosedScan s = b.scans[static_cast<size_t>(p.corrected_index)];
    s.robot_pose = p.corrected;
    paired.push_back(std::move(s));
    const CarmenLaser& l = raw.lasers[static_cast<size_t>(p.raw_index)];
    b.raw_scans.push_back(l.scan);
    b.raw_odometry.push_back(l.odom);
    b.times.push_back(p.logger_time);
  }
  b.scans = std::move(paired);
  size_t next_pair = 0;
  b.all_raw_first = pairs.front().raw_index;
  for (int ri = pairs.front().raw_index; ri <= pairs.back().raw_index; ++ri) {
    const CarmenLaser& l = raw.lasers[static_cast<size_t>(ri)];
    b.all_raw_scans.push_back(l.scan);
    b.all_raw_odometry.push_back(l.odom);
    b.all_raw_times.push_back(l.stamp.logger_timestamp);
    if (next_pair < pairs.size() && pairs[next_pair].raw_index == ri) {
      b.all_raw_truth.push_back(b.scans[next_pair].robot_pose);
      ++next_pair;
    } else {
      b.all_raw_truth.push_back(std::nullopt);
    }
  }
  return b;
}

}  // namespace annloc::io
