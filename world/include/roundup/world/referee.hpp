// The referee's geometry (docs/design.md "Referee"). Pure functions.
#pragma once

#include <vector>

#include "roundup/common/geometry.hpp"

namespace roundup::world {

/// Largest angular gap (rad, in [0, 2 pi]) between the bearings of `points`
/// seen from `centre`; 2 pi when there are fewer than 2 points.
double largest_angular_gap(const Vec2& centre, const std::vector<Vec2>& points);

/// Target at `target` is enclosed when at least `min_pursuers` of
/// `pursuers` are within `radius` and their largest angular gap seen from
/// the target is below pi (it lies strictly inside their convex hull).
bool enclosed(const Vec2& target, const std::vector<Vec2>& pursuers, double radius, int min_pursuers);

}  // namespace roundup::world
