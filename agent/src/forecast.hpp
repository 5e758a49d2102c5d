// Private to the agent's control code: where the obstacle model
// (obstacle_model.hpp) lets each sensed obstacle be at the safety layer's
// roll-out times, worked out once per tick. Inline: the roll-outs ask for
// tens of thousands of these gaps per UAV and tick.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <tuple>
#include <utility>
#include <vector>

#include "roundup/agent/control_input.hpp"
#include "roundup/common/kinematics.hpp"
#include "roundup/common/params.hpp"

namespace roundup::agent::detail {

/// Surface-to-body gap at x to obstacle o moved t seconds along its
/// (sensed) velocity; body_radius is the UAV's. Slot tracking measures
/// clearance this way; the safety layer takes off the model's doubt too
/// (forecast_gap).
inline double predicted_gap(const Vec2& x, const ObstacleView& o, double t, double body_radius) {
  return (x - (o.position + o.velocity * t)).norm() - o.radius - body_radius;
}

// The fold (reflect_axis, the world's own) of the interval [a, b] (a <= b):
// an interval again, since the fold is continuous; its ends are those of the
// ends' folds, or the wall lines the interval crosses.
inline std::pair<double, double> fold_interval(double a, double b, double lo, double hi) {
  const double fa = reflect_axis(a, lo, hi), fb = reflect_axis(b, lo, hi);
  double first = std::min(fa, fb), last = std::max(fa, fb);
  if (a < lo && b > lo) first = lo;
  if (a < hi && b > hi) last = hi;
  return {first, last};
}

// Where the model lets a sensed obstacle's centre be t ahead: a box of
// centres (a point for a static one), the centre it would have at its
// sensed velocity (the squeeze's direction), and the doubt taken off the
// gap.
struct Forecast {
  double x0, x1, y0, y1;  // the box
  Vec2 centre;            // position + velocity t
  double radius;
  double doubt;  // m
  bool moving;
};

// Reflection at the walls (ours), as the world folds an obstacle's centre
// into [r, W - r] x [r, H - r], one axis at a time: the fold of the box is
// the box of the folded intervals. Before the redraw the sensed centre c1
// is folded (the interval of one point); the positions after it are the
// fold of the box of positions from the folded c1 (an obstacle that
// bounces and is then redrawn starts from there; that folding the box once
// covers what bounces within it is what the model's test checks against
// the world). Folding moves points by no more than their distance, so the
// sensing doubt stays a disc around the folded positions.
inline void fold_at_walls(Forecast& f, const Vec2& c1, const ObstacleMotion& m) {
  const double lo = f.radius, hi_x = m.width - f.radius, hi_y = m.height - f.radius;
  if (std::min(c1.x(), f.x0) < lo || std::max(c1.x(), f.x1) > hi_x) {
    const double cx = reflect_axis(c1.x(), lo, hi_x) - c1.x();
    std::tie(f.x0, f.x1) = fold_interval(f.x0 + cx, f.x1 + cx, lo, hi_x);
  }
  if (std::min(c1.y(), f.y0) < lo || std::max(c1.y(), f.y1) > hi_y) {
    const double cy = reflect_axis(c1.y(), lo, hi_y) - c1.y();
    std::tie(f.y0, f.y1) = fold_interval(f.y0 + cy, f.y1 + cy, lo, hi_y);
  }
}

inline Forecast forecast(const ControlInput& in, const ObstacleView& o, double t, const ControlParams& cp) {
  const ObstacleMotion& m = in.obstacle_motion;
  Forecast f;
  f.centre = o.position + o.velocity * t;
  f.radius = o.radius;
  f.moving = o.velocity.squaredNorm() > 0;
  if (!f.moving) {
    f.x0 = f.x1 = f.centre.x();
    f.y0 = f.y1 = f.centre.y();
    f.doubt = 0.0;
    return f;
  }
  // The sensed velocity for t1, then tau of any velocity in the box
  // [v_lo, v_hi]^2 (after a second redraw within t too: the box is convex,
  // so tau1 * box + tau2 * box = (tau1 + tau2) * box). The positions it can
  // reach form the box c1 + tau * [v_lo, v_hi]^2, whose nearest point to x
  // is a clamp.
  const double t1 = std::min(t, m.redraw_in);
  const double tau = t - t1;
  const Vec2 c1 = o.position + o.velocity * t1;
  f.x0 = c1.x() + tau * m.v_lo;
  f.x1 = c1.x() + tau * m.v_hi;
  f.y0 = c1.y() + tau * m.v_lo;
  f.y1 = c1.y() + tau * m.v_hi;
  if (m.width > 0.0 && m.height > 0.0) fold_at_walls(f, c1, m);
  f.doubt = cp.velocity_unsure * t1;
  return f;
}

// The gap at x to a forecast obstacle: to the nearest centre it allows,
// less the radii and the doubt.
inline double forecast_gap(const Forecast& f, const Vec2& x, double body_radius) {
  const Vec2 nearest(std::clamp(x.x(), f.x0, f.x1), std::clamp(x.y(), f.y0, f.y1));
  return (x - nearest).norm() - f.radius - body_radius - f.doubt;
}

// The safety layer's roll-outs and the forecasts of the obstacles step in
// kRolloutDt: the forecast of step s is the one for the roll-outs' time
// s x kRolloutDt.
constexpr double kRolloutDt = 0.1;  // s
inline int rollout_steps(const ControlParams& cp) {
  return std::max(1, static_cast<int>(std::ceil(cp.safety_horizon / kRolloutDt)));
}

// The forecasts of every sensed obstacle at the roll-outs' steps, t = s x
// kRolloutDt for s = 0..steps: the same for every command a tick rates, so
// the safety layer works them out once.
class Forecasts {
 public:
  Forecasts(const ControlInput& in, const ControlParams& cp, int steps) : n_(in.obstacles.size()) {
    all_.reserve(n_ * (steps + 1));
    for (int s = 0; s <= steps; ++s)
      for (const auto& o : in.obstacles) all_.push_back(forecast(in, o, s * kRolloutDt, cp));
  }
  /// The forecasts at step s (0 <= s <= steps), one per obstacle.
  const Forecast* at(int s) const { return all_.data() + static_cast<std::size_t>(s) * n_; }
  std::size_t size() const { return n_; }

 private:
  std::size_t n_;
  std::vector<Forecast> all_;
};

}  // namespace roundup::agent::detail
