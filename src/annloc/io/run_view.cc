#include "annloc/io/run_view.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <stdexcept>

#include "annloc/common/error.h"
#include "annloc/io/image.h"
#include "annloc/io/report.h"
#include "annloc/io/run_view_page.h"
#include "annloc/localization/mcl.h"

namespace annloc::io {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

constexpr const char* kFormat = "annloc-view";
constexpr int kVersion = 1;

double Round(double v, double scale) { return std::round(v * scale) / scale; }

json PoseJson(const Pose2D& p) {
  return json::array({Round(p.x, 1e3), Round(p.y, 1e3), Round(p.theta, 1e3)});
}

json OptionalPose(const std::optional<Pose2D>& p) { return p ? PoseJson(*p) : json(nullptr); }

fs::path FramesPath(const fs::path& dir, const std::string& stem) {
  return dir / (stem + "_frames.jsonl");
}
fs::path MapPath(const fs::path& dir, const std::string& stem) { return dir / (stem + "_map.png"); }

bool ValidId(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
  });
}

int MapScale(const World& world, int map_pixels) {
  const int side = std::max(1, std::max(world.grid.width(), world.grid.height()));
  return std::clamp(map_pixels / side, 1, 8);
}

// "where: what" unless 'ok'.
void Check(bool ok, const std::string& where, const std::string& what) {
  if (!ok) throw InputError(where + ": " + what);
}

bool IsPose(const json& j) {
  return j.is_array() && j.size() == 3 &&
         std::all_of(j.begin(), j.end(), [](const json& v) { return v.is_number(); });
}

void CheckHeader(const json& h, const std::string& where) {
  Check(h.is_object() && h.value("format", "") == kFormat, where,
        std::string("not an annloc view header (\"format\": \"") + kFormat + "\")");
  Check(h.value("version", 0) == kVersion, where,
        "unsupported view version (expected " + std::to_string(kVersion) + ")");
  Check(h.contains("map") && h["map"].is_object(), where, "missing 'map'");
  const json& m = h["map"];
  for (const char* k : {"resolution", "width", "height", "scale"}) {
    Check(m.contains(k) && m[k].is_number() && m[k].get<double>() > 0, where,
          std::string("map '") + k + "' must be a positive number");
  }
  Check(m.contains("origin") && IsPose(m["origin"]), where, "map 'origin' must be [x, y, theta]");
  Check(h.contains("agents") && h["agents"].is_array() && !h["agents"].empty(), where,
        "'agents' must be a non-empty array");
  for (const json& a : h["agents"]) {
    Check(a.is_object() && a.contains("id") && a["id"].is_string() && a.contains("methods") &&
              a["methods"].is_array(),
          where, "every agent needs 'id' and 'methods'");
  }
}

void CheckFrame(const json& f, size_t agents, const std::string& where) {
  Check(f.is_object() && f.contains("t") && f["t"].is_number(), where, "frame needs a time 't'");
  Check(f.contains("agents") && f["agents"].is_array() && f["agents"].size() == agents, where,
        "frame needs " + std::to_string(agents) + " agent entries");
  for (const json& a : f["agents"]) {
    Check(a.is_object(), where, "an agent entry must be an object");
    for (const char* k : {"truth", "odom"}) {
      Check(!a.contains(k) || a[k].is_null() || IsPose(a[k]), where,
            std::string("'") + k + "' must be [x, y, theta] or null");
    }
    Check(!a.contains("est") || a["est"].is_array(), where, "'est' must be an array");
  }
}

}  // namespace

void RunViewOptions::Validate() const {
  Require(max_frames >= 2 && max_frames <= 100000, "view: 'max_frames' must be in [2, 100000]");
  Require(max_particles >= 0 && max_particles <= 10000,
          "view: 'max_particles' must be in [0, 10000]");
  Require(max_candidates >= 0 && max_candidates <= 100,
          "view: 'max_candidates' must be in [0, 100]");
  Require(map_pixels >= 64, "view: 'map_pixels' must be >= 64");
  Require(max_bytes >= 10000, "view: 'max_bytes' must be >= 10000");
}

json ViewHeaderJson(const ViewHeader& header, const World& world, const RunViewOptions& options,
                    size_t records, size_t stride) {
  json h;
  h["format"] = kFormat;
  h["version"] = kVersion;
  h["title"] = header.title;
  json info = json::array();
  for (const auto& [k, v] : header.info) info.push_back({k, v});
  h["info"] = info;
  const OccupancyGrid& g = world.grid;
  h["map"] = {{"resolution", g.resolution()},
              {"origin", PoseJson(g.origin())},
              {"width", g.width()},
              {"height", g.height()},
              {"scale", MapScale(world, options.map_pixels)}};
  json agents = json::array();
  for (const ViewAgent& a : header.agents) {
    Require(ValidId(a.id), "view: agent id '" + a.id + "' must match [A-Za-z0-9_-]+");
    json j = {{"id", a.id}, {"kind", a.kind}, {"methods", a.methods}};
    if (a.laser && a.laser->beams > 0) {
      const LaserOptions& l = *a.laser;
      j["laser"] = {{"beams", l.beams},
                    {"angle_min", l.angle_min()},
                    {"angle_increment", l.angle_increment()},
                    {"max_range", l.max_range},
                    {"mount", PoseJson(l.mount)}};
    }
    agents.push_back(j);
  }
  h["agents"] = agents;
  h["records"] = records;
  h["stride"] = stride;
  h["max_frames"] = options.max_frames;
  h["max_particles"] = options.max_particles;
  return h;
}

json ViewFrameJson(const ViewFrame& frame) {
  json f;
  f["t"] = Round(frame.time, 1e3);
  f["i"] = frame.index;
  json agents = json::array();
  for (const ViewAgentFrame& a : frame.agents) {
    json j;
    j["truth"] = OptionalPose(a.truth);
    j["odom"] = OptionalPose(a.odometry);
    if (!a.ranges.empty()) {
      json r = json::array();
      for (float v : a.ranges) r.push_back(std::isfinite(v) ? Round(v, 1e2) : 0.0);
      j["scan"] = std::move(r);
    }
    json est = json::array();
    for (const ViewEstimate& e : a.estimates) {
      json ej;
      ej["valid"] = e.valid;
      ej["pose"] = e.valid ? PoseJson(e.pose) : json(nullptr);
      ej["conf"] = std::isfinite(e.confidence) ? Round(e.confidence, 1e4) : 0.0;
      if (!e.particles.empty()) {
        json p = json::array();
        for (const Pose2D& q : e.particles) {
          p.push_back(Round(q.x, 1e2));
          p.push_back(Round(q.y, 1e2));
          p.push_back(Round(q.theta, 1e2));
        }
        ej["particles"] = std::move(p);
      }
      if (!e.candidates.empty()) {
        json c = json::array();
        for (const auto& [q, s] : e.candidates) {
          c.push_back({Round(q.x, 1e3), Round(q.y, 1e3), Round(q.theta, 1e3),
                       std::isfinite(s) ? Round(s, 1e4) : 0.0});
        }
        ej["cand"] = std::move(c);
      }
      est.push_back(std::move(ej));
    }
    j["est"] = std::move(est);
    agents.push_back(std::move(j));
  }
  f["agents"] = std::move(agents);
  return f;
}

std::vector<Pose2D> SampleParticles(const Localizer& localizer, int max) {
  std::vector<Pose2D> out;
  const auto* mcl = dynamic_cast<const MclLocalizer*>(&localizer);
  if (mcl == nullptr || max <= 0) return out;
  const std::vector<Pose2D>& p = mcl->particles();
  const size_t n = std::min(p.size(), static_cast<size_t>(max));
  out.reserve(n);
  for (size_t k = 0; k < n; ++k) out.push_back(p[k * p.size() / n]);
  return out;
}

std::vector<std::pair<Pose2D, double>> Candidates(PoseMeasurementSource& source,
                                                  const LaserScan& scan, int max) {
  std::vector<std::pair<Pose2D, double>> out;
  for (const PoseEstimate& e : source.Hypotheses(scan)) {
    if (static_cast<int>(out.size()) >= max) break;
    out.emplace_back(e.pose, e.confidence);
  }
  return out;
}

// ---------------------------------------------------------------------------

size_t ViewStride(size_t records, const RunViewOptions& options) {
  const size_t cap = static_cast<size_t>(std::max(2, options.max_frames));
  return std::max<size_t>(1, (records + cap - 2) / (cap - 1));
}

ViewRecorder::ViewRecorder(const fs::path& dir, const std::string& stem, const ViewHeader& header,
                           const World& world, size_t records, const RunViewOptions& options)
    : dir_(dir), stem_(stem), options_(options), agents_(header.agents.size()), records_(records) {
  options_.Validate();
  Require(!header.agents.empty(), "view: a run needs at least one agent");
  stride_ = ViewStride(records, options_);
  page_ = dir / (stem + ".html");
  EnsureDirectory(dir);
  RenderOptions ro;
  ro.scale = MapScale(world, options_.map_pixels);
  ro.label_rooms = false;
  WritePng(MapPath(dir, stem).string(), RenderWorld(world, ro));
  frames_ = std::make_unique<AtomicFile>(FramesPath(dir, stem));
  frames_->stream() << ViewHeaderJson(header, world, options_, records, stride_).dump() << '\n';
}

bool ViewRecorder::Wants(size_t index) const {
  return index % stride_ == 0 || index + 1 == records_;
}

void ViewRecorder::Add(const ViewFrame& frame) {
  if (frame.agents.size() != agents_) {
    throw std::invalid_argument("ViewRecorder::Add: one entry per agent expected");
  }
  ViewFrame f = frame;
  for (ViewAgentFrame& a : f.agents) {
    for (ViewEstimate& e : a.estimates) {
      if (e.particles.size() > static_cast<size_t>(options_.max_particles)) {
        std::vector<Pose2D> s;
        const size_t n = options_.max_particles;
        for (size_t k = 0; k < n; ++k) s.push_back(e.particles[k * e.particles.size() / n]);
        e.particles = std::move(s);
      }
      if (e.candidates.size() > static_cast<size_t>(options_.max_candidates)) {
        e.candidates.resize(options_.max_candidates);
      }
    }
  }
  frames_->stream() << ViewFrameJson(f).dump() << '\n';
}

fs::path ViewRecorder::Finish() {
  frames_->Commit();
  return WriteRunView(dir_, page_, stem_, options_);
}

// ---------------------------------------------------------------------------

const char* RunViewTemplate() { return kRunViewPage; }

std::string Base64(const std::string& bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const uint32_t v = (static_cast<uint8_t>(bytes[i]) << 16) |
                       (static_cast<uint8_t>(bytes[i + 1]) << 8) |
                       static_cast<uint8_t>(bytes[i + 2]);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (i < bytes.size()) {
    uint32_t v = static_cast<uint8_t>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<uint8_t>(bytes[i + 1]) << 8;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::vector<fs::path> FindRunViews(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  const std::string suffix = "_frames.jsonl";
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.size() <= suffix.size() ||
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) {
      continue;
    }
    const fs::path page = dir / (name.substr(0, name.size() - suffix.size()) + ".html");
    if (fs::is_regular_file(page, ec)) out.push_back(page);
  }
  std::sort(out.begin(), out.end());
  return out;
}

fs::path WriteRunView(const fs::path& dir, const fs::path& page, const std::string& stem,
                      const RunViewOptions& options) {
  options.Validate();
  const fs::path frames_path = FramesPath(dir, stem);
  const fs::path map_path = MapPath(dir, stem);
  Require(fs::is_directory(dir), "view: '" + dir.string() + "' is not a run directory");
  for (const fs::path& p : {frames_path, map_path}) {
    Require(fs::is_regular_file(p),
            "view: missing " + p.string() + " (written by localize, replay and the experiments)");
  }
  std::ifstream in(frames_path, std::ios::binary);
  Require(static_cast<bool>(in), "view: cannot read " + frames_path.string());
  std::string line;
  size_t line_no = 0;
  json header;
  std::vector<json> frames;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    const std::string where = frames_path.string() + ":" + std::to_string(line_no);
    json j;
    try {
      j = json::parse(line);
    } catch (const json::parse_error& e) {
      throw InputError(where + ": invalid JSON at byte " + std::to_string(e.byte));
    } catch (const json::exception& e) {
      throw InputError(where + ": invalid JSON: " + e.what());
    }
    if (header.is_null()) {
      CheckHeader(j, where);
      header = std::move(j);
    } else {
      CheckFrame(j, header["agents"].size(), where);
      frames.push_back(std::move(j));
    }
  }
  Require(!header.is_null(), frames_path.string() + ": empty (no view header)");
  Require(!frames.empty(), frames_path.string() + ": no frames");
  // Thin to the frame cap and the byte budget, evenly, keeping the first
  // and the last frame.
  const std::string map_uri = "data:image/png;base64," + Base64(ReadFile(map_path));
  size_t frame_bytes = 0;
  for (const json& f : frames) frame_bytes += f.dump().size() + 1;
  const size_t fixed = map_uri.size() + std::string(RunViewTemplate()).size() + 4096;
  size_t cap = std::min(frames.size(), static_cast<size_t>(options.max_frames));
  if (fixed + frame_bytes > options.max_bytes && frame_bytes > 0) {
    const double room = options.max_bytes > fixed ? double(options.max_bytes - fixed) : 0.0;
    cap = std::min(cap, static_cast<size_t>(frames.size() * room / frame_bytes));
  }
  cap = std::max<size_t>(cap, std::min<size_t>(2, frames.size()));
  if (frames.size() > cap) {
    std::vector<json> kept;
    for (size_t k = 0; k < cap; ++k) {
      kept.push_back(std::move(frames[k * (frames.size() - 1) / (cap - 1)]));
    }
    frames = std::move(kept);
  }
  json data;
  data["header"] = header;
  data["frames"] = std::move(frames);
  data["map_image"] = map_uri;
  std::string text = data.dump(-1, ' ', true);
  // "</" only occurs inside JSON strings, where "<\/" means the same.
  for (size_t p = text.find("</"); p != std::string::npos; p = text.find("</", p + 3)) {
    text.replace(p, 2, "<\\/");
  }
  std::string html = RunViewTemplate();
  const std::string data_mark = "/*ANNLOC_VIEW_DATA*/null";
  const size_t at = html.find(data_mark);
  if (at == std::string::npos) throw std::logic_error("run view template without data mark");
  html.replace(at, data_mark.size(), text);
  const std::string title_mark = "ANNLOC_VIEW_TITLE";
  const std::string title = HtmlEscape(header.value("title", std::string("annloc run")));
  for (size_t p = html.find(title_mark); p != std::string::npos && p < at;
       p = html.find(title_mark, p + title.size())) {
    html.replace(p, title_mark.size(), title);
  }
  const fs::path out = page.empty() ? dir / (stem + ".html") : page;
  WriteFileAtomic(out, html);
  return out;
}

}  // namespace annloc::io
