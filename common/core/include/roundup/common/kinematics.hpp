// The unicycle motion model of (1)-(2), shared by the world, which moves
// every body by it, and a mission UAV's dead reckoning of itself between
// position fixes, which must move as the world does.
#pragma once

#include "roundup/common/geometry.hpp"
#include "roundup/common/params.hpp"

namespace roundup {

/// (1)-(2): integrate one unicycle over dt with perturbation theta_dis (rad).
/// Explicit Euler on the pre-step heading: position += v dt (cos, sin)(heading
/// + theta_dis), then heading += omega dt (wrapped to (-pi, pi]).
/// The caller saturates the command first (world::saturate_command; World::step does).
void integrate_unicycle(Vec2& position, double& heading, double v, double omega, double theta_dis, double dt);

/// Keeps the centre of a body of radius r inside the arena (a body pressing
/// into a wall slides along it); returns true if it had to.
bool clamp_into_arena(Vec2& pos, double r, const ArenaParams& a);

/// A moving obstacle's reflection at the walls, one axis: a centre c below
/// lo comes back as far above it, above hi as far below it, then it is
/// clamped to [lo, hi]. The world moves obstacles by it; the safety layer's
/// obstacle model folds its predictions by it.
double reflect_axis(double c, double lo, double hi);

}  // namespace roundup
