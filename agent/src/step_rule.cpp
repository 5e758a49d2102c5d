// One-step reciprocal rule of the safety layer (ours; the paper has no
// such rule).
//
// The world applies every command of a tick at once, and every UAV
// (targets too) runs the same safety filter, each predicting the others
// from their sensed velocity of the previous tick: two UAVs that both see
// the other standing still may both start towards each other in the same
// tick (this is how pairs pinned at a wall collided). A unicycle can always
// stop at once (v = 0 is allowed), so we add a rule that holds whatever the
// other does as long as it follows the same rule: once the gap to a sensed
// UAV / target is below `keep`, the position after one tick must not be
// closer to its CURRENT sensed position than the UAV is now. Both obeying
// it, a pair can only lose the second-order s^2 / r of two tangential steps
// of length s. Static obstacles get the same rule with keep = safety_margin
// (they do not move, so standing still always obeys it), so a UAV already
// inside the margin never closes in further.
//
// `floor >= 0` relaxes the rule for sensed UAVs and targets: the gap may
// shrink, but not below `floor`. The filter uses it only when the strict
// rule leaves no moving command at all: two hovering unicycles a couple of
// metres apart, each with its nose slightly towards the other, can
// otherwise never move again (neither can turn without a step that closes
// in a little; seen as pairs hovering for the rest of the run, far from
// their slots). With every UAV obeying the relaxed rule against the others'
// current positions, a gap below `floor` can shrink by at most one step of
// the other per tick and then only grow. `static_floor >= 0` relaxes the
// rule for static obstacles the same way (the escape rule of the filter).
#include "step_rule.hpp"

#include <algorithm>
#include <cmath>

namespace roundup::agent::detail {
namespace {

// Where one step of speed v may put the UAV: along its heading, slid along
// the walls it may be clamped at (xs, checked against every neighbour), and
// also turned by the heading perturbation (xs_static, checked against the
// static obstacles).
struct StepPositions {
  Vec2 xs[4];
  Vec2 xs_static[6];
};

StepPositions step_positions(const ControlInput& in, double v, const ArenaParams& arena) {
  const double dt = in.step_dt;
  const Vec2 step = v * dt * Vec2(std::cos(in.heading), std::sin(in.heading));
  // The own position is known to ~1 m only, so near a wall we cannot tell
  // whether the world will clamp the step (a slide along the wall) or not:
  // the rule must hold for each. Near a corner it may clamp either component
  // alone, or both. A component is taken as possibly clamped when the wall
  // it goes into is closer than kWallSlop: 4 m, 4 sigma of the own-position
  // error, since a UAV hovering by a wall for seconds meets a 3-sigma error
  // (docs/design.md "Safety layer").
  constexpr double kWallSlop = 4.0;  // m
  const bool clamp_x =
      (in.position.x() < kWallSlop && step.x() < 0) || (in.position.x() > arena.width - kWallSlop && step.x() > 0);
  const bool clamp_y =
      (in.position.y() < kWallSlop && step.y() < 0) || (in.position.y() > arena.height - kWallSlop && step.y() > 0);
  const Vec2 slide(clamp_x ? 0.0 : step.x(), clamp_y ? 0.0 : step.y());
  const Vec2 slide_x = clamp_x && clamp_y ? Vec2(0.0, step.y()) : slide;  // only x clamped
  const Vec2 slide_y = clamp_x && clamp_y ? Vec2(step.x(), 0.0) : slide;  // only y clamped
  // The world turns this step by theta_dis ~ N(0, heading_sigma) of (2):
  // near a static obstacle the rule holds for the step turned by
  // kHeadingGuard sigma either way too (ours). A UAV could otherwise keep a
  // perceived gap of centimetres step after step while the perturbation
  // walks it into the obstacle; the rule should hold for the motion the
  // world will actually make.
  const double dth = kHeadingGuard * in.heading_sigma;
  const Vec2 turned_l = v * dt * Vec2(std::cos(in.heading + dth), std::sin(in.heading + dth));
  const Vec2 turned_r = v * dt * Vec2(std::cos(in.heading - dth), std::sin(in.heading - dth));
  return {{in.position + step, in.position + slide, in.position + slide_x, in.position + slide_y},
          {in.position + step, in.position + slide, in.position + turned_l, in.position + turned_r,
           in.position + slide_x, in.position + slide_y}};
}

}  // namespace

double step_slack(const ControlInput& in, double v, const ControlParams& cp, const UavParams& up,
                  const ArenaParams& arena, double floor, double static_floor) {
  const double dt = in.step_dt;
  const StepPositions sp = step_positions(in, v, arena);
  // keep: the safety margin plus one full-speed step (two steps kept
  // pursuers too far apart).
  const double keep = cp.safety_margin + up.v_max * dt;
  double worst = INFINITY;
  auto neighbour = [&](const NeighbourView& n) {
    const double gap0 = (in.position - n.position).norm() - 2.0 * up.radius;
    if (gap0 >= keep + up.v_max * dt) return;
    for (const Vec2& x : sp.xs) {
      const double gap1 = (x - n.position).norm() - 2.0 * up.radius;
      const double need = std::min(gap0, keep);
      worst = std::min(worst, gap1 - (floor >= 0.0 ? std::min(need, floor) : need));
    }
  };
  for (const auto& n : in.uavs) neighbour(n);
  for (const auto& n : in.targets) neighbour(n);
  for (const auto& o : in.obstacles) {
    // Static obstacles only: against a moving one, standing still may break
    // the rule, and the roll-out handles those (the rule on dynamic
    // obstacles too gave more obstacle hits).
    if (o.velocity.squaredNorm() > 0) continue;
    const double gap0 = (in.position - o.position).norm() - o.radius - up.radius;
    if (gap0 >= cp.safety_margin + up.v_max * dt) continue;
    for (const Vec2& x : sp.xs_static) {
      const double gap1 = (x - o.position).norm() - o.radius - up.radius;
      const double need = std::min(gap0, cp.safety_margin);
      worst = std::min(worst, gap1 - (static_floor >= 0.0 ? std::min(need, static_floor) : need));
    }
  }
  return worst;
}

}  // namespace roundup::agent::detail
