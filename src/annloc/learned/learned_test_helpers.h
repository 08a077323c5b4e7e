#ifndef ANNLOC_LEARNED_LEARNED_TEST_HELPERS_H_
#define ANNLOC_LEARNED_LEARNED_TEST_HELPERS_H_

// Test-only: a tiny ensemble of responsible networks.

#include <cstdint>
#include <vector>

#include "annloc/learned/responsible_nets.h"
#include "annloc/sim/collection.h"
#include "annloc/sim/test_worlds.h"

namespace annloc {

// Two members of 3 regions (seeds 21, 22), trained for 'epochs' on a 0.5 m
// lattice (2 headings) of a 6 x 4 m arena with items and a 72-beam laser:
// small enough for the sanitizer build.
struct TinyEnsemble {
  Dataset train;
  std::vector<ResponsibleNets> members;
};
inline TinyEnsemble MakeTinyEnsemble(int epochs) {
  WorldSpec spec = sim_testing::MakeArena(6.0, 4.0, /*items=*/true, /*rooms=*/false, 0.05);
  spec.laser.beams = 72;
  spec.laser.max_range = 8.0;
  CollectionSpec c;
  c.pattern = "grid";
  c.grid.spacing = 0.5;
  c.grid.headings = 2;
  c.margin = 0.1;
  TinyEnsemble e;
  e.train = Collect(spec, c, 5);
  for (uint64_t seed : {21, 22}) {
    ResponsibleNetsOptions o;
    o.split.regions = 3;
    o.region_net.hidden = {10};
    o.region_net.trainer.max_epochs = epochs;
    o.classifier.hidden = {8};
    o.classifier.trainer.max_epochs = epochs;
    o.seed = seed;
    e.members.push_back(ResponsibleNets::Train(e.train, o));
  }
  return e;
}

}  // namespace annloc

#endif  // ANNLOC_LEARNED_LEARNED_TEST_HELPERS_H_
