#include "annloc/learned/room_classifier.h"

#include <algorithm>
#include <cmath>
#include <thread>
#include <utility>

#include "annloc/common/error.h"
#include "annloc/sim/free_space.h"

namespace annloc {

std::string RoomOutputName(RoomOutput o) {
  return o == RoomOutput::kSoftmax ? "softmax" : "sigmoid";
}

RoomOutput RoomOutputFromName(const std::string& name, const std::string& where) {
  if (name == "softmax") return RoomOutput::kSoftmax;
  if (name == "sigmoid") return RoomOutput::kSigmoid;
  throw InputError(where + "'" + name + "' is not a room output (valid: softmax, sigmoid)");
}

std::string RoomFeaturesName(RoomFeatures f) {
  switch (f) {
    case RoomFeatures::kShape:
      return "shape";
    case RoomFeatures::kFourier:
      return "fourier";
    case RoomFeatures::kRanges:
      return "ranges";
  }
  return "?";
}

RoomFeatures RoomFeaturesFromName(const std::string& name, const std::string& where) {
  if (name == "shape") return RoomFeatures::kShape;
  if (name == "fourier") return RoomFeatures::kFourier;
  if (name == "ranges") return RoomFeatures::kRanges;
  throw InputError(where + "'" + name +
                   "' is not a room feature set (valid: shape, fourier, ranges)");
}

int RoomShapeFeatureCount(int fourier_terms) { return 24 + fourier_terms; }

void RoomShapeFeatures(std::span<const float> ranges, double max_range, double angle_increment,
                       bool full_circle, int fourier_terms, std::span<float> out) {
  const int n = static_cast<int>(ranges.size());
  Require(n >= 2, "room features: a scan needs at least 2 beams");
  Require(fourier_terms >= 1 && fourier_terms <= n / 2 + 1,
          "room features: 'fourier_terms' must be in [1, beams / 2 + 1]");
  Require(static_cast<int>(out.size()) == RoomShapeFeatureCount(fourier_terms),
          "room features: output size");
  thread_local std::vector<double> r;
  r.resize(n);
  int no_return = 0;
  for (int i = 0; i < n; ++i) {
    const double v = std::isnan(ranges[i]) ? max_range : ranges[i];
    r[i] = std::clamp(v, 0.0, max_range);
    if (r[i] >= max_range - 1e-6) ++no_return;
  }
  const double sin_a = std::sin(angle_increment), cos_a = std::cos(angle_increment);
  double area = 0.0, perimeter = 0.0;
  const int edges = full_circle ? n : n - 1;
  for (int i = 0; i < edges; ++i) {
    const double a = r[i], b = r[(i + 1) % n];
    area += 0.5 * a * b * sin_a;
    perimeter += std::sqrt(std::max(0.0, a * a + b * b - 2.0 * a * b * cos_a));
  }
  out[0] = static_cast<float>(area);
  out[1] = static_cast<float>(perimeter);
  thread_local std::vector<double> sorted;
  sorted = r;
  std::sort(sorted.begin(), sorted.end());
  for (int q = 0; q <= 20; ++q) out[2 + q] = static_cast<float>(sorted[q * (n - 1) / 20]);
  out[23] = static_cast<float>(static_cast<double>(no_return) / n);
  // cos/sin table of the DFT, cached per thread for the last (n, terms).
  thread_local std::vector<double> table;
  thread_local int table_n = 0, table_terms = 0;
  if (table_n != n || table_terms != fourier_terms) {
    table.resize(2 * static_cast<size_t>(n) * fourier_terms);
    for (int k = 0; k < fourier_terms; ++k) {
      for (int i = 0; i < n; ++i) {
        const double ang = 2.0 * kPi * static_cast<double>(k) * i / n;
        table[(2 * static_cast<size_t>(k)) * n + i] = std::cos(ang);
        table[(2 * static_cast<size_t>(k) + 1) * n + i] = std::sin(ang);
      }
    }
    table_n = n;
    table_terms = fourier_terms;
  }
  for (int i = 0; i < n; ++i) r[i] = 1.0 / std::max(r[i], 0.1);
  for (int k = 0; k < fourier_terms; ++k) {
    const double* c = table.data() + (2 * static_cast<size_t>(k)) * n;
    const double* sn = c + n;
    double re = 0.0, im = 0.0;
    for (int i = 0; i < n; ++i) {
      re += r[i] * c[i];
      im += r[i] * sn[i];
    }
    out[24 + k] = static_cast<float>((k == 0 ? 1.0 : 2.0) * std::hypot(re, im) / n);
  }
}

RoomFeatureEncoder RoomFeatureEncoder::For(const LaserOptions& laser, RoomFeatures features,
                                           int fourier_terms) {
  RoomFeatureEncoder e;
  e.features = features;
  e.fourier_terms = fourier_terms;
  e.beams = laser.beams;
  e.max_range = laser.max_range;
  e.angle_increment = laser.angle_increment();
  e.full_circle = laser.fov >= 2 * kPi - 1e-9;
  if (features != RoomFeatures::kRanges && fourier_terms > laser.beams / 2 + 1) {
    throw InputError("room_classifier: 'fourier_terms' must be <= beams / 2 + 1 = " +
                     std::to_string(laser.beams / 2 + 1));
  }
  if (features == RoomFeatures::kShape && laser.beams < 2) {
    throw InputError("room_classifier: shape features need at least 2 beams");
  }
  e.codec.targets.room = true;
  e.codec.beams = laser.beams;
  e.codec.max_range = laser.max_range;
  e.codec.scan_scale = ScanScale::kSymmetric;
  e.codec.SetFeatures(
      features == RoomFeatures::kFourier ? ScanFeatures::kFourierMagnitude : ScanFeatures::kRanges,
      std::min(fourier_terms, laser.beams / 2 + 1));
  return e;
}

int RoomFeatureEncoder::num_inputs() const {
  return features == RoomFeatures::kShape ? RoomShapeFeatureCount(fourier_terms)
                                          : codec.num_inputs();
}

void RoomFeatureEncoder::Encode(std::span<const float> ranges, std::span<float> out) const {
  Require(static_cast<int>(ranges.size()) == beams,
          "room_classifier: a scan has " + std::to_string(ranges.size()) + " beams, the laser " +
              std::to_string(beams));
  if (features == RoomFeatures::kShape) {
    RoomShapeFeatures(ranges, max_range, angle_increment, full_circle, fourier_terms, out);
  } else {
    codec.EncodeInput(ranges, out);
  }
}

void FoldInputStandardization(nn::Network& net, std::span<const float> mean,
                              std::span<const float> deviation) {
  const int n = net.num_inputs();
  Require(net.num_layers() >= 2 && static_cast<int>(mean.size()) == n &&
              static_cast<int>(deviation.size()) == n,
          "FoldInputStandardization: sizes do not match the network");
  const nn::Network::Layer& first = net.layers().front();
  Require(first.src_offset == 0 && first.src_count == n,
          "FoldInputStandardization: the first layer must read exactly the inputs");
  // A copy set back with SetWeights, so the network stays packed (Run's
  // fast path, bit-reproducible).
  nn::MatrixRM w = first.weights;
  for (int j = 0; j < static_cast<int>(w.rows()); ++j) {
    double bias = w(j, n);
    for (int i = 0; i < n; ++i) {
      Require(deviation[i] > 0, "FoldInputStandardization: deviation must be > 0");
      const double wi = w(j, i) / deviation[i];
      bias -= wi * mean[i];
      w(j, i) = static_cast<float>(wi);
    }
    w(j, n) = static_cast<float>(bias);
  }
  net.SetWeights(1, w);
}

void RoomClassifierOptions::Validate() const {
  if (!(unknown_threshold >= 0.0 && unknown_threshold <= 1.0)) {
    throw InputError("room_classifier: 'unknown_threshold' must be in [0, 1]");
  }
  if (fourier_terms < 1) throw InputError("room_classifier: 'fourier_terms' must be >= 1");
  network.Validate();
}

namespace {

// Network layout forced by the output kind.
void ApplyOutput(RoomClassifierOptions& o) {
  o.network.output_activation =
      o.output == RoomOutput::kSoftmax ? nn::Activation::kSoftmax : nn::Activation::kSigmoid;
  if (o.output == RoomOutput::kSigmoid) o.network.output_steepness = 0.5f;
}

nn::TrainData RoomTrainData(const Dataset& data, const RoomFeatureEncoder& enc, int num_rooms) {
  nn::TrainData td;
  td.num_inputs = enc.num_inputs();
  td.num_outputs = num_rooms;
  std::vector<float> in(enc.num_inputs()), out(num_rooms);
  for (const Sample& s : data.samples) {
    if (s.room < 0 || s.room >= num_rooms) continue;
    enc.Encode(s.ranges, in);
    std::fill(out.begin(), out.end(), 0.0f);
    out[s.room] = 1.0f;
    td.Add(in, out);
  }
  return td;
}

void Standardize(nn::TrainData& td, std::span<const float> mean, std::span<const float> dev) {
  const int n = td.num_inputs;
  for (size_t r = 0; r < td.size(); ++r) {
    for (int i = 0; i < n; ++i) {
      float& v = td.inputs[r * n + i];
      v = (v - mean[i]) / dev[i];
    }
  }
}

}  // namespace

RoomClassifier RoomClassifier::Train(const Dataset& train, const Dataset* test,
                                     const RoomClassifierOptions& options_in,
                                     TrainedScanNet* info) {
  RoomClassifierOptions options = options_in;
  ApplyOutput(options);
  options.Validate();
  const int rooms = static_cast<int>(train.meta.room_names.size());
  if (rooms < 2) {
    throw InputError("landmarks: the world '" + train.meta.world_source + "' has " +
                     std::to_string(rooms) +
                     " rooms; room recognition needs at least 2 labelled rooms (a 'rooms:' "
                     "list in the world file, e.g. --world rooms)");
  }
  RoomClassifier c;
  c.room_names_ = train.meta.room_names;
  c.options_ = options;
  c.encoder_ = RoomFeatureEncoder::For(train.meta.laser, options.features, options.fourier_terms);
  nn::TrainData td = RoomTrainData(train, c.encoder_, rooms);
  if (td.size() == 0) throw InputError("landmarks: no training sample lies in a room");
  nn::TrainData vd;
  if (test) vd = RoomTrainData(*test, c.encoder_, rooms);
  // Standardisation over the training rows (a constant column keeps
  // deviation 1).
  const int n = td.num_inputs;
  std::vector<double> sum(n, 0.0), sq(n, 0.0);
  for (size_t r = 0; r < td.size(); ++r) {
    for (int i = 0; i < n; ++i) sum[i] += td.inputs[r * n + i];
  }
  std::vector<float> mean(n), dev(n);
  for (int i = 0; i < n; ++i) mean[i] = static_cast<float>(sum[i] / td.size());
  for (size_t r = 0; r < td.size(); ++r) {
    for (int i = 0; i < n; ++i) {
      const double d = td.inputs[r * n + i] - mean[i];
      sq[i] += d * d;
    }
  }
  for (int i = 0; i < n; ++i) {
    const double s = std::sqrt(sq[i] / td.size());
    dev[i] = s > 1e-6 ? static_cast<float>(s) : 1.0f;
  }
  Standardize(td, mean, dev);
  Standardize(vd, mean, dev);
  TrainedScanNet t = TrainScanNetwork(options.network, td, vd.size() ? &vd : nullptr,
                                      "rooms " + RoomOutputName(options.output));
  FoldInputStandardization(t.network, mean, dev);
  c.network_ = t.network;
  if (info) *info = std::move(t);
  return c;
}

RoomClassifier::RoomClassifier(nn::Network network, std::vector<std::string> room_names,
                               const LaserOptions& laser, RoomClassifierOptions options)
    : network_(std::move(network)), room_names_(std::move(room_names)), options_(options) {
  ApplyOutput(options_);
  options_.Validate();
  encoder_ = RoomFeatureEncoder::For(laser, options_.features, options_.fourier_terms);
  if (network_.num_inputs() != encoder_.num_inputs() || network_.num_outputs() != num_rooms()) {
    throw InputError("room_classifier: the network has " + std::to_string(network_.num_inputs()) +
                     " inputs and " + std::to_string(network_.num_outputs()) +
                     " outputs, expected " + std::to_string(encoder_.num_inputs()) + " and " +
                     std::to_string(num_rooms()));
  }
}

RoomClassification RoomClassifier::Classify(std::span<const float> ranges) const {
  thread_local std::vector<float> in;
  in.resize(encoder_.num_inputs());
  RoomClassification r;
  r.probabilities.assign(num_rooms(), 0.0f);
  if (static_cast<int>(ranges.size()) != encoder_.beams || num_rooms() == 0) return r;
  encoder_.Encode(ranges, in);
  network_.Run(in, r.probabilities);
  const auto best = std::max_element(r.probabilities.begin(), r.probabilities.end());
  r.room = static_cast<int>(best - r.probabilities.begin());
  if (options_.output == RoomOutput::kSoftmax) {
    r.confidence = *best;
  } else {
    r.confidence = std::clamp(static_cast<double>(*best), 0.0, 1.0);
    double sum = 0.0;
    for (float p : r.probabilities) sum += std::max(0.0f, p);
    for (float& p : r.probabilities)
      p = sum > 0 ? static_cast<float>(std::max(0.0f, p) / sum) : 0.0f;
  }
  if (!std::isfinite(r.confidence)) r.confidence = 0.0;
  r.unknown = r.confidence < options_.unknown_threshold;
  return r;
}

std::vector<int> AcceptableRooms(const World& world, const Eigen::Vector2d& p, double radius) {
  std::vector<int> out;
  auto add = [&](const Eigen::Vector2d& q) {
    const auto r = world.RoomAt(q);
    if (r && std::find(out.begin(), out.end(), *r) == out.end()) out.push_back(*r);
  };
  add(p);
  for (int k = 0; k < 8; ++k) {
    const double a = k * kPi / 4.0;
    add(p + radius * Eigen::Vector2d(std::cos(a), std::sin(a)));
  }
  return out;
}

RoomEvaluation EvaluateRooms(const RoomClassifier& classifier, const World& world,
                             const Dataset& data, int threads) {
  const int n = classifier.num_rooms();
  // World room index -> classifier room index (by name).
  std::vector<int> to_class(world.rooms.size(), -1);
  for (size_t i = 0; i < world.rooms.size(); ++i) {
    const auto it = std::find(classifier.room_names().begin(), classifier.room_names().end(),
                              world.rooms[i].name);
    if (it != classifier.room_names().end()) {
      to_class[i] = static_cast<int>(it - classifier.room_names().begin());
    }
  }
  std::vector<RoomClassification> out(data.size());
  const int t = std::max(1, std::min<int>(threads, static_cast<int>(data.size())));
  {
    std::vector<std::thread> pool;
    for (int w = 0; w < t; ++w) {
      pool.emplace_back([&, w] {
        for (size_t i = w; i < data.size(); i += t) {
          out[i] = classifier.Classify(data.samples[i].ranges);
        }
      });
    }
    for (auto& th : pool) th.join();
  }
  RoomEvaluation e;
  e.confusion.assign(n, std::vector<double>(n + 1, 0.0));
  for (size_t i = 0; i < data.size(); ++i) {
    const Sample& s = data.samples[i];
    const RoomClassification& r = out[i];
    std::vector<int> ok;
    if (s.door) {
      for (int w : AcceptableRooms(world, s.pose.translation())) {
        if (to_class[w] >= 0) ok.push_back(to_class[w]);
      }
    } else if (s.room >= 0) {
      ok.push_back(s.room);
    } else {
      continue;  // neither in a room nor in a door zone: not scored
    }
    RoomScores& sc = s.door ? e.doors : e.rooms;
    ++sc.total;
    if (r.unknown) {
      ++sc.unknown;
    } else if (std::find(ok.begin(), ok.end(), r.room) != ok.end()) {
      ++sc.correct;
    } else {
      ++sc.wrong;
    }
    if (!s.door && s.room < n) e.confusion[s.room][r.unknown ? n : r.room] += 1.0;
  }
  return e;
}

std::vector<Pose2D> DoorPoses(const World& world, double clearance, int count, Rng& rng) {
  std::vector<int> doors;
  for (size_t i = 0; i < world.rooms.size(); ++i) {
    if (world.rooms[i].is_door) doors.push_back(static_cast<int>(i));
  }
  if (doors.empty()) throw InputError("landmarks: the world has no door zones");
  const FreeSpace fs(world.grid);
  std::vector<Pose2D> poses;
  int attempts = 0;
  while (static_cast<int>(poses.size()) < count) {
    if (++attempts > 1000 * count) {
      throw InputError("landmarks: the door zones leave no room for the robot");
    }
    const Room& d = world.rooms[doors[UniformIndex(rng, doors.size())]];
    const Eigen::Vector2d lo = d.area.Min(), hi = d.area.Max();
    const Eigen::Vector2d p(Uniform(rng, lo.x(), hi.x()), Uniform(rng, lo.y(), hi.y()));
    const double th = Uniform(rng, -kPi, kPi);
    if (!d.area.Contains(p) || !fs.DiscIsFree(p, clearance)) continue;
    poses.push_back({p.x(), p.y(), th});
  }
  return poses;
}

}  // namespace annloc
