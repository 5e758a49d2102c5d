// The safety layer's model of how the sensed dynamic obstacles move (ours):
// the world's own redraw rule, seen from a UAV sensing at a given tick.
#pragma once

#include <cstdint>

#include "roundup/agent/control_input.hpp"
#include "roundup/common/params.hpp"

namespace roundup::agent {

/// The obstacle motion a UAV sensing at `tick` may assume under `p`
/// (redraw_in infinite when the obstacles are never redrawn).
ObstacleMotion obstacle_motion(const Params& p, int64_t tick);

/// The surface gap the safety layer assumes at `x`, `t` seconds ahead, to
/// the dynamic obstacle `o` (the worst in.obstacle_motion allows): the
/// nearest position it can reach at its sensed velocity until the redraw,
/// less cp.velocity_unsure per second of that, then at any velocity of the
/// redraw box, reflected at the walls as the world reflects it. An obstacle
/// sensed with zero velocity is a static one: the plain gap.
double assumed_obstacle_gap(const ControlInput& in, const Vec2& x, const ObstacleView& o, double t,
                            const ControlParams& cp, const UavParams& up);

}  // namespace roundup::agent
