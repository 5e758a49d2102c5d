// Builders of the samples and edges the test programs feed the cores and
// validators. No gtest here: the fuzz targets (tests/fuzz) use it too.
#pragma once

#include <cstdint>
#include <vector>

#include "roundup/common/messages.hpp"
#include "roundup/common/params.hpp"
#include "roundup/common/validate.hpp"

namespace roundup::test {

/// A detection of `id` at `pos` moving at `vel`.
inline Detection det(int id, const Vec2& pos, const Vec2& vel = Vec2(0, 0)) {
  Detection d;
  d.uav_id = id;
  d.position = pos;
  d.velocity = vel;
  return d;
}

/// A detection of `id` at (x, y), still.
inline Detection det(int id, double x, double y) { return det(id, Vec2(x, y)); }

/// An observation of target `id` sensed at tick `stamp`.
inline TargetObservation obs(int id, int64_t stamp, double x, double y, double vx = 0, double vy = 0) {
  TargetObservation o;
  o.target_id = id;
  o.stamp_tick = stamp;
  o.position = Vec2(x, y);
  o.velocity = Vec2(vx, vy);
  return o;
}

/// Every body of `p` in the roster: mission ids 1..n, then target ids 101..100+m.
inline std::vector<RosterEntry> full_roster(const Params& p) {
  std::vector<RosterEntry> roster;
  for (int i = 0; i < p.uav.count; ++i) roster.push_back({mission_id(i), Role::Mission});
  for (int j = 0; j < p.target.count; ++j) roster.push_back({target_id(j), Role::Target});
  return roster;
}

/// The edge of the default run (9 vs 3, 5 static + 10 dynamic obstacles,
/// arena 200 x 200) at `tick` (-1: before the run starts).
inline Edge default_edge(int64_t tick) {
  Params p;
  Edge e = Edge::from(p, full_roster(p));
  e.tick = tick;
  return e;
}

}  // namespace roundup::test
