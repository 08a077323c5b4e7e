#ifndef ANNLOC_IO_CARMEN_H_
#define ANNLOC_IO_CARMEN_H_

// CARMEN log files (Carnegie Mellon Robot Navigation Toolkit; the format of
// the Radish / Freiburg 2-D laser datasets), read and written.
//
// One message per line, fields separated by blanks, '#' starts a comment
// line. The messages this module understands (n = number of readings):
//
//   PARAM name value ipc_timestamp ipc_hostname logger_timestamp
//   ODOM x y theta tv rv accel ipc_timestamp ipc_hostname logger_timestamp
//   TRUEPOS true_x true_y true_theta odom_x odom_y odom_theta
//           ipc_timestamp ipc_hostname logger_timestamp
//   FLASER n r_0 .. r_{n-1} x y theta odom_x odom_y odom_theta
//          ipc_timestamp ipc_hostname logger_timestamp          (n + 11 tokens)
//   RLASER  (same layout, the rear laser)
//   ROBOTLASER1 laser_type start_angle fov angular_resolution max_range
//          accuracy remission_mode n r_0 .. r_{n-1} m e_0 .. e_{m-1}
//          laser_x laser_y laser_theta robot_x robot_y robot_theta
//          tv rv forward_safety_dist side_safety_dist turn_axis
//          ipc_timestamp ipc_hostname logger_timestamp
//   RAWLASER1 laser_type start_angle fov angular_resolution max_range
//          accuracy remission_mode n r.. m e.. ipc_timestamp ipc_hostname
//          logger_timestamp
//   NEFF value                                  (GMapping "gfs" logs only)
// Other message names (SYNC, RAWLASER2..4, ROBOTLASER2, ...) are counted as
// unknown and skipped; a line that does not start with a message name
// (upper-case letters, digits, '_') is malformed. A message stamped before
// the previous one of its kind is kept and counted (time_reversals): real
// logs interleave corrected laser lines with raw odometry. Layouts: CARMEN's logger documentation
// (carmen.sourceforge.net/logger_playback.html), MRPT's
// libs/obs/src/carmen_log_tools.cpp, and the PROVENANCE notes of the logs in
// data/ in the source tree.
//
// Beam geometry of FLASER / RLASER (the lines carry no angles): 180 degrees
// from -90 degrees (beam 0 to the robot's right) counter-clockwise; n odd
// (181, 361) covers -90..+90 inclusive (step pi / (n - 1)), n even (180,
// 360) steps pi / n from -90 degrees. RLASER faces backwards (mount theta =
// pi). A PARAM laser_{front,rear}_laser_resolution (degrees) overrides the
// step; robot_{front,rear}laser_offset gives the mount's x offset.
//
// No return: every reading >= the scan's max_range is set to max_range,
// which (as in sensor/laser.h) means "no return". For ROBOTLASER1 /
// RAWLASER1 the line gives max_range. FLASER / RLASER do not; unless
// CarmenReadOptions::max_range says otherwise, with L the largest reading
// of the log's old-style scans and P the PARAM robot_front_laser_max:
// P when L <= P; else L when it occurs at least twice (a no-echo sentinel,
// e.g. 81.83 / 81.91 m for a SICK LMS, 50.0 m in the ACES log; the CSAIL
// log declares P = 50 but uses 81.91); else P if given; else L.
//
// The writer (simulated runs) emits PARAM lines for the laser, then per step
// ODOM (odometry pose and command), TRUEPOS (true pose and odometry pose)
// and, on steps with a scan, the laser line: FLASER when the laser has the
// FLASER geometry (180 degree FOV, an odd number of beams, mount at the
// origin facing forward), otherwise ROBOTLASER1 (which carries the start
// angle, FOV and resolution and is read by MRPT's carmen2rawlog and
// GMapping alike). The pose fields of both are the odometry pose (what a
// real robot logs); the truth is in TRUEPOS. Timestamps are the simulated
// time, host "annloc"; numbers are printed with std::to_chars in fixed
// notation (6 decimals for poses, 3 for ranges), so the same run gives the
// same bytes. Paths ending in ".gz" are written gzip-compressed.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "annloc/geometry/pose2d.h"
#include "annloc/sensor/laser.h"
#include "annloc/sim/simulator.h"

namespace annloc::io {

// Timestamps and host of a message.
struct CarmenStamp {
  double ipc_timestamp = 0.0;
  std::string host;
  double logger_timestamp = 0.0;
  // 1-based line number in the file.
  int line = 0;
};

struct CarmenLaser {
  enum class Kind { kFlaser, kRlaser, kRobotLaser1, kRawLaser1 };
  Kind kind = Kind::kFlaser;
  // Ranges and beam geometry in the laser's frame; readings equal to
  // scan.max_range are no returns.
  LaserScan scan;
  // Remission values (ROBOTLASER1 / RAWLASER1), usually empty.
  std::vector<float> remissions;
  // FLASER/RLASER: the pose fields x y theta (the log's robot pose: raw
  // odometry in raw logs, the corrected pose in GMapping-corrected logs).
  // ROBOTLASER1: robot_x robot_y robot_theta. RAWLASER1: not given.
  Pose2D pose;
  // FLASER/RLASER: odom_x odom_y odom_theta; ROBOTLASER1: the robot pose.
  Pose2D odom;
  bool has_pose = false;
  // The laser in the robot frame (FLASER: front offset; RLASER: rear
  // offset, facing backwards; ROBOTLASER1: derived from laser_pose and
  // robot_pose).
  Pose2D mount;
  // ROBOTLASER1: tv, rv (m/s, rad/s).
  double tv = 0.0;
  double rv = 0.0;
  CarmenStamp stamp;
};

struct CarmenOdom {
  Pose2D pose;
  double tv = 0.0, rv = 0.0, accel = 0.0;
  CarmenStamp stamp;
};

struct CarmenTruePos {
  Pose2D true_pose;
  Pose2D odom_pose;
  CarmenStamp stamp;
};

struct CarmenLog {
  std::vector<std::pair<std::string, std::string>> params;  // in file order
  std::vector<CarmenLaser> lasers;  // FLASER, RLASER, ROBOTLASER1, RAWLASER1
  std::vector<CarmenOdom> odometry;
  std::vector<CarmenTruePos> true_poses;
  std::vector<double> neff;
  // Lines skipped as malformed (only with skip_bad_lines) and the first
  // error message among them; lines of unknown messages.
  int skipped_lines = 0;
  std::string first_error;
  int unknown_lines = 0;
  std::string first_unknown;  // the first unknown message name
  // Messages stamped (ipc_timestamp) before the previous one of their kind,
  // and where the first one is ("file:line: KIND ...").
  int time_reversals = 0;
  std::string first_time_reversal;

  // The value of the last PARAM 'name', or 'fallback'.
  std::string Param(const std::string& name, const std::string& fallback = "") const;
};

struct CarmenReadOptions {
  // Continue past malformed lines, counting them in skipped_lines (false:
  // throw InputError "file:line: message" at the first one).
  bool skip_bad_lines = false;
  // Stop after this many laser messages (0: read the whole file).
  size_t max_lasers = 0;
  // No-return threshold for FLASER / RLASER (m); 0 = automatic (see above).
  double max_range = 0.0;
};

// Reads a CARMEN log, plain or gzip-compressed (detected by the magic bytes,
// not the extension), one line at a time: memory grows with the messages
// kept, not with the file (comments and unknown messages cost nothing), and
// is checked against io::MemoryLimit(). Tolerates CRLF line ends, tabs and
// '#' comments. ROBOTLASER1 / RAWLASER1 lines whose field of view is not in
// (0, 2 pi] or does not match their readings and resolution are malformed.
CarmenLog ReadCarmenLog(const std::filesystem::path& path, const CarmenReadOptions& options = {});
// Same from text in memory; 'origin' names it in error messages.
CarmenLog ParseCarmenLog(const std::string& text, const std::string& origin,
                         const CarmenReadOptions& options = {});

// What reading the log skipped or found odd, for the user ("" when
// nothing): "skipped 2 malformed lines (first: f:9: ...); 5 unknown
// messages (first: SYNC); 440 messages stamped before the previous one of
// their kind (first: f:12: ODOM ...)".
std::string CarmenWarnings(const CarmenLog& log);

// The CARMEN text of a simulated run (see the writer notes above).
std::string FormatCarmenLog(const SimRun& run);
// Writes it atomically; gzip-compressed when 'path' ends in ".gz".
void WriteCarmenLog(const std::filesystem::path& path, const SimRun& run);

// The beam geometry of an old-style FLASER line with n readings: angle_min
// -pi/2 and increment pi/(n-1) for odd n, pi/n for even n
// ('resolution_deg' > 0 overrides the increment).
void FlaserGeometry(int n, double resolution_deg, double* angle_min, double* angle_increment);

// Reads a whole file, gunzipping it when it starts with the gzip magic
// bytes 1f 8b. Throws InputError "cannot read 'path'" or a zlib error, or
// when the uncompressed size exceeds io::MemoryLimit().
std::string ReadMaybeGzipped(const std::filesystem::path& path);

// The longest line ReadLinesMaybeGzipped accepts (bytes).
inline constexpr size_t kMaxLogLineBytes = size_t{16} << 20;
// Passes each line of 'path' (gzip or plain; without its '\n') to 'line'
// until it returns false, holding one line at a time. Throws InputError for
// a line longer than kMaxLogLineBytes and for read or zlib errors.
void ReadLinesMaybeGzipped(const std::filesystem::path& path,
                           const std::function<bool(std::string_view)>& line);
// Deterministic gzip (no name, mtime 0) of 'data' at the given level (0-9).
std::string GzipCompress(const std::string& data, int level = 6);

}  // namespace annloc::io

#endif  // ANNLOC_IO_CARMEN_H_
