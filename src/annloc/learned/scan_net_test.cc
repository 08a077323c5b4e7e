#include "annloc/learned/scan_net.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/common/random.h"
#include "gtest/gtest.h"

namespace annloc {
namespace {

TEST(HeadingEncoding, SinCosIsContinuousAcrossTheWrap) {
  float a[2], b[2];
  EncodeHeading(DegToRad(359.0), HeadingEncoding::kSinCos, a);
  EncodeHeading(DegToRad(1.0), HeadingEncoding::kSinCos, b);
  // Two outputs 2 degrees apart on the unit circle: chord 2 sin(1 deg).
  EXPECT_NEAR(std::hypot(a[0] - b[0], a[1] - b[1]), 2 * std::sin(DegToRad(1.0)), 1e-6);
  EXPECT_NEAR(RadToDeg(DecodeHeading(a, HeadingEncoding::kSinCos)), -1.0, 1e-4);
  EXPECT_NEAR(RadToDeg(DecodeHeading(b, HeadingEncoding::kSinCos)), 1.0, 1e-4);
}

TEST(HeadingEncoding, SingleOutputPutsTheWrapAtTheEnds) {
  float a[1], b[1];
  EncodeHeading(DegToRad(359.0), HeadingEncoding::kSingle, a);
  EncodeHeading(DegToRad(1.0), HeadingEncoding::kSingle, b);
  EXPECT_NEAR(a[0], -1.0 / 180.0, 1e-6);  // 359 deg == -1 deg
  EXPECT_NEAR(b[0], 1.0 / 180.0, 1e-6);
  EncodeHeading(DegToRad(179.0), HeadingEncoding::kSingle, a);
  EncodeHeading(DegToRad(181.0), HeadingEncoding::kSingle, b);
  EXPECT_NEAR(a[0] - b[0], 2.0 - 2.0 / 180.0,
              1e-5);  // neighbours at opposite ends
  const float over[1] = {1.5f};
  EXPECT_NEAR(DecodeHeading(over, HeadingEncoding::kSingle), -kPi,
              1e-9);  // clamped, wrapped
}

TEST(HeadingEncoding, RoundTripsEveryDegree) {
  for (HeadingEncoding e : {HeadingEncoding::kSinCos, HeadingEncoding::kSingle}) {
    for (int d = -720; d <= 720; ++d) {
      float v[2];
      EncodeHeading(DegToRad(d), e, std::span<float>(v, HeadingOutputs(e)));
      const double back = DecodeHeading(std::span<const float>(v, HeadingOutputs(e)), e);
      EXPECT_LT(std::abs(AngleDiff(back, DegToRad(d))), 1e-5) << d;
    }
  }
  EXPECT_EQ(HeadingEncodingFromName("single"), HeadingEncoding::kSingle);
  EXPECT_THROW(HeadingEncodingFromName("polar"), InputError);
}

DatasetMeta Meta() {
  DatasetMeta m;
  m.world_min = {-2.0, 1.0};
  m.world_max = {8.0, 6.0};
  m.laser.beams = 8;
  m.laser.max_range = 4.0;
  m.room_names = {"a", "b", "c"};
  return m;
}

TEST(PositionScaler, MapsTheBoxOntoMinusOneOne) {
  const PositionScaler s = PositionScaler::FromMeta(Meta());
  EXPECT_FLOAT_EQ(s.Scale(0, -2.0), -1.0f);
  EXPECT_FLOAT_EQ(s.Scale(0, 8.0), 1.0f);
  EXPECT_FLOAT_EQ(s.Scale(1, 3.5), 0.0f);
  for (double x : {-2.0, -0.37, 3.0, 7.99}) EXPECT_NEAR(s.Descale(0, s.Scale(0, x)), x, 1e-5);
  for (double y : {1.0, 2.2, 6.0}) EXPECT_NEAR(s.Descale(1, s.Scale(1, y)), y, 1e-5);
}

TEST(ScanNetCodec, TargetsRoundTrip) {
  TargetSpec t;
  t.x = t.y = t.room = true;
  t.heading = HeadingEncoding::kSinCos;
  const ScanNetCodec c = ScanNetCodec::ForDataset(Meta(), t);
  EXPECT_EQ(c.num_inputs(), 8);
  EXPECT_EQ(c.num_outputs(), 1 + 1 + 2 + 3);
  EXPECT_EQ(c.OutputNames(Meta().room_names),
            (std::vector<std::string>{"x", "y", "sin", "cos", "a", "b", "c"}));
  std::vector<float> out(c.num_outputs());
  c.EncodeTarget({1.25, 4.5, DegToRad(-170)}, 1, out);
  EXPECT_FLOAT_EQ(out[4], -1.0f);
  EXPECT_FLOAT_EQ(out[5], 1.0f);
  const ScanNetOutput d = c.Decode(out);
  EXPECT_NEAR(*d.x, 1.25, 1e-5);
  EXPECT_NEAR(*d.y, 4.5, 1e-5);
  EXPECT_NEAR(RadToDeg(*d.theta), -170.0, 1e-4);
  EXPECT_NEAR(*d.heading_norm, 1.0, 1e-6);
  EXPECT_EQ(d.room, 1);
  EXPECT_THROW(TargetSpec{}.Validate(), InputError);
}

TEST(ScanNetCodec, FourierFeaturesIgnoreTurning) {
  DatasetMeta m = Meta();
  m.laser.beams = 36;
  TargetSpec t;
  t.x = true;
  const ScanNetCodec c =
      ScanNetCodec::ForDataset(m, t, ScanScale::kSymmetric, ScanFeatures::kFourierMagnitude, 10);
  ASSERT_EQ(c.num_inputs(), 10);
  std::vector<float> scan(36), shifted(36);
  for (int i = 0; i < 36; ++i) scan[i] = 1.0f + 2.0f * std::sin(0.3 * i) + 0.1f * (i % 5);
  for (int i = 0; i < 36; ++i) shifted[(i + 7) % 36] = scan[i];  // a 70 deg turn
  std::vector<float> a(10), b(10);
  c.EncodeInput(scan, a);
  c.EncodeInput(shifted, b);
  for (int k = 0; k < 10; ++k) EXPECT_NEAR(a[k], b[k], 1e-5) << k;
  // Same without the precomputed table.
  ScanNetCodec slow = c;
  slow.dft_table.reset();
  slow.EncodeInput(scan, b);
  for (int k = 0; k < 10; ++k) EXPECT_NEAR(a[k], b[k], 1e-6) << k;
}

// A scan with a clear first harmonic and structure at higher ones.
std::vector<float> Bumpy(int n) {
  std::vector<float> scan(n);
  for (int i = 0; i < n; ++i) {
    scan[i] = 2.0f + 1.2f * std::cos(2 * kPi * i / n - 0.4) + 0.5f * std::sin(6 * kPi * i / n) +
              0.1f * (i % 5);
  }
  return scan;
}

TEST(ScanNetCodec, AlignedFeaturesIgnoreTurningAndTheReferenceTurnsWithTheRobot) {
  DatasetMeta m = Meta();
  m.laser.beams = 36;
  TargetSpec t;
  t.x = true;
  t.heading = HeadingEncoding::kSinCos;
  const ScanNetCodec c =
      ScanNetCodec::ForDataset(m, t, ScanScale::kSymmetric, ScanFeatures::kAlignedFourier, 6);
  ASSERT_EQ(c.num_inputs(), 2 * 6 - 2);
  const std::vector<float> scan = Bumpy(36);
  std::vector<float> a(10), b(10);
  const double psi = c.EncodeInput(scan, a);
  for (int m_beams : {1, 7, 18, 35}) {
    // The robot turned left by m beams: beam i now sees what beam i + m saw.
    std::vector<float> turned(36);
    for (int i = 0; i < 36; ++i) turned[i] = scan[(i + m_beams) % 36];
    const double psi_t = c.EncodeInput(turned, b);
    for (int k = 0; k < 10; ++k) EXPECT_NEAR(a[k], b[k], 1e-5) << m_beams << " " << k;
    EXPECT_NEAR(AngleDiff(psi_t, psi - 2 * kPi * m_beams / 36), 0.0, 1e-5) << m_beams;
  }
  // Hand check of the first terms: G_0 is the mean, |G_1| twice the first
  // harmonic's amplitude over N, of the normalised scan 2 r / 4 - 1.
  double mean = 0, re = 0, im = 0;
  for (int i = 0; i < 36; ++i) {
    const double v = 2.0 * scan[i] / 4.0 - 1.0;
    mean += v / 36;
    re += v * std::cos(2 * kPi * i / 36);
    im += v * std::sin(2 * kPi * i / 36);
  }
  EXPECT_NEAR(a[0], mean, 1e-5);
  EXPECT_NEAR(a[1], 2 * std::hypot(re, im) / 36, 1e-5);
  EXPECT_NEAR(AngleDiff(psi, std::atan2(im, re)), 0.0, 1e-5);
  EXPECT_EQ(ScanFeaturesFromName("aligned"), ScanFeatures::kAlignedFourier);
  EXPECT_EQ(ScanFeaturesName(ScanFeatures::kAlignedFourier), "aligned");
  EXPECT_THROW(ScanFeaturesFromName("wavelet"), InputError);
}

TEST(ScanNetCodec, AlignedHeadingTargetsRoundTripAcrossTheWrap) {
  DatasetMeta m = Meta();
  m.laser.beams = 36;
  TargetSpec t;
  t.x = t.y = true;
  t.heading = HeadingEncoding::kSinCos;
  const ScanNetCodec c =
      ScanNetCodec::ForDataset(m, t, ScanScale::kSymmetric, ScanFeatures::kAlignedFourier, 4);
  std::vector<float> in(c.num_inputs()), out(c.num_outputs()), out2(c.num_outputs());
  const std::vector<float> scan = Bumpy(36);
  const double psi = c.EncodeInput(scan, in);
  for (double deg : {-179.5, -90.0, 0.0, 1.0, 179.5, 359.0}) {
    const Pose2D pose{1.0, 2.0, DegToRad(deg)};
    c.EncodeTarget(pose, -1, out, psi);
    EXPECT_LT(std::abs(AngleDiff(*c.Decode(out, psi).theta, pose.theta)), 1e-5) << deg;
    // The target is the map-frame reference gamma = theta + psi: the same
    // pose seen after a turn of m beams has the same target.
    std::vector<float> turned(36);
    for (int i = 0; i < 36; ++i) turned[i] = scan[(i + 9) % 36];
    const double psi_t = c.EncodeInput(turned, in);
    c.EncodeTarget({pose.x, pose.y, pose.theta + 2 * kPi * 9 / 36}, -1, out2, psi_t);
    for (size_t k = 0; k < out.size(); ++k) EXPECT_NEAR(out[k], out2[k], 1e-5) << deg;
  }
}

// Exact ranges of a laser at 'pose' (sensor at the robot centre) inside a
// 6 m x 4 m rectangle centred at the origin whose walls run along
// 'wall_deg' and wall_deg + 90 degrees.
std::vector<float> RectangleScan(const Pose2D& pose, double wall_deg, const LaserOptions& l) {
  const double w = DegToRad(wall_deg);
  const double half[2] = {3.0, 2.0};
  // The pose in the rectangle's frame.
  const double px = std::cos(w) * pose.x + std::sin(w) * pose.y;
  const double py = -std::sin(w) * pose.x + std::cos(w) * pose.y;
  std::vector<float> r(l.beams);
  for (int i = 0; i < l.beams; ++i) {
    const double a = pose.theta + l.BeamAngle(i) - w;
    const double u[2] = {std::cos(a), std::sin(a)}, p[2] = {px, py};
    double t = 1e9;
    for (int axis = 0; axis < 2; ++axis) {
      if (std::abs(u[axis]) < 1e-12) continue;
      const double wall = u[axis] > 0 ? half[axis] : -half[axis];
      t = std::min(t, (wall - p[axis]) / u[axis]);
    }
    r[i] = static_cast<float>(t);
  }
  return r;
}

TEST(DominantWallDirection, IsTheWallDirectionInTheSensorFrameModuloNinetyDegrees) {
  LaserOptions l = LaserPreset("sick");  // 180 deg, 181 beams 1 deg apart, 8 m
  for (double wall_deg : {0.0, 20.0, -33.0}) {
    for (double theta_deg : {0.0, 17.0, 44.0, 46.0, 100.0, -170.0}) {
      const Pose2D pose{0.7, -0.4, DegToRad(theta_deg)};
      const std::vector<float> scan = RectangleScan(pose, wall_deg, l);
      const double psi = DominantWallDirection(scan, l.angle_min(), l.angle_increment(), 8.0);
      EXPECT_GE(psi, -kPi / 4);
      EXPECT_LT(psi, kPi / 4);
      // theta + psi is a wall direction: wall_deg + k 90 degrees.
      const double off = RadToDeg(pose.theta + psi) - wall_deg;
      EXPECT_NEAR(std::remainder(off, 90.0), 0.0, 0.3) << wall_deg << " " << theta_deg;
    }
  }
  // No two neighbouring returns: no wall, 0.
  const std::vector<float> empty(l.beams, 8.0f);
  EXPECT_EQ(DominantWallDirection(empty, l.angle_min(), l.angle_increment(), 8.0), 0.0);
  // A jump between two surfaces does not count: two beams on far-apart
  // surfaces (a 3 m gap, only two returns) give no segment.
  std::vector<float> jump(l.beams, 8.0f);
  jump[90] = 1.0f;
  jump[91] = 4.0f;
  EXPECT_EQ(DominantWallDirection(jump, l.angle_min(), l.angle_increment(), 8.0), 0.0);
}

// Range noise and clutter, as in a real building: 3 cm noise on every beam,
// and three objects that are not walls in front of them (a corner whose faces
// recede 3 cm per beam, a round column, a board receding 4 cm per beam), at
// random places, wall directions and poses.
// A mean over the segments between neighbouring beams (9 cm apart at 5 m)
// is pulled off by both; the mode of the 25-degree line fits is not.
TEST(DominantWallDirection, StaysWithinADegreeUnderNoiseAndClutter) {
  const LaserOptions l = LaserPreset("sick");
  Rng rng(11);
  std::vector<double> errors;
  for (int trial = 0; trial < 60; ++trial) {
    const double wall_deg = Uniform(rng, -45.0, 45.0);
    const Pose2D pose{Uniform(rng, -1.0, 1.0), Uniform(rng, -0.8, 0.8), Uniform(rng, -kPi, kPi)};
    std::vector<float> scan = RectangleScan(pose, wall_deg, l);
    // Clutter: beam windows replaced by nearer, non-wall surfaces.
    const auto window = [&](int first, int count, const std::function<float(int)>& range) {
      for (int i = first; i < std::min(first + count, l.beams); ++i) {
        scan[i] = std::min(scan[i], range(i - first));
      }
    };
    const int a = static_cast<int>(UniformIndex(rng, l.beams - 40));
    // Corner: its tip 1.2 m away.
    window(a, 17, [](int k) { return 1.2f + 0.03f * static_cast<float>(std::abs(k - 8)); });
    // Column: a 0.3 m circle 1.5 m away.
    window(a + 20, 12,
           [](int k) { return static_cast<float>(1.8 - 0.3 * std::cos(DegToRad((k - 6) * 8.0))); });
    const int c = static_cast<int>(UniformIndex(rng, l.beams - 15));
    // Board: 2 m away at its near end.
    window(c, 14, [](int k) { return 2.0f + 0.04f * static_cast<float>(k); });
    for (float& r : scan) r += static_cast<float>(Gaussian(rng, 0.0, 0.03));
    const double psi = DominantWallDirection(scan, l.angle_min(), l.angle_increment(), 8.0);
    errors.push_back(std::abs(std::remainder(RadToDeg(pose.theta + psi) - wall_deg, 90.0)));
  }
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[errors.size() / 2], 0.5);
  EXPECT_LT(errors[errors.size() * 9 / 10], 1.0);
  EXPECT_LT(errors.back(), 2.0);
}

// One wall seen over 40 beams of an otherwise empty scan gives its
// direction, and so does a piece too short for a line fit (the fallback); a
// circle around the sensor (every direction alike) gives some angle in
// range.
TEST(DominantWallDirection, OneWallIsEnoughAndCurvesStayInRange) {
  const LaserOptions l = LaserPreset("sick");
  std::vector<float> scan(l.beams, 8.0f);
  // A wall 2 m ahead along y (perpendicular to beam 90, the forward beam):
  // r_i = 2 / cos(a_i).
  for (int i = 70; i < 110; ++i) scan[i] = static_cast<float>(2.0 / std::cos(l.BeamAngle(i)));
  EXPECT_NEAR(RadToDeg(DominantWallDirection(scan, l.angle_min(), l.angle_increment(), 8.0)), 0.0,
              1e-3);
  // A wall piece of 12 beams, shorter than a 25-beam window: no straight
  // run, so the segments' mean gives it. The wall's normal points along 20
  // degrees, r_i = 2 / cos(a_i - 20 deg); its direction is 110 = 20 mod 90.
  std::vector<float> piece(l.beams, 8.0f);
  for (int i = 100; i < 112; ++i) {
    piece[i] = static_cast<float>(2.0 / std::cos(l.BeamAngle(i) - DegToRad(20.0)));
  }
  EXPECT_NEAR(RadToDeg(DominantWallDirection(piece, l.angle_min(), l.angle_increment(), 8.0)), 20.0,
              1e-3);
  std::vector<float> circle(l.beams, 3.0f);
  const double psi = DominantWallDirection(circle, l.angle_min(), l.angle_increment(), 8.0);
  EXPECT_GE(psi, -kPi / 4);
  EXPECT_LT(psi, kPi / 4);
}

TEST(ScanNetCodec, WallAlignedRingTurnsWithTheRobotOnlyByQuarterTurns) {
  DatasetMeta m = Meta();
  m.laser = LaserPreset("sick");
  TargetSpec t;
  t.x = t.y = true;
  t.heading = HeadingEncoding::kSinCos;
  const ScanNetCodec c =
      ScanNetCodec::ForDataset(m, t, ScanScale::kSymmetric, ScanFeatures::kWallAligned);
  ASSERT_EQ(c.num_inputs(), 2 * kWallBins);
  EXPECT_EQ(ScanFeaturesFromName("wall"), ScanFeatures::kWallAligned);
  EXPECT_EQ(ScanFeaturesName(ScanFeatures::kWallAligned), "wall");
  const double wall_deg = 20.0;
  const Eigen::Vector2d at(0.7, -0.4);
  auto encode = [&](double theta_deg, std::vector<float>& in) {
    const Pose2D pose{at.x(), at.y(), DegToRad(theta_deg)};
    return c.EncodeInput(RectangleScan(pose, wall_deg, m.laser), in);
  };
  std::vector<float> a(c.num_inputs()), b(c.num_inputs());
  // Heading 25 deg: psi = -5 deg, gamma = theta + psi = 20 deg.
  const double psi_a = encode(25.0, a);
  EXPECT_NEAR(RadToDeg(psi_a), -5.0, 0.3);
  int seen = 0;
  for (int bin = 0; bin < kWallBins; ++bin) {
    EXPECT_TRUE(a[kWallBins + bin] == 0.0f || a[kWallBins + bin] == 1.0f);
    if (a[kWallBins + bin] == 0.0f) {
      EXPECT_EQ(a[bin], 0.0f) << bin;
    }
    seen += a[kWallBins + bin] == 1.0f ? 1 : 0;
  }
  EXPECT_EQ(seen, 181);  // one beam per 1-degree bin
  // Bin 180 is straight ahead in the wall frame, 185 is 5 deg to the left:
  // the beam at +0 deg (robot frame, bin 180 + 5) reads the range at the
  // heading, normalised 2 r / 8 - 1.
  const std::vector<float> scan =
      RectangleScan({at.x(), at.y(), DegToRad(25.0)}, wall_deg, m.laser);
  EXPECT_NEAR(a[185], 2.0f * scan[90] / 8.0f - 1.0f, 1e-5);
  // A turn within the same quarter (25 -> 55 deg, psi -35 deg): the bins
  // both windows see hold the same ranges.
  const double psi_b = encode(55.0, b);
  EXPECT_NEAR(RadToDeg(psi_b), -35.0, 0.3);
  int common = 0;
  for (int bin = 0; bin < kWallBins; ++bin) {
    if (a[kWallBins + bin] == 1.0f && b[kWallBins + bin] == 1.0f) {
      EXPECT_NEAR(a[bin], b[bin], 1e-4) << bin;
      ++common;
    }
  }
  EXPECT_EQ(common, 151);
  // A turn into the next quarter (25 -> 70 deg, psi +40 deg, gamma 110 deg):
  // the ring turns by 90 bins.
  const double psi_q = encode(70.0, b);
  EXPECT_NEAR(RadToDeg(psi_q), 40.0, 0.3);
  common = 0;
  for (int bin = 0; bin < kWallBins; ++bin) {
    const int from = (bin + 90) % kWallBins;
    if (b[kWallBins + bin] == 1.0f && a[kWallBins + from] == 1.0f) {
      EXPECT_NEAR(b[bin], a[from], 1e-4) << bin;
      ++common;
    }
  }
  EXPECT_EQ(common, 136);
  // Heading targets encode gamma and decode back to the heading.
  std::vector<float> out(c.num_outputs()), out2(c.num_outputs());
  c.EncodeTarget({at.x(), at.y(), DegToRad(25.0)}, -1, out, psi_a);
  c.EncodeTarget({at.x(), at.y(), DegToRad(55.0)}, -1, out2, psi_b);
  for (size_t k = 0; k < out.size(); ++k) EXPECT_NEAR(out[k], out2[k], 1e-2) << k;
  EXPECT_NEAR(RadToDeg(*c.Decode(out, psi_a).theta), 25.0, 1e-3);
  EXPECT_NEAR(RadToDeg(*c.Decode(out2, psi_b).theta), 55.0, 1e-3);
  EXPECT_NE(DescribeInput(c).find("aligned to the walls"), std::string::npos);
}

TEST(ScanNetCodec, StandardizationCentresAndScalesEveryInput) {
  DatasetMeta m = Meta();
  m.laser.beams = 36;
  TargetSpec t;
  t.x = true;
  ScanNetCodec c =
      ScanNetCodec::ForDataset(m, t, ScanScale::kSymmetric, ScanFeatures::kAlignedFourier, 5);
  Dataset d;
  d.meta = m;
  for (int j = 0; j < 40; ++j) {
    Sample s;
    s.ranges = Bumpy(36);
    for (int i = 0; i < 36; ++i) s.ranges[i] *= 0.5f + 0.02f * j + 0.01f * ((i * j) % 7);
    d.samples.push_back(s);
  }
  c.FitStandardization(d);
  ASSERT_EQ(static_cast<int>(c.input_mean.size()), c.num_inputs());
  std::vector<double> sum(c.num_inputs()), sum2(c.num_inputs());
  std::vector<float> f(c.num_inputs());
  for (const Sample& s : d.samples) {
    c.EncodeInput(s.ranges, f);
    for (int k = 0; k < c.num_inputs(); ++k) {
      sum[k] += f[k];
      sum2[k] += f[k] * f[k];
    }
  }
  for (int k = 0; k < c.num_inputs(); ++k) {
    EXPECT_NEAR(sum[k] / 40, 0.0, 1e-4) << k;
    EXPECT_NEAR(sum2[k] / 40, 1.0, 1e-3) << k;
  }
  // A constant input column stays finite (inv_std 1).
  Dataset flat = d;
  for (Sample& s : flat.samples) s.ranges = d.samples[0].ranges;
  c.FitStandardization(flat);
  c.EncodeInput(flat.samples[0].ranges, f);
  for (float v : f) EXPECT_TRUE(std::isfinite(v));
  for (float v : c.input_inv_std) EXPECT_EQ(v, 1.0f);
}

Dataset Poses() {
  Dataset d;
  d.meta = Meta();
  for (int rep = 0; rep < 3; ++rep) {
    for (int p = 0; p < 5; ++p) {
      for (int h = 0; h < 4; ++h) {
        Sample s;
        s.pose = {0.5 * p, 2.0, NormalizeAngle(h * kPi / 2 + kPi)};  // includes -pi
        s.ranges.assign(8, 1.0f + rep);
        d.samples.push_back(s);
      }
    }
  }
  return d;
}

TEST(Holdout, SplitsKeepPosesDisjoint) {
  const Dataset d = Poses();
  Rng rng(3);
  for (SplitGroup g : {SplitGroup::kPose, SplitGroup::kPosition}) {
    const HoldoutSplit s = SplitByGroup(d, 0.3, rng, g);
    EXPECT_EQ(s.train.size() + s.test.size(), d.size());
    EXPECT_FALSE(s.test.empty());
    EXPECT_FALSE(s.train.empty());
    EXPECT_TRUE(SplitIsDisjoint(d, s, g));
    EXPECT_TRUE(SplitIsDisjoint(d, s, SplitGroup::kPose));  // position groups are coarser
    // Every repeat of a test pose is in the test set.
    EXPECT_EQ(s.test.size() % 3, 0u);
  }
  const HoldoutSplit k = SplitEveryKth(d, 4, 1);
  EXPECT_EQ(k.test.size(), 3u * 5u);  // one heading of four
  EXPECT_TRUE(SplitIsDisjoint(d, k));
  // A split by sample index would not be disjoint: the first half (repeat 0
  // and half of repeat 1) shares poses with the second half (repeat 2).
  HoldoutSplit naive;
  for (size_t i = 0; i < d.size(); ++i) (i < d.size() / 2 ? naive.train : naive.test).push_back(i);
  EXPECT_FALSE(SplitIsDisjoint(d, naive));
}

TEST(BuildTrainData, RowsFollowTheCodec) {
  const Dataset d = Poses();
  TargetSpec t;
  t.x = true;
  const ScanNetCodec c = ScanNetCodec::ForDataset(d.meta, t);
  const std::vector<size_t> idx = {3, 7};
  const nn::TrainData td = BuildTrainData(d, c, idx);
  ASSERT_EQ(td.size(), 2u);
  EXPECT_FLOAT_EQ(td.input(0)[0], 2.0f * 1.0f / 4.0f - 1.0f);
  EXPECT_NEAR(c.positions.Descale(0, td.output(1)[0]), d.samples[7].pose.x, 1e-5);
  Dataset bad = d;
  bad.samples[0].ranges.resize(5);
  EXPECT_THROW(BuildTrainData(bad, c), InputError);
}

TEST(TrainScanNetwork, LearnsAndRecordsTheCurve) {
  // y = x0 - x1 on a few points: the training MSE must fall.
  nn::TrainData train;
  for (int i = 0; i < 40; ++i) {
    const float a = -0.8f + 0.04f * i, b = 0.5f * std::sin(i * 1.0f);
    const float in[2] = {a, b};
    const float out[1] = {0.5f * (a - b)};
    train.Add(in, out);
  }
  ScanNetOptions o;
  o.hidden = {4};
  o.trainer.max_epochs = 200;
  const TrainedScanNet t = TrainScanNetwork(o, train, &train, "test");
  ASSERT_EQ(t.curve.size(), 200u);
  EXPECT_LT(t.curve.back().mse_fann, 0.05 * t.curve.front().mse_fann);
  EXPECT_TRUE(std::isfinite(t.curve.back().test_mse_fann));
  EXPECT_EQ(t.train_size, 40u);
  // Mini-batch Adam through the scan-net trainer: it learns.
  o.trainer.algorithm = nn::Algorithm::kAdam;
  o.trainer.adam_learning_rate = 0.01f;
  o.trainer.batch_size = 8;
  const TrainedScanNet a = TrainScanNetwork(o, train, &train, "adam");
  EXPECT_LT(a.curve.back().mse_fann, 0.05 * a.curve.front().mse_fann);
}

TEST(NetworkPoseSource, UnknownComponentsGetAHugeVariance) {
  Rng rng(1);
  nn::NetworkOptions no;
  no.layers = {8, 3, 1};
  const nn::Network net = nn::Network::Create(no, rng);
  TargetSpec t;
  t.x = true;
  const ScanNetCodec c = ScanNetCodec::ForDataset(Meta(), t);
  NetworkPoseSourceOptions o;
  o.stddev_x = 0.1;
  NetworkPoseSource src({{&net, c}}, o);
  LaserScan scan;
  scan.ranges.assign(8, 2.0f);
  const auto m = src.Measure(scan);
  ASSERT_TRUE(m.has_value());
  EXPECT_NEAR(m->covariance(0, 0), 0.01, 1e-12);
  EXPECT_GT(m->covariance(1, 1), 1e5);
  EXPECT_GT(m->covariance(2, 2), 1e5);
  EXPECT_NEAR(m->confidence, 1.0 / (1.0 + 0.01 / 0.09), 1e-9);
  scan.ranges.resize(7);
  EXPECT_FALSE(src.Measure(scan).has_value());
  TargetSpec th;
  th.heading = HeadingEncoding::kSinCos;
  EXPECT_THROW(NetworkPoseSource({{&net, ScanNetCodec::ForDataset(Meta(), th)}}), InputError);
}

TEST(Timing, MedianMicrosIsFinite) {
  volatile double x = 0;
  const double us =
      MedianMicros([&](size_t i) { x = x + std::sqrt(static_cast<double>(i)); }, 100, 5);
  EXPECT_GE(us, 0.0);
  EXPECT_TRUE(std::isfinite(us));
}

}  // namespace
}  // namespace annloc
