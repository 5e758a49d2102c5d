// The referee's geometry (DESIGN.md "Roundup success"): a target is enclosed
// when enough pursuers are close and it lies strictly inside their convex
// hull, i.e. no angular gap between their bearings reaches 180 degrees.
#include "roundup/world/referee.hpp"

#include <algorithm>
#include <cmath>

namespace roundup::world {

namespace {
// A pursuer closer than this to the target has no bearing; it is ignored
// by the gap (it is a collision anyway).
constexpr double kSameSpot = 1e-9;
// Gaps within this of pi count as pi: a target on the hull's edge is not
// strictly inside it.
constexpr double kGapTolerance = 1e-9;
}  // namespace

double largest_angular_gap(const Vec2& centre, const std::vector<Vec2>& points) {
  std::vector<double> bearings;
  bearings.reserve(points.size());
  for (const Vec2& q : points) {
    const Vec2 d = q - centre;
    if (d.norm() < kSameSpot) continue;
    bearings.push_back(std::atan2(d.y(), d.x()));
  }
  if (bearings.size() < 2) return 2.0 * kPi;
  std::sort(bearings.begin(), bearings.end());
  double gap = 2.0 * kPi - (bearings.back() - bearings.front());  // across +-pi
  for (std::size_t i = 1; i < bearings.size(); ++i)
    gap = std::max(gap, bearings[i] - bearings[i - 1]);
  return gap;
}

bool enclosed(const Vec2& target, const std::vector<Vec2>& pursuers, double radius,
              int min_pursuers) {
  std::vector<Vec2> near;
  for (const Vec2& q : pursuers)
    if ((q - target).norm() <= radius) near.push_back(q);
  if (static_cast<int>(near.size()) < std::max(min_pursuers, 1)) return false;
  return largest_angular_gap(target, near) < kPi - kGapTolerance;
}

}  // namespace roundup::world
