#include "annloc/experiments/run_pages.h"

#include <stdexcept>

#include "annloc/common/error.h"

namespace annloc {

MethodsView::MethodsView(const std::vector<LocalizeRecord>& records,
                         std::vector<std::string> methods, const io::RunViewOptions& options)
    : records_(records), methods_(std::move(methods)), options_(options) {
  options_.Validate();
  Require(!methods_.empty(), "view: a page needs at least one method");
  stride_ = io::ViewStride(records_.size(), options_);
  for (size_t i = 0; i < records_.size(); ++i) {
    if (i % stride_ == 0 || i + 1 == records_.size()) kept_.push_back(i);
  }
  estimates_.assign(methods_.size(), std::vector<io::ViewEstimate>(kept_.size()));
}

LocalizeObserver MethodsView::Observer(size_t method, PoseMeasurementSource* source) {
  if (method >= methods_.size()) throw std::out_of_range("MethodsView::Observer: no such method");
  return [this, method, source](size_t i, const Localizer& loc, const PoseEstimate& e) {
    size_t slot = 0;
    if (i % stride_ == 0) {
      slot = i / stride_;
    } else if (i + 1 == records_.size()) {
      slot = kept_.size() - 1;
    } else {
      return;
    }
    io::ViewEstimate& v = estimates_[method][slot];
    v.valid = e.valid;
    v.pose = e.pose;
    v.confidence = e.confidence;
    v.particles = io::SampleParticles(loc, options_.max_particles);
    if (source != nullptr) {
      v.candidates = io::Candidates(*source, records_[i].scan, options_.max_candidates);
    }
  };
}

std::filesystem::path MethodsView::Write(
    const std::filesystem::path& dir, const std::string& stem, const std::string& title,
    const World& world, const LaserOptions& laser,
    std::vector<std::pair<std::string, std::string>> info) const {
  io::ViewHeader h;
  h.title = title;
  h.info = std::move(info);
  io::ViewAgent robot;
  robot.methods = methods_;
  robot.laser = laser;
  h.agents = {robot};
  io::ViewRecorder rec(dir, stem, h, world, records_.size(), options_);
  // The odometry in the map frame, anchored at the first record's truth.
  Pose2D anchor;
  if (!records_.empty()) {
    const Pose2D start = records_.front().truth.value_or(records_.front().odometry_pose);
    anchor = start * records_.front().odometry_pose.inverse();
  }
  for (size_t k = 0; k < kept_.size(); ++k) {
    const LocalizeRecord& r = records_[kept_[k]];
    io::ViewFrame f;
    f.time = r.time;
    f.index = kept_[k];
    io::ViewAgentFrame a;
    a.truth = r.truth;
    a.odometry = anchor * r.odometry_pose;
    a.ranges = r.scan.ranges;
    for (const auto& per_method : estimates_) a.estimates.push_back(per_method[k]);
    f.agents = {std::move(a)};
    rec.Add(f);
  }
  return rec.Finish();
}

}  // namespace annloc
