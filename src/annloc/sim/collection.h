#ifndef ANNLOC_SIM_COLLECTION_H_
#define ANNLOC_SIM_COLLECTION_H_

#include <cstdint>
#include <string>
#include <vector>

#include "annloc/common/random.h"
#include "annloc/sim/dataset.h"
#include "annloc/sim/free_space.h"
#include "annloc/sim/world_spec.h"

namespace annloc {

// Names of the collection patterns: rotation, line, grid, rooms, random.
std::vector<std::string> CollectionPatternNames();

// The poses of a pattern (see the options structs in sim/dataset.h), every
// one clear of walls by robot_radius + spec.margin (FreeSpace::DiscIsFree).
// Random draws (jitter, random points and headings) come from 'rng'.
// rotation: points x headings; throws InputError if a given point collides.
// line: points x headings; points on the line that collide are skipped.
// grid: lattice points that collide are skipped.
// rooms: per_room points x headings for each non-door room, in room order.
// random: 'count' poses, uniform over the clear area (a uniformly chosen
// clear cell, then a uniform point in it; the heading uniform in [-pi, pi)).
// Throws InputError when a pattern finds no room for the robot.
std::vector<Pose2D> CollectionPoses(const World& world, const FreeSpace& free_space,
                                    double robot_radius, const CollectionSpec& spec, Rng& rng);

// Collects a dataset: the poses of the pattern, each scanned by the world's
// laser from the true pose, labelled with its room. Poses are drawn from
// DeriveSeed(seed, 0) and laser noise from DeriveSeed(seed, 1); the same
// inputs give the same dataset, byte for byte.
Dataset Collect(const WorldSpec& world, const CollectionSpec& spec, uint64_t seed);

}  // namespace annloc

#endif  // ANNLOC_SIM_COLLECTION_H_
