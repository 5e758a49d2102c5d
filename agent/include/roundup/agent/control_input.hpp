// What the mission-UAV control law, slot tracking and the safety layer see
// of one tick: the UAV's own state, its goal, and the sensed UAVs, targets
// and obstacles. Plain data, no DDS.
#pragma once

#include <limits>
#include <vector>

#include "roundup/common/geometry.hpp"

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

/// How the sensed dynamic obstacles may move over a roll-out (ours). The
/// world redraws every dynamic obstacle's velocity at the ticks that are
/// multiples of the redraw period, each component from U(v_lo, v_hi)
/// (world.cpp): until the next redraw an obstacle keeps the velocity it is
/// sensed with, up to the sensing error, and after it its velocity is
/// anywhere in that box. Like the world, the model reflects an obstacle at
/// the walls of a width x height arena (0 x 0: no walls modelled).
struct ObstacleMotion {
  /// s until the next redraw (0: this tick's step already uses the new
  /// velocity; infinity: never, the sensed velocity holds throughout).
  double redraw_in = std::numeric_limits<double>::infinity();
  double v_lo = 0.0;    ///< m/s, smallest redrawn velocity component
  double v_hi = 0.0;    ///< m/s, largest redrawn velocity component
  double width = 0.0;   ///< m, arena the obstacles bounce in (0: no walls)
  double height = 0.0;  ///< m
};

struct ControlInput {
  Vec2 position{0, 0};
  double heading = 0;  ///< rad
  double speed = 0;    ///< m/s
  bool has_goal = false;
  Vec2 goal{0, 0};            ///< slot position, m
  Vec2 goal_velocity{0, 0};   ///< m/s, how the slot moves (its cluster's velocity), fed forward
  bool goal_is_slot = false;  ///< the goal is a ring slot (not a search goal): slot tracking applies
  SwarmView swarm;
  std::vector<NeighbourView> uavs;      ///< sensed mission UAVs (not itself)
  std::vector<NeighbourView> targets;   ///< sensed target UAVs (kept clear of)
  std::vector<ObstacleView> obstacles;  ///< sensed obstacles
  /// s, one control tick: the safety layer's one-step (reciprocal) rule
  /// checks where a command puts the UAV after this long (ours).
  double step_dt = 0.1;
  /// rad, standard deviation of the world's heading perturbation theta_dis
  /// of (2) (a property of the vehicle): the one-step rule holds for steps
  /// turned by up to kHeadingGuard of it either way (step_rule.cpp).
  double heading_sigma = 0.0;
  /// A committed turn (TurnCommitment): +1 left, -1 right, 0 none. The
  /// safety layer then takes, of the safe moving commands turning this way,
  /// the sharpest turn (then the fastest); the law's own command only if it
  /// turns this way too.
  int turn_commit = 0;
  /// How the dynamic obstacles may move (default: never redrawn, no walls).
  ObstacleMotion obstacle_motion;
};

struct UnicycleCommand {
  double v = 0;      ///< m/s
  double omega = 0;  ///< rad/s
};

}  // namespace roundup::agent
