#include "annloc/io/world_entities.h"

#include <algorithm>
#include <set>

#include "annloc/io/carmen.h"
#include "annloc/io/run_view.h"

namespace annloc::io {
namespace {

namespace fs = std::filesystem;

std::string Safe(const std::string& name) {
  std::string out = name.empty() ? "agent" : name;
  for (char& c : out) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    if (!ok) c = '_';
  }
  return out;
}

}  // namespace

std::vector<fs::path> SceneLogPaths(const fs::path& output, const MultiRun& run) {
  std::string base = output.filename().string();
  std::string ext;
  for (const char* e : {".log.gz", ".clf.gz", ".gz", ".log", ".clf"}) {
    if (base.size() > std::string(e).size() && base.ends_with(e)) {
      ext = e;
      base.resize(base.size() - ext.size());
      break;
    }
  }
  std::vector<fs::path> out;
  for (const std::string& name : run.robot_names) {
    out.push_back(output.parent_path() / (base + "." + Safe(name) + ext));
  }
  return out;
}

std::vector<fs::path> WriteSceneLogs(const fs::path& output, const MultiRun& run,
                                     double time_offset) {
  const std::vector<fs::path> paths = SceneLogPaths(output, run);
  for (size_t i = 0; i < run.robots.size(); ++i) {
    SimRun r = run.robots[i];
    for (RunStep& s : r.steps) s.time += time_offset;
    WriteCarmenLog(paths[i], r);
  }
  return paths;
}

std::vector<std::string> SceneAgentIds(const MultiRun& run) {
  std::vector<std::string> names = run.robot_names;
  for (const PersonOptions& p : run.people) names.push_back(p.name);
  std::vector<std::string> ids;
  std::set<std::string> taken;
  for (size_t i = 0; i < names.size(); ++i) {
    std::string id = Safe(names[i]);
    if (taken.count(id)) id += "-" + std::to_string(i);
    taken.insert(id);
    ids.push_back(id);
  }
  return ids;
}

fs::path WriteSceneView(const fs::path& dir, const std::string& stem, const std::string& title,
                        const World& world, const MultiRun& run) {
  const std::vector<std::string> ids = SceneAgentIds(run);
  ViewHeader header;
  header.title = title;
  const size_t n = run.robots.size();
  for (size_t i = 0; i < ids.size(); ++i) {
    ViewAgent a;
    a.id = ids[i];
    a.kind = i < n ? "robot" : "person";
    if (i < n) a.laser = run.robots[i].laser;
    header.agents.push_back(std::move(a));
  }
  header.info.push_back({"robots", std::to_string(n)});
  header.info.push_back({"people", std::to_string(run.people.size())});
  if (!run.robots.empty()) header.info.push_back({"seed", std::to_string(run.robots[0].seed)});
  size_t records = run.people_positions.size();
  for (const SimRun& r : run.robots) records = std::max(records, r.steps.size());
  ViewRecorder view(dir, stem, header, world, records);
  for (size_t k = 0; k < records; ++k) {
    if (!view.Wants(k)) continue;
    ViewFrame f;
    f.index = k;
    f.time = static_cast<double>(k) * run.dt;
    for (size_t i = 0; i < n; ++i) {
      const std::vector<RunStep>& steps = run.robots[i].steps;
      ViewAgentFrame a;
      if (!steps.empty()) {
        const RunStep& s = steps[std::min(k, steps.size() - 1)];
        a.truth = s.true_pose;
        a.odometry = s.odom_pose;
        if (k < steps.size()) a.ranges = s.ranges;
      }
      f.agents.push_back(std::move(a));
    }
    for (size_t j = 0; j < run.people.size(); ++j) {
      ViewAgentFrame a;
      if (!run.people_positions.empty()) {
        const Eigen::Vector2d& p =
            run.people_positions[std::min(k, run.people_positions.size() - 1)][j];
        a.truth = Pose2D{p.x(), p.y(), 0.0};
      }
      f.agents.push_back(std::move(a));
    }
    view.Add(f);
  }
  return view.Finish();
}

}  // namespace annloc::io
