// Mission-UAV control law (DESIGN.md "Control"): slot attraction (8), swarm
// term (18), inter-UAV boundary-threshold forces (12)-(13), obstacle
// repulsion (14), wall repulsion, Chang's rotational field, Cao's
// safe-braking speed limit, and the unicycle conversion with
// |omega| <= v / R_min. Pure functions, no DDS. Forces are desired
// velocities in m/s (the paper's potential-field "forces" used as velocity
// commands, as in its simulations).
#pragma once

#include <vector>

#include "roundup/common/geometry.hpp"
#include "roundup/common/params.hpp"

namespace roundup::agent {

struct NeighbourView {
  int id = 0;
  Vec2 position{0, 0};
  Vec2 velocity{0, 0};
};

struct ObstacleView {
  Vec2 position{0, 0};  ///< centre, m
  Vec2 velocity{0, 0};  ///< m/s
  double radius = 0;    ///< m
};

/// The swarm term (18) needs the team of pursuers of the same cluster.
struct SwarmView {
  bool valid = false;
  Vec2 target{0, 0};    ///< x_f: the cluster's predicted centre
  Vec2 centroid{0, 0};  ///< x_s: centroid (17) of the pursuers assigned to it
  double d_min = 0;     ///< D_min^sf: closest assigned pursuer to the target, m
  double d_max = 0;     ///< D_max^sf: farthest assigned pursuer to the target, m
};

/// How the sensed dynamic obstacles may move over a roll-out
/// (control.obstacle_model; ours). The world redraws every dynamic
/// obstacle's velocity at the ticks that are multiples of the redraw
/// period, each component from U(v_lo, v_hi) (world.cpp): until the next
/// redraw an obstacle keeps the velocity it is sensed with, up to the
/// sensing error, and after it its velocity is anywhere in that box. Like
/// the world, the model reflects an obstacle at the walls of a
/// width x height arena (0 x 0: no walls modelled).
struct ObstacleMotion {
  /// s until the next redraw (0: this tick's step already uses the new
  /// velocity); < 0: unknown, the drift model (control.obstacle_unsure).
  double redraw_in = -1.0;
  double v_lo = 0.0;             ///< m/s, smallest redrawn velocity component
  double v_hi = 0.0;             ///< m/s, largest redrawn velocity component
  double width = 0.0;            ///< m, arena the obstacles bounce in (0: no walls)
  double height = 0.0;           ///< m
};

/// The obstacle motion a UAV sensing at `tick` may assume under `p`
/// (redraw_in < 0 for obstacle_model drift).
ObstacleMotion obstacle_motion(const Params& p, int64_t tick);

struct ControlInput {
  Vec2 position{0, 0};
  double heading = 0;      ///< rad
  double speed = 0;        ///< m/s
  bool has_goal = false;
  Vec2 goal{0, 0};         ///< slot position, m
  Vec2 goal_velocity{0, 0};///< m/s, how the slot moves (its cluster's velocity), fed forward
  bool goal_is_slot = false;///< the goal is a ring slot (not a search goal): slot tracking applies
  SwarmView swarm;
  std::vector<NeighbourView> uavs;     ///< sensed mission UAVs (not itself)
  std::vector<NeighbourView> targets;  ///< sensed target UAVs (kept clear of)
  std::vector<ObstacleView> obstacles; ///< sensed obstacles
  /// s, one control tick: the safety layer's one-step (reciprocal) rule
  /// checks where a command puts the UAV after this long (ours).
  double step_dt = 0.1;
  /// rad, standard deviation of the world's heading perturbation theta_dis
  /// of (2) (a property of the vehicle): the one-step rule holds for steps
  /// turned by up to kHeadingGuard of it either way (control.cpp).
  double heading_sigma = 0.0;
  /// A committed turn (TurnCommitment): +1 left, -1 right, 0 none. The
  /// safety layer then takes, of the safe moving commands turning this way,
  /// the sharpest turn (then the fastest); the law's own command only if it
  /// turns this way too.
  int turn_commit = 0;
  /// How the dynamic obstacles may move (default: drift).
  ObstacleMotion obstacle_motion;
};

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

struct UnicycleCommand {
  double v = 0;      ///< m/s
  double omega = 0;  ///< rad/s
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
Vec2 rotational_field(const Vec2& x, const Vec2& desired, const ObstacleView& o, double k_rot,
                      double d_max);

/// Virtual walls (Cao): repulsion of the form (14) from each arena wall
/// closer than `range`.
Vec2 wall_repulsion(const Vec2& x, const ArenaParams& arena, double k_wall, double range);

/// The surface gap the safety layer assumes at `x`, `t` seconds ahead, to
/// the dynamic obstacle `o` (the worst the motion model allows): drift, the
/// obstacle moved along its sensed velocity less cp.obstacle_unsure * t;
/// redraw (in.obstacle_motion.redraw_in >= 0), the nearest position it can
/// reach: its sensed velocity until the redraw, less cp.velocity_unsure per
/// second of that, then any velocity of the redraw box, reflected at the
/// walls as the world reflects it. An obstacle sensed with zero velocity is
/// a static one: the plain gap.
double assumed_obstacle_gap(const ControlInput& in, const Vec2& x, const ObstacleView& o, double t,
                            const ControlParams& cp, const UavParams& up);

/// Cao (35) / Vasarhelyi's braking curve D(r, a, p): the largest speed from
/// which the UAV can still stop within distance r.
double safe_braking_speed(double r, double a, double p);

/// Desired velocity -> (v, omega) with v <= v_cap and |omega| <= v / r_min.
UnicycleCommand to_unicycle(const Vec2& desired, double heading, double v_cap,
                            const UavParams& up, const ControlParams& cp);

/// Safety layer (ours; DESIGN.md "Control" asks for zero collisions, and a
/// unicycle with |omega| <= v / R_min cannot always turn away in time on
/// potential fields alone). Rolls `cmd` out over cp.safety_horizon with the
/// sensed obstacles, UAVs and targets moving at their sensed velocities; if
/// it keeps cp.safety_margin of clearance it is returned unchanged,
/// otherwise the safe command of a dynamic window (5 speeds x 9 turn rates)
/// closest to the desired velocity, or, if none is safe, the one with the
/// largest clearance. `changed` tells whether it overrode.
UnicycleCommand safety_filter(const ControlInput& in, const UnicycleCommand& cmd, const Vec2& desired,
                              const ControlParams& cp, const UavParams& up, const ArenaParams& arena,
                              bool* changed = nullptr);

/// Committed turn (ours). A unicycle cannot turn while it hovers
/// (|omega| <= v / R_min), and the safety layer hovers when every command
/// towards the law's desired direction would close in on an obstacle: with
/// that direction behind the UAV and the short way round blocked, the long
/// way round is safe but leads away from it at first, so it ranks below
/// hovering, tick after tick (seen as pursuers hovering for the rest of the
/// run next to a static obstacle, their target left with two). After
/// cp.turn_after s of hovering while the law wants to move (desired speed
/// above cp.hover_below) with the desired direction more than 60 deg off
/// the heading, it commits to the long way round until the heading is
/// within 60 deg of the desired direction, the law stops asking, or 8 s
/// have passed. A tick on which no safe command turns the committed way
/// (the safety layer hovered again) switches the side.
class TurnCommitment {
 public:
  /// Before the safety layer: the turn to commit to this tick (-1, 0, +1).
  /// `heading_error` is the desired direction minus the heading, wrapped
  /// to (-pi, pi]; `dt` the control tick, s.
  int before(double heading_error, double desired_speed, const ControlParams& cp, double dt);
  /// After it: the command the safety layer gave.
  void after(const UnicycleCommand& cmd, double desired_speed, const ControlParams& cp);
  int side() const { return side_; }

  static constexpr double kAligned = kPi / 3;  ///< rad: within this it is done
  static constexpr double kMaxTime = 8.0;      ///< s: a commitment lasts at most this long

 private:
  double hovered_ = 0.0;    ///< s hovering while the law wants to move
  double committed_ = 0.0;  ///< s into the current commitment
  double dt_ = 0.1;
  int side_ = 0;
};

/// Slot tracking (ours; `control.track_range`, `control.track_horizon`).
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
constexpr double kTrackVelocityWeight = 1.0;  ///< s: 1 m/s of mismatch weighs 1 m
constexpr double kTrackClearanceWeight = 4.0; ///< 1 m short of track_clearance weighs 4 m
SlotTrack track_slot(const ControlInput& in, double v_cap, const UavParams& up, const ControlParams& cp);
/// Whether slot tracking replaces the law's command: the goal is a ring
/// slot within `control.track_range` (> 0).
bool tracks_slot(const ControlInput& in, const ControlParams& cp);

/// The whole control law of one tick.
ControlTerms compute_terms(const ControlInput& in, const ControlParams& cp, const UavParams& up,
                           const ArenaParams& arena);
UnicycleCommand compute_command(const ControlInput& in, const ControlParams& cp,
                                const UavParams& up, const ArenaParams& arena);

}  // namespace roundup::agent
