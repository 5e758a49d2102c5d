// Placement: the initial positions of the obstacles, mission UAVs and
// targets, drawn from the seed (see "World and sensors" in docs/design.md).
// Pure and deterministic for a given Params.
#pragma once

#include <vector>

#include "roundup/common/params.hpp"
#include "roundup/world/world.hpp"

namespace roundup::world {

/// The initial state of a run: obstacles (static ids 1..s, dynamic s+1..s+d)
/// and bodies (mission UAVs, then targets, at their starts and initial
/// headings).
struct Placement {
  std::vector<Obstacle> obstacles;
  std::vector<Body> bodies;
};

/// Places obstacles uniform in the start box without overlap, then mission
/// starts with start.clearance, then the targets by escape mode around them
/// (re-placing the mission UAVs when the targets do not fit). Throws
/// std::runtime_error naming what does not fit.
Placement place_world(const Params& p);

/// Offsets of a compact formation with `spacing` between neighbours: the
/// first n points of a hexagonal lattice spiral (1 point, 2 a line, 3 a
/// triangle, 7 a hexagon), centred on their centroid.
std::vector<Vec2> formation_offsets(int n, double spacing);

/// Sub-group sizes of the targets in id order for the escape mode; throws
/// std::runtime_error if target.groups does not fit target.count.
std::vector<int> target_groups(const TargetParams& tp);

}  // namespace roundup::world
