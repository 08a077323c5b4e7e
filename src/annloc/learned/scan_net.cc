#include "annloc/learned/scan_net.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <numeric>
#include <sstream>
#include <tuple>

#include "annloc/common/error.h"
#include "annloc/common/progress.h"
#include "annloc/learned/metrics.h"
#include "annloc/sensor/ray_caster.h"

namespace annloc {

// ---------------------------------------------------------------------------
// Heading encodings

std::string_view HeadingEncodingName(HeadingEncoding e) {
  return e == HeadingEncoding::kSinCos ? "sincos" : "single";
}

HeadingEncoding HeadingEncodingFromName(const std::string& name, const std::string& where) {
  if (name == "sincos") return HeadingEncoding::kSinCos;
  if (name == "single") return HeadingEncoding::kSingle;
  throw InputError(where + "'" + name + "' is not a heading encoding (valid: sincos, single)");
}

int HeadingOutputs(HeadingEncoding e) { return e == HeadingEncoding::kSinCos ? 2 : 1; }

void EncodeHeading(double theta, HeadingEncoding e, std::span<float> out) {
  Require(static_cast<int>(out.size()) == HeadingOutputs(e), "EncodeHeading: wrong output size");
  const double t = NormalizeAngle(theta);
  if (e == HeadingEncoding::kSinCos) {
    out[0] = static_cast<float>(std::sin(t));
    out[1] = static_cast<float>(std::cos(t));
  } else {
    out[0] = static_cast<float>(t / kPi);
  }
}

double DecodeHeading(std::span<const float> out, HeadingEncoding e) {
  Require(static_cast<int>(out.size()) == HeadingOutputs(e), "DecodeHeading: wrong output size");
  if (e == HeadingEncoding::kSinCos) {
    if (out[0] == 0.0f && out[1] == 0.0f) return 0.0;
    return NormalizeAngle(std::atan2(static_cast<double>(out[0]), static_cast<double>(out[1])));
  }
  const double v = std::clamp(static_cast<double>(out[0]), -1.0, 1.0);
  return NormalizeAngle(kPi * v);
}

// ---------------------------------------------------------------------------
// Positions

PositionScaler PositionScaler::FromMeta(const DatasetMeta& meta) {
  PositionScaler s;
  s.min = meta.world_min;
  s.max = meta.world_max;
  for (int a = 0; a < 2; ++a) {
    Require(std::isfinite(s.min[a]) && std::isfinite(s.max[a]) && s.max[a] > s.min[a],
            "scan net: the dataset's world bounding box is empty");
  }
  return s;
}

PositionScaler PositionScaler::FromWorld(const World& world) {
  const OccupancyGrid& g = world.grid;
  Require(!g.empty(), "scan net: the world has an empty grid");
  const Eigen::Vector2d size = g.size_m();
  const Pose2D& o = g.origin();
  Eigen::Vector2d lo(std::numeric_limits<double>::max(), std::numeric_limits<double>::max());
  Eigen::Vector2d hi = -lo;
  for (const Eigen::Vector2d& c :
       {Eigen::Vector2d(0, 0), Eigen::Vector2d(size.x(), 0), Eigen::Vector2d(0, size.y()), size}) {
    const Eigen::Vector2d p = o * c;
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  PositionScaler s;
  s.min = lo;
  s.max = hi;
  return s;
}

float PositionScaler::Scale(int axis, double v) const {
  return static_cast<float>(2.0 * (v - min[axis]) / (max[axis] - min[axis]) - 1.0);
}

double PositionScaler::Descale(int axis, float v) const {
  return min[axis] + (static_cast<double>(v) + 1.0) * 0.5 * (max[axis] - min[axis]);
}

// ---------------------------------------------------------------------------
// Targets

void TargetSpec::Validate() const {
  Require(x || y || heading.has_value() || room,
          "scan net: the target spec selects no output (x, y, heading, room)");
}

std::string TargetSpec::Describe() const {
  std::vector<std::string> parts;
  if (x) parts.push_back("x");
  if (y) parts.push_back("y");
  if (heading) parts.push_back("heading (" + std::string(HeadingEncodingName(*heading)) + ")");
  if (room) parts.push_back("room (one-hot)");
  std::string s;
  for (size_t i = 0; i < parts.size(); ++i) s += (i ? ", " : "") + parts[i];
  return s;
}

std::string_view ScanFeaturesName(ScanFeatures f) {
  switch (f) {
    case ScanFeatures::kRanges:
      return "ranges";
    case ScanFeatures::kFourierMagnitude:
      return "fourier";
    case ScanFeatures::kAlignedFourier:
      return "aligned";
    case ScanFeatures::kWallAligned:
      return "wall";
  }
  return "ranges";
}

ScanFeatures ScanFeaturesFromName(const std::string& name, const std::string& where) {
  if (name == "ranges") return ScanFeatures::kRanges;
  if (name == "fourier") return ScanFeatures::kFourierMagnitude;
  if (name == "aligned") return ScanFeatures::kAlignedFourier;
  if (name == "wall") return ScanFeatures::kWallAligned;
  throw InputError(where + "'" + name +
                   "' is not a scan feature set (valid: ranges, fourier, aligned, wall)");
}

namespace {
// Rows 2k (cos) and 2k+1 (sin) of the DFT, each 'beams' long, row-major.
std::shared_ptr<const std::vector<float>> MakeDftTable(int beams, int terms) {
  auto t = std::make_shared<std::vector<float>>(static_cast<size_t>(2) * beams * terms);
  for (int k = 0; k < terms; ++k) {
    for (int i = 0; i < beams; ++i) {
      const double a = 2 * kPi * static_cast<double>(k) * i / beams;
      (*t)[(2 * static_cast<size_t>(k)) * beams + i] = static_cast<float>(std::cos(a));
      (*t)[(2 * static_cast<size_t>(k) + 1) * beams + i] = static_cast<float>(std::sin(a));
    }
  }
  return t;
}
}  // namespace

void ScanNetCodec::SetFeatures(ScanFeatures f, int terms) {
  features = f;
  fourier_terms = terms;
  dft_table.reset();
  input_mean.clear();
  input_inv_std.clear();
  if (f == ScanFeatures::kFourierMagnitude) {
    Require(terms >= 1 && terms <= beams / 2 + 1,
            "scan net: 'fourier_terms' must be in [1, beams / 2 + 1]");
    dft_table = MakeDftTable(beams, terms);
  } else if (f == ScanFeatures::kAlignedFourier) {
    Require(terms >= 2 && terms <= beams / 2 + 1,
            "scan net: 'fourier_terms' must be in [2, beams / 2 + 1] for "
            "aligned features");
    dft_table = MakeDftTable(beams, terms);
  }
}

int ScanNetCodec::num_inputs() const {
  switch (features) {
    case ScanFeatures::kRanges:
      return beams;
    case ScanFeatures::kFourierMagnitude:
      return fourier_terms;
    case ScanFeatures::kAlignedFourier:
      return 2 * fourier_terms - 2;
    case ScanFeatures::kWallAligned:
      return 2 * kWallBins;
  }
  return beams;
}

ScanNetCodec ScanNetCodec::ForDataset(const DatasetMeta& meta, const TargetSpec& targets,
                                      ScanScale scale, ScanFeatures features, int fourier_terms) {
  targets.Validate();
  ScanNetCodec c;
  c.targets = targets;
  if (targets.x || targets.y) c.positions = PositionScaler::FromMeta(meta);
  c.num_rooms = static_cast<int>(meta.room_names.size());
  Require(!targets.room || c.num_rooms > 0, "scan net: room targets but the world has no rooms");
  c.max_range = meta.laser.max_range;
  c.beams = meta.laser.beams;
  c.angle_min = meta.laser.angle_min();
  c.angle_increment = meta.laser.angle_increment();
  c.scan_scale = scale;
  c.SetFeatures(features, fourier_terms);
  return c;
}

int ScanNetCodec::num_outputs() const {
  int n = 0;
  if (targets.x) ++n;
  if (targets.y) ++n;
  if (targets.heading) n += HeadingOutputs(*targets.heading);
  if (targets.room) n += num_rooms;
  return n;
}

std::vector<std::string> ScanNetCodec::OutputNames(const std::vector<std::string>& rooms) const {
  std::vector<std::string> n;
  if (targets.x) n.push_back("x");
  if (targets.y) n.push_back("y");
  if (targets.heading) {
    if (*targets.heading == HeadingEncoding::kSinCos) {
      n.push_back("sin");
      n.push_back("cos");
    } else {
      n.push_back("heading");
    }
  }
  if (targets.room) {
    for (int i = 0; i < num_rooms; ++i) {
      n.push_back(i < static_cast<int>(rooms.size()) ? rooms[i] : "room" + std::to_string(i));
    }
  }
  return n;
}

double ScanNetCodec::EncodeInput(std::span<const float> ranges, std::span<float> out) const {
  double reference = 0.0;
  if (features == ScanFeatures::kRanges) {
    NormalizeScan(ranges, max_range, out, scan_scale);
  } else if (features == ScanFeatures::kWallAligned) {
    Require(
        static_cast<int>(ranges.size()) == beams && static_cast<int>(out.size()) == num_inputs(),
        "scan net: EncodeInput sizes do not match the codec");
    thread_local std::vector<float> norm;
    thread_local std::vector<int> count;
    norm.resize(ranges.size());
    NormalizeScan(ranges, max_range, norm, scan_scale);
    reference = DominantWallDirection(ranges, angle_min, angle_increment, max_range);
    count.assign(kWallBins, 0);
    std::fill(out.begin(), out.end(), 0.0f);
    for (int i = 0; i < beams; ++i) {
      const double a = angle_min + i * angle_increment - reference;
      int bin = static_cast<int>(std::floor((a + kPi) / (2 * kPi) * kWallBins + 0.5)) % kWallBins;
      if (bin < 0) bin += kWallBins;
      out[bin] += norm[i];
      ++count[bin];
    }
    for (int bin = 0; bin < kWallBins; ++bin) {
      if (count[bin] == 0) continue;
      out[bin] /= static_cast<float>(count[bin]);
      out[kWallBins + bin] = 1.0f;
    }
  } else {
    Require(
        static_cast<int>(ranges.size()) == beams && static_cast<int>(out.size()) == num_inputs(),
        "scan net: EncodeInput sizes do not match the codec");
    thread_local std::vector<float> norm;
    norm.resize(ranges.size());
    NormalizeScan(ranges, max_range, norm, scan_scale);
    std::shared_ptr<const std::vector<float>> table = dft_table;
    if (!table) table = MakeDftTable(beams, fourier_terms);
    thread_local std::vector<float> prod;
    prod.resize(2 * static_cast<size_t>(fourier_terms));
    const Eigen::Map<const nn::MatrixRM> dft(table->data(), 2 * fourier_terms, beams);
    Eigen::Map<Eigen::VectorXf>(prod.data(), 2 * fourier_terms).noalias() =
        dft * Eigen::Map<const Eigen::VectorXf>(norm.data(), beams);
    const double inv_n = 1.0 / static_cast<double>(beams);
    if (features == ScanFeatures::kFourierMagnitude) {
      for (int k = 0; k < fourier_terms; ++k) {
        const double re = prod[2 * k], im = prod[2 * k + 1];
        out[k] = static_cast<float>(k == 0 ? re * inv_n : 2.0 * std::hypot(re, im) * inv_n);
      }
    } else {
      // G_k = (2 / N) F_k exp(-i k psi), psi = arg F_1.
      reference = std::atan2(static_cast<double>(prod[3]), static_cast<double>(prod[2]));
      out[0] = static_cast<float>(prod[0] * inv_n);
      out[1] = static_cast<float>(2.0 * std::hypot(prod[2], prod[3]) * inv_n);
      size_t j = 2;
      for (int k = 2; k < fourier_terms; ++k) {
        const double c = std::cos(k * reference), s = std::sin(k * reference);
        const double re = prod[2 * k], im = prod[2 * k + 1];
        out[j++] = static_cast<float>(2.0 * (re * c + im * s) * inv_n);
        out[j++] = static_cast<float>(2.0 * (im * c - re * s) * inv_n);
      }
    }
  }
  if (!input_mean.empty()) {
    for (size_t i = 0; i < out.size(); ++i) out[i] = (out[i] - input_mean[i]) * input_inv_std[i];
  }
  return reference;
}

double DominantWallDirection(std::span<const float> ranges, double angle_min,
                             double angle_increment, double max_range) {
  const size_t n = ranges.size();
  const double step = std::abs(angle_increment);
  const auto returns = [&](float r) { return std::isfinite(r) && r > 0.0f && r < max_range; };
  // Beam end points, and whether beam i and i + 1 lie on one surface.
  std::vector<double> px(n), py(n);
  std::vector<char> linked(n, 0);
  // Beam directions by rotation (one cos/sin pair per scan; the recurrence's
  // error stays near 1e-14 over a few thousand beams).
  const double ci = std::cos(angle_increment), si = std::sin(angle_increment);
  double c = std::cos(angle_min), sn = std::sin(angle_min);
  for (size_t i = 0; i < n; ++i) {
    px[i] = returns(ranges[i]) ? ranges[i] * c : 0.0;
    py[i] = returns(ranges[i]) ? ranges[i] * sn : 0.0;
    const double next_c = c * ci - sn * si;
    sn = sn * ci + c * si;
    c = next_c;
  }
  for (size_t i = 0; i + 1 < n; ++i) {
    if (!returns(ranges[i]) || !returns(ranges[i + 1])) continue;
    const double gap = std::hypot(px[i + 1] - px[i], py[i + 1] - py[i]);
    linked[i] = gap <= std::max(kWallMaxGapM, kWallGapBeams * ranges[i] * step);
  }
  // Prefix sums over the end points (moments) and the links, so that every
  // window's line fit is O(1).
  std::vector<double> sx(n + 1, 0.0), sy(n + 1, 0.0), sxx(n + 1, 0.0), syy(n + 1, 0.0),
      sxy(n + 1, 0.0);
  std::vector<int> links(n + 1, 0);
  for (size_t i = 0; i < n; ++i) {
    sx[i + 1] = sx[i] + px[i];
    sy[i + 1] = sy[i] + py[i];
    sxx[i + 1] = sxx[i] + px[i] * px[i];
    syy[i + 1] = syy[i] + py[i] * py[i];
    sxy[i + 1] = sxy[i] + px[i] * py[i];
    links[i + 1] = links[i] + linked[i];
  }
  const int half =
      std::max(2, static_cast<int>(std::lround(kWallWindowHalfAngle / std::max(step, 1e-9))));
  const int width = 2 * half + 1;
  // Every straight window: (cos 4 phi, sin 4 phi) times its weight, 4 phi,
  // and the histogram of 4 phi.
  struct Run {
    double c4, s4, phi4;
  };
  std::vector<Run> lines;
  std::array<double, kWallHistogramBins> hist{};
  for (size_t lo = 0; lo + static_cast<size_t>(width) <= n; ++lo) {
    const size_t hi = lo + static_cast<size_t>(width);     // window [lo, hi)
    if (links[hi - 1] - links[lo] != width - 1) continue;  // a gap or a jump inside
    const double k = width;
    const double mx = (sx[hi] - sx[lo]) / k, my = (sy[hi] - sy[lo]) / k;
    const double cxx = (sxx[hi] - sxx[lo]) / k - mx * mx;
    const double cyy = (syy[hi] - syy[lo]) / k - my * my;
    const double cxy = (sxy[hi] - sxy[lo]) / k - mx * my;
    // Smallest eigenvalue of the 2x2 covariance: the squared RMS distance
    // of the points from their best line.
    const double mean = 0.5 * (cxx + cyy);
    const double disc = std::hypot(0.5 * (cxx - cyy), cxy);
    if (mean - disc > kWallMaxResidualM * kWallMaxResidualM || disc <= 0.0) continue;
    // (cos 2 phi, sin 2 phi) of the principal axis, then the double angle.
    const double c2 = 0.5 * (cxx - cyy) / disc, s2 = cxy / disc;
    const double weight = std::hypot(px[hi - 1] - px[lo], py[hi - 1] - py[lo]);
    const double c4 = c2 * c2 - s2 * s2, s4 = 2.0 * s2 * c2;
    const double phi4 = std::atan2(s4, c4);  // [-pi, pi]
    lines.push_back({weight * c4, weight * s4, phi4});
    const int bin = static_cast<int>((phi4 + kPi) / (2 * kPi) * kWallHistogramBins);
    hist[std::clamp(bin, 0, kWallHistogramBins - 1)] += weight;
  }
  double re = 0.0, im = 0.0;
  if (!lines.empty()) {
    // The mode of the smoothed histogram, refined by the weighted circular
    // mean of the windows near it: clutter at other angles does not pull it.
    // exp(-d^2 / 2) for d = -2..2.
    constexpr double kKernel[5] = {0.1353352832366127, 0.6065306597126334, 1.0, 0.6065306597126334,
                                   0.1353352832366127};
    int best = 0;
    double best_value = -1.0;
    for (int b = 0; b < kWallHistogramBins; ++b) {
      double v = 0.0;
      for (int d = -2; d <= 2; ++d) {
        v += hist[(b + d + kWallHistogramBins) % kWallHistogramBins] * kKernel[d + 2];
      }
      if (v > best_value) {
        best_value = v;
        best = b;
      }
    }
    const double peak = (best + 0.5) / kWallHistogramBins * 2 * kPi - kPi;
    for (const Run& run : lines) {
      if (std::abs(std::remainder(run.phi4 - peak, 2 * kPi)) > 4.0 * kWallModeHalfWidth) continue;
      re += run.c4;
      im += run.s4;
    }
  } else {
    // No straight run: the length-weighted 4-fold mean of the segments
    // between linked neighbours.
    for (size_t i = 0; i + 1 < n; ++i) {
      if (!linked[i]) continue;
      const double dx = px[i + 1] - px[i], dy = py[i + 1] - py[i];
      const double len = std::hypot(dx, dy), phi4 = 4.0 * std::atan2(dy, dx);
      re += len * std::cos(phi4);
      im += len * std::sin(phi4);
    }
  }
  if (re == 0.0 && im == 0.0) return 0.0;
  double psi = std::atan2(im, re) / 4.0;  // (-pi/4, pi/4]
  if (psi >= kPi / 4) psi -= kPi / 2;
  return psi;
}

namespace {
// The shortest decimal that reads back as 'v' (std::to_chars).
std::string FormatShortest(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, res.ptr);
}
}  // namespace

std::string DescribeInput(const ScanNetCodec& c) {
  std::string input = std::to_string(c.beams) + " ranges / " + FormatShortest(c.max_range) +
                      " m -> " + (c.scan_scale == ScanScale::kUnit ? "[0, 1]" : "[-1, 1]");
  const std::string terms = "terms 0.." + std::to_string(c.fourier_terms - 1);
  if (c.features == ScanFeatures::kFourierMagnitude) {
    input += ", |DFT| " + terms + " (rotation-invariant)";
  } else if (c.features == ScanFeatures::kAlignedFourier) {
    input += ", DFT " + terms + " aligned to the first harmonic (rotation-invariant)";
  } else if (c.features == ScanFeatures::kWallAligned) {
    input += ", " + std::to_string(kWallBins) +
             "-bin ring aligned to the walls (mod 90 deg) + seen flags";
  }
  if (!c.input_mean.empty()) input += ", standardised";
  return input;
}

void ScanNetCodec::FitStandardization(const Dataset& data, std::span<const size_t> indices) {
  input_mean.clear();
  input_inv_std.clear();
  const size_t n = indices.empty() ? data.size() : indices.size();
  Require(n > 0, "scan net: no samples to fit the input standardisation on");
  const int m = num_inputs();
  std::vector<double> sum(m, 0.0), sum2(m, 0.0);
  std::vector<float> f(m);
  for (size_t r = 0; r < n; ++r) {
    const size_t i = indices.empty() ? r : indices[r];
    Require(i < data.size(), "FitStandardization: sample index out of range");
    EncodeInput(data.samples[i].ranges, f);
    for (int c = 0; c < m; ++c) {
      sum[c] += f[c];
      sum2[c] += static_cast<double>(f[c]) * f[c];
    }
  }
  std::vector<float> mean(m), inv(m);
  for (int c = 0; c < m; ++c) {
    const double mu = sum[c] / n;
    const double sd = std::sqrt(std::max(0.0, sum2[c] / n - mu * mu));
    mean[c] = static_cast<float>(mu);
    inv[c] = sd > 1e-6 ? static_cast<float>(1.0 / sd) : 1.0f;
  }
  input_mean = std::move(mean);
  input_inv_std = std::move(inv);
}

void ScanNetCodec::EncodeTarget(const Pose2D& pose, int room, std::span<float> out,
                                double reference) const {
  Require(static_cast<int>(out.size()) == num_outputs(), "EncodeTarget: wrong output size");
  size_t k = 0;
  if (targets.x) out[k++] = positions.Scale(0, pose.x);
  if (targets.y) out[k++] = positions.Scale(1, pose.y);
  if (targets.heading) {
    const int h = HeadingOutputs(*targets.heading);
    EncodeHeading(pose.theta + reference, *targets.heading, out.subspan(k, h));
    k += h;
  }
  if (targets.room) {
    for (int i = 0; i < num_rooms; ++i) out[k++] = (i == room) ? 1.0f : -1.0f;
  }
}

ScanNetOutput ScanNetCodec::Decode(std::span<const float> out, double reference) const {
  Require(static_cast<int>(out.size()) == num_outputs(), "Decode: wrong output size");
  ScanNetOutput r;
  size_t k = 0;
  if (targets.x) r.x = positions.Descale(0, out[k++]);
  if (targets.y) r.y = positions.Descale(1, out[k++]);
  if (targets.heading) {
    const int h = HeadingOutputs(*targets.heading);
    r.theta = NormalizeAngle(DecodeHeading(out.subspan(k, h), *targets.heading) - reference);
    if (*targets.heading == HeadingEncoding::kSinCos) {
      r.heading_norm = std::hypot(static_cast<double>(out[k]), static_cast<double>(out[k + 1]));
    }
    k += h;
  }
  if (targets.room) {
    r.room_scores.assign(out.begin() + k, out.begin() + k + num_rooms);
    if (num_rooms > 0) {
      r.room = static_cast<int>(std::max_element(r.room_scores.begin(), r.room_scores.end()) -
                                r.room_scores.begin());
    }
  }
  return r;
}

ScanNetOutput ScanNetCodec::Predict(const nn::Network& net, std::span<const float> ranges) const {
  std::vector<float> in(num_inputs()), out(net.num_outputs());
  const double reference = EncodeInput(ranges, in);
  net.Run(in, out);
  return Decode(out, reference);
}

void ScanNetCodec::CheckNetwork(const nn::Network& net, const std::string& who) const {
  if (net.num_inputs() != num_inputs() || net.num_outputs() != num_outputs()) {
    throw InputError(who + ": network has " + std::to_string(net.num_inputs()) + " inputs and " +
                     std::to_string(net.num_outputs()) + " outputs, expected " +
                     std::to_string(num_inputs()) + " and " + std::to_string(num_outputs()) + " (" +
                     targets.Describe() + ")");
  }
}

Dataset ScanPoses(const WorldSpec& world, const std::vector<Pose2D>& poses, bool laser_noise,
                  uint64_t seed) {
  const RayCaster caster(world.world.grid);
  const Laser laser(world.laser);
  Rng laser_rng(DeriveSeed(seed, 1));
  Dataset data;
  DatasetMeta& m = data.meta;
  m.world_source = world.source;
  m.laser = world.laser;
  m.robot_radius = world.robot.radius;
  m.spec.pattern = "poses";
  m.spec.laser_noise = laser_noise;
  m.seed = seed;
  m.room_names = world.world.RoomNames();
  m.world_min = world.world.grid.MinCorner();
  m.world_max = world.world.grid.MaxCorner();
  std::vector<int> label(world.world.rooms.size(), -1);
  int next = 0;
  for (size_t i = 0; i < world.world.rooms.size(); ++i) {
    if (!world.world.rooms[i].is_door) label[i] = next++;
  }
  data.samples.resize(poses.size());
  for (size_t i = 0; i < poses.size(); ++i) {
    Sample& s = data.samples[i];
    s.pose = poses[i];
    s.ranges.resize(laser.options().beams);
    laser.ScanInto(caster, s.pose, laser_noise ? &laser_rng : nullptr, s.ranges.data());
    const auto room = world.world.RoomAt(s.pose.translation());
    s.room = room ? label[*room] : -1;
    s.door = world.world.DoorAt(s.pose.translation()).has_value();
  }
  return data;
}

nn::TrainData BuildTrainData(const Dataset& data, const ScanNetCodec& codec,
                             std::span<const size_t> indices) {
  std::vector<size_t> all;
  if (indices.empty()) {
    all.resize(data.size());
    std::iota(all.begin(), all.end(), size_t{0});
    indices = all;
  }
  nn::TrainData t;
  t.num_inputs = codec.num_inputs();
  t.num_outputs = codec.num_outputs();
  t.inputs.resize(indices.size() * t.num_inputs);
  t.outputs.resize(indices.size() * t.num_outputs);
  for (size_t r = 0; r < indices.size(); ++r) {
    const size_t i = indices[r];
    Require(i < data.size(), "BuildTrainData: sample index out of range");
    const Sample& s = data.samples[i];
    if (static_cast<int>(s.ranges.size()) != codec.beams) {
      throw InputError("scan net: sample " + std::to_string(i) + " has " +
                       std::to_string(s.ranges.size()) + " ranges, the network reads " +
                       std::to_string(codec.beams));
    }
    const double reference = codec.EncodeInput(
        s.ranges,
        std::span<float>(t.inputs.data() + r * t.num_inputs, static_cast<size_t>(t.num_inputs)));
    codec.EncodeTarget(
        s.pose, s.room,
        std::span<float>(t.outputs.data() + r * t.num_outputs, static_cast<size_t>(t.num_outputs)),
        reference);
  }
  return t;
}

// ---------------------------------------------------------------------------
// Holdout

namespace {

// Group ids in first-appearance order.
std::vector<size_t> GroupIds(const Dataset& data, SplitGroup group, size_t* count) {
  std::map<std::tuple<long long, long long, long long>, size_t> ids;
  std::vector<size_t> out(data.size());
  for (size_t i = 0; i < data.size(); ++i) {
    const Pose2D& p = data.samples[i].pose;
    const long long qx = std::llround(p.x * 1e6);
    const long long qy = std::llround(p.y * 1e6);
    long long qt = 0;
    if (group == SplitGroup::kPose) {
      qt = std::llround(NormalizeAngle(p.theta) * 1e6);
      if (qt == std::llround(-kPi * 1e6)) qt = std::llround(kPi * 1e6);  // -pi == pi
    }
    auto [it, inserted] = ids.emplace(std::make_tuple(qx, qy, qt), ids.size());
    out[i] = it->second;
  }
  *count = ids.size();
  return out;
}

HoldoutSplit SplitFromGroups(const std::vector<size_t>& ids, const std::vector<char>& test) {
  HoldoutSplit s;
  for (size_t i = 0; i < ids.size(); ++i) (test[ids[i]] ? s.test : s.train).push_back(i);
  return s;
}

}  // namespace

HoldoutSplit SplitByGroup(const Dataset& data, double test_fraction, Rng& rng, SplitGroup group) {
  Require(test_fraction >= 0.0 && test_fraction < 1.0,
          "holdout: 'test_fraction' must be in [0, 1)");
  size_t n = 0;
  const std::vector<size_t> ids = GroupIds(data, group, &n);
  size_t k = static_cast<size_t>(std::llround(test_fraction * static_cast<double>(n)));
  if (test_fraction > 0 && n >= 2) k = std::clamp<size_t>(k, 1, n - 1);
  // Partial Fisher-Yates with portable draws.
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), size_t{0});
  for (size_t i = 0; i < k; ++i) {
    const size_t j = i + static_cast<size_t>(UniformIndex(rng, n - i));
    std::swap(order[i], order[j]);
  }
  std::vector<char> test(n, 0);
  for (size_t i = 0; i < k; ++i) test[order[i]] = 1;
  return SplitFromGroups(ids, test);
}

HoldoutSplit SplitEveryKth(const Dataset& data, int k, int offset, SplitGroup group) {
  Require(k >= 2, "holdout: every k-th needs k >= 2");
  size_t n = 0;
  const std::vector<size_t> ids = GroupIds(data, group, &n);
  std::vector<char> test(n, 0);
  for (size_t g = 0; g < n; ++g) {
    test[g] = ((static_cast<long>(g) - offset) % k + k) % k == 0;
  }
  return SplitFromGroups(ids, test);
}

bool SplitIsDisjoint(const Dataset& data, const HoldoutSplit& split, SplitGroup group) {
  size_t n = 0;
  const std::vector<size_t> ids = GroupIds(data, group, &n);
  std::vector<char> in_train(n, 0);
  for (size_t i : split.train) in_train[ids.at(i)] = 1;
  for (size_t i : split.test) {
    if (in_train[ids.at(i)]) return false;
  }
  return true;
}

// ---------------------------------------------------------------------------
// Training

void ScanNetOptions::Validate() const {
  for (int h : hidden) {
    Require(h >= 1 && h <= 10000, "scan net: 'hidden' sizes must be in [1, 10000]");
  }
  Require(hidden_steepness > 0 && hidden_steepness <= 1000,
          "scan net: 'hidden_steepness' must be in (0, 1000]");
  Require(output_steepness > 0 && output_steepness <= 1000,
          "scan net: 'output_steepness' must be in (0, 1000]");
  trainer.Validate();
}

TrainedScanNet TrainScanNetwork(const ScanNetOptions& options, const nn::TrainData& train,
                                const nn::TrainData* test, const std::string& label) {
  options.Validate();
  Require(train.size() > 0, "scan net: empty training set");
  if (test && test->size() == 0) test = nullptr;
  nn::NetworkOptions no;
  no.layers.clear();
  no.layers.push_back(train.num_inputs);
  for (int h : options.hidden) no.layers.push_back(h);
  no.layers.push_back(train.num_outputs);
  no.hidden_activation = options.hidden_activation;
  no.output_activation = options.output_activation;
  no.hidden_steepness = options.hidden_steepness;
  no.output_steepness = options.output_steepness;
  no.init = options.init;
  Rng rng(options.seed);
  nn::Network net = nn::Network::Create(no, rng);

  TrainedScanNet r;
  r.options = options;
  r.train_size = train.size();
  r.test_size = test ? test->size() : 0;
  nn::Trainer trainer(std::move(net), options.trainer);
  Progress progress(label, options.trainer.max_epochs);
  const auto t0 = std::chrono::steady_clock::now();
  nn::TrainResult res = trainer.Train(train, test, [&](const nn::EpochStats& s) {
    char extra[96];
    std::snprintf(extra, sizeof extra, "MSE %.3g test %.3g", s.mse_fann, s.test_mse_fann);
    progress.Update(s.epoch, extra);
    return true;
  });
  r.training_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  progress.Finish();
  r.curve = std::move(res.curve);
  r.epochs = static_cast<int>(r.curve.size());
  r.best_epoch = res.best_epoch;
  if (options.keep_best && res.best_network) {
    r.network = std::move(*res.best_network);
  } else {
    r.network = trainer.TakeNetwork();
  }
  return r;
}

// ---------------------------------------------------------------------------
// Timing

double MedianMicros(const std::function<void(size_t)>& fn, int calls, int warmup) {
  Require(calls >= 1, "MedianMicros: calls must be >= 1");
  for (int i = 0; i < warmup; ++i) fn(static_cast<size_t>(i));
  std::vector<double> t(calls);
  for (int i = 0; i < calls; ++i) {
    const auto a = std::chrono::steady_clock::now();
    fn(static_cast<size_t>(i));
    const auto b = std::chrono::steady_clock::now();
    t[i] = std::chrono::duration<double, std::micro>(b - a).count();
  }
  return Percentile(std::move(t), 50.0);
}

double InferenceMicrosPerScan(const nn::Network& net, const ScanNetCodec& codec,
                              const std::vector<std::vector<float>>& scans, int calls) {
  Require(!scans.empty(), "InferenceMicrosPerScan: no scans");
  codec.CheckNetwork(net, "inference timing");
  std::vector<float> in(codec.num_inputs()), out(codec.num_outputs());
  volatile double sink = 0;
  const double us = MedianMicros(
      [&](size_t i) {
        const double reference = codec.EncodeInput(scans[i % scans.size()], in);
        net.Run(in, out);
        const ScanNetOutput o = codec.Decode(out, reference);
        sink = sink + (o.theta ? *o.theta : 0.0) + (o.x ? *o.x : 0.0);
      },
      calls);
  (void)sink;
  return us;
}

// ---------------------------------------------------------------------------
// NetworkPoseSource

void NetworkPoseSourceOptions::Validate() const {
  Require(stddev_x > 0 && std::isfinite(stddev_x), "network source: 'stddev_x' must be > 0");
  Require(stddev_y > 0 && std::isfinite(stddev_y), "network source: 'stddev_y' must be > 0");
  Require(stddev_theta > 0 && std::isfinite(stddev_theta),
          "network source: 'stddev_theta' must be > 0");
  Require(unknown_stddev > 0 && std::isfinite(unknown_stddev),
          "network source: 'unknown_stddev' must be > 0");
  Require(confidence_stddev_m > 0 && std::isfinite(confidence_stddev_m),
          "network source: 'confidence_stddev_m' must be > 0");
}

NetworkPoseSource::NetworkPoseSource(std::vector<NetworkPart> parts,
                                     NetworkPoseSourceOptions options)
    : parts_(std::move(parts)), options_(options) {
  options_.Validate();
  Require(!parts_.empty(), "network source: no network");
  for (size_t i = 0; i < parts_.size(); ++i) {
    Require(parts_[i].network != nullptr, "network source: null network");
    parts_[i].codec.CheckNetwork(*parts_[i].network, "network source part " + std::to_string(i));
  }
}

ScanNetOutput NetworkPoseSource::Predict(std::span<const float> ranges) const {
  ScanNetOutput merged;
  for (const NetworkPart& p : parts_) {
    ScanNetOutput o = p.codec.Predict(*p.network, ranges);
    if (o.x) merged.x = o.x;
    if (o.y) merged.y = o.y;
    if (o.theta) {
      merged.theta = o.theta;
      merged.heading_norm = o.heading_norm;
    }
    if (!o.room_scores.empty()) {
      merged.room = o.room;
      merged.room_scores = std::move(o.room_scores);
    }
  }
  return merged;
}

std::optional<PoseEstimate> NetworkPoseSource::Measure(const LaserScan& scan) {
  for (const NetworkPart& p : parts_) {
    if (static_cast<int>(scan.ranges.size()) != p.codec.beams) return std::nullopt;
  }
  const ScanNetOutput o = Predict(scan.ranges);
  PoseEstimate e;
  e.valid = true;
  e.pose = {o.x.value_or(0.0), o.y.value_or(0.0), NormalizeAngle(o.theta.value_or(0.0))};
  const double u2 = options_.unknown_stddev * options_.unknown_stddev;
  e.covariance = Eigen::Matrix3d::Zero();
  e.covariance(0, 0) = o.x ? options_.stddev_x * options_.stddev_x : u2;
  e.covariance(1, 1) = o.y ? options_.stddev_y * options_.stddev_y : u2;
  e.covariance(2, 2) = o.theta ? options_.stddev_theta * options_.stddev_theta : u2;
  double var_xy = 0.0;
  if (o.x) var_xy += e.covariance(0, 0);
  if (o.y) var_xy += e.covariance(1, 1);
  const double s2 = options_.confidence_stddev_m * options_.confidence_stddev_m;
  double conf = 1.0 / (1.0 + var_xy / s2);
  if (o.heading_norm) conf *= std::clamp(*o.heading_norm, 0.0, 1.0);
  e.confidence = conf;
  return e;
}

}  // namespace annloc
