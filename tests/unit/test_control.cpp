// Unit tests of the mission-UAV control law (agent/control.hpp): every term
// against hand-computed values (arithmetic in the comments), the limits of
// the unicycle conversion, and two small closed loops.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "roundup/agent/control.hpp"
#include "roundup/common/rng.hpp"
#include "roundup/world/world.hpp"

namespace roundup::agent {
namespace {

constexpr double kEps = 1e-9;

void expect_vec(const Vec2& got, double x, double y, double tol = 1e-9) {
  EXPECT_NEAR(got.x(), x, tol) << "got (" << got.x() << ", " << got.y() << ")";
  EXPECT_NEAR(got.y(), y, tol) << "got (" << got.x() << ", " << got.y() << ")";
}

ObstacleView obstacle(double x, double y, double r) {
  ObstacleView o;
  o.position = Vec2(x, y);
  o.radius = r;
  return o;
}

// ---------------------------------------------------------------- (8)

TEST(SlotAttraction, HandValues) {
  // -1 * ((1, 2) - (4, -2)) = -(-3, 4) = (3, -4)
  expect_vec(slot_attraction(Vec2(1, 2), Vec2(4, -2), 1.0), 3.0, -4.0);
  // -0.5 * ((10, 0) - (0, 0)) = (-5, 0)
  expect_vec(slot_attraction(Vec2(10, 0), Vec2(0, 0), 0.5), -5.0, 0.0);
  expect_vec(slot_attraction(Vec2(7, 7), Vec2(7, 7), 1.0), 0.0, 0.0);
}

// ---------------------------------------------------------------- (12)/(13)

TEST(NeighbourForce, RepulsionRegionR1) {
  const Vec2 x(0, 0);
  // neighbour (3,0), mu 0.6, R1 4: 0.6 * (3,0) * (3-4)/3 = (-0.6, 0)
  expect_vec(neighbour_force(x, Vec2(3, 0), 0.6, 4, 10, 40), -0.6, 0.0);
  // neighbour (0,2): 0.6 * (0,2) * (2-4)/2 = (0, -1.2)
  expect_vec(neighbour_force(x, Vec2(0, 2), 0.6, 4, 10, 40), 0.0, -1.2);
  // farthest gain mu2 0.05, neighbour (-1,0): 0.05 * (-1,0) * (1-4)/1 = (0.15, 0)
  expect_vec(neighbour_force(x, Vec2(-1, 0), 0.05, 4, 10, 40), 0.15, 0.0);
}

TEST(NeighbourForce, BoundariesAndEquilibrium) {
  const Vec2 x(0, 0);
  // r = R1 = 4: (4-4) = 0, continuous with the equilibrium region
  expect_vec(neighbour_force(x, Vec2(4, 0), 0.6, 4, 10, 40), 0.0, 0.0);
  // r = 5 ((3,4)) and r = 7: equilibrium region R1 < r <= R2 -> 0
  expect_vec(neighbour_force(x, Vec2(3, 4), 0.6, 4, 10, 40), 0.0, 0.0);
  expect_vec(neighbour_force(x, Vec2(0, -7), 0.6, 4, 10, 40), 0.0, 0.0);
  // r = R2 = 10 ((6,8)): still equilibrium
  expect_vec(neighbour_force(x, Vec2(6, 8), 0.6, 4, 10, 40), 0.0, 0.0);
  // r = 0: no direction
  expect_vec(neighbour_force(x, x, 0.6, 4, 10, 40), 0.0, 0.0);
}

TEST(NeighbourForce, AttractionRegionR3) {
  const Vec2 x(0, 0);
  // r = 10.5: 0.6 * 10.5 * (10.5-10)/10.5 = 0.3 along +x
  expect_vec(neighbour_force(x, Vec2(10.5, 0), 0.6, 4, 10, 40), 0.3, 0.0);
  // (12,16), r = 20: 0.6 * (12,16) * (20-10)/20 = (3.6, 4.8)
  expect_vec(neighbour_force(x, Vec2(12, 16), 0.6, 4, 10, 40), 3.6, 4.8);
  // r = R3 = 40: 0.6 * 40 * 30/40 = 18 (last point of the region)
  expect_vec(neighbour_force(x, Vec2(40, 0), 0.6, 4, 10, 40), 18.0, 0.0);
  // r > R3: zero
  expect_vec(neighbour_force(x, Vec2(40.01, 0), 0.6, 4, 10, 40), 0.0, 0.0);
  expect_vec(neighbour_force(x, Vec2(0, 100), 0.6, 4, 10, 40), 0.0, 0.0);
  // translation invariance: x = (5,5), neighbour (5,25): (0, 0.6*20*10/20) = (0, 6)
  expect_vec(neighbour_force(Vec2(5, 5), Vec2(5, 25), 0.6, 4, 10, 40), 0.0, 6.0);
}

// ---------------------------------------------------------------- (14)

TEST(ObstacleRepulsion, HandValueAtFiveMetres) {
  // centre (15,0), radius 10, x = (0,0): d = 15 - 10 = 5, u = (-1, 0)
  // 60 * (20 - 5)^2 / 5^3 = 60 * 225 / 125 = 108
  expect_vec(obstacle_repulsion(Vec2(0, 0), obstacle(15, 0, 10), 60, 20), -108.0, 0.0);
  // centre (0,0), radius 10, x = (9,12): |x| = 15, d = 5, u = (0.6, 0.8)
  // 108 * (0.6, 0.8) = (64.8, 86.4)
  expect_vec(obstacle_repulsion(Vec2(9, 12), obstacle(0, 0, 10), 60, 20), 64.8, 86.4);
  // d = 19: 60 * 1^2 / 19^3 = 60 / 6859
  expect_vec(obstacle_repulsion(Vec2(0, 0), obstacle(29, 0, 10), 60, 20), -60.0 / 6859.0, 0.0);
}

TEST(ObstacleRepulsion, ZeroAtAndBeyondDmax) {
  // d = 20 = D_max and d = 25
  expect_vec(obstacle_repulsion(Vec2(0, 0), obstacle(30, 0, 10), 60, 20), 0.0, 0.0);
  expect_vec(obstacle_repulsion(Vec2(0, 0), obstacle(35, 0, 10), 60, 20), 0.0, 0.0);
}

TEST(ObstacleRepulsion, FiniteAndCappedInside) {
  // x inside the obstacle: d floored at 1e-3 -> capped at 1e3, pushing out (-x)
  const Vec2 f = obstacle_repulsion(Vec2(14, 0), obstacle(15, 0, 10), 60, 20);
  ASSERT_TRUE(finite(f));
  expect_vec(f, -1e3, 0.0, 1e-6);
  // at the centre: still finite
  EXPECT_TRUE(finite(obstacle_repulsion(Vec2(15, 0), obstacle(15, 0, 10), 60, 20)));
  // monotone: closer is stronger
  const double f2 = obstacle_repulsion(Vec2(0, 0), obstacle(12, 0, 10), 60, 20).norm();
  const double f5 = obstacle_repulsion(Vec2(0, 0), obstacle(15, 0, 10), 60, 20).norm();
  const double f10 = obstacle_repulsion(Vec2(0, 0), obstacle(20, 0, 10), 60, 20).norm();
  EXPECT_GT(f2, f5);
  EXPECT_GT(f5, f10);
}

// ---------------------------------------------------------------- walls

TEST(WallRepulsion, HandValues) {
  ArenaParams arena;  // 200 x 200
  // centre: nothing
  expect_vec(wall_repulsion(Vec2(100, 100), arena, 40, 5), 0.0, 0.0);
  // 1 m from the west wall: 40 * (5-1)^2 / 1^3 = 640, inward (+x)
  expect_vec(wall_repulsion(Vec2(1, 100), arena, 40, 5), 640.0, 0.0);
  // (198,197): east d = 2 -> 40*9/8 = 45 (-x); north d = 3 -> 40*4/27 (-y)
  expect_vec(wall_repulsion(Vec2(198, 197), arena, 40, 5), -45.0, -160.0 / 27.0);
  // 2 m from the south wall: 40 * 9 / 8 = 45 (+y)
  expect_vec(wall_repulsion(Vec2(100, 2), arena, 40, 5), 0.0, 45.0);
  // exactly at the range: zero
  expect_vec(wall_repulsion(Vec2(5, 100), arena, 40, 5), 0.0, 0.0);
  // outside the arena: floored distance -> the capped push back in
  expect_vec(wall_repulsion(Vec2(-1, 100), arena, 40, 5), 1e3, 0.0, 1e-6);
}

// ---------------------------------------------------------------- Cao (35)

TEST(SafeBraking, ThreePiecesAndContinuity) {
  const double a = 6.0, p = 1.5;  // a / p^2 = 2.666..., a / p = 4
  EXPECT_DOUBLE_EQ(safe_braking_speed(-1.0, a, p), 0.0);
  EXPECT_DOUBLE_EQ(safe_braking_speed(0.0, a, p), 0.0);
  // linear piece r p: 1 * 1.5, 2 * 1.5
  EXPECT_NEAR(safe_braking_speed(1.0, a, p), 1.5, kEps);
  EXPECT_NEAR(safe_braking_speed(2.0, a, p), 3.0, kEps);
  // sqrt piece: sqrt(2*6*8 - 36/2.25) = sqrt(96 - 16) = sqrt(80)
  EXPECT_NEAR(safe_braking_speed(8.0, a, p), std::sqrt(80.0), kEps);
  // sqrt(2*6*10 - 16) = sqrt(104)
  EXPECT_NEAR(safe_braking_speed(10.0, a, p), std::sqrt(104.0), kEps);
  // continuity at r = a / p^2: both pieces give a / p = 4
  const double r0 = a / (p * p);
  EXPECT_NEAR(safe_braking_speed(r0 - 1e-9, a, p), 4.0, 1e-6);
  EXPECT_NEAR(safe_braking_speed(r0 + 1e-9, a, p), 4.0, 1e-6);
  EXPECT_NEAR(safe_braking_speed(r0, a, p), 4.0, 1e-9);
  // monotone non-decreasing
  double prev = 0.0;
  for (double r = 0.0; r < 50.0; r += 0.05) {
    const double v = safe_braking_speed(r, a, p);
    EXPECT_GE(v, prev - 1e-12);
    prev = v;
  }
}

// ---------------------------------------------------------------- Chang

TEST(RotationalField, GoalOnTheLeftTurnsCounterclockwise) {
  // x = (0,0), obstacle centre (15,0), radius 10: d = 5, D_max = 20.
  // desired (3,4): |desired| = 5, cross((15,0),(3,4)) = 60 >= 0 -> left
  // tangent (0,1); magnitude 0.8 * 5 * (20-5)/20 = 3 -> (0, 3)
  const Vec2 desired(3, 4);
  const Vec2 f = rotational_field(Vec2(0, 0), desired, obstacle(15, 0, 10), 0.8, 20);
  expect_vec(f, 0.0, 3.0);
  // adding it turns the desired direction counterclockwise
  const Vec2 sum = desired + f;
  EXPECT_GT(std::atan2(sum.y(), sum.x()), std::atan2(desired.y(), desired.x()));
  // perpendicular to the line of sight
  EXPECT_NEAR(f.dot(Vec2(15, 0)), 0.0, kEps);
}

TEST(RotationalField, GoalOnTheRightTurnsClockwise) {
  // desired (3,-4): cross = 15*(-4) = -60 < 0 -> (0, -3)
  const Vec2 f = rotational_field(Vec2(0, 0), Vec2(3, -4), obstacle(15, 0, 10), 0.8, 20);
  expect_vec(f, 0.0, -3.0);
}

TEST(RotationalField, HeadOnPicksLeftDeterministically) {
  // desired (5,0) exactly at the centre: cross = 0 -> left, 0.8*5*15/20 = 3
  expect_vec(rotational_field(Vec2(0, 0), Vec2(5, 0), obstacle(15, 0, 10), 0.8, 20), 0.0, 3.0);
}

TEST(RotationalField, ZeroWhenMovingAwayOrOutOfRange) {
  const ObstacleView o = obstacle(15, 0, 10);
  expect_vec(rotational_field(Vec2(0, 0), Vec2(-1, 0), o, 0.8, 20), 0.0, 0.0);  // away
  expect_vec(rotational_field(Vec2(0, 0), Vec2(0, 1), o, 0.8, 20), 0.0, 0.0);   // tangent
  expect_vec(rotational_field(Vec2(0, 0), Vec2(0, 0), o, 0.8, 20), 0.0, 0.0);   // no desire
  // d = 30 >= D_max
  expect_vec(rotational_field(Vec2(0, 0), Vec2(1, 0), obstacle(40, 0, 10), 0.8, 20), 0.0, 0.0);
}

// ---------------------------------------------------------------- (18)

TEST(SwarmTerm, HandValues) {
  ControlParams cp;  // w1 = w2 = w3 = 1, k_swarm = 0.02
  SwarmView s;
  s.valid = true;
  s.target = Vec2(50, 0);
  s.centroid = Vec2(10, 0);
  s.d_min = 30;
  s.d_max = 50;
  // d_sf = 40: (40-30) + (50-40) + 40 = 60; 0.02 * 60 = 1.2 along +x
  expect_vec(swarm_term(s, cp), 1.2, 0.0);
  // w1 = 2, w2 = 0.5: 2*10 + 0.5*10 + 40 = 65 -> 1.3
  ControlParams cw = cp;
  cw.w1 = 2.0;
  cw.w2 = 0.5;
  expect_vec(swarm_term(s, cw), 1.3, 0.0);
  // diagonal: target (30,40), centroid (0,0), d_sf = 50, D_min 45, D_max 60:
  // 5 + 10 + 50 = 65, * 0.02 = 1.3, * (0.6, 0.8) = (0.78, 1.04)
  s.target = Vec2(30, 40);
  s.centroid = Vec2(0, 0);
  s.d_min = 45;
  s.d_max = 60;
  expect_vec(swarm_term(s, cp), 0.78, 1.04);
}

TEST(SwarmTerm, ZeroWhenInvalidOrCoincident) {
  ControlParams cp;
  SwarmView s;
  s.valid = false;
  s.target = Vec2(50, 0);
  s.d_max = 10;
  expect_vec(swarm_term(s, cp), 0.0, 0.0);
  s.valid = true;
  s.centroid = s.target;
  expect_vec(swarm_term(s, cp), 0.0, 0.0);
}

// ---------------------------------------------------------------- unicycle

TEST(ToUnicycle, HandValues) {
  UavParams up;      // v_max 10, r_min 5
  ControlParams cp;  // k_heading 3, v_turn_min 6
  // straight ahead: v = 10, omega = 0
  UnicycleCommand c = to_unicycle(Vec2(10, 0), 0.0, 10.0, up, cp);
  EXPECT_NEAR(c.v, 10.0, kEps);
  EXPECT_NEAR(c.omega, 0.0, kEps);
  // goal on the left (90 deg): v = max(10 cos 90, min(10, 6)) = 6,
  // omega = clamp(3 * pi/2, +-6/5) = +1.2 (counterclockwise)
  c = to_unicycle(Vec2(0, 10), 0.0, 10.0, up, cp);
  EXPECT_NEAR(c.v, 6.0, kEps);
  EXPECT_NEAR(c.omega, 1.2, kEps);
  // on the right: omega = -1.2
  c = to_unicycle(Vec2(0, -10), 0.0, 10.0, up, cp);
  EXPECT_NEAR(c.v, 6.0, kEps);
  EXPECT_NEAR(c.omega, -1.2, kEps);
  // a request slower than v_turn_min: |desired| 3 on the left,
  // v = max(0, min(3, 6)) = 3, omega = clamp(3 * pi/2, +-3/5) = +0.6
  c = to_unicycle(Vec2(0, 3), 0.0, 10.0, up, cp);
  EXPECT_NEAR(c.v, 3.0, kEps);
  EXPECT_NEAR(c.omega, 0.6, kEps);
  // small error 0.1 rad, |desired| 8: v = max(8 cos 0.1, min(8, 6)) =
  // 8 cos 0.1, omega = 3 * 0.1 = 0.3 (< v / 5 = 1.59, not clamped)
  c = to_unicycle(8.0 * Vec2(std::cos(0.1), std::sin(0.1)), 0.0, 10.0, up, cp);
  EXPECT_NEAR(c.v, 8.0 * std::cos(0.1), kEps);
  EXPECT_NEAR(c.omega, 0.3, kEps);
  // |desired| 5 is below v_turn_min: v = max(5 cos 0.1, min(5, 6)) = 5
  c = to_unicycle(5.0 * Vec2(std::cos(0.1), std::sin(0.1)), 0.0, 10.0, up, cp);
  EXPECT_NEAR(c.v, 5.0, kEps);
  // the cap: |desired| 10, v_cap 1 -> v = 1
  c = to_unicycle(Vec2(10, 0), 0.0, 1.0, up, cp);
  EXPECT_NEAR(c.v, 1.0, kEps);
  // |desired| above v_max: v = v_max
  c = to_unicycle(Vec2(50, 0), 0.0, 100.0, up, cp);
  EXPECT_NEAR(c.v, 10.0, kEps);
  // the heading wraps: heading 3.0, desired at -3.0 rad -> e = 2pi - 6 = 0.283
  c = to_unicycle(Vec2(std::cos(-3.0), std::sin(-3.0)), 3.0, 10.0, up, cp);
  EXPECT_GT(c.omega, 0.0);
  // no desire: stop
  c = to_unicycle(Vec2(0, 0), 1.0, 10.0, up, cp);
  EXPECT_EQ(c.v, 0.0);
  EXPECT_EQ(c.omega, 0.0);
  // zero cap: stop (and therefore no turn)
  c = to_unicycle(Vec2(5, 5), 1.0, 0.0, up, cp);
  EXPECT_EQ(c.v, 0.0);
  EXPECT_EQ(c.omega, 0.0);
}

TEST(ToUnicycle, LimitsHoldOverRandomSweep) {
  UavParams up;
  ControlParams cp;
  Rng rng(42, 7);
  for (int i = 0; i < 20000; ++i) {
    const Vec2 desired(rng.uniform(-30, 30), rng.uniform(-30, 30));
    const double heading = rng.uniform(-10, 10);
    const double v_cap = rng.uniform(0, 15);
    const UnicycleCommand c = to_unicycle(desired, heading, v_cap, up, cp);
    ASSERT_GE(c.v, 0.0);
    ASSERT_LE(c.v, v_cap + 1e-12);
    ASSERT_LE(c.v, up.v_max + 1e-12);
    ASSERT_LE(std::abs(c.omega), c.v / up.r_min + 1e-12);
    // turns the right way: the sign of omega follows the heading error
    const double e = wrap_angle(std::atan2(desired.y(), desired.x()) - heading);
    if (std::abs(e) > 1e-6 && c.v > 0.0) {
      ASSERT_EQ(c.omega > 0.0, e > 0.0) << "e = " << e;
    }
  }
}

// ---------------------------------------------------------------- slot tracking

ControlInput slot_input(double gx, double gy, double ux, double uy) {
  ControlInput in;
  in.position = Vec2(50, 50);
  in.heading = 0.0;
  in.has_goal = true;
  in.goal_is_slot = true;
  in.goal = Vec2(gx, gy);
  in.goal_velocity = Vec2(ux, uy);
  return in;
}

TEST(TrackSlot, HandValuesForAStillSlotAhead) {
  // Slot 10 m straight ahead, still, T = 2 s. Straight at v ends at 2v m:
  // J(v) = |2v - 10| + v, 10 - v below 5 m/s and 3v - 10 above, so the
  // minimum is v = 5 m/s with J = 5 (any turn ends off the line, farther).
  const ControlInput in = slot_input(60, 50, 0, 0);
  ControlParams cp;
  cp.track_horizon = 2.0;
  const SlotTrack t = track_slot(in, 10.0, UavParams{}, cp);
  EXPECT_NEAR(t.command.v, 5.0, kEps);
  EXPECT_NEAR(t.command.omega, 0.0, kEps);
  EXPECT_NEAR(t.cost, 5.0, 1e-9);
  expect_vec(t.desired, 5.0, 0.0);
  // The speed cap (safe braking) bounds it: J(v) = 10 - v up to the cap.
  EXPECT_NEAR(track_slot(in, 3.0, UavParams{}, cp).command.v, 3.0, kEps);
}

TEST(TrackSlot, KeepsTrackClearanceFromAnObstacleBesideTheWay) {
  // The still slot 10 m ahead as above, with a static obstacle (radius 2 m)
  // 4 m to the right of it. Straight at 5 m/s ends 4 - 2 - 1 = 1 m from it:
  // J = 5 + 4 x (4 - 1) = 17. Hovering, 7.77 m from it, costs 10 and no
  // penalty, so the best costs at most 10 and is not the straight one; it
  // does not turn towards the obstacle. With track_clearance 0 the obstacle
  // does not count: v = 5 m/s straight, J = 5.
  ControlInput in = slot_input(60, 50, 0, 0);
  in.obstacles.push_back(ObstacleView{Vec2(60, 46), Vec2(0, 0), 2.0});
  ControlParams cp;
  cp.track_horizon = 2.0;
  cp.track_clearance = 4.0;
  const SlotTrack t = track_slot(in, 10.0, UavParams{}, cp);
  EXPECT_LE(t.cost, 10.0 + 1e-9);
  EXPECT_GE(t.command.omega, 0.0);
  EXPECT_FALSE(std::abs(t.command.v - 5.0) < kEps && std::abs(t.command.omega) < kEps);
  cp.track_clearance = 0.0;
  const SlotTrack off = track_slot(in, 10.0, UavParams{}, cp);
  EXPECT_NEAR(off.command.v, 5.0, kEps);
  EXPECT_NEAR(off.command.omega, 0.0, kEps);
  EXPECT_NEAR(off.cost, 5.0, 1e-9);
}

TEST(TrackSlot, WaitsForASlotComingFromBehind) {
  // 6 m ahead of its slot, which comes along the heading at 3 m/s: it is
  // where the UAV is in 2 s. Hovering: J = 0 + |0 - 3| = 3; straight at
  // 1 m/s: 2 + 2 = 4; every turn ends farther off. The law (k_att 1 plus
  // the feed-forward: -6 + 3 = -3 m/s, behind) loops round instead.
  const ControlInput in = slot_input(44, 50, 3, 0);
  const ControlParams cp;
  const UavParams up;
  const SlotTrack t = track_slot(in, up.v_max, up, cp);
  EXPECT_EQ(t.command.v, 0.0);
  EXPECT_EQ(t.command.omega, 0.0);
  EXPECT_NEAR(t.cost, 3.0, 1e-9);
  const UnicycleCommand law = to_unicycle(Vec2(-3, 0), in.heading, up.v_max, up, cp);
  EXPECT_GT(law.v, 0.0);
  EXPECT_GT(std::abs(law.omega), 0.0);
}

TEST(TrackSlot, TurnsTheWayThatEndsBesideAMovingSlot) {
  // Slot 8 m to the left, moving left (+y) at 4 m/s: the best command turns
  // left (omega > 0), and ends nearer the slot's place in 2 s, (50, 66),
  // than going straight on or hovering do.
  const ControlInput in = slot_input(50, 58, 0, 4);
  const ControlParams cp;
  const UavParams up;
  const SlotTrack t = track_slot(in, up.v_max, up, cp);
  EXPECT_GT(t.command.omega, 0.0);
  EXPECT_GT(t.command.v, 0.0);
  // Hovering: |(50,50) - (50,66)| + 4 = 20; its cost must be well below.
  EXPECT_LT(t.cost, 10.0);
}

TEST(TrackSlot, AppliesOnlyToARingSlotWithinRange) {
  ControlParams cp;  // track_range 20 m
  ControlInput in = slot_input(60, 50, 0, 0);
  EXPECT_TRUE(tracks_slot(in, cp));
  in.goal = Vec2(70, 50);  // 20 m: not within
  EXPECT_FALSE(tracks_slot(in, cp));
  in.goal = Vec2(60, 50);
  in.goal_is_slot = false;  // a search goal
  EXPECT_FALSE(tracks_slot(in, cp));
  in.goal_is_slot = true;
  in.has_goal = false;
  EXPECT_FALSE(tracks_slot(in, cp));
  in.has_goal = true;
  cp.track_range = 0.0;  // off
  EXPECT_FALSE(tracks_slot(in, cp));
}

// ---------------------------------------------------------------- compute_terms

TEST(ComputeTerms, RotationalFieldFollowsTheRepulsionNearAnObstacle) {
  // A UAV 2 m from the surface of an obstacle that lies between it and its
  // goal: (14) is much larger than the attraction, so (27)'s |f_desire|
  // scaling is replaced by k_rot_rep |f_rep| (ours); k_rot_rep = 0 gives
  // Chang's field. The goal is slightly to the left of the line of sight, so
  // the field is the line of sight rotated +90 deg: (0, 1).
  ControlParams cp;
  UavParams up;
  ArenaParams arena;
  ControlInput in;
  in.position = Vec2(100, 100);
  in.has_goal = true;
  in.goal = Vec2(130, 101);
  in.obstacles = {ObstacleView{Vec2(112, 100), Vec2(0, 0), 10.0}};
  const ControlTerms t = compute_terms(in, cp, up, arena);
  const double d = 2.0;  // surface distance
  const double rep = obstacle_repulsion(in.position, in.obstacles[0], cp.beta, up.d_max).norm();
  ASSERT_GT(cp.k_rot_rep * rep, t.attraction.norm());
  const double fade = (up.d_max - d) / up.d_max;
  expect_vec(t.rotation, 0.0, cp.k_rot * cp.k_rot_rep * rep * fade);
  cp.k_rot_rep = 0.0;
  const ControlTerms chang = compute_terms(in, cp, up, arena);
  expect_vec(chang.rotation, 0.0, cp.k_rot * (t.attraction + t.swarm).norm() * fade);
}

TEST(ComputeTerms, HandCombination) {
  ControlParams cp;  // the hand values below use mu1 = 0.6, mu2 = 0.05
  cp.mu1 = 0.6;
  cp.mu2 = 0.05;
  UavParams up;
  ArenaParams arena;
  ControlInput in;
  in.position = Vec2(100, 100);
  in.has_goal = true;
  in.goal = Vec2(110, 100);  // attraction -1 * (-10, 0) = (10, 0)
  NeighbourView n1, n2, n3;
  n1.id = 2;
  n1.position = Vec2(103, 100);  // nearest, r = 3: 0.6*(3,0)*(-1/3) = (-0.6, 0)
  n2.id = 3;
  n2.position = Vec2(100, 120);  // farthest, r = 20: 0.05*(0,20)*(10/20) = (0, 0.5)
  n3.id = 4;
  n3.position = Vec2(100, 93);  // r = 7, neither nearest nor farthest
  in.uavs = {n3, n2, n1};
  NeighbourView tg;
  tg.id = 101;
  tg.position = Vec2(100, 102);  // r = 2 < R1: 0.6*(0,2)*(2-4)/2 = (0, -1.2)
  in.targets = {tg};

  const ControlTerms t = compute_terms(in, cp, up, arena);
  expect_vec(t.attraction, 10.0, 0.0);
  expect_vec(t.swarm, 0.0, 0.0);
  expect_vec(t.nearest, -0.6, 0.0);
  expect_vec(t.farthest, 0.0, 0.5);
  expect_vec(t.obstacle, 0.0, 0.0);
  expect_vec(t.rotation, 0.0, 0.0);
  expect_vec(t.wall, 0.0, 0.0);
  expect_vec(t.target_clearance, 0.0, -1.2);
  // (10 - 0.6, 0.5 - 1.2)
  expect_vec(t.total, 9.4, -0.7);
  // braking for the neighbour dead ahead (heading 0): free distance
  // 3 - 2 * 1 (radii) - 1 (margin) = 0 -> D(0) = 0, so the cap is 0
  EXPECT_NEAR(t.speed_cap, 0.0, kEps);
  // with the UAV facing away from it, nothing to brake for (walls 98 m away)
  in.heading = kPi;
  EXPECT_NEAR(compute_terms(in, cp, up, arena).speed_cap, 10.0, kEps);
}

TEST(ComputeTerms, SingleNeighbourIsNearestOnly) {
  ControlParams cp;  // the hand values below use mu1 = 0.6, mu2 = 0.05
  cp.mu1 = 0.6;
  cp.mu2 = 0.05;
  UavParams up;
  ArenaParams arena;
  ControlInput in;
  in.position = Vec2(100, 100);
  NeighbourView n;
  n.position = Vec2(120, 100);  // r = 20: 0.6 * 20 * 10/20 = 6
  in.uavs = {n};
  const ControlTerms t = compute_terms(in, cp, up, arena);
  expect_vec(t.nearest, 6.0, 0.0);
  expect_vec(t.farthest, 0.0, 0.0);
  expect_vec(t.total, 6.0, 0.0);
}

TEST(ComputeTerms, BrakingTowardsAnObstacle) {
  ControlParams cp;
  UavParams up;
  ArenaParams arena;
  ControlInput in;
  in.position = Vec2(50, 100);
  in.has_goal = true;
  in.goal = Vec2(150, 100);  // attraction (100, 0)
  in.obstacles = {obstacle(70, 100, 10)};
  // d = 20 - 10 = 10: (14) 60 * 10^2 / 10^3 = 6 -> (-6, 0)
  // rotation: head-on, left: 0.8 * 100 * (20-10)/20 = 40 -> (0, 40)
  // total (94, 40), |total| = sqrt(10436), cos to the obstacle = 94/sqrt(10436)
  // free distance r = 20 - 10 - 1 (radius) - 1 (margin) = 8:
  // D(8) = sqrt(80); cap = sqrt(80) / (94 / sqrt(10436)) = 9.7204...
  const ControlTerms t = compute_terms(in, cp, up, arena);
  expect_vec(t.obstacle, -6.0, 0.0);
  expect_vec(t.rotation, 0.0, 40.0);
  expect_vec(t.total, 94.0, 40.0);
  EXPECT_NEAR(t.speed_cap, std::sqrt(80.0) * std::sqrt(10436.0) / 94.0, 1e-9);
  EXPECT_LT(t.speed_cap, up.v_max);
}

TEST(ComputeTerms, NeverStuckWhenLeavingAnObstacle) {
  ControlParams cp;
  UavParams up;
  ArenaParams arena;
  ControlInput in;
  in.position = Vec2(50, 100);
  in.has_goal = true;
  in.goal = Vec2(0, 100);                  // away from the obstacle
  in.obstacles = {obstacle(62, 100, 10)};  // surface 2 m away: free distance 0
  const ControlTerms t = compute_terms(in, cp, up, arena);
  EXPECT_LT(t.total.x(), 0.0);
  EXPECT_NEAR(t.speed_cap, up.v_max, kEps);
  // facing away from it (heading pi): leaves at once
  in.heading = kPi;
  const UnicycleCommand c = compute_command(in, cp, up, arena);
  EXPECT_GT(c.v, 0.0);
  // pointing into it (heading 0) with room to turn (surface 8 m away): the
  // braking cap does not freeze it, it moves and turns
  in.heading = 0.0;
  in.obstacles = {obstacle(68, 100, 10)};
  const UnicycleCommand c2 = compute_command(in, cp, up, arena);
  EXPECT_GT(c2.v, 0.0);
  EXPECT_GT(std::abs(c2.omega), 0.0);
  // pointing into it 2 m away: any forward motion, even the tightest turn
  // (R_min = 5 m), enters it, so the safety layer stops the UAV
  in.obstacles = {obstacle(62, 100, 10)};
  EXPECT_EQ(compute_command(in, cp, up, arena).v, 0.0);
}

TEST(ComputeTerms, BrakingTowardsAWall) {
  ControlParams cp;
  UavParams up;
  ArenaParams arena;
  ControlInput in;
  in.position = Vec2(100, 4);
  in.has_goal = true;
  in.goal = Vec2(100, -50);  // attraction (0, -54)
  // south wall d = 4 < 5: 40 * 1 / 64 = 0.625 up; total (0, -53.375)
  // free distance 4 - 1 - 1 = 2: D(2) = 2 * 1.5 = 3, cos = 1 -> cap 3
  const ControlTerms t = compute_terms(in, cp, up, arena);
  expect_vec(t.wall, 0.0, 0.625);
  expect_vec(t.total, 0.0, -53.375);
  EXPECT_NEAR(t.speed_cap, 3.0, kEps);
}

// ---------------------------------------------------------------- closed loop

struct Pose {
  Vec2 p;
  double theta;
};

// (1) unicycle kinematics, forward Euler over one tick.
void step(Pose& s, const UnicycleCommand& c, double dt) {
  s.p += dt * c.v * Vec2(std::cos(s.theta), std::sin(s.theta));
  s.theta = wrap_angle(s.theta + dt * c.omega);
}

struct LoopResult {
  double final_distance;
  double min_surface_distance;
  double max_speed;
};

const ObstacleView kBlocker = obstacle(60, 100, 10);
const Vec2 kGoalBehind(100, 100);  // on the line start -> centre: the local-minimum setup

LoopResult run_goal_behind_obstacle(const ControlParams& cp, Pose s) {
  const UavParams up;
  const ArenaParams arena;
  const ObstacleView& o = kBlocker;
  LoopResult r{0.0, 1e9, 0.0};
  for (int k = 0; k < 600; ++k) {  // 60 s at 0.1 s
    ControlInput in;
    in.position = s.p;
    in.heading = s.theta;
    in.has_goal = true;
    in.goal = kGoalBehind;
    if ((s.p - o.position).norm() - o.radius < up.d_max) in.obstacles = {o};
    const UnicycleCommand c = compute_command(in, cp, up, arena);
    r.max_speed = std::max(r.max_speed, c.v);
    step(s, c, 0.1);
    r.min_surface_distance = std::min(r.min_surface_distance, (s.p - o.position).norm() - o.radius);
  }
  r.final_distance = (s.p - kGoalBehind).norm();
  return r;
}

TEST(ClosedLoop, RotationalFieldLeadsAroundAnObstacleToTheGoal) {
  const ControlParams cp;
  const LoopResult r = run_goal_behind_obstacle(cp, Pose{Vec2(20, 100), 0.0});
  EXPECT_LT(r.final_distance, 3.0);
  // never inside the obstacle, body radius (1 m) included
  EXPECT_GT(r.min_surface_distance, UavParams{}.radius);
  EXPECT_LE(r.max_speed, UavParams{}.v_max + 1e-12);
  // without the field the unicycle's own turn breaks the symmetry too, but
  // it gets much closer to the obstacle (about 1.3 m vs 4.6 m of surface
  // clearance with the defaults)
  ControlParams no_rot = cp;
  no_rot.k_rot = 0.0;
  const LoopResult r0 = run_goal_behind_obstacle(no_rot, Pose{Vec2(20, 100), 0.0});
  EXPECT_GT(r.min_surface_distance, r0.min_surface_distance + 1.0);
}

TEST(ClosedLoop, RotationalFieldLeavesTheLocalMinimum) {
  // The equilibrium of (8) and (14) on the line in front of the obstacle:
  // x = 50 - d (surface distance d), attraction 100 - x = 50 + d, repulsion
  // 60 (20 - d)^2 / d^3; solve 60 (20-d)^2 / d^3 = 50 + d by bisection
  // (d ~ 5.95 m).
  double lo = 0.5, hi = 20.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    const double f = 60.0 * (20.0 - mid) * (20.0 - mid) / (mid * mid * mid) - (50.0 + mid);
    (f > 0.0 ? lo : hi) = mid;
  }
  const Pose trap{Vec2(50.0 - lo, 100.0), 0.0};
  ControlParams no_rot;
  no_rot.k_rot = 0.0;
  no_rot.safety_horizon = 0.0;
  {
    ControlInput in;
    in.position = trap.p;
    in.has_goal = true;
    in.goal = kGoalBehind;
    in.obstacles = {kBlocker};
    // a local minimum indeed: the desired velocity vanishes there ...
    EXPECT_LT(compute_terms(in, no_rot, UavParams{}, ArenaParams{}).total.norm(), 1e-6);
  }
  // ... and without the rotational field the UAV stays trapped
  const LoopResult r0 = run_goal_behind_obstacle(no_rot, trap);
  EXPECT_GT(r0.final_distance, 40.0);
  // with it, the UAV leaves, passes the obstacle and reaches the goal
  // (the paper's law alone: the safety layer is tested on its own below)
  ControlParams law;
  law.safety_horizon = 0.0;
  const LoopResult r = run_goal_behind_obstacle(law, trap);
  EXPECT_LT(r.final_distance, 3.0);
  EXPECT_GT(r.min_surface_distance, UavParams{}.radius);
}

TEST(ClosedLoop, PursuerFollowsAGoalMovingAtSixMetresPerSecond) {
  const ControlParams cp;
  const UavParams up;
  const ArenaParams arena;
  // goal on a circle of radius 40 m around the arena centre at 6 m/s
  const Vec2 c(100, 100);
  const double radius = 40.0, w = 6.0 / radius;
  Pose s{Vec2(20, 20), 0.0};
  double worst_late = 0.0;
  for (int k = 0; k <= 600; ++k) {
    const double time = 0.1 * k;
    const Vec2 goal = c + radius * Vec2(std::cos(w * time), std::sin(w * time));
    if (time >= 30.0) worst_late = std::max(worst_late, (s.p - goal).norm());
    ControlInput in;
    in.position = s.p;
    in.heading = s.theta;
    in.has_goal = true;
    in.goal = goal;
    step(s, compute_command(in, cp, up, arena), 0.1);
  }
  // a proportional pursuer lags about v / k_att = 6 m behind; it must stay
  // close over the whole second half
  EXPECT_LT(worst_late, 10.0);
}

// ---------------------------------------------------------------- safety layer

TEST(SafetyFilter, KeepsANominalCommandThatIsSafe) {
  ControlParams cp;
  UavParams up;
  ArenaParams arena;
  ControlInput in;
  in.position = Vec2(100, 100);
  const UnicycleCommand nominal{10.0, 0.0};
  bool changed = true;
  const UnicycleCommand c = safety_filter(in, nominal, Vec2(10, 0), cp, up, arena, &changed);
  EXPECT_FALSE(changed);
  EXPECT_EQ(c.v, 10.0);
  EXPECT_EQ(c.omega, 0.0);
}

TEST(SafetyFilter, AvoidsAHeadOnUav) {
  // Two UAVs 12 m apart flying at each other at 10 m/s: the nominal command
  // closes the gap in 0.5 s. The filtered one keeps the margin over the
  // horizon (the other holds its course).
  ControlParams cp;
  UavParams up;
  ArenaParams arena;
  ControlInput in;
  in.position = Vec2(100, 100);
  in.heading = 0.0;
  in.uavs = {NeighbourView{2, Vec2(112, 100), Vec2(-10, 0)}};
  bool changed = false;
  const UnicycleCommand c = safety_filter(in, {10.0, 0.0}, Vec2(10, 0), cp, up, arena, &changed);
  EXPECT_TRUE(changed);
  // roll it out by hand against the other's straight line
  Vec2 x = in.position;
  double th = in.heading, worst = 1e9;
  for (int s = 1; s <= 15; ++s) {
    th += c.omega * 0.1;
    x += c.v * 0.1 * Vec2(std::cos(th), std::sin(th));
    worst = std::min(worst, (x - Vec2(112 - 10 * 0.1 * s, 100)).norm() - 2.0);
  }
  EXPECT_GT(worst, 0.0);
  EXPECT_LE(std::abs(c.omega), c.v / up.r_min + 1e-12);
}

TEST(SafetyFilter, OffWhenTheHorizonIsZero) {
  ControlParams cp;
  cp.safety_horizon = 0.0;
  ControlInput in;
  in.position = Vec2(100, 100);
  in.uavs = {NeighbourView{2, Vec2(101.5, 100), Vec2(0, 0)}};
  const UnicycleCommand c = safety_filter(in, {10.0, 0.0}, Vec2(10, 0), cp, UavParams{}, ArenaParams{});
  EXPECT_EQ(c.v, 10.0);
}

/// A UAV hovering at (100, 100), nose east (+x), with the world's 0.1 s
/// step: the pose most safety-filter tests start from.
ControlInput at_100_nose_east() {
  ControlInput in;
  in.position = Vec2(100, 100);
  in.heading = 0.0;
  in.step_dt = 0.1;
  return in;
}

/// Where the world puts a UAV after one tick at speed v: it moves along its
/// pre-step heading (the turn of the tick applies to the next one).
Vec2 after_one_tick(const ControlInput& in, double v) {
  return in.position + v * in.step_dt * Vec2(std::cos(in.heading), std::sin(in.heading));
}

TEST(SafetyFilter, NeverClosesInOnANeighbourWithinOneStep) {
  // Two UAVs 3.5 m apart nose to nose, both sensed standing still: each
  // could start towards the other in the same tick. The one-step rule: with
  // a gap (beyond the radii) below margin + one full-speed step, here
  // 3.5 - 2 = 1.5 m < 2 + 10 * 0.1 = 3 m, the position after one tick may not
  // be closer to the other's current position than now.
  // Hovering must be safe over the horizon here, else the escape rule
  // relaxes the one-step rule: so a 2.25 s horizon (an earlier default).
  // Over the 3 s default the neighbour's growing doubt rates
  // hovering below 0.75 of the margin, and the escape rule lets the gap
  // shrink to half the margin, no further (below).
  ControlParams cp;
  cp.safety_horizon = 2.25;
  UavParams up;
  ArenaParams arena;
  ControlInput in = at_100_nose_east();
  const Vec2 other(103.5, 100);
  in.uavs = {NeighbourView{2, other, Vec2(0, 0)}};
  const UnicycleCommand c = safety_filter(in, {10.0, 0.0}, Vec2(10, 0), cp, up, arena);
  // the world moves along the pre-step heading
  const Vec2 next = after_one_tick(in, c.v);
  EXPECT_GE((next - other).norm(), (in.position - other).norm() - 1e-9);
  EXPECT_LE(std::abs(c.omega), c.v / up.r_min + 1e-12);
  const ControlParams dflt;
  const UnicycleCommand e = safety_filter(in, {10.0, 0.0}, Vec2(10, 0), dflt, up, arena);
  const Vec2 after = after_one_tick(in, e.v);
  EXPECT_GE((after - other).norm() - 2.0 * up.radius, 0.5 * dflt.safety_margin - 1e-9);
  // facing away, it may leave at full speed
  in.heading = kPi;
  const UnicycleCommand away = safety_filter(in, {10.0, 0.0}, Vec2(-10, 0), cp, up, arena);
  EXPECT_GT(away.v, 0.0);
}

// Where the world may clamp a step at a wall, the step it really makes is a
// slide along the wall. The one-step rule holds for that slide too.
namespace {
// The position after one tick for each way the world may clamp the step.
std::vector<Vec2> clamped_steps(const Vec2& at, double heading, double v, double dt) {
  const Vec2 s = v * dt * Vec2(std::cos(heading), std::sin(heading));
  return {at + s, at + Vec2(0.0, s.y()), at + Vec2(s.x(), 0.0), at};
}
}  // namespace

TEST(SafetyFilter, NoSlideAlongAWallClosesOnANeighbour) {
  // Sensed 3.5 m below the top wall (the own position is known to 1 m: it
  // may be on the wall), heading up-right, a neighbour to the right below:
  // the full step opens the gap, the slide along the wall (x only) closes
  // it (2.50 -> 2.21 m at 7.5 m/s). With the 3 m wall band of before,
  // the slide went unchecked (formation-dynamic seed 1192: a collision).
  ControlParams cp;
  UavParams up;
  ArenaParams arena;
  ControlInput in;
  in.position = Vec2(10.0, 196.5);
  in.heading = kPi / 3;
  in.step_dt = 0.1;
  const Vec2 other(12.0, 195.0);
  in.uavs = {NeighbourView{2, other, Vec2(0, 0)}};
  const UnicycleCommand c = safety_filter(in, {7.5, 0.0}, Vec2(5, 8), cp, up, arena);
  const double now = (in.position - other).norm();
  const Vec2 slide = in.position + Vec2(c.v * in.step_dt * std::cos(in.heading), 0.0);
  EXPECT_GE((slide - other).norm(), now - 1e-9) << "v " << c.v << " omega " << c.omega;
}

TEST(SafetyFilter, NoSlideIntoACornerClosesOnANeighbour) {
  // Near the top-left corner, heading into it (135 degrees), a neighbour on
  // the top wall to the right: the full step opens the gap, clamping both
  // components stands still, but the world may clamp x alone, a slide up
  // the west wall towards the neighbour (2.50 -> 2.22 m). Before, only the
  // two-walls clamp was checked (formation-dynamic seed 94: a collision).
  ControlParams cp;
  UavParams up;
  ArenaParams arena;
  ControlInput in;
  in.position = Vec2(2.0, 197.5);
  in.heading = 0.75 * kPi;
  in.step_dt = 0.1;
  const Vec2 other(4.0, 199.0);
  in.uavs = {NeighbourView{2, other, Vec2(0, 0)}};
  const UnicycleCommand c = safety_filter(in, {7.5, 0.0}, Vec2(-5, 5), cp, up, arena);
  const double now = (in.position - other).norm();
  for (const Vec2& next : clamped_steps(in.position, in.heading, c.v, in.step_dt))
    EXPECT_GE((next - other).norm(), now - 1e-9) << "v " << c.v << " to " << next.transpose();
}

TEST(SafetyFilter, TwoHoveringNeighboursNoseToNoseCanLeave) {
  // Seen in dispersed-free seed 30: two hovering UAVs 4.1 m apart, each with
  // its nose a little towards the other, their slots 30 m away behind them.
  // Every forward step closes in on the other by a few centimetres, so the
  // strict one-step rule left hovering only, for the rest of the run. The
  // relaxed rule lets the gap shrink to 0.9 of the margin (1.8 m here).
  ControlParams cp;
  UavParams up;
  ArenaParams arena;
  ControlInput in;
  in.position = Vec2(129, 73);
  in.heading = -78.0 * kPi / 180.0;
  in.step_dt = 0.1;
  const Vec2 other(133, 72);
  in.uavs = {NeighbourView{5, other, Vec2(0, 0)}};
  const Vec2 desired(-33, -10);
  const UnicycleCommand nominal = to_unicycle(desired, in.heading, 10.0, up, cp);
  ASSERT_GT(nominal.v, 0.0);
  const UnicycleCommand c = safety_filter(in, nominal, desired, cp, up, arena);
  EXPECT_GT(c.v, 0.0);
  const Vec2 next = after_one_tick(in, c.v);
  EXPECT_GE((next - other).norm() - 2.0 * up.radius, 0.9 * cp.safety_margin - 1e-9);
  EXPECT_LT((next - other).norm(), (in.position - other).norm());  // it does close in a little
  // without the unstick rules: the old deadlock
  cp.unstick = false;
  EXPECT_EQ(safety_filter(in, nominal, desired, cp, up, arena).v, 0.0);
}

TEST(SafetyFilter, EscapesAMovingObstacleWhenStoppedBeforeAStaticOne) {
  // Nose-first 1.5 m (surface gap) before a static obstacle, hovering, with a
  // dynamic one coming from behind at 1 m/s: every forward step closes in on
  // the static obstacle, so the strict one-step rule left only hovering, and
  // the UAV waited to be hit (seen in dispersed-mixed seed 6). With hovering
  // unsafe the rule is relaxed to a quarter of the margin for static
  // obstacles: it creeps away.
  ControlParams cp;
  UavParams up;
  ArenaParams arena;
  ControlInput in = at_100_nose_east();
  const ObstacleView wall_ahead{Vec2(100 + 1 + 1.5 + 10, 100), Vec2(0, 0), 10.0};
  in.obstacles = {wall_ahead, ObstacleView{Vec2(100 - 1 - 1.5 - 5, 100), Vec2(1, 0), 5.0}};
  const Vec2 desired(0, 10);
  const UnicycleCommand nominal = to_unicycle(desired, in.heading, 10.0, up, cp);
  const UnicycleCommand c = safety_filter(in, nominal, desired, cp, up, arena);
  EXPECT_GT(c.v, 0.0);
  const Vec2 next = after_one_tick(in, c.v);
  EXPECT_GE((next - wall_ahead.position).norm() - wall_ahead.radius - up.radius, 0.25 * cp.safety_margin - 1e-9);
  cp.unstick = false;  // the old behaviour: it hovers
  EXPECT_EQ(safety_filter(in, nominal, desired, cp, up, arena).v, 0.0);
}

// A squeeze: a pursuer flew at full speed into the 6 m passage
// between a static obstacle and a moving one, fled the moving one into the
// static one's margin, and hovered there pinned until the moving one came
// (dispersed-mixed seed 371). With control.squeeze_width, a roll-out point
// between a static and a dynamic obstacle on opposite sides counts half of
// (the two gaps - the width) as its clearance, unless the UAV is in such a
// passage already. Here the passage ahead keeps 3 m on either side of the
// straight line: straight on keeps the 2 m margin to each obstacle alone,
// not the squeeze's (3 + 3 - 3) / 2 = 1.5 m.
TEST(SafetyFilter, ASqueezeBetweenAStaticAndAMovingObstacleCountsBothGaps) {
  ControlParams cp;
  cp.velocity_unsure = 0.0;  // the obstacle's course is known: only the squeeze rates the passage
  const UavParams up;
  const ArenaParams arena;
  ControlInput in = at_100_nose_east();
  const double gap = 3.0;
  in.obstacles = {ObstacleView{Vec2(115, 100 + up.radius + gap + 10.0), Vec2(0, 0), 10.0},
                  ObstacleView{Vec2(115, 100 - up.radius - gap - 5.0), Vec2(0.01, 0), 5.0}};
  const Vec2 desired(10, 0);
  const UnicycleCommand nominal = to_unicycle(desired, in.heading, 10.0, up, cp);
  ASSERT_NEAR(nominal.v, 10.0, 1e-9);
  ASSERT_NEAR(nominal.omega, 0.0, 1e-9);
  bool changed = true;
  cp.squeeze_width = 0.0;  // off: each gap alone keeps the margin
  safety_filter(in, nominal, desired, cp, up, arena, &changed);
  EXPECT_FALSE(changed);
  cp.squeeze_width = 3.0;
  const UnicycleCommand c = safety_filter(in, nominal, desired, cp, up, arena, &changed);
  EXPECT_TRUE(changed);
  EXPECT_FALSE(c.v == nominal.v && c.omega == nominal.omega);
  // Already in the passage (its own position squeezed below the margin), the
  // UAV is left to the other rules: the same command as without the rating.
  ControlInput inside = in;
  inside.position = Vec2(115, 100);
  const UnicycleCommand with = safety_filter(inside, nominal, desired, cp, up, arena);
  cp.squeeze_width = 0.0;
  const UnicycleCommand without = safety_filter(inside, nominal, desired, cp, up, arena);
  EXPECT_EQ(with.v, without.v);
  EXPECT_EQ(with.omega, without.omega);
  cp.squeeze_width = 3.0;
  // A moving obstacle alone, or two static ones, is no squeeze.
  ControlInput alone = in;
  alone.obstacles[0].velocity = Vec2(0.01, 0);
  safety_filter(alone, nominal, desired, cp, up, arena, &changed);
  EXPECT_FALSE(changed);
  alone.obstacles[0].velocity = Vec2(0, 0);
  alone.obstacles[1].velocity = Vec2(0, 0);
  safety_filter(alone, nominal, desired, cp, up, arena, &changed);
  EXPECT_FALSE(changed);
}

// Most collisions left before the pin penalty were pursuers pinned a few tenths of a
// metre from a static obstacle, nose in, where neither turning circle is
// free, until a moving obstacle came: they had stepped there while fleeing
// something else. A step after which the better turning circle keeps less
// than a quarter of the margin from the static obstacles costs kPinPenalty
// (1 m) of roll-out clearance. Here, 1 m from a static obstacle 60 deg left
// of the nose with a moving obstacle coming from behind, the filter takes
// 5 m/s on a right turn without the penalty, a step after which neither
// circle keeps that floor; with it, a command that can still turn round.
TEST(SafetyFilter, AStepIntoAPoseThatCannotTurnRoundRanksLower) {
  // The geometry was built for a 2.25 s horizon (an earlier default).
  // With 3 s the obstacle from behind is judged to reach every
  // command that can still turn round, and the last tier takes the right
  // turn into the pin (its clearance less the penalty is still the best).
  ControlParams cp;
  cp.safety_horizon = 2.25;
  const UavParams up;
  const ArenaParams arena;
  ControlInput in = at_100_nose_east();
  const double gap = 1.0, bearing = 60.0 * kPi / 180.0;
  const ObstacleView ahead{in.position + (up.radius + gap + 10.0) * Vec2(std::cos(bearing), std::sin(bearing)),
                           Vec2(0, 0), 10.0};
  in.obstacles = {ahead, ObstacleView{Vec2(100 - up.radius - 4.0 - 5.0, 97), Vec2(2, 0), 5.0}};
  const double floor = 0.25 * cp.safety_margin;
  const auto turnable = [&](const Vec2& p, double th) {
    for (double side : {1.0, -1.0}) {
      const Vec2 c = p + side * up.r_min * Vec2(-std::sin(th), std::cos(th));
      if ((c - ahead.position).norm() - up.r_min - ahead.radius - up.radius >= floor) return true;
    }
    return false;
  };
  ASSERT_TRUE(turnable(in.position, in.heading));
  const Vec2 desired(0, 10);
  const UnicycleCommand nominal = to_unicycle(desired, in.heading, 10.0, up, cp);
  const UnicycleCommand c = safety_filter(in, nominal, desired, cp, up, arena);
  EXPECT_GT(c.v, 0.0);
  const Vec2 next = after_one_tick(in, c.v);
  EXPECT_TRUE(turnable(next, in.heading + c.omega * in.step_dt)) << "took v " << c.v << " omega " << c.omega;
}

TEST(SafetyFilter, StepRuleHoldsForTheWorldsHeadingPerturbation) {
  // 0.4 m from a static obstacle (below the escape rule's floor, a quarter
  // of the margin), flying along its tangent: the nominal step keeps the gap,
  // but the world turns every step by theta_dis ~ N(0, 3 deg) of (2), and a
  // step turned 6 deg towards the obstacle closes in (seen in dispersed-mixed
  // seed 2: a UAV sat 0.04 m from an obstacle, then hit it). With
  // heading_sigma the chosen command keeps the gap for steps turned by 2
  // sigma either way.
  ControlParams cp;
  UavParams up;
  ArenaParams arena;
  ControlInput in = at_100_nose_east();
  const double gap0 = 0.4;
  const ObstacleView below{Vec2(100, 100 - up.radius - gap0 - 10.0), Vec2(0, 0), 10.0};
  in.obstacles = {below};
  const Vec2 desired(10, 0);
  const UnicycleCommand nominal = to_unicycle(desired, in.heading, 10.0, up, cp);
  const auto gap_after = [&](double v, double turn) {
    const Vec2 x = in.position + v * in.step_dt * Vec2(std::cos(in.heading + turn), std::sin(in.heading + turn));
    return (x - below.position).norm() - below.radius - up.radius;
  };
  const double dth = 2.0 * 3.0 * kPi / 180.0;
  // Without the perturbation in the rule: it flies on, and its step turned
  // by 2 sigma towards the obstacle would close in.
  in.heading_sigma = 0.0;
  const UnicycleCommand c0 = safety_filter(in, nominal, desired, cp, up, arena);
  ASSERT_GT(c0.v, 0.0);
  EXPECT_LT(gap_after(c0.v, -dth), gap0);
  // With it, no step it takes closes in, turned either way or not.
  in.heading_sigma = 3.0 * kPi / 180.0;
  const UnicycleCommand c = safety_filter(in, nominal, desired, cp, up, arena);
  for (double turn : {-dth, 0.0, dth}) EXPECT_GE(gap_after(c.v, turn), gap0 - 1e-9) << "turn " << turn;
}

// Seen in dispersed-mixed seed 28 (with a fusion rule that was not kept;
// the default build has the same deadlock elsewhere, e.g. seed
// 33): UAV 6 hovers 4.2 m (surface gap) east of a static obstacle, heading
// -134 deg, its slot 88 m away at 141 deg, behind the obstacle. The short way round (right) meets the
// obstacle; the long way (left) is safe but points away from the slot at
// first, so it ranks below hovering: it hovered for the last 44 s of the run.
ControlInput stuck_east_of_an_obstacle() {
  ControlInput in;
  in.position = Vec2(93.06, 117.98);
  in.heading = -134.0 * kPi / 180.0;
  in.step_dt = 0.1;
  in.obstacles = {ObstacleView{Vec2(77.96, 117.24), Vec2(0, 0), 10.0}};
  return in;
}

TEST(SafetyFilter, HoversWithItsGoalBehindAnObstacleUnlessATurnIsCommitted) {
  ControlParams cp;
  UavParams up;
  ArenaParams arena;
  ControlInput in = stuck_east_of_an_obstacle();
  const Vec2 desired = 10.0 * Vec2(std::cos(141.0 * kPi / 180.0), std::sin(141.0 * kPi / 180.0));
  const UnicycleCommand nominal = to_unicycle(desired, in.heading, 10.0, up, cp);
  ASSERT_LT(nominal.omega, 0.0);                                         // the law turns the short way (right)
  EXPECT_EQ(safety_filter(in, nominal, desired, cp, up, arena).v, 0.0);  // the deadlock
  in.turn_commit = 1;                                                    // left, the long way
  const UnicycleCommand c = safety_filter(in, nominal, desired, cp, up, arena);
  ASSERT_GT(c.v, 0.0);
  EXPECT_GT(c.omega, 0.0);
  EXPECT_LE(c.omega, c.v / up.r_min + 1e-12);
  // Held, the turn is a full circle of radius v / omega >= R_min: it keeps
  // the margin from the obstacle all the way round (the left circle's
  // centre is 18.8 m from the obstacle's: 18.8 - 5 - 10 - 1 = 2.8 m > 2 m).
  Vec2 x = in.position;
  double th = in.heading, worst = 1e9;
  for (int s = 1; s <= 200; ++s) {
    th += c.omega * 0.1;
    x += c.v * 0.1 * Vec2(std::cos(th), std::sin(th));
    worst = std::min(worst, (x - in.obstacles[0].position).norm() - 10.0 - up.radius);
  }
  EXPECT_GE(worst, cp.safety_margin);
  // A committed turn the other way is not safe here: no moving command
  // turns right, and the filter falls back to its ordinary choice.
  in.turn_commit = -1;
  EXPECT_EQ(safety_filter(in, nominal, desired, cp, up, arena).v, 0.0);
}

TEST(SafetyFilter, TheLawsOwnCommandStandsWhenItTurnsTheCommittedWay) {
  ControlParams cp;
  UavParams up;
  ArenaParams arena;
  ControlInput in;
  in.position = Vec2(100, 100);
  const UnicycleCommand nominal{8.0, 1.0};
  in.turn_commit = 1;
  bool changed = true;
  const UnicycleCommand c = safety_filter(in, nominal, Vec2(0, 8), cp, up, arena, &changed);
  EXPECT_FALSE(changed);
  EXPECT_EQ(c.v, 8.0);
  EXPECT_EQ(c.omega, 1.0);
  // turning the other way, it is replaced by the sharpest left turn
  in.turn_commit = -1;
  const UnicycleCommand r = safety_filter(in, nominal, Vec2(0, 8), cp, up, arena, &changed);
  EXPECT_TRUE(changed);
  EXPECT_LT(r.omega, 0.0);
  EXPECT_NEAR(r.omega, -r.v / up.r_min, 1e-12);
  EXPECT_EQ(r.v, up.v_max);
}

// ---------------------------------------------------------------- committed turn

TEST(TurnCommitment, CommitsTheLongWayAfterHoveringTurnAfter) {
  ControlParams cp;  // turn_after 2 s, hover_below 0.5 m/s
  TurnCommitment t;
  const double right = -1.5;      // the desired direction 86 deg to the right
  for (int k = 0; k < 20; ++k) {  // 20 ticks of 0.1 s hovering: 2 s
    EXPECT_EQ(t.before(right, 5.0, cp, 0.1), 0) << "tick " << k;
    t.after({0.0, 0.0}, 5.0, cp);
  }
  EXPECT_EQ(t.before(right, 5.0, cp, 0.1), 1);  // left: the long way round
  t.after({10.0, 2.0}, 5.0, cp);
  EXPECT_EQ(t.before(-2.5, 5.0, cp, 0.1), 1);  // still turning
  t.after({10.0, 2.0}, 5.0, cp);
  // the heading comes round to within 60 deg of the desired direction: done
  EXPECT_EQ(t.before(0.9, 5.0, cp, 0.1), 0);
}

TEST(TurnCommitment, OnlyHoveringThatTheLawDidNotAskForCounts) {
  ControlParams cp;
  TurnCommitment t;
  for (int k = 0; k < 40; ++k) {
    EXPECT_EQ(t.before(3.0, 0.4, cp, 0.1), 0);  // the law asks for 0.4 m/s <= hover_below
    t.after({0.0, 0.0}, 0.4, cp);
  }
  for (int k = 0; k < 19; ++k) {
    t.before(3.0, 5.0, cp, 0.1);
    t.after({0.0, 0.0}, 5.0, cp);
  }
  t.before(3.0, 5.0, cp, 0.1);
  t.after({2.0, 0.4}, 5.0, cp);  // it moved: the count starts again
  for (int k = 0; k < 19; ++k) {
    EXPECT_EQ(t.before(3.0, 5.0, cp, 0.1), 0);
    t.after({0.0, 0.0}, 5.0, cp);
  }
  // hovering with the desired direction ahead (a turn would not help)
  TurnCommitment ahead;
  for (int k = 0; k < 40; ++k) {
    EXPECT_EQ(ahead.before(0.5, 5.0, cp, 0.1), 0);
    ahead.after({0.0, 0.0}, 5.0, cp);
  }
}

TEST(TurnCommitment, SwitchesSideWhenTheCommittedWayIsNotSafeAndEnds) {
  ControlParams cp;
  cp.turn_after = 1.0;
  TurnCommitment t;
  for (int k = 0; k < 10; ++k) {
    t.before(2.0, 5.0, cp, 0.1);
    t.after({0.0, 0.0}, 5.0, cp);
  }
  EXPECT_EQ(t.before(2.0, 5.0, cp, 0.1), -1);  // desired to the left: right is the long way
  t.after({0.0, 0.0}, 5.0, cp);                // the safety layer hovered: no safe right turn
  EXPECT_EQ(t.side(), 1);
  EXPECT_EQ(t.before(2.0, 5.0, cp, 0.1), 1);
  t.after({5.0, 1.0}, 5.0, cp);
  // the law stops asking: the commitment ends
  EXPECT_EQ(t.before(2.0, 0.2, cp, 0.1), 0);
  // a commitment lasts at most kMaxTime
  TurnCommitment u;
  for (int k = 0; k < 10; ++k) {
    u.before(2.0, 5.0, cp, 0.1);
    u.after({0.0, 0.0}, 5.0, cp);
  }
  int ticks = 0;
  while (u.before(2.0, 5.0, cp, 0.1) != 0 && ticks < 1000) {
    u.after({5.0, -1.0}, 5.0, cp);
    ++ticks;
  }
  EXPECT_EQ(ticks, static_cast<int>(TurnCommitment::kMaxTime / 0.1));
}

TEST(TurnCommitment, OffWhenTurnAfterIsZero) {
  ControlParams cp;
  cp.turn_after = 0.0;
  TurnCommitment t;
  for (int k = 0; k < 200; ++k) {
    EXPECT_EQ(t.before(3.0, 5.0, cp, 0.1), 0);
    t.after({0.0, 0.0}, 5.0, cp);
  }
}

// ------------------------------------------------ obstacle model (ours)

// The gap the safety layer assumes to a dynamic obstacle, by hand. UAV of
// radius 1 at the origin; obstacle of radius 5 at (20, 0) sensed moving at
// (-1, 0).
TEST(ObstacleModel, AssumedGapsByHand) {
  ControlParams cp;
  cp.velocity_unsure = 0.5;  // the sensed velocity is off by up to 0.5 m/s
  const UavParams up;        // radius 1
  ControlInput in;
  const ObstacleView o{Vec2(20, 0), Vec2(-1, 0), 5.0};
  // never redrawn (the default motion): centre (20 - 3, 0) after 3 s, less
  // 0.5 m/s x 3 s: 17 - 5 - 1 - 1.5 = 9.5.
  EXPECT_NEAR(assumed_obstacle_gap(in, Vec2(0, 0), o, 3.0, cp, up), 9.5, kEps);
  // redraw in 1 s, components of the new velocity in [-1, 2]:
  in.obstacle_motion = ObstacleMotion{1.0, -1.0, 2.0};
  // before the redraw: centre (19, 0), 19 - 6 - 0.5 x 1 = 12.5
  EXPECT_NEAR(assumed_obstacle_gap(in, Vec2(0, 0), o, 1.0, cp, up), 12.5, kEps);
  // 3 s: (19, 0) after 1 s, then 2 s of at most -1 m/s in x: (17, 0),
  // 17 - 6 - 0.5 = 10.5
  EXPECT_NEAR(assumed_obstacle_gap(in, Vec2(0, 0), o, 3.0, cp, up), 10.5, kEps);
  // towards (30, 10) it can go at up to (2, 2): (19, 0) + 2 x (2, 2) =
  // (23, 4), sqrt(7^2 + 6^2) - 6 - 0.5
  EXPECT_NEAR(assumed_obstacle_gap(in, Vec2(30, 10), o, 3.0, cp, up), std::sqrt(85.0) - 6.5, kEps);
  // a point the box reaches exactly: (19, 0) + 2 x (1, 0.5) = (21, 1) is
  // inside the obstacle then: 0 - 6 - 0.5
  EXPECT_NEAR(assumed_obstacle_gap(in, Vec2(21, 1), o, 3.0, cp, up), -6.5, kEps);
  // redrawn this very step: the box from the start, (20, 0) + 1 x (-1, 0)
  in.obstacle_motion.redraw_in = 0.0;
  EXPECT_NEAR(assumed_obstacle_gap(in, Vec2(0, 0), o, 1.0, cp, up), 19.0 - 6.0, kEps);
}

TEST(ObstacleModel, RedrawTimesFollowTheWorldsPeriod) {
  Params p;                                                    // redraw_period 2 s, dt 0.1 s: every 20 ticks
  ASSERT_EQ(redraw_period_ticks(p.obstacles, p.time.dt), 20);  // the world's period too
  // the world's first redraw is at its step from tick 20, not from tick 0
  EXPECT_NEAR(obstacle_motion(p, 0).redraw_in, 2.0, kEps);
  EXPECT_NEAR(obstacle_motion(p, 1).redraw_in, 1.9, kEps);
  EXPECT_NEAR(obstacle_motion(p, 19).redraw_in, 0.1, kEps);
  EXPECT_NEAR(obstacle_motion(p, 20).redraw_in, 0.0, kEps);
  EXPECT_NEAR(obstacle_motion(p, 25).redraw_in, 1.5, kEps);
  const ObstacleMotion m = obstacle_motion(p, 7);
  EXPECT_EQ(m.v_lo, p.obstacles.dynamic_v_lo);
  EXPECT_EQ(m.v_hi, p.obstacles.dynamic_v_hi);
  // never redrawn: the sensed velocity holds throughout
  p.obstacles.redraw_period = 0.0;
  EXPECT_TRUE(std::isinf(obstacle_motion(p, 7).redraw_in));
}

// The model against the world itself: from every tick of 40 s of 20 moving
// obstacles in a small arena, where they often bounce at the walls (sensed
// without noise, so velocity_unsure 0), every position an obstacle takes over
// the next 3 s is one the model allows (distance 0 to the set it can reach).
// One tick late on the redraw, or without the walls, the model misses some.
TEST(ObstacleModel, TheWorldsObstaclesStayWhereTheRedrawModelAllows) {
  Params p;
  p.arena.width = 100.0;
  p.arena.height = 100.0;
  p.start.min = 5.0;  // obstacles are placed in the start box
  p.start.max = 95.0;
  p.uav.count = 0;
  p.target.count = 0;
  p.obstacles.static_count = 0;
  p.obstacles.dynamic_count = 20;
  p.control.velocity_unsure = 0.0;
  p.time.t_max = 1000;
  world::World w(p);
  std::vector<std::vector<world::Obstacle>> ticks{w.obstacles()};
  for (int k = 0; k < 430; ++k) {
    w.step({});
    ticks.push_back(w.obstacles());
  }
  const int ahead = 30;
  const ControlParams cp = p.control;
  UavParams point;
  point.radius = 0.0;
  int checked = 0, missed_late = 0, missed_without_walls = 0;
  for (int k = 0; k + ahead < static_cast<int>(ticks.size()); ++k) {
    ControlInput in;
    in.obstacle_motion = obstacle_motion(p, k);
    ASSERT_EQ(in.obstacle_motion.width, p.arena.width);
    ASSERT_EQ(in.obstacle_motion.height, p.arena.height);
    ControlInput late = in;
    late.obstacle_motion.redraw_in += p.time.dt;
    ControlInput no_walls = in;
    no_walls.obstacle_motion.width = no_walls.obstacle_motion.height = 0.0;
    for (std::size_t i = 0; i < ticks[k].size(); ++i) {
      const world::Obstacle& o = ticks[k][i];
      const ObstacleView view{o.position, o.velocity, o.radius};
      for (int s = 1; s <= ahead; ++s) {
        const Vec2 x = ticks[k + s][i].position;
        // the obstacle's centre itself lies in the set: a gap of at most -radius
        ASSERT_LE(assumed_obstacle_gap(in, x, view, s * p.time.dt, cp, point), -o.radius + 1e-9)
            << "obstacle " << i << " from tick " << k << ", " << s << " ticks ahead";
        ++checked;
        if (assumed_obstacle_gap(late, x, view, s * p.time.dt, cp, point) > -o.radius + 1e-6) ++missed_late;
        if (assumed_obstacle_gap(no_walls, x, view, s * p.time.dt, cp, point) > -o.radius + 1e-6)
          ++missed_without_walls;
      }
    }
  }
  EXPECT_EQ(checked, static_cast<int>(ticks.size() - ahead) * 20 * ahead);
  EXPECT_GT(missed_late, 0);
  EXPECT_GT(missed_without_walls, 0);
}

// Reflection by hand: an obstacle of radius 5 at (50, 90) in a 100 x 100
// arena, whose centre the world keeps below the line y = 95 (the north wall
// less its radius), redrawn now. After 6 s at -1 to 2 m/s per axis its
// centre could be anywhere in y in [84, 102] without the wall; the world
// folds the part past 95 back, to [88, 95]. A UAV at (50, 99) is inside the
// unfolded box, but 4 m from the folded one.
TEST(ObstacleModel, ReflectsAtTheWallsAsTheWorldDoes) {
  ControlParams cp;
  cp.velocity_unsure = 0.0;
  UavParams point;
  point.radius = 0.0;
  ControlInput in;
  in.obstacle_motion = ObstacleMotion{0.0, -1.0, 2.0, 100.0, 100.0};
  const ObstacleView o{Vec2(50, 90), Vec2(1, 1), 5.0};  // moving; redrawn now, so its velocity does not count
  // walls modelled: nearest reachable centre (50, 95), gap 4 - 5
  EXPECT_NEAR(assumed_obstacle_gap(in, Vec2(50, 99), o, 6.0, cp, point), 4.0 - 5.0, kEps);
  // a UAV at (50, 80), 10 m south of the start: straight south at -1 m/s the
  // box reaches y = 84 (4 m away); no fold gets closer
  EXPECT_NEAR(assumed_obstacle_gap(in, Vec2(50, 80), o, 6.0, cp, point), 4.0 - 5.0, kEps);
  // the fold is what matters for points the box reaches only past the wall:
  // sensed at (50, 93) moving north at 2 m/s, redraw in 2 s: after 2 s the
  // world has it at 97 -> folded to 2 x 95 - 97 = 93, moving south. A UAV at
  // (50, 93) is then hit (gap -5), which the unfolded centre (50, 97) would
  // put 4 m away.
  in.obstacle_motion.redraw_in = 2.0;
  const ObstacleView up_north{Vec2(50, 93), Vec2(0, 2), 5.0};
  EXPECT_NEAR(assumed_obstacle_gap(in, Vec2(50, 93), up_north, 2.0, cp, point), -5.0, kEps);
  ControlInput no_walls = in;
  no_walls.obstacle_motion.width = no_walls.obstacle_motion.height = 0.0;
  EXPECT_NEAR(assumed_obstacle_gap(no_walls, Vec2(50, 93), up_north, 2.0, cp, point), 4.0 - 5.0, kEps);
  // one mirror image, not the box past the east wall: an obstacle at
  // (90, 50) redrawn now, after 6 s its unfolded box is x in [84, 102]; a
  // UAV at (99, 50) meets its folded positions (up to x = 95) 4 m short
  const ObstacleView east{Vec2(90, 50), Vec2(1, 1), 5.0};
  in.obstacle_motion.redraw_in = 0.0;
  EXPECT_NEAR(assumed_obstacle_gap(in, Vec2(99, 50), east, 6.0, cp, point), 4.0 - 5.0, kEps);
  // in the corner both walls fold: (90, 90) into the box [84, 95]^2, and a
  // UAV at (99, 99) is sqrt(4^2 + 4^2) from its corner (95, 95)
  const ObstacleView corner{Vec2(90, 90), Vec2(1, 1), 5.0};
  EXPECT_NEAR(assumed_obstacle_gap(in, Vec2(99, 99), corner, 6.0, cp, point), std::sqrt(32.0) - 5.0, kEps);
}

}  // namespace
}  // namespace roundup::agent
