#include "annloc/io/model_io.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <system_error>
#include <utility>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/common/hash.h"
#include "annloc/io/atomic_file.h"
#include "annloc/io/fann_net_io.h"
#include "annloc/io/learned_io.h"
#include "annloc/io/map_server.h"
#include "annloc/io/report.h"
#include "nlohmann/json.hpp"

namespace annloc::io {

namespace fs = std::filesystem;
using nlohmann::json;

std::string Fnv1aHex(const std::string& bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "fnv1a64:%016llx",
                static_cast<unsigned long long>(Fnv1a64Of(bytes)));
  return buf;
}

namespace {

json PoseJson(const Pose2D& p) { return json::array({p.x, p.y, p.theta}); }

Pose2D PoseFromJson(const json& j) {
  Require(j.is_array() && j.size() == 3, "expected [x, y, theta]");
  return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()};
}

json SequenceJson(const SequenceVoteOptions& s) {
  return {{"max_speed_mps", s.max_speed_mps},
          {"slack_m", s.slack_m},
          {"jump_cost_per_m", s.jump_cost_per_m},
          {"memory", s.memory},
          {"per_member", s.per_member},
          {"min_probability", s.min_probability},
          {"check_weight", s.check_weight},
          {"refine_evaluations", s.refine_evaluations},
          {"refine_step_m", s.refine_step_m},
          {"refine_step_rad", s.refine_step_rad},
          {"carry", s.carry}};
}

SequenceVoteOptions SequenceFromJson(const json& j) {
  SequenceVoteOptions s;
  s.max_speed_mps = j.at("max_speed_mps").get<double>();
  s.slack_m = j.at("slack_m").get<double>();
  s.jump_cost_per_m = j.at("jump_cost_per_m").get<double>();
  s.memory = j.at("memory").get<double>();
  s.per_member = j.at("per_member").get<int>();
  s.min_probability = j.at("min_probability").get<double>();
  s.check_weight = j.at("check_weight").get<double>();
  s.refine_evaluations = j.at("refine_evaluations").get<int>();
  s.refine_step_m = j.at("refine_step_m").get<double>();
  s.refine_step_rad = j.at("refine_step_rad").get<double>();
  s.carry = j.at("carry").get<int>();
  s.Validate();
  return s;
}

// Every regular file under 'root', relative, in sorted order.
std::vector<std::string> ListFiles(const fs::path& root) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (e.is_regular_file()) out.push_back(fs::relative(e.path(), root).generic_string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// A relative path inside the model directory (no "..", not absolute).
bool SafeRelative(const std::string& name) {
  if (name.empty() || name.front() == '/') return false;
  for (const auto& part : fs::path(name)) {
    if (part == ".." || part == ".") return false;
  }
  return true;
}

void CheckMember(const ResponsibleNets& nets, const std::string& where) {
  for (int k = 0; k < nets.regions(); ++k) {
    Require(nets.region_codec(k).input_mean.empty(),
            where + ": a model's networks read the features unstandardised");
  }
}

}  // namespace

void WriteModel(const fs::path& dir, const LocalizationModel& model, const OccupancyGrid* map) {
  Require(!model.members.empty(), "model: no networks to write");
  for (const ResponsibleNets& m : model.members) CheckMember(m, dir.string());
  for (const ResponsibleNets& m : model.sequence_members) CheckMember(m, dir.string());
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    Require(
        fs::is_directory(dir, ec) && (fs::exists(dir / "model.json", ec) || fs::is_empty(dir, ec)),
        "'" + dir.string() + "' exists and is not a model directory (no model.json)");
  }
  const fs::path parent = dir.has_parent_path() ? dir.parent_path() : fs::path(".");
  fs::create_directories(parent, ec);
  const fs::path tmp = parent / ("." + dir.filename().string() + ".tmp");
  fs::remove_all(tmp, ec);
  fs::create_directories(tmp, ec);
  Require(!ec, "cannot create '" + tmp.string() + "': " + ec.message());
  // Removes the temporary directory unless the rename below happened.
  struct Cleanup {
    fs::path p;
    bool armed = true;
    ~Cleanup() {
      std::error_code e;
      if (armed) fs::remove_all(p, e);
    }
  } cleanup{tmp};

  json j;
  j["format"] = "annloc-model";
  j["version"] = kModelFormatVersion;
  const LaserOptions& l = model.laser;
  j["laser"] = {{"beams", l.beams},
                {"first_beam_rad", l.mount.theta + l.angle_min()},
                {"angle_step_rad", l.angle_increment()},
                {"fov_rad", l.fov},
                {"max_range_m", l.max_range},
                {"min_range_m", l.min_range},
                {"mount", PoseJson(l.mount)}};
  j["map"] = {{"hash", model.map.hash},
              {"resolution_m", model.map.resolution},
              {"origin", PoseJson(model.map.origin)},
              {"width", model.map.width},
              {"height", model.map.height},
              {"file", map ? json("map.yaml") : json(nullptr)}};
  const ScanNetCodec& c0 = model.members.front().region_codec(0);
  j["encoding"] = {{"features", std::string(ScanFeaturesName(c0.features))},
                   {"fourier_terms", c0.fourier_terms},
                   {"network_max_range_m", c0.max_range},
                   {"scan_scale", c0.scan_scale == ScanScale::kSymmetric ? "symmetric" : "unit"}};
  json members = json::array();
  const auto add = [&](const std::vector<ResponsibleNets>& list, const std::string& role,
                       const std::string& prefix) {
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string sub = prefix + std::to_string(i);
      WriteResponsibleNets(tmp / sub, list[i]);
      members.push_back({{"role", role}, {"dir", sub}, {"regions", list[i].regions()}});
    }
  };
  add(model.members, "scan", "member_");
  add(model.sequence_members, "sequence", "sequence_");
  j["members"] = members;
  if (model.profile) {
    const RangeProfileNets& p = *model.profile;
    json regions = json::array();
    fs::create_directories(tmp / "profile", ec);
    Require(!ec, "cannot create '" + (tmp / "profile").string() + "': " + ec.message());
    for (int k = 0; k < p.split().size(); ++k) {
      const std::string file = "profile/region_" + std::to_string(k) + ".net";
      const RangeProfileNets::Region& r = p.region(k);
      regions.push_back({{"center", {p.split().centers[k].x(), p.split().centers[k].y()}},
                         {"lo", {r.lo.x(), r.lo.y()}},
                         {"hi", {r.hi.x(), r.hi.y()}},
                         {"network", file}});
      WriteFannNet(tmp / file, r.net);
    }
    j["profile"] = {{"role", "check"},
                    {"bearings", p.bearings()},
                    {"max_range_m", p.max_range()},
                    {"regions", regions}};
  } else {
    j["profile"] = nullptr;
  }
  j["sequence"] = SequenceJson(model.sequence);
  j["check"] = {{"tolerance_m", model.check_tolerance_m}, {"stride", model.check_stride}};
  j["measurement"] = {{"stddev_xy_m", model.stddev_xy_m},
                      {"stddev_theta_rad", model.stddev_theta_rad}};
  const ModelProvenance& pv = model.provenance;
  j["training"] = {{"seed", pv.seed},
                   {"poses", pv.poses},
                   {"profile_positions", pv.profile_positions},
                   {"validation_poses", pv.validation_poses},
                   {"wall_time_s", pv.wall_time_s},
                   {"annloc_version", pv.annloc_version},
                   {"source", pv.source}};
  if (map) WriteMapServer((tmp / "map.yaml").string(), *map);
  json files = json::object();
  for (const std::string& f : ListFiles(tmp)) files[f] = Fnv1aHex(ReadFile(tmp / f));
  j["files"] = files;
  WriteFileAtomic(tmp / "model.json", j.dump(2) + "\n");

  // Replace the old directory (if any) by the new one.
  const fs::path old = parent / ("." + dir.filename().string() + ".old");
  fs::remove_all(old, ec);
  const bool had_old = fs::exists(dir, ec);
  if (had_old) {
    fs::rename(dir, old, ec);
    Require(!ec, "cannot replace '" + dir.string() + "': " + ec.message());
  }
  fs::rename(tmp, dir, ec);
  Require(!ec, "cannot write '" + dir.string() + "': " + ec.message());
  cleanup.armed = false;
  if (had_old) fs::remove_all(old, ec);
}

LoadedModel ReadModel(const fs::path& dir) {
  const fs::path meta = dir / "model.json";
  std::error_code ec;
  Require(fs::is_regular_file(meta, ec),
          meta.string() + ": missing (not a model directory: train one with `annloc train`)");
  const json j = ReadJsonFile(meta);
  const std::string where = meta.string() + ": ";
  LoadedModel out;
  LocalizationModel& m = out.model;
  try {
    Require(j.is_object() && j.value("format", "") == "annloc-model",
            where + "not an annloc model file");
    Require(j.at("version").get<int>() == kModelFormatVersion,
            where + "unsupported version " + j.at("version").dump() + " (this annloc reads " +
                std::to_string(kModelFormatVersion) + ")");
    // Every file first: nothing is parsed from a file that is not intact.
    const json& files = j.at("files");
    Require(files.is_object() && !files.empty(), where + "'files' must list the model's files");
    for (const auto& [name, sum] : files.items()) {
      Require(SafeRelative(name), where + "'files': bad file name '" + name + "'");
      const fs::path p = dir / name;
      Require(fs::is_regular_file(p, ec), p.string() + ": missing (model.json lists it)");
      const std::string have = Fnv1aHex(ReadFile(p));
      Require(have == sum.get<std::string>(),
              p.string() + ": checksum " + have + " differs from model.json's " +
                  sum.get<std::string>() + " (the file was edited or truncated)");
    }
    const auto listed = [&](const std::string& name) {
      Require(files.contains(name), where + "'" + name + "' is not in 'files'");
      return dir / name;
    };

    const json& lj = j.at("laser");
    LaserOptions& l = m.laser;
    l.beams = lj.at("beams").get<int>();
    l.fov = lj.at("fov_rad").get<double>();
    l.max_range = lj.at("max_range_m").get<double>();
    l.min_range = lj.at("min_range_m").get<double>();
    l.mount = PoseFromJson(lj.at("mount"));
    l.range_noise_stddev = 0.0;
    l.Validate();
    Require(
        std::abs(l.mount.theta + l.angle_min() - lj.at("first_beam_rad").get<double>()) < 1e-9 &&
            std::abs(l.angle_increment() - lj.at("angle_step_rad").get<double>()) < 1e-9,
        where + "laser: first_beam_rad / angle_step_rad disagree with fov_rad and beams");

    const json& mj = j.at("map");
    m.map.hash = mj.at("hash").get<std::string>();
    m.map.resolution = mj.at("resolution_m").get<double>();
    m.map.origin = PoseFromJson(mj.at("origin"));
    m.map.width = mj.at("width").get<int>();
    m.map.height = mj.at("height").get<int>();
    m.encoding = ScanFeaturesFromName(j.at("encoding").at("features").get<std::string>(),
                                      where + "encoding: ");

    for (const json& mem : j.at("members")) {
      const std::string role = mem.at("role").get<std::string>();
      const std::string sub = mem.at("dir").get<std::string>();
      Require(SafeRelative(sub), where + "members: bad dir '" + sub + "'");
      Require(role == "scan" || role == "sequence",
              where + "members: unknown role '" + role + "' (valid: scan, sequence)");
      listed(sub + "/responsible.json");
      ResponsibleNets nets = ReadResponsibleNets(dir / sub);
      CheckMember(nets, (dir / sub).string());
      Require(nets.beams() == l.beams,
              (dir / sub).string() + ": reads " + std::to_string(nets.beams()) +
                  " beams, the model's laser has " + std::to_string(l.beams));
      Require(nets.region_codec(0).features == m.encoding,
              (dir / sub).string() + ": its encoding differs from model.json's");
      (role == "scan" ? m.members : m.sequence_members).push_back(std::move(nets));
    }
    Require(!m.members.empty(), where + "'members' has no member of role 'scan'");

    const json& pj = j.at("profile");
    if (!pj.is_null()) {
      RegionSplit split;
      std::vector<RangeProfileNets::Region> regions;
      for (const json& r : pj.at("regions")) {
        split.centers.emplace_back(r.at("center").at(0).get<double>(),
                                   r.at("center").at(1).get<double>());
        RangeProfileNets::Region reg;
        reg.lo = {r.at("lo").at(0).get<double>(), r.at("lo").at(1).get<double>()};
        reg.hi = {r.at("hi").at(0).get<double>(), r.at("hi").at(1).get<double>()};
        reg.net = ReadFannNet(listed(r.at("network").get<std::string>()));
        regions.push_back(std::move(reg));
      }
      m.profile = RangeProfileNets::FromParts(
          std::move(split), std::move(regions), pj.at("bearings").get<int>(),
          pj.at("max_range_m").get<double>(), where + "profile: ");
    }
    m.sequence = SequenceFromJson(j.at("sequence"));
    m.check_tolerance_m = j.at("check").at("tolerance_m").get<double>();
    m.check_stride = j.at("check").at("stride").get<int>();
    Require(m.check_tolerance_m > 0 && m.check_stride >= 1, where + "check: bad tolerance/stride");
    m.stddev_xy_m = j.at("measurement").at("stddev_xy_m").get<double>();
    m.stddev_theta_rad = j.at("measurement").at("stddev_theta_rad").get<double>();
    Require(m.stddev_xy_m > 0 && m.stddev_theta_rad > 0,
            where + "measurement: stddevs must be > 0");
    const json& tj = j.at("training");
    m.provenance.seed = tj.at("seed").get<uint64_t>();
    m.provenance.poses = tj.at("poses").get<int>();
    m.provenance.profile_positions = tj.at("profile_positions").get<int>();
    m.provenance.validation_poses = tj.at("validation_poses").get<int>();
    m.provenance.wall_time_s = tj.at("wall_time_s").get<double>();
    m.provenance.annloc_version = tj.at("annloc_version").get<std::string>();
    m.provenance.source = tj.at("source").get<std::string>();
    if (!mj.at("file").is_null()) {
      const fs::path yaml = listed(mj.at("file").get<std::string>());
      out.map = LoadMapServer(yaml.string());
    }
  } catch (const json::exception& e) {
    throw InputError(where + e.what());
  }
  return out;
}

}  // namespace annloc::io
