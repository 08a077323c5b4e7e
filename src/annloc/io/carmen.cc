#include "annloc/io/carmen.h"

#include <zlib.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <functional>
#include <map>
#include <string_view>

#include "annloc/common/error.h"
#include "annloc/io/atomic_file.h"
#include "annloc/io/limits.h"

namespace annloc::io {
namespace {

// --- gzip -------------------------------------------------------------------

std::string GzipError(const std::string& what, int code) {
  return what + " (zlib error " + std::to_string(code) + ")";
}

// --- tokenising ---------------------------------------------------------------

class LineTokens {
 public:
  explicit LineTokens(std::string_view line) {
    size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
      const size_t start = i;
      while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
      if (i > start) tokens_.push_back(line.substr(start, i - start));
    }
  }
  size_t size() const { return tokens_.size(); }
  std::string_view operator[](size_t i) const { return tokens_[i]; }

 private:
  std::vector<std::string_view> tokens_;
};

// Thrown inside the parser, turned into "origin:line: message".
struct LineError {
  std::string message;
};

double ParseDouble(std::string_view s, const char* what) {
  std::string_view t = s;
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec != std::errc() || ptr != t.data() + t.size() || t.empty()) {
    throw LineError{std::string(what) + " '" + std::string(s) + "' is not a number"};
  }
  if (!std::isfinite(v)) {
    throw LineError{std::string(what) + " '" + std::string(s) + "' is not finite"};
  }
  return v;
}

int ParseCount(std::string_view s, const char* what, int max) {
  int v = 0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || ptr != s.data() + s.size() || v < 0 || v > max) {
    throw LineError{std::string(what) + " '" + std::string(s) + "' is not a count in [0, " +
                    std::to_string(max) + "]"};
  }
  return v;
}

void RequireTokens(const LineTokens& t, size_t n) {
  if (t.size() != n) {
    throw LineError{"expected " + std::to_string(n) + " fields, found " + std::to_string(t.size())};
  }
}

Pose2D ParsePose(const LineTokens& t, size_t i, const char* what) {
  Pose2D p{ParseDouble(t[i], what), ParseDouble(t[i + 1], what), ParseDouble(t[i + 2], what)};
  p.theta = NormalizeAngle(p.theta);
  return p;
}

CarmenStamp ParseStamp(const LineTokens& t, size_t i, int line) {
  CarmenStamp s;
  s.ipc_timestamp = ParseDouble(t[i], "ipc_timestamp");
  s.host = std::string(t[i + 1]);
  s.logger_timestamp = ParseDouble(t[i + 2], "logger_timestamp");
  s.line = line;
  return s;
}

std::vector<float> ParseRanges(const LineTokens& t, size_t first, int n) {
  std::vector<float> r(n);
  for (int i = 0; i < n; ++i) {
    const double v = ParseDouble(t[first + i], "range");
    if (v < 0) throw LineError{"negative range '" + std::string(t[first + i]) + "'"};
    r[i] = static_cast<float>(v);
  }
  return r;
}

constexpr int kMaxBeams = 100000;

// FLASER / RLASER: n r.. x y theta odom_x odom_y odom_theta stamp(3).
CarmenLaser ParseOldLaser(const LineTokens& t, bool rear, int line) {
  if (t.size() < 2) throw LineError{"missing reading count"};
  const int n = ParseCount(t[1], "reading count", kMaxBeams);
  RequireTokens(t, static_cast<size_t>(n) + 11);
  CarmenLaser l;
  l.kind = rear ? CarmenLaser::Kind::kRlaser : CarmenLaser::Kind::kFlaser;
  l.scan.ranges = ParseRanges(t, 2, n);
  l.pose = ParsePose(t, 2 + n, "pose");
  l.odom = ParsePose(t, 5 + n, "odometry");
  l.has_pose = true;
  l.stamp = ParseStamp(t, 8 + n, line);
  return l;
}

// The common head of ROBOTLASER1 / RAWLASER1; returns the index after the
// remissions.
size_t ParseNewLaserHead(const LineTokens& t, CarmenLaser* l) {
  if (t.size() < 10) throw LineError{"too few fields"};
  const double start = ParseDouble(t[2], "start_angle");
  const double fov = ParseDouble(t[3], "field_of_view");
  const double res = ParseDouble(t[4], "angular_resolution");
  const double max_range = ParseDouble(t[5], "maximum_range");
  if (!(max_range > 0)) throw LineError{"maximum_range must be > 0"};
  const int n = ParseCount(t[8], "reading count", kMaxBeams);
  // The beams must fit the field of view: n beams 'res' apart span (n - 1)
  // res, and loggers write either that or n res as the FOV.
  if (!(fov > 0 && fov <= 2 * kPi + 1e-6)) {
    throw LineError{"field_of_view " + std::string(t[3]) + " must be in (0, 2 pi] rad"};
  }
  if (n > 1 && !(res > 0 && std::abs(fov - res * (n - 1)) <= 1.01 * res + 1e-6)) {
    throw LineError{"field_of_view " + std::string(t[3]) + " does not match " + std::to_string(n) +
                    " readings " + std::string(t[4]) + " rad apart"};
  }
  if (t.size() < 9 + static_cast<size_t>(n) + 1) throw LineError{"too few readings"};
  l->scan.angle_min = start;
  l->scan.angle_increment = res;
  l->scan.max_range = max_range;
  l->scan.ranges = ParseRanges(t, 9, n);
  const size_t mi = 9 + n;
  const int m = ParseCount(t[mi], "remission count", kMaxBeams);
  if (t.size() < mi + 1 + m) throw LineError{"too few remissions"};
  l->remissions.resize(m);
  for (int i = 0; i < m; ++i) {
    l->remissions[i] = static_cast<float>(ParseDouble(t[mi + 1 + i], "remission"));
  }
  return mi + 1 + m;
}

void ClampToMaxRange(LaserScan* scan) {
  const float m = static_cast<float>(scan->max_range);
  for (float& r : scan->ranges) r = std::min(r, m);
}

// --- formatting --------------------------------------------------------------

void AppendFixed(std::string* out, double v, int decimals) {
  char buf[64];
  if (std::abs(v) < 0.5 * std::pow(10.0, -decimals)) v = 0.0;  // no "-0.000"
  const auto [ptr, ec] =
      std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::fixed, decimals);
  out->append(buf, ec == std::errc() ? ptr : buf);
}

void AppendInt(std::string* out, long v) {
  char buf[32];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof(buf), v);
  out->append(buf, ec == std::errc() ? ptr : buf);
}

void AppendPose(std::string* out, const Pose2D& p) {
  AppendFixed(out, p.x, 6);
  *out += ' ';
  AppendFixed(out, p.y, 6);
  *out += ' ';
  AppendFixed(out, p.theta, 6);
}

void AppendStamp(std::string* out, double t) {
  *out += ' ';
  AppendFixed(out, t, 6);
  *out += " annloc ";
  AppendFixed(out, t, 6);
  *out += '\n';
}

bool HasFlaserGeometry(const LaserOptions& o) {
  return std::abs(o.fov - kPi) < 1e-9 && o.beams % 2 == 1 && o.beams >= 3 && o.mount.x == 0 &&
         o.mount.y == 0 && o.mount.theta == 0;
}

}  // namespace

namespace {

// Reads 'path' (gzip or plain) in chunks of up to 64 KiB, passing each to
// 'sink' until it returns false. Throws InputError naming the file on a
// read or zlib error.
void ReadChunks(const std::filesystem::path& path,
                const std::function<bool(std::string_view)>& sink) {
  RequireReadableFile(path);
  // gzopen/gzread read gzip streams and, in transparent mode, plain files:
  // zlib decides by the magic bytes 1f 8b, never by the name.
  gzFile f = gzopen(path.c_str(), "rb");
  if (f == nullptr) throw InputError("cannot read '" + path.string() + "'");
  std::vector<char> buf(1 << 16);
  try {
    while (true) {
      const int n = gzread(f, buf.data(), static_cast<unsigned>(buf.size()));
      if (n < 0) {
        int code = 0;
        const std::string msg = gzerror(f, &code);
        throw InputError("'" + path.string() + "': corrupt gzip data: " + msg);
      }
      if (n == 0 || !sink(std::string_view(buf.data(), static_cast<size_t>(n)))) break;
    }
  } catch (...) {
    gzclose(f);
    throw;
  }
  const int rc = gzclose(f);
  if (rc == Z_BUF_ERROR) throw InputError("'" + path.string() + "': truncated gzip data");
  if (rc != Z_OK) throw InputError("'" + path.string() + "': " + GzipError("cannot read", rc));
}

}  // namespace

std::string ReadMaybeGzipped(const std::filesystem::path& path) {
  std::string data;
  ReadChunks(path, [&](std::string_view chunk) {
    if (data.size() + chunk.size() > MemoryLimit()) {
      CheckMemoryCost("reading '" + path.string() + "' (uncompressed)",
                      static_cast<double>(data.size() + chunk.size()));
    }
    data.append(chunk);
    return true;
  });
  return data;
}

void ReadLinesMaybeGzipped(const std::filesystem::path& path,
                           const std::function<bool(std::string_view)>& line) {
  std::string pending;
  bool more = true;
  ReadChunks(path, [&](std::string_view chunk) {
    while (more && !chunk.empty()) {
      const size_t nl = chunk.find('\n');
      const std::string_view part = chunk.substr(0, nl);
      if (pending.size() + part.size() > kMaxLogLineBytes) {
        throw InputError("'" + path.string() + "': a line longer than " +
                         std::to_string(kMaxLogLineBytes >> 20) + " MB");
      }
      if (nl == std::string_view::npos) {
        pending.append(part);
        break;
      }
      if (pending.empty()) {
        more = line(part);
      } else {
        pending.append(part);
        more = line(pending);
        pending.clear();
      }
      chunk.remove_prefix(nl + 1);
    }
    return more;
  });
  if (more && !pending.empty()) line(pending);
}

std::string GzipCompress(const std::string& data, int level) {
  z_stream zs;
  std::memset(&zs, 0, sizeof(zs));
  // windowBits 15 + 16: a gzip wrapper with an empty header (mtime 0, no
  // name), so the output depends on the data only.
  int rc = deflateInit2(&zs, std::clamp(level, 0, 9), Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY);
  if (rc != Z_OK) throw InputError(GzipError("cannot compress", rc));
  std::string out;
  out.resize(deflateBound(&zs, data.size()) + 32);
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  zs.avail_in = static_cast<uInt>(data.size());
  zs.next_out = reinterpret_cast<Bytef*>(out.data());
  zs.avail_out = static_cast<uInt>(out.size());
  rc = deflate(&zs, Z_FINISH);
  const size_t written = zs.total_out;
  deflateEnd(&zs);
  if (rc != Z_STREAM_END) throw InputError(GzipError("cannot compress", rc));
  out.resize(written);
  return out;
}

void FlaserGeometry(int n, double resolution_deg, double* angle_min, double* angle_increment) {
  *angle_min = -kPi / 2;
  if (resolution_deg > 0) {
    *angle_increment = DegToRad(resolution_deg);
  } else if (n <= 1) {
    *angle_increment = 0.0;
  } else {
    *angle_increment = n % 2 == 1 ? kPi / (n - 1) : kPi / n;
  }
}

std::string CarmenLog::Param(const std::string& name, const std::string& fallback) const {
  for (auto it = params.rbegin(); it != params.rend(); ++it) {
    if (it->first == name) return it->second;
  }
  return fallback;
}

namespace {

// A CARMEN message name: upper-case letters, digits and '_' (FLASER,
// ROBOTLASER1, GPSNMEA, ...). Anything else on a line is garbage.
bool IsMessageName(std::string_view s) {
  if (s.empty() || s.size() > 40 || !(s[0] >= 'A' && s[0] <= 'Z')) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
  });
}

// At most 40 bytes of 'token' for a message (main() escapes control bytes).
std::string Quote(std::string_view token) {
  std::string s(token.substr(0, 40));
  if (token.size() > 40) s += "...";
  return "'" + s + "'";
}

// Parses a log one line at a time; only the messages are kept, so comments
// and unknown messages cost no memory however many there are.
class CarmenParser {
 public:
  CarmenParser(std::string origin, const CarmenReadOptions& options)
      : origin_(std::move(origin)), options_(options) {}

  bool Full() const { return options_.max_lasers > 0 && log_.lasers.size() >= options_.max_lasers; }

  void Line(std::string_view line, int line_no) {
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const LineTokens t(line);
    if (t.size() == 0 || t[0].front() == '#') return;
    const std::string_view kind = t[0];
    try {
      if (!IsMessageName(kind)) {
        throw LineError{Quote(kind) + " is not a CARMEN message (expected a name such as FLASER)"};
      }
      Message(t, kind, line_no);
    } catch (const LineError& e) {
      const std::string head = IsMessageName(kind) ? std::string(kind) + ": " : "";
      const std::string message = origin_ + ":" + std::to_string(line_no) + ": " + head + e.message;
      if (!options_.skip_bad_lines) throw InputError(message);
      if (log_.skipped_lines++ == 0) log_.first_error = message;
    }
  }

  CarmenLog Finish();

 private:
  void Account(size_t bytes) {
    bytes_ += bytes;
    if (bytes_ > next_check_) {
      CheckMemoryCost("the messages of '" + origin_ + "'", static_cast<double>(bytes_));
      next_check_ = bytes_ + (1u << 20);
    }
  }

  // Counts a message stamped earlier than the previous one of its kind
  // (real logs interleave corrected laser lines with raw odometry, so this
  // is a warning, not an error).
  void CheckTime(std::string_view kind, const CarmenStamp& s) {
    double& last = last_time_[std::string(kind)];
    if (s.ipc_timestamp < last) {
      if (log_.time_reversals++ == 0) {
        log_.first_time_reversal = origin_ + ":" + std::to_string(s.line) + ": " +
                                   std::string(kind) + " stamped before the previous one";
      }
    }
    last = std::max(last, s.ipc_timestamp);
  }

  void Message(const LineTokens& t, std::string_view kind, int line_no) {
    if (kind == "FLASER" || kind == "RLASER") {
      CarmenLaser l = ParseOldLaser(t, kind == "RLASER", line_no);
      CheckTime(kind, l.stamp);
      Account(sizeof(CarmenLaser) + 4 * l.scan.ranges.size() + l.stamp.host.size());
      log_.lasers.push_back(std::move(l));
    } else if (kind == "ROBOTLASER1") {
      CarmenLaser l;
      l.kind = CarmenLaser::Kind::kRobotLaser1;
      const size_t i = ParseNewLaserHead(t, &l);
      RequireTokens(t, i + 14);
      const Pose2D laser_pose = ParsePose(t, i, "laser pose");
      l.pose = ParsePose(t, i + 3, "robot pose");
      l.odom = l.pose;
      l.has_pose = true;
      l.mount = l.pose.inverse() * laser_pose;
      l.tv = ParseDouble(t[i + 6], "tv");
      l.rv = ParseDouble(t[i + 7], "rv");
      l.stamp = ParseStamp(t, i + 11, line_no);
      ClampToMaxRange(&l.scan);
      CheckTime(kind, l.stamp);
      Account(sizeof(CarmenLaser) + 4 * (l.scan.ranges.size() + l.remissions.size()));
      log_.lasers.push_back(std::move(l));
    } else if (kind == "RAWLASER1") {
      CarmenLaser l;
      l.kind = CarmenLaser::Kind::kRawLaser1;
      const size_t i = ParseNewLaserHead(t, &l);
      RequireTokens(t, i + 3);
      l.stamp = ParseStamp(t, i, line_no);
      ClampToMaxRange(&l.scan);
      CheckTime(kind, l.stamp);
      Account(sizeof(CarmenLaser) + 4 * (l.scan.ranges.size() + l.remissions.size()));
      log_.lasers.push_back(std::move(l));
    } else if (kind == "ODOM") {
      RequireTokens(t, 10);
      CarmenOdom o;
      o.pose = ParsePose(t, 1, "pose");
      o.tv = ParseDouble(t[4], "tv");
      o.rv = ParseDouble(t[5], "rv");
      o.accel = ParseDouble(t[6], "accel");
      o.stamp = ParseStamp(t, 7, line_no);
      CheckTime(kind, o.stamp);
      Account(sizeof(CarmenOdom) + o.stamp.host.size());
      log_.odometry.push_back(std::move(o));
    } else if (kind == "TRUEPOS") {
      RequireTokens(t, 10);
      CarmenTruePos p;
      p.true_pose = ParsePose(t, 1, "true pose");
      p.odom_pose = ParsePose(t, 4, "odometry");
      p.stamp = ParseStamp(t, 7, line_no);
      CheckTime(kind, p.stamp);
      Account(sizeof(CarmenTruePos) + p.stamp.host.size());
      log_.true_poses.push_back(std::move(p));
    } else if (kind == "PARAM") {
      // The value is one token; older logs omit the stamp, and some (the
      // Intel and ACES logs) write only "hostname timestamp" after it.
      if (t.size() != 3 && t.size() != 5 && t.size() != 6) {
        throw LineError{"expected 3, 5 or 6 fields, found " + std::to_string(t.size())};
      }
      Account(64 + t[1].size() + t[2].size());
      log_.params.emplace_back(std::string(t[1]), std::string(t[2]));
    } else if (kind == "NEFF") {
      if (t.size() < 2) throw LineError{"missing value"};
      Account(sizeof(double));
      log_.neff.push_back(ParseDouble(t[1], "NEFF value"));
    } else {
      if (log_.unknown_lines++ == 0) log_.first_unknown = std::string(kind);
    }
  }

  std::string origin_;
  CarmenReadOptions options_;
  CarmenLog log_;
  size_t bytes_ = 0;
  size_t next_check_ = 1u << 20;
  std::map<std::string, double> last_time_;
};

CarmenLog CarmenParser::Finish() {
  CarmenLog& log = log_;
  // Old-style lasers: geometry, mount and the no-return threshold.
  // Numeric PARAM values (0 when absent or not a number).
  auto param_value = [&log](const char* name) {
    const std::string v = log.Param(name, "0");
    try {
      return ParseDouble(v, name);
    } catch (const LineError&) {
      return 0.0;
    }
  };
  const double front_res = param_value("laser_front_laser_resolution");
  const double rear_res = param_value("laser_rear_laser_resolution");
  const double front_off = param_value("robot_frontlaser_offset");
  const double rear_off = param_value("robot_rearlaser_offset");
  double max_range = options_.max_range;
  if (max_range <= 0) {
    float largest = 0.0f;
    long count = 0;
    for (const CarmenLaser& l : log.lasers) {
      if (l.kind != CarmenLaser::Kind::kFlaser && l.kind != CarmenLaser::Kind::kRlaser) {
        continue;
      }
      for (float r : l.scan.ranges) {
        if (r > largest) {
          largest = r;
          count = 1;
        } else if (r == largest) {
          ++count;
        }
      }
    }
    const double param = param_value("robot_front_laser_max");
    if (param > 0 && largest <= param) {
      max_range = param;
    } else if (count >= 2) {
      max_range = largest;  // a no-echo sentinel above any declared maximum
    } else {
      max_range = param > 0 ? param : largest;
    }
    if (max_range <= 0) max_range = 1.0;  // every reading is 0: keep them
  }
  for (CarmenLaser& l : log.lasers) {
    const bool rear = l.kind == CarmenLaser::Kind::kRlaser;
    if (l.kind != CarmenLaser::Kind::kFlaser && !rear) continue;
    const int n = static_cast<int>(l.scan.ranges.size());
    FlaserGeometry(n, rear ? rear_res : front_res, &l.scan.angle_min, &l.scan.angle_increment);
    l.scan.max_range = max_range;
    l.scan.min_range = 0.0;
    l.mount = rear ? Pose2D{-rear_off, 0.0, kPi} : Pose2D{front_off, 0.0, 0.0};
    ClampToMaxRange(&l.scan);
  }
  return std::move(log_);
}

}  // namespace

CarmenLog ParseCarmenLog(const std::string& text, const std::string& origin,
                         const CarmenReadOptions& options) {
  CarmenParser parser(origin, options);
  int line_no = 0;
  size_t pos = 0;
  while (pos < text.size() && !parser.Full()) {
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    parser.Line(std::string_view(text.data() + pos, end - pos), ++line_no);
    pos = end + 1;
  }
  return parser.Finish();
}

CarmenLog ReadCarmenLog(const std::filesystem::path& path, const CarmenReadOptions& options) {
  CarmenParser parser(path.string(), options);
  int line_no = 0;
  bool full = false;
  ReadLinesMaybeGzipped(path, [&](std::string_view line) {
    parser.Line(line, ++line_no);
    full = parser.Full();
    return !full;
  });
  return parser.Finish();
}

std::string CarmenWarnings(const CarmenLog& log) {
  std::string out;
  auto add = [&out](const std::string& part) { out += (out.empty() ? "" : "; ") + part; };
  if (log.skipped_lines > 0) {
    add("skipped " + std::to_string(log.skipped_lines) + " malformed line" +
        (log.skipped_lines == 1 ? "" : "s") + " (first: " + log.first_error + ")");
  }
  if (log.unknown_lines > 0) {
    add("skipped " + std::to_string(log.unknown_lines) + " unknown message" +
        (log.unknown_lines == 1 ? "" : "s") + " (first: " + log.first_unknown + ")");
  }
  if (log.time_reversals > 0) {
    add(std::to_string(log.time_reversals) + " message" + (log.time_reversals == 1 ? "" : "s") +
        " stamped before the previous one of their kind (first: " + log.first_time_reversal + ")");
  }
  return out;
}

std::string FormatCarmenLog(const SimRun& run) {
  const LaserOptions& laser = run.laser;
  const bool flaser = HasFlaserGeometry(laser);
  std::string out;
  out += "# CARMEN log written by annloc (simulated run)\n";
  out += "# world: " + run.world_source + "  path: " + run.path + "  seed: ";
  AppendInt(&out, static_cast<long>(run.seed));
  out += "\n# message formats defined: PARAM ODOM TRUEPOS ";
  out += flaser ? "FLASER\n" : "ROBOTLASER1\n";
  auto param = [&out](const std::string& name, const std::string& value) {
    out += "PARAM " + name + " " + value + " 0.000000 annloc 0.000000\n";
  };
  auto fixed = [](double v, int d) {
    std::string s;
    AppendFixed(&s, v, d);
    return s;
  };
  param("robot_front_laser_max", fixed(laser.max_range, 3));
  param("laser_front_laser_fov", fixed(RadToDeg(laser.fov), 6));
  param("laser_front_laser_resolution", fixed(RadToDeg(laser.angle_increment()), 6));
  param("robot_frontlaser_offset", fixed(laser.mount.x, 6));
  param("robot_width", fixed(2 * run.robot.radius, 6));
  param("robot_length", fixed(2 * run.robot.radius, 6));
  param("simulator_dt", fixed(run.robot.dt, 6));
  for (const RunStep& s : run.steps) {
    out += "ODOM ";
    AppendPose(&out, s.odom_pose);
    out += ' ';
    AppendFixed(&out, s.command.v, 6);
    out += ' ';
    AppendFixed(&out, s.command.omega, 6);
    out += " 0.000000";
    AppendStamp(&out, s.time);
    out += "TRUEPOS ";
    AppendPose(&out, s.true_pose);
    out += ' ';
    AppendPose(&out, s.odom_pose);
    AppendStamp(&out, s.time);
    if (s.ranges.empty()) continue;
    if (flaser) {
      out += "FLASER ";
      AppendInt(&out, static_cast<long>(s.ranges.size()));
      for (float r : s.ranges) {
        out += ' ';
        AppendFixed(&out, r, 3);
      }
      out += ' ';
      AppendPose(&out, s.odom_pose);
      out += ' ';
      AppendPose(&out, s.odom_pose);
    } else {
      out += "ROBOTLASER1 0 ";
      AppendFixed(&out, laser.angle_min(), 6);
      out += ' ';
      AppendFixed(&out, laser.fov, 6);
      out += ' ';
      AppendFixed(&out, laser.angle_increment(), 9);
      out += ' ';
      AppendFixed(&out, laser.max_range, 3);
      out += ' ';
      AppendFixed(&out, laser.range_noise_stddev, 3);
      out += " 0 ";
      AppendInt(&out, static_cast<long>(s.ranges.size()));
      for (float r : s.ranges) {
        out += ' ';
        AppendFixed(&out, r, 3);
      }
      out += " 0 ";
      AppendPose(&out, s.odom_pose * laser.mount);
      out += ' ';
      AppendPose(&out, s.odom_pose);
      out += ' ';
      AppendFixed(&out, s.command.v, 6);
      out += ' ';
      AppendFixed(&out, s.command.omega, 6);
      out += " 0.000000 0.000000 0.000000";
    }
    AppendStamp(&out, s.time);
  }
  return out;
}

void WriteCarmenLog(const std::filesystem::path& path, const SimRun& run) {
  const std::string text = FormatCarmenLog(run);
  const std::string name = path.filename().string();
  const bool gz = name.size() > 3 && name.compare(name.size() - 3, 3, ".gz") == 0;
  WriteFileAtomic(path, gz ? GzipCompress(text, 6) : text);
}

}  // namespace annloc::io
