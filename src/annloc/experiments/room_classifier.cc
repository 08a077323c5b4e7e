#include "annloc/experiments/room_classifier.h"

#include <algorithm>
#include <cmath>
#include <thread>
#include <utility>

#include "annloc/common/error.h"
#include "annloc/io/fann_net_io.h"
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

void RoomClassifierOptions::Validate() const {
  if (!(unknown_threshold >= 0.0 && unknown_threshold <= 1.0)) {
    throw InputError("room_classifier: 'unknown_threshold' must be in [0, 1]");
  }
  if (fourier_terms < 1) throw InputError("room_classifier: 'fourier_terms' must be >= 1");
  network.Validate();
}

RoomClassifierOptions ReadRoomClassifierOptions(ConfigReader& c,
                                                const RoomClassifierOptions& defaults,
                                                uint64_t seed, int threads) {
  RoomClassifierOptions o = defaults;
  o.output = RoomOutputFromName(
      c.GetChoice("output", RoomOutputName(defaults.output), {"softmax", "sigmoid"}));
  o.features = ScanFeaturesFromName(
      c.GetChoice("features", std::string(ScanFeaturesName(defaults.features)),
                  {"ranges", "fourier"}),
      c.Where("features"));
  o.fourier_terms = c.Get("fourier_terms", defaults.fourier_terms, 1, 100000);
  o.unknown_threshold = c.Get("unknown_threshold", defaults.unknown_threshold, 0.0, 1.0);
  ScanNetOptions net = defaults.network;
  net.output_activation = o.output == RoomOutput::kSoftmax ? nn::Activation::kSoftmax
                                                           : nn::Activation::kSigmoid;
  o.network = ReadScanNetOptions(c, net, seed, threads);
  return o;
}

namespace {

ScanNetCodec MakeCodec(const LaserOptions& laser, int num_rooms,
                       const RoomClassifierOptions& o) {
  ScanNetCodec codec;
  codec.targets.room = true;
  codec.num_rooms = num_rooms;
  codec.beams = laser.beams;
  codec.max_range = laser.max_range;
  codec.scan_scale = ScanScale::kSymmetric;
  if (o.features == ScanFeatures::kFourierMagnitude &&
      o.fourier_terms > laser.beams / 2 + 1) {
    throw InputError("room_classifier: 'fourier_terms' must be <= beams / 2 + 1 = " +
                     std::to_string(laser.beams / 2 + 1));
  }
  codec.SetFeatures(o.features, o.fourier_terms);
  return codec;
}

// Network layout forced by the output kind.
void ApplyOutput(RoomClassifierOptions& o) {
  o.network.output_activation = o.output == RoomOutput::kSoftmax ? nn::Activation::kSoftmax
                                                                 : nn::Activation::kSigmoid;
  if (o.output == RoomOutput::kSigmoid) o.network.output_steepness = 0.5f;
}

nn::TrainData RoomTrainData(const Dataset& data, const ScanNetCodec& codec) {
  nn::TrainData td;
  td.num_inputs = codec.num_inputs();
  td.num_outputs = codec.num_rooms;
  std::vector<float> in(codec.num_inputs()), out(codec.num_rooms);
  for (const Sample& s : data.samples) {
    if (s.room < 0 || s.room >= codec.num_rooms) continue;
    if (static_cast<int>(s.ranges.size()) != codec.beams) {
      throw InputError("room_classifier: a sample has " + std::to_string(s.ranges.size()) +
                       " beams, the laser " + std::to_string(codec.beams));
    }
    codec.EncodeInput(s.ranges, in);
    std::fill(out.begin(), out.end(), 0.0f);
    out[s.room] = 1.0f;
    td.Add(in, out);
  }
  return td;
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
  c.codec_ = MakeCodec(train.meta.laser, rooms, options);
  const nn::TrainData td = RoomTrainData(train, c.codec_);
  if (td.size() == 0) throw InputError("landmarks: no training sample lies in a room");
  nn::TrainData vd;
  if (test) vd = RoomTrainData(*test, c.codec_);
  TrainedScanNet t = TrainScanNetwork(options.network, td, vd.size() ? &vd : nullptr,
                                      "rooms " + RoomOutputName(options.output));
  c.network_ = t.network;
  if (info) *info = std::move(t);
  return c;
}

RoomClassifier::RoomClassifier(nn::Network network, std::vector<std::string> room_names,
                               const LaserOptions& laser, RoomClassifierOptions options)
    : network_(std::move(network)), room_names_(std::move(room_names)), options_(options) {
  ApplyOutput(options_);
  options_.Validate();
  codec_ = MakeCodec(laser, static_cast<int>(room_names_.size()), options_);
  if (network_.num_inputs() != codec_.num_inputs() ||
      network_.num_outputs() != codec_.num_rooms) {
    throw InputError("room_classifier: the network has " +
                     std::to_string(network_.num_inputs()) + " inputs and " +
                     std::to_string(network_.num_outputs()) + " outputs, expected " +
                     std::to_string(codec_.num_inputs()) + " and " +
                     std::to_string(codec_.num_rooms));
  }
}

RoomClassifier RoomClassifier::Load(const std::filesystem::path& path,
                                    std::vector<std::string> room_names,
                                    const LaserOptions& laser, RoomClassifierOptions options) {
  nn::Network net = io::ReadFannNet(path);
  if (options.output == RoomOutput::kSoftmax) {
    net.SetActivation(net.num_layers() - 1, nn::Activation::kSoftmax);
  }
  return RoomClassifier(std::move(net), std::move(room_names), laser, options);
}

void RoomClassifier::Save(const std::filesystem::path& path) const {
  nn::Network copy = network_;
  if (options_.output == RoomOutput::kSoftmax) {
    copy.SetActivation(copy.num_layers() - 1, nn::Activation::kLinear);
  }
  io::WriteFannNet(path, copy);
}

RoomClassification RoomClassifier::Classify(std::span<const float> ranges) const {
  std::vector<float> in(codec_.num_inputs());
  RoomClassification r;
  r.probabilities.assign(num_rooms(), 0.0f);
  if (static_cast<int>(ranges.size()) != codec_.beams || num_rooms() == 0) return r;
  codec_.EncodeInput(ranges, in);
  network_.Run(in, r.probabilities);
  const auto best = std::max_element(r.probabilities.begin(), r.probabilities.end());
  r.room = static_cast<int>(best - r.probabilities.begin());
  if (options_.output == RoomOutput::kSoftmax) {
    r.confidence = *best;
  } else {
    r.confidence = std::clamp(static_cast<double>(*best), 0.0, 1.0);
    double sum = 0.0;
    for (float p : r.probabilities) sum += std::max(0.0f, p);
    for (float& p : r.probabilities) p = sum > 0 ? static_cast<float>(std::max(0.0f, p) / sum) : 0.0f;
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
