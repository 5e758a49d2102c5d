// Slot tracking (ours; docs/design.md "Control law"): near its ring slot a
// pursuer picks the unicycle command by where it leads, instead of
// converting the law's velocity.
#pragma once

#include "roundup/agent/control_input.hpp"
#include "roundup/common/geometry.hpp"
#include "roundup/common/params.hpp"

namespace roundup::agent {

/// Slot tracking (`control.track_range`, `control.track_horizon`).
/// Of the unicycle commands (v in 11 steps of v_max / 10 up to `v_cap`,
/// omega in 9 steps of +-v / R_min), each held for the horizon T or turned
/// for 0.5 s / 1 s and then straight, the one that minimises
///   J = |x(T) - (goal + goal_velocity T)| + kTrackVelocityWeight |v(T) - goal_velocity|
///       + kTrackClearanceWeight max(0, cp.track_clearance - c)
/// (where it ends against where the slot will be, how it then moves
/// against how the slot moves, and how close it comes to an obstacle: c is
/// the roll-out's smallest obstacle clearance, dynamic obstacles moving at
/// their sensed velocity; ties: the first in that order, so slower before
/// faster). `desired` is the mean velocity that reaches the slot's
/// predicted position in T (what the safety layer ranks other commands by).
struct SlotTrack {
  UnicycleCommand command;
  Vec2 desired{0, 0};
  double cost = 0;
};
constexpr double kTrackVelocityWeight = 1.0;   ///< s: 1 m/s of mismatch weighs 1 m
constexpr double kTrackClearanceWeight = 4.0;  ///< 1 m short of track_clearance weighs 4 m
SlotTrack track_slot(const ControlInput& in, double v_cap, const UavParams& up, const ControlParams& cp);
/// Whether slot tracking replaces the law's command: the goal is a ring
/// slot within `control.track_range` (> 0).
bool tracks_slot(const ControlInput& in, const ControlParams& cp);

}  // namespace roundup::agent
