// Safety layer (ours; docs/design.md "Safety layer"): the mission asks for
// zero collisions, and a unicycle with |omega| <= v / R_min cannot always
// turn away in time on potential fields alone. Pure functions, no DDS.
#pragma once

#include "roundup/agent/control_input.hpp"
#include "roundup/common/geometry.hpp"
#include "roundup/common/params.hpp"

namespace roundup::agent {

/// Rolls `cmd` out over cp.safety_horizon with the sensed obstacles (as the
/// obstacle model lets them move), UAVs and targets; if it obeys the
/// one-step rule and keeps cp.safety_margin of clearance it is returned
/// unchanged, otherwise the safe command of a dynamic window (5 speeds x 9
/// turn rates) closest to the desired velocity, in tiers: the full margin,
/// a quarter of it, the largest clearance. `changed` tells whether it
/// overrode.
UnicycleCommand safety_filter(const ControlInput& in, const UnicycleCommand& cmd, const Vec2& desired,
                              const ControlParams& cp, const UavParams& up, const ArenaParams& arena,
                              bool* changed = nullptr);

}  // namespace roundup::agent
