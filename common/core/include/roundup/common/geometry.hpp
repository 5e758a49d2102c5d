// Small planar geometry helpers shared by every library (no DDS here).
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace roundup {

using Vec2 = Eigen::Vector2d;

constexpr double kPi = 3.14159265358979323846;

/// Angle wrapped to (-pi, pi].
inline double wrap_angle(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

inline double deg2rad(double d) { return d * kPi / 180.0; }
inline double rad2deg(double r) { return r * 180.0 / kPi; }

/// z-component of the 2-D cross product a x b.
inline double cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

/// Vector clipped to length at most `max_norm` (direction kept).
inline Vec2 clip_norm(const Vec2& v, double max_norm) {
  const double n = v.norm();
  return (n > max_norm && n > 0.0) ? Vec2(v * (max_norm / n)) : v;
}

inline bool finite(const Vec2& v) { return std::isfinite(v.x()) && std::isfinite(v.y()); }

}  // namespace roundup
