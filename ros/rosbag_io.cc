// rosbag_io.h through librosbag (compiled as C++17: ROS 1 message headers
// use std::allocator<void>::rebind, which C++20 removed).
#include "ros/rosbag_io.h"

#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2_msgs/TFMessage.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <set>
#include <string_view>
#include <tuple>

#include "annloc/common/error.h"

namespace annloc::rosbag_io {
namespace {

// Bag format 2.0 structure check (http://wiki.ros.org/Bags/Format/2.0).
// librosbag trusts every length it reads (a record header that claims more
// bytes than the file holds is parsed out of bounds by ros::Header::parse),
// so a bag is walked here first: each record's header_len and data_len must
// lie inside the file (or inside its uncompressed chunk), each header field
// inside its header, each field of a known name must have its size, and the
// bag header's index_pos, conn_count and chunk_count must describe records
// that exist. Compressed chunks (bz2, lz4) are checked as far as the outer
// record goes: their inner records are parsed by librosbag after
// decompression.
constexpr char kMagic[] = "#ROSBAG V2.0\n";
constexpr size_t kMagicLen = sizeof(kMagic) - 1;
// Largest uncompressed chunk accepted (rosbag writes 768 KiB chunks).
constexpr uint64_t kMaxChunkBytes = uint64_t{1} << 30;

enum Op : uint8_t {
  kMessageData = 0x02,
  kBagHeader = 0x03,
  kIndexData = 0x04,
  kChunk = 0x05,
  kChunkInfo = 0x06,
  kConnection = 0x07,
};

struct Record {
  uint64_t pos = 0;  // byte offset of header_len
  std::map<std::string, std::string> fields;
  uint64_t data_pos = 0, data_len = 0;
  uint64_t end = 0;  // offset just past the data
  uint8_t op = 0;
};

class BagChecker {
 public:
  BagChecker(const std::string& path, std::string bytes) : path_(path), bytes_(std::move(bytes)) {}

  void Check() {
    if (bytes_.compare(0, kMagicLen, kMagic) != 0) {
      throw InputError("'" + path_ + "': not a valid ROS bag: no \"#ROSBAG V2.0\" line at byte 0");
    }
    std::vector<Record> top;
    std::map<uint64_t, size_t> at;  // record offset -> index in top
    for (uint64_t pos = kMagicLen; pos < bytes_.size();) {
      Record r = ReadRecord(pos, bytes_.size());
      at[pos] = top.size();
      pos = r.end;
      top.push_back(std::move(r));
    }
    if (top.empty() || top[0].op != kBagHeader) {
      Fail(kMagicLen, "the first record is not the bag header");
    }
    const Record& h = top[0];
    const uint64_t index_pos = U64(h, "index_pos");
    const uint32_t conn_count = U32(h, "conn_count");
    const uint32_t chunk_count = U32(h, "chunk_count");
    if (index_pos == 0) return;  // unindexed: librosbag refuses it itself
    const auto ix = at.find(index_pos);
    if (ix == at.end()) Fail(h.pos, "index_pos " + std::to_string(index_pos) + " is not a record");
    if (ix->second + uint64_t{conn_count} + chunk_count > top.size()) {
      Fail(h.pos, "conn_count + chunk_count exceed the records after index_pos");
    }
    for (size_t i = 0; i < conn_count; ++i) {
      Expect(top[ix->second + i], kConnection, "a connection record");
    }
    for (size_t i = 0; i < chunk_count; ++i) {
      const Record& ci = top[ix->second + conn_count + i];
      Expect(ci, kChunkInfo, "a chunk info record");
      const uint64_t chunk_pos = U64(ci, "chunk_pos");
      const auto c = at.find(chunk_pos);
      if (c == at.end() || top[c->second].op != kChunk) {
        Fail(ci.pos, "chunk_pos " + std::to_string(chunk_pos) + " is not a chunk record");
      }
    }
  }

 private:
  [[noreturn]] void Fail(uint64_t pos, const std::string& what) const {
    throw InputError("'" + path_ + "': not a valid ROS bag: record at byte " + std::to_string(pos) +
                     ": " + what);
  }

  uint32_t Le32(uint64_t pos) const {
    uint32_t v = 0;
    for (int i = 3; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(bytes_[pos + i]);
    return v;
  }

  // Reads the record at 'pos', which must end by 'limit'; walks the inner
  // records of an uncompressed chunk and checks the sizes of known fields.
  Record ReadRecord(uint64_t pos, uint64_t limit, bool in_chunk = false) {
    Record r;
    r.pos = pos;
    if (limit - pos < 4) Fail(pos, "truncated header length");
    const uint64_t header_len = Le32(pos);
    if (header_len > limit - pos - 4) {
      Fail(pos, "header length " + std::to_string(header_len) + " exceeds the " +
                    std::to_string(limit - pos - 4) + " bytes left");
    }
    ParseFields(pos, pos + 4, pos + 4 + header_len, r.fields);
    const uint64_t len_pos = pos + 4 + header_len;
    if (limit - len_pos < 4) Fail(pos, "truncated data length");
    r.data_len = Le32(len_pos);
    r.data_pos = len_pos + 4;
    if (r.data_len > limit - r.data_pos) {
      Fail(pos, "data length " + std::to_string(r.data_len) + " exceeds the " +
                    std::to_string(limit - r.data_pos) + " bytes left");
    }
    r.end = r.data_pos + r.data_len;
    const auto op = r.fields.find("op");
    if (op == r.fields.end() || op->second.size() != 1) Fail(pos, "no 1-byte 'op' field");
    r.op = static_cast<uint8_t>(op->second[0]);
    if (in_chunk && r.op != kMessageData && r.op != kConnection) {
      Fail(pos, "a chunk holds only message data and connection records");
    }
    CheckFields(r);
    return r;
  }

  // Header fields in [begin, end): field_len (uint32 LE) + "name=value".
  void ParseFields(uint64_t rec, uint64_t begin, uint64_t end,
                   std::map<std::string, std::string>& out) const {
    for (uint64_t p = begin; p < end;) {
      if (end - p < 4) Fail(rec, "truncated field length at byte " + std::to_string(p));
      const uint64_t n = Le32(p);
      if (n > end - p - 4) {
        Fail(rec, "field length " + std::to_string(n) + " at byte " + std::to_string(p) +
                      " exceeds its header");
      }
      const std::string_view f(bytes_.data() + p + 4, n);
      const size_t eq = f.find('=');
      if (eq == std::string_view::npos || eq == 0) {
        Fail(rec, "field at byte " + std::to_string(p) + " has no name=value");
      }
      out[std::string(f.substr(0, eq))] = std::string(f.substr(eq + 1));
      p += 4 + n;
    }
  }

  const std::string& Field(const Record& r, const char* name) const {
    const auto f = r.fields.find(name);
    if (f == r.fields.end()) Fail(r.pos, std::string("no '") + name + "' field");
    return f->second;
  }
  uint64_t Int(const Record& r, const char* name, size_t size) const {
    const std::string& v = Field(r, name);
    if (v.size() != size) {
      Fail(r.pos, std::string("field '") + name + "' has " + std::to_string(v.size()) +
                      " bytes, not " + std::to_string(size));
    }
    uint64_t x = 0;
    for (size_t i = size; i-- > 0;) x = (x << 8) | static_cast<unsigned char>(v[i]);
    return x;
  }
  uint32_t U32(const Record& r, const char* name) const {
    return static_cast<uint32_t>(Int(r, name, 4));
  }
  uint64_t U64(const Record& r, const char* name) const { return Int(r, name, 8); }

  void Expect(const Record& r, uint8_t op, const char* what) const {
    if (r.op != op) Fail(r.pos, std::string("expected ") + what);
  }

  void CheckFields(const Record& r) {
    switch (r.op) {
      case kBagHeader:
        U64(r, "index_pos");
        U32(r, "conn_count");
        U32(r, "chunk_count");
        break;
      case kMessageData:
        U32(r, "conn");
        U64(r, "time");
        break;
      case kConnection: {
        U32(r, "conn");
        Field(r, "topic");
        // The data is a second header: topic, type, md5sum, definition.
        std::map<std::string, std::string> inner;
        ParseFields(r.pos, r.data_pos, r.end, inner);
        break;
      }
      case kIndexData: {
        U32(r, "conn");
        const uint32_t count = U32(r, "count");
        if (Int(r, "ver", 4) != 1) Fail(r.pos, "index data version is not 1");
        if (r.data_len != uint64_t{count} * 12) Fail(r.pos, "index data size is not count * 12");
        for (uint32_t i = 0; i < count; ++i) {
          const uint32_t offset = Le32(r.data_pos + 12 * i + 8);
          if (offset >= chunk_size_) {
            Fail(r.pos, "message offset " + std::to_string(offset) + " is outside its chunk");
          }
        }
        break;
      }
      case kChunkInfo: {
        if (Int(r, "ver", 4) != 1) Fail(r.pos, "chunk info version is not 1");
        U64(r, "chunk_pos");
        U64(r, "start_time");
        U64(r, "end_time");
        const uint32_t count = U32(r, "count");
        if (r.data_len != uint64_t{count} * 8) Fail(r.pos, "chunk info size is not count * 8");
        break;
      }
      case kChunk: {
        const std::string& compression = Field(r, "compression");
        const uint64_t size = U32(r, "size");
        if (size > kMaxChunkBytes) Fail(r.pos, "chunk size " + std::to_string(size) + " too large");
        if (compression == "none") {
          if (size != r.data_len) Fail(r.pos, "uncompressed chunk size differs from its data");
          for (uint64_t p = r.data_pos; p < r.end;) {
            p = ReadRecord(p, r.end, true).end;
          }
        } else if (compression != "bz2" && compression != "lz4") {
          Fail(r.pos, "unknown compression '" + compression + "'");
        } else if (r.data_len == 0 && size != 0) {
          Fail(r.pos, "compressed chunk has no data");
        }
        chunk_size_ = size;
        break;
      }
      default:
        Fail(r.pos, "unknown op " + std::to_string(r.op));
    }
  }

  std::string path_;
  std::string bytes_;
  uint64_t chunk_size_ = 0;  // uncompressed size of the last chunk read
};

// Throws InputError unless 'path' is a structurally sound bag (see above).
void CheckBag(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("'" + path + "': cannot open the bag");
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw InputError("'" + path + "': cannot read the bag");
  BagChecker(path, std::move(bytes)).Check();
}

std::string Slashed(const std::string& topic) {
  return topic.empty() || topic[0] == '/' ? topic : "/" + topic;
}

ros::Time ToRosTime(double t, const std::string& where) {
  if (!std::isfinite(t) || t < 1e-9 || t > 4294967295.0) {
    throw InputError(where + ": time " + std::to_string(t) +
                     " s is not a valid ROS time (must be in (0, 2^32) s; CARMEN logs carry "
                     "Unix times)");
  }
  return ros::Time(t);
}

geometry_msgs::Quaternion Yaw(double theta) {
  geometry_msgs::Quaternion q;
  q.w = std::cos(theta / 2);
  q.z = std::sin(theta / 2);
  q.x = q.y = 0.0;
  return q;
}

double YawOf(const geometry_msgs::Quaternion& q) {
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}

geometry_msgs::TransformStamped ToMsg(const BagTransform& t, const std::string& where) {
  geometry_msgs::TransformStamped m;
  m.header.stamp = ToRosTime(t.stamp, where);
  m.header.frame_id = t.parent;
  m.child_frame_id = t.child;
  m.transform.translation.x = t.x;
  m.transform.translation.y = t.y;
  m.transform.translation.z = 0.0;
  m.transform.rotation = Yaw(t.theta);
  return m;
}

BagTransform FromMsg(const geometry_msgs::TransformStamped& m) {
  BagTransform t;
  t.stamp = m.header.stamp.toSec();
  t.parent = m.header.frame_id;
  t.child = m.child_frame_id;
  t.x = m.transform.translation.x;
  t.y = m.transform.translation.y;
  t.theta = YawOf(m.transform.rotation);
  return t;
}

std::string TopicsText(const std::vector<std::pair<std::string, std::string>>& topics) {
  if (topics.empty()) return "none";
  std::string s;
  for (const auto& [name, type] : topics) {
    if (!s.empty()) s += ", ";
    s += name + " (" + type + ")";
  }
  return s;
}

}  // namespace

void WriteBag(const std::string& path, const BagContents& c, const BagTopics& topics) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  const fs::path tmp =
      target.parent_path() / ("." + target.filename().string() + ".tmp" + std::to_string(getpid()));
  // Messages by time; at equal times tf, then the scan, then the truth.
  enum Kind { kTf = 0, kScan = 1, kTruth = 2 };
  std::vector<std::tuple<double, int, size_t>> order;
  order.reserve(c.scans.size() + c.tf.size() + c.truth.size());
  for (size_t i = 0; i < c.tf.size(); ++i) order.emplace_back(c.tf[i].stamp, kTf, i);
  for (size_t i = 0; i < c.scans.size(); ++i) order.emplace_back(c.scans[i].stamp, kScan, i);
  for (size_t i = 0; i < c.truth.size(); ++i) order.emplace_back(c.truth[i].stamp, kTruth, i);
  std::stable_sort(order.begin(), order.end(), [](const auto& a, const auto& b) {
    return std::tie(std::get<0>(a), std::get<1>(a)) < std::tie(std::get<0>(b), std::get<1>(b));
  });
  try {
    rosbag::Bag bag(tmp.string(), rosbag::bagmode::Write);
    bag.setCompression(rosbag::compression::LZ4);
    if (!c.tf_static.empty()) {
      tf2_msgs::TFMessage m;
      for (const BagTransform& t : c.tf_static) m.transforms.push_back(ToMsg(t, path));
      // Latched, as tf2's StaticTransformBroadcaster advertises it, so that
      // rosbag play re-publishes it latched.
      auto header = boost::make_shared<ros::M_string>();
      (*header)["callerid"] = "/annloc_bag";
      (*header)["latching"] = "1";
      (*header)["type"] = ros::message_traits::DataType<tf2_msgs::TFMessage>::value();
      (*header)["md5sum"] = ros::message_traits::MD5Sum<tf2_msgs::TFMessage>::value();
      (*header)["message_definition"] =
          ros::message_traits::Definition<tf2_msgs::TFMessage>::value();
      const double t0 = order.empty() ? c.tf_static.front().stamp : std::get<0>(order.front());
      bag.write(Slashed(topics.tf_static), ToRosTime(t0, path), m, header);
    }
    for (const auto& [t, kind, i] : order) {
      const ros::Time stamp = ToRosTime(t, path);
      if (kind == kTf) {
        tf2_msgs::TFMessage m;
        m.transforms.push_back(ToMsg(c.tf[i], path));
        bag.write(Slashed(topics.tf), stamp, m);
      } else if (kind == kScan) {
        const BagScan& s = c.scans[i];
        sensor_msgs::LaserScan m;
        m.header.stamp = stamp;
        m.header.frame_id = s.frame_id;
        m.header.seq = static_cast<uint32_t>(i);
        m.angle_min = static_cast<float>(s.angle_min);
        m.angle_increment = static_cast<float>(s.angle_increment);
        m.angle_max = static_cast<float>(
            s.angle_min + s.angle_increment * (s.ranges.empty() ? 0.0 : s.ranges.size() - 1.0));
        m.range_min = static_cast<float>(s.range_min);
        m.range_max = static_cast<float>(s.range_max);
        m.scan_time = static_cast<float>(s.scan_time);
        m.time_increment = 0.0f;
        m.ranges = s.ranges;
        bag.write(Slashed(topics.scan), stamp, m);
      } else {
        const BagPose& p = c.truth[i];
        nav_msgs::Odometry m;
        m.header.stamp = stamp;
        m.header.frame_id = p.frame_id;
        m.child_frame_id = p.child_frame_id;
        m.pose.pose.position.x = p.x;
        m.pose.pose.position.y = p.y;
        m.pose.pose.orientation = Yaw(p.theta);
        bag.write(Slashed(topics.truth), stamp, m);
      }
    }
    bag.close();
  } catch (const rosbag::BagException& e) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw InputError("'" + path + "': cannot write the bag: " + e.what());
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw InputError("'" + path + "': cannot write the bag: " + ec.message());
  }
}

std::vector<std::pair<std::string, std::string>> BagTopicList(const std::string& path) {
  CheckBag(path);
  std::vector<std::pair<std::string, std::string>> out;
  try {
    rosbag::Bag bag(path, rosbag::bagmode::Read);
    rosbag::View view(bag);
    std::set<std::pair<std::string, std::string>> seen;
    for (const rosbag::ConnectionInfo* c : view.getConnections()) {
      seen.insert({c->topic, c->datatype});
    }
    out.assign(seen.begin(), seen.end());
  } catch (const rosbag::BagException& e) {
    throw InputError("'" + path + "': not a readable ROS bag: " + e.what());
  }
  return out;
}

BagContents ReadBag(const std::string& path, const BagTopics& topics, bool require_truth) {
  const std::vector<std::pair<std::string, std::string>> list = BagTopicList(path);
  const auto has = [&](const std::string& topic, const std::string& type) {
    return std::any_of(list.begin(), list.end(), [&](const auto& p) {
      return p.first == Slashed(topic) && p.second == type;
    });
  };
  const auto require = [&](const std::string& topic, const std::string& type) {
    if (!has(topic, type)) {
      throw InputError("'" + path + "' has no topic '" + Slashed(topic) + "' of type " + type +
                       " (its topics: " + TopicsText(list) + ")");
    }
  };
  require(topics.scan, "sensor_msgs/LaserScan");
  if (require_truth) require(topics.truth, "nav_msgs/Odometry");
  BagContents c;
  try {
    rosbag::Bag bag(path, rosbag::bagmode::Read);
    std::vector<std::string> names = {Slashed(topics.scan)};
    if (!topics.tf.empty()) names.push_back(Slashed(topics.tf));
    if (!topics.tf_static.empty()) names.push_back(Slashed(topics.tf_static));
    if (!topics.truth.empty()) names.push_back(Slashed(topics.truth));
    rosbag::View view(bag, rosbag::TopicQuery(names));
    for (const rosbag::MessageInstance& m : view) {
      const std::string& topic = m.getTopic();
      if (topic == Slashed(topics.scan)) {
        if (auto s = m.instantiate<sensor_msgs::LaserScan>()) {
          BagScan b;
          b.stamp = s->header.stamp.toSec();
          b.frame_id = s->header.frame_id;
          b.angle_min = s->angle_min;
          b.angle_increment = s->angle_increment;
          b.range_min = s->range_min;
          b.range_max = s->range_max;
          b.scan_time = s->scan_time;
          b.ranges = s->ranges;
          c.scans.push_back(std::move(b));
        }
      } else if (topic == Slashed(topics.truth)) {
        if (auto o = m.instantiate<nav_msgs::Odometry>()) {
          BagPose p;
          p.stamp = o->header.stamp.toSec();
          p.frame_id = o->header.frame_id;
          p.child_frame_id = o->child_frame_id;
          p.x = o->pose.pose.position.x;
          p.y = o->pose.pose.position.y;
          p.theta = YawOf(o->pose.pose.orientation);
          c.truth.push_back(p);
        }
      } else if (auto t = m.instantiate<tf2_msgs::TFMessage>()) {
        std::vector<BagTransform>& dst = topic == Slashed(topics.tf) ? c.tf : c.tf_static;
        for (const geometry_msgs::TransformStamped& ts : t->transforms) dst.push_back(FromMsg(ts));
      }
    }
  } catch (const rosbag::BagException& e) {
    throw InputError("'" + path + "': cannot read the bag: " + e.what());
  }
  return c;
}

}  // namespace annloc::rosbag_io
