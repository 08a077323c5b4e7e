// Uses the installed annloc package: loads a built-in world, ray-casts a
// noise-free scan from the centre of the vacant arena and checks it against
// the arena's geometry, then runs a network on the scan. Installed next to
// bin/annloc, it must find the installed worlds from its own location.
// Exit 0 when every check holds, 1 with a message otherwise.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "annloc/common/random.h"
#include "annloc/io/world_file.h"
#include "annloc/nn/network.h"
#include "annloc/sensor/laser.h"
#include "annloc/sensor/ray_caster.h"
#include "annloc/version.h"

namespace {

int failures = 0;

void Check(bool ok, const std::string& what) {
  if (!ok) {
    std::fprintf(stderr, "annloc_install_probe: FAILED: %s\n", what.c_str());
    ++failures;
  }
}

}  // namespace

int main() {
  namespace fs = std::filesystem;
  Check(std::string(ANNLOC_VERSION) == PROBE_PACKAGE_VERSION,
        std::string("version.h says ") + ANNLOC_VERSION + ", the package " + PROBE_PACKAGE_VERSION);
  Check(fs::equivalent(annloc::io::WorldsDirectory(), PROBE_WORLDS_DIR),
        "worlds found at " + annloc::io::WorldsDirectory().string() + ", not the installed " +
            PROBE_WORLDS_DIR);

  // The arena: a 10 m x 10 m square with 0.1 m walls. From its centre a beam
  // at angle a (map frame) meets the inner wall face, 4.9 m away along the
  // axes, at 4.9 / max(|cos a|, |sin a|) m (at most 6.93 m < max range 8 m).
  const annloc::WorldSpec spec = annloc::io::LoadWorld("arena");
  const annloc::RayCaster caster(spec.world.grid);
  const annloc::Laser laser(spec.laser);
  const annloc::LaserScan scan = laser.Scan(caster, annloc::Pose2D{5.0, 5.0, 0.0}, nullptr);
  Check(scan.size() == 360, "scan has " + std::to_string(scan.size()) + " beams, not 360");
  double worst = 0.0;
  for (size_t i = 0; i < scan.size(); ++i) {
    const double a = scan.BeamAngle(i);
    const double expected = 4.9 / std::max(std::abs(std::cos(a)), std::abs(std::sin(a)));
    worst = std::max(worst, std::abs(scan.ranges[i] - expected));
  }
  // One 0.05 m cell along the diagonal (0.071 m) bounds the discretisation.
  Check(worst <= 0.075, "scan is " + std::to_string(worst) + " m off the arena's geometry");

  // A 360-16-2 network, seeded: outputs in the sigmoid's [0, 1], the same for
  // the same seed, different for a different scan.
  annloc::nn::NetworkOptions options;
  options.layers = {360, 16, 2};
  annloc::Rng rng_a(7), rng_b(7);
  const annloc::nn::Network net_a = annloc::nn::Network::Create(options, rng_a);
  const annloc::nn::Network net_b = annloc::nn::Network::Create(options, rng_b);
  std::vector<float> out_a(2), out_b(2), out_c(2);
  net_a.Run(scan.ranges, out_a);
  net_b.Run(scan.ranges, out_b);
  std::vector<float> halved = scan.ranges;
  for (float& r : halved) r *= 0.5f;
  net_a.Run(halved, out_c);
  for (float v : out_a) Check(std::isfinite(v) && v >= 0.0f && v <= 1.0f, "output out of [0, 1]");
  Check(out_a == out_b, "two networks from the same seed disagree");
  Check(out_a != out_c, "the network ignores its input");

  if (failures == 0) {
    std::printf("annloc_install_probe: annloc %s: scan within %.3f m, network (%.4f, %.4f)\n",
                ANNLOC_VERSION, worst, out_a[0], out_a[1]);
  }
  return failures == 0 ? 0 : 1;
}
