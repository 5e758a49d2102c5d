// Mission-UAV control law (docs/design.md "Control law"): slot attraction
// (8), swarm term (18), inter-UAV boundary-threshold forces (12)-(13),
// obstacle repulsion (14), wall repulsion, Chang's rotational field, Cao's
// safe-braking speed limit, and the unicycle conversion with
// |omega| <= v / R_min. Pure functions, no DDS. Forces are desired
// velocities in m/s (the paper's potential-field "forces" used as velocity
// commands, as in its simulations).
#pragma once

#include "roundup/agent/control_input.hpp"
#include "roundup/common/geometry.hpp"
#include "roundup/common/params.hpp"

namespace roundup::agent {

/// Each term separately, for tests and for the explain output.
struct ControlTerms {
  Vec2 attraction{0, 0};
  Vec2 swarm{0, 0};
  Vec2 nearest{0, 0};
  Vec2 farthest{0, 0};
  Vec2 obstacle{0, 0};
  Vec2 rotation{0, 0};
  Vec2 wall{0, 0};
  Vec2 target_clearance{0, 0};
  Vec2 total{0, 0};
  double speed_cap = 0;  ///< m/s after safe braking
};

/// (8) F_att = -k_att (x - x_g).
Vec2 slot_attraction(const Vec2& x, const Vec2& goal, double k_att);

/// (18) swarm term, scaled by k_swarm.
Vec2 swarm_term(const SwarmView& s, const ControlParams& cp);

/// (12)/(13) boundary-threshold force on UAV at x from neighbour at xn with
/// gain mu: repulsion inside r1, zero in (r1, r2], attraction in (r2, r3],
/// zero beyond r3.
Vec2 neighbour_force(const Vec2& x, const Vec2& xn, double mu, double r1, double r2, double r3);

/// (14) repulsion from one obstacle; d is the distance to its surface.
/// Zero beyond d_max.
Vec2 obstacle_repulsion(const Vec2& x, const ObstacleView& o, double beta, double d_max);

/// Chang (27)-(30) rotational field around one obstacle, turning `desired`
/// around it on the side of the goal; zero beyond d_max.
Vec2 rotational_field(const Vec2& x, const Vec2& desired, const ObstacleView& o, double k_rot, double d_max);

/// Virtual walls (Cao): repulsion of the form (14) from each arena wall
/// closer than `range`.
Vec2 wall_repulsion(const Vec2& x, const ArenaParams& arena, double k_wall, double range);

/// Cao (35) / Vasarhelyi's braking curve D(r, a, p): the largest speed from
/// which the UAV can still stop within distance r.
double safe_braking_speed(double r, double a, double p);

/// Desired velocity -> (v, omega) with v <= v_cap and |omega| <= v / r_min.
UnicycleCommand to_unicycle(const Vec2& desired, double heading, double v_cap, const UavParams& up,
                            const ControlParams& cp);

/// The whole control law of one tick: every term, their sum and the
/// safe-braking cap.
ControlTerms compute_terms(const ControlInput& in, const ControlParams& cp, const UavParams& up,
                           const ArenaParams& arena);

}  // namespace roundup::agent
