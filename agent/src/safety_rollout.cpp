// The safety layer's roll-outs (ours): how close a command comes to the
// sensed obstacles, UAVs and targets over the horizon, and how far a pose's
// turning circles keep from the static obstacles.
#include "safety_rollout.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace roundup::agent::detail {
namespace {

// m/s: how fast a moving thing's position may drift from its constant-
// velocity prediction in the safety roll-out.
constexpr double kUnsureSpeed = 1.0;

// The squeeze (ours, control.squeeze_width W): a point with the nearest
// static and the nearest moving obstacle on opposite sides (directions to
// their centres more than 90 degrees apart) counts half of (static gap +
// moving gap - W) as its clearance, so a passage between them needs W
// more than two margins of free width. It keeps a UAV from entering such
// a passage; one already in it (its own position squeezed below the
// margin) is left to the other rules, which lead it out (rated by the
// squeeze, it would take the quickest way out even into a pin). Without
// it a pursuer flew into a narrow passage, fled the moving obstacle into
// the static one's margin and hovered there pinned until it was hit
// (docs/design.md, "Safety layer").
//
// Moving things may change course within the horizon (dynamic obstacles
// redraw their velocity, targets dodge): their clearance shrinks by a
// bound that grows with the look-ahead time.
// Returns (the smallest obstacle gap at x, t ahead; the squeeze rating
// there, +inf when not squeezed or `with_squeeze` is false).
inline std::pair<double, double> obstacle_gaps(const Forecasts& fc, int step, const Vec2& x, bool with_squeeze,
                                               const ControlParams& cp, const UavParams& up) {
  double worst = INFINITY, gs = INFINITY, gd = INFINITY;
  Vec2 us{0, 0}, ud{0, 0};
  const Forecast* f = fc.at(step);
  for (std::size_t i = 0; i < fc.size(); ++i) {
    const double g = forecast_gap(f[i], x, up.radius);
    worst = std::min(worst, g);
    if (with_squeeze && f[i].moving && g < gd) {
      gd = g;
      ud = f[i].centre - x;
    } else if (with_squeeze && !f[i].moving && g < gs) {
      gs = g;
      us = f[i].centre - x;
    }
  }
  const bool squeezed = std::isfinite(gs) && std::isfinite(gd) && us.dot(ud) < 0;
  return std::make_pair(worst, squeezed ? 0.5 * (gs + gd - cp.squeeze_width) : INFINITY);
}

// The smallest clearance at x, roll-out step s (t = s x kRolloutDt): the
// obstacles (and the squeeze), then the sensed UAVs and targets at their
// sensed velocities, less kUnsureSpeed per second.
inline double nearest_gap(const ControlInput& in, const Forecasts& fc, const Vec2& x, int s, double t, bool squeeze_on,
                          const ControlParams& cp, const UavParams& up) {
  const auto [obstacles, squeeze] = obstacle_gaps(fc, s, x, squeeze_on, cp, up);
  double worst = std::min(obstacles, squeeze);
  for (const auto& n : in.uavs)
    worst = std::min(worst, (x - (n.position + n.velocity * t)).norm() - 2.0 * up.radius - kUnsureSpeed * t);
  for (const auto& n : in.targets)
    worst = std::min(worst, (x - (n.position + n.velocity * t)).norm() - 2.0 * up.radius - kUnsureSpeed * t);
  return worst;
}

// One roll-out branch: a UAV's pose along one turn time.
struct Branch {
  Vec2 x;
  double th;
  double th_done = NAN;  // the heading `dir` was computed for
  Vec2 dir{0, 0};
  double worst = INFINITY;
};

// Advances branch i of `br` one step of v, its heading already turned. The
// safety filter rolls out ~110 commands a tick (this is the agents' hottest
// code): cosine and sine again only when the heading changed, which gives
// the values of computing them every step (and from an earlier branch with
// the same heading).
template <std::size_t N>
inline void advance(std::array<Branch, N>& br, std::size_t i, double v, double dt, const UavParams& up,
                    const ArenaParams& arena) {
  Branch& b = br[i];
  if (!(b.th == b.th_done)) {
    std::size_t j = 0;
    while (j < i && !(br[j].th_done == b.th)) ++j;
    b.dir = j < i ? br[j].dir : Vec2(std::cos(b.th), std::sin(b.th));
    b.th_done = b.th;
  }
  b.x += v * dt * b.dir;
  // The world keeps every UAV inside the arena: one pressing into a wall
  // slides along it, and the roll-out must predict that slide.
  b.x = Vec2(std::clamp(b.x.x(), up.radius, arena.width - up.radius),
             std::clamp(b.x.y(), up.radius, arena.height - up.radius));
}

}  // namespace

bool squeeze_rated(const ControlInput& in, const Forecasts& fc, const ControlParams& cp, const UavParams& up) {
  return cp.squeeze_width > 0 && obstacle_gaps(fc, 0, in.position, true, cp, up).second >= cp.safety_margin;
}

// A constant turn of 1.5 s at full speed is most of a loop of radius R_min
// and comes back to where it started, so a UAV boxed in by a moving
// obstacle saw no way out and stayed until it was hit: hence the turn
// times (ours). Several turn times at once (the continuations of one
// command): their paths are the same until the first turn time, and a step
// whose position equals an earlier branch's (bit for bit) takes that
// branch's distances, so the result is, for each, exactly the plain
// roll-out's. `squeeze_on`: rate the squeeze (squeeze_rated).
//
// The arena walls are virtual (the world keeps every UAV inside and only
// counts the contact): they are no collision, so they are not ranked here
// (doing so froze UAVs in corners); the law's wall term and braking cap
// keep UAVs off them.
template <std::size_t N>
std::array<double, N> rollout_clearances(const ControlInput& in, const Forecasts& fc, double v, double omega,
                                         const ControlParams& cp, const UavParams& up, const ArenaParams& arena,
                                         const std::array<double, N>& turn_times, bool squeeze_on) {
  const double dt = kRolloutDt;
  const int steps = rollout_steps(cp);
  std::array<Branch, N> br;
  for (auto& b : br) {
    b.x = in.position;
    b.th = in.heading;
  }
  std::array<double, N> step_min{};
  for (int s = 1; s <= steps; ++s) {
    const double t = s * dt;
    for (std::size_t i = 0; i < N; ++i) {
      Branch& b = br[i];
      if (t <= turn_times[i] + 1e-9) b.th += omega * dt;
      advance(br, i, v, dt, up, arena);
      std::size_t same = i;
      for (std::size_t j = 0; j < i && same == i; ++j)
        if (br[j].x.x() == b.x.x() && br[j].x.y() == b.x.y()) same = j;
      step_min[i] = same < i ? step_min[same] : nearest_gap(in, fc, b.x, s, t, squeeze_on, cp, up);
      b.worst = std::min(b.worst, step_min[i]);
    }
  }
  std::array<double, N> out{};
  for (std::size_t i = 0; i < N; ++i) out[i] = br[i].worst;
  return out;
}

template std::array<double, 1> rollout_clearances<1>(const ControlInput&, const Forecasts&, double, double,
                                                     const ControlParams&, const UavParams&, const ArenaParams&,
                                                     const std::array<double, 1>&, bool);
template std::array<double, 3> rollout_clearances<3>(const ControlInput&, const Forecasts&, double, double,
                                                     const ControlParams&, const UavParams&, const ArenaParams&,
                                                     const std::array<double, 3>&, bool);

double rollout_clearance(const ControlInput& in, const Forecasts& fc, double v, double omega, const ControlParams& cp,
                         const UavParams& up, const ArenaParams& arena, bool squeeze_on) {
  return rollout_clearances<1>(in, fc, v, omega, cp, up, arena, {INFINITY}, squeeze_on)[0];
}

// Whether a unicycle at (p, th) can still turn round: how far the better of
// its two full turning circles (radius r_min, left or right) keeps from
// every static obstacle (the smallest surface gap, m; +inf without static
// obstacles or with r_min = 0). A UAV that stops nose-first in front of an
// obstacle with neither circle free can never move again (it cannot turn in
// place); the filter does not let a command lead into such a pose. Walls
// are virtual (the world keeps UAVs inside), so they do not count.
double turn_clearance(const ControlInput& in, const Vec2& p, double th, const UavParams& up) {
  if (up.r_min <= 0) return INFINITY;
  double best = -INFINITY;
  for (double side : {1.0, -1.0}) {
    const Vec2 centre = p + side * up.r_min * Vec2(-std::sin(th), std::cos(th));
    double worst = INFINITY;
    for (const auto& o : in.obstacles) {
      if (o.velocity.squaredNorm() > 0) continue;  // dynamic ones move on; the roll-out handles them
      worst = std::min(worst, (centre - o.position).norm() - up.r_min - o.radius - up.radius);
    }
    best = std::max(best, worst);
  }
  return best;
}

}  // namespace roundup::agent::detail
