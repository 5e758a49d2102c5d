// Unit tests of the target escape behaviour (target/escape.hpp): sub-groups,
// escape headings, each term against hand-computed values, command limits.
#include <gtest/gtest.h>

#include <cmath>

#include "roundup/common/rng.hpp"
#include "roundup/target/escape.hpp"
#include "roundup_test/expect.hpp"
#include "roundup_test/samples.hpp"

namespace roundup::target {
namespace {

constexpr double kEps = 1e-9;

using test::det;
using test::expect_vec;

SensorFrame frame_at(int index, double x, double y) {
  SensorFrame f;
  f.uav_id = target_id(index);
  f.tick = 17;
  f.position = Vec2(x, y);
  return f;
}

/// Angle between two headings, in [0, pi].
double angle_between(double a, double b) { return std::abs(wrap_angle(a - b)); }

// ---------------------------------------------------------------- groups

TEST(GroupOfTargets, Modes) {
  TargetParams tp;  // count 3
  tp.escape = EscapeMode::Dispersed;
  EXPECT_EQ(group_of_targets(tp), (std::vector<int>{0, 1, 2}));
  tp.escape = EscapeMode::Formation;
  EXPECT_EQ(group_of_targets(tp), (std::vector<int>{0, 0, 0}));
  tp.escape = EscapeMode::Group;  // default {count-1, 1}
  EXPECT_EQ(group_of_targets(tp), (std::vector<int>{0, 0, 1}));
  tp.groups = {1, 2};
  EXPECT_EQ(group_of_targets(tp), (std::vector<int>{0, 1, 1}));
  tp.count = 5;
  tp.groups = {2, 3};
  EXPECT_EQ(group_of_targets(tp), (std::vector<int>{0, 0, 1, 1, 1}));
  // fewer listed than targets: the rest is one extra group
  tp.groups = {2};
  EXPECT_EQ(group_of_targets(tp), (std::vector<int>{0, 0, 1, 1, 1}));
}

// ---------------------------------------------------------------- headings

TEST(EscapeHeading, FormationSharesTheGivenHeading) {
  Params p;
  p.target.escape = EscapeMode::Formation;
  p.target.heading_deg = 90.0;
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(escape_heading(p, i), kPi / 2.0, kEps);
}

TEST(EscapeHeading, FormationSharesADrawnHeading) {
  Params p;
  p.target.escape = EscapeMode::Formation;  // heading_deg 1000: drawn
  p.seed = 7;
  const double h0 = escape_heading(p, 0);
  EXPECT_DOUBLE_EQ(escape_heading(p, 1), h0);
  EXPECT_DOUBLE_EQ(escape_heading(p, 2), h0);
  // deterministic, and the seed matters
  EXPECT_DOUBLE_EQ(escape_heading(p, 0), h0);
  p.seed = 8;
  EXPECT_GT(angle_between(escape_heading(p, 0), h0), 1e-6);
}

TEST(EscapeHeading, GroupsSplitEvenlyFromTheGivenHeading) {
  Params p;
  p.target.escape = EscapeMode::Group;  // groups {0, 0, 1}
  p.target.heading_deg = 0.0;
  // group 0: 0; group 1: 0 + 2 pi * 1 / 2 = pi
  EXPECT_NEAR(escape_heading(p, 0), 0.0, kEps);
  EXPECT_NEAR(escape_heading(p, 1), 0.0, kEps);
  EXPECT_NEAR(angle_between(escape_heading(p, 2), kPi), 0.0, kEps);
}

TEST(EscapeHeading, DrawnGroupHeadingsSharedWithinAGroup) {
  Params p;
  p.target.escape = EscapeMode::Group;
  p.seed = 3;
  EXPECT_DOUBLE_EQ(escape_heading(p, 0), escape_heading(p, 1));
  EXPECT_GT(angle_between(escape_heading(p, 0), escape_heading(p, 2)), 1e-6);
}

TEST(EscapeHeading, DispersedHeadingsDiffer) {
  Params p;
  p.target.escape = EscapeMode::Dispersed;
  p.seed = 1;
  const double h0 = escape_heading(p, 0), h1 = escape_heading(p, 1), h2 = escape_heading(p, 2);
  EXPECT_GT(angle_between(h0, h1), 1e-6);
  EXPECT_GT(angle_between(h0, h2), 1e-6);
  EXPECT_GT(angle_between(h1, h2), 1e-6);
  for (double h : {h0, h1, h2}) {
    EXPECT_GT(h, -kPi - kEps);
    EXPECT_LE(h, kPi + kEps);
  }
}

// ---------------------------------------------------------------- terms

TEST(EscapeTerms, FleesEastFromAPursuerToTheWest) {
  Params p;
  p.target.escape = EscapeMode::Formation;
  p.target.heading_deg = 90.0;  // escape (0, 4)
  SensorFrame f = frame_at(0, 100, 100);
  f.uavs = {det(1, 90, 100)};
  // d = 10, R_s = 40: 60 * (1/10 - 1/40) / 10 = 60 * 0.075 / 10 = 0.45 east
  EscapeTerms t = escape_terms(f, 0, p);
  expect_vec(t.flee, 0.45, 0.0);
  expect_vec(t.escape, 0.0, 4.0);
  expect_vec(t.total, 0.45, 4.0);
  // a pursuer at 3 m: 60 * (1/3 - 1/40) / 3 = 6.1667 east, whatever the
  // escape heading (4 m/s): the total still points east
  p.target.escape = EscapeMode::Dispersed;
  f.uavs = {det(1, 97, 100)};
  for (int i = 0; i < 3; ++i) {
    f.uav_id = target_id(i);
    t = escape_terms(f, i, p);
    expect_vec(t.flee, 60.0 * (1.0 / 3.0 - 1.0 / 40.0) / 3.0, 0.0);
    EXPECT_GT(t.total.x(), 0.0);
    EXPECT_LE(t.total.norm(), p.target.v_max + kEps);
  }
  // beyond the sensing range: nothing
  f.uavs = {det(1, 50, 100)};
  expect_vec(escape_terms(f, 0, p).flee, 0.0, 0.0);
}

TEST(EscapeTerms, FleeCommandHeadsEast) {
  Params p;
  p.target.escape = EscapeMode::Formation;
  p.target.heading_deg = 0.0;
  p.target.k_escape = 0.0;  // flee only
  SensorFrame f = frame_at(0, 100, 100);
  f.heading = kPi / 2.0;  // facing north
  f.uavs = {det(1, 95, 100)};
  const Command c = escape_command(f, 0, p);
  EXPECT_EQ(c.uav_id, target_id(0));
  EXPECT_EQ(c.tick, 17);
  EXPECT_GT(c.v, 0.0);
  EXPECT_LT(c.omega, 0.0);  // east is to the right of north: clockwise
}

TEST(EscapeTerms, SeparationInDispersedMode) {
  Params p;
  p.target.escape = EscapeMode::Dispersed;
  SensorFrame f = frame_at(0, 100, 100);
  f.targets = {det(target_id(1), 110, 100)};
  // range 2 R_form = 40, d = 10: 30 * (1/10 - 1/40) / 10 = 0.225 west
  const EscapeTerms t = escape_terms(f, 0, p);
  expect_vec(t.separation, -0.225, 0.0);
  expect_vec(t.cohesion, 0.0, 0.0);
}

TEST(EscapeTerms, CohesionKeepsTheFormationSpacing) {
  Params p;
  p.target.escape = EscapeMode::Formation;  // spacing 8, k_cohesion 0.5
  SensorFrame f = frame_at(0, 100, 100);
  // one mate 20 m east: 0.5 * (20 - 8) = 6 east
  f.targets = {det(target_id(1), 120, 100)};
  expect_vec(escape_terms(f, 0, p).cohesion, 6.0, 0.0);
  // one mate 4 m east: 0.5 * (4 - 8) = -2 (pushed apart)
  f.targets = {det(target_id(1), 104, 100)};
  expect_vec(escape_terms(f, 0, p).cohesion, -2.0, 0.0);
  // two mates, (110,100) and (100,104): mean((2,0), (0,-4)) = (1,-2), * 0.5
  f.targets = {det(target_id(1), 110, 100), det(target_id(2), 100, 104)};
  const EscapeTerms t = escape_terms(f, 0, p);
  expect_vec(t.cohesion, 0.5, -1.0);
  expect_vec(t.separation, 0.0, 0.0);
}

TEST(EscapeTerms, CohesionOnlyWithinTheSubGroup) {
  Params p;
  p.target.escape = EscapeMode::Group;  // groups {0, 0, 1}
  SensorFrame f = frame_at(0, 100, 100);
  // target 1 is a mate (20 m north: 0.5 * 12 = 6 north), target 2 is not
  f.targets = {det(target_id(1), 100, 120), det(target_id(2), 90, 100)};
  expect_vec(escape_terms(f, 0, p).cohesion, 0.0, 6.0);
  // target 2 alone in its group: no mate, no cohesion
  f = frame_at(2, 90, 100);
  f.targets = {det(target_id(0), 100, 100), det(target_id(1), 100, 120)};
  expect_vec(escape_terms(f, 2, p).cohesion, 0.0, 0.0);
}

TEST(EscapeTerms, ObstacleAndWall) {
  Params p;
  p.target.escape = EscapeMode::Formation;
  p.target.heading_deg = 0.0;
  SensorFrame f = frame_at(0, 100, 100);
  ObstacleDetection o;
  o.position = Vec2(115, 100);
  o.radius = 10;
  f.obstacles = {o};
  // d = 5, D_max = 40 / 2 = 20, beta 40: 40 * 225 / 125 = 72 west
  EscapeTerms t = escape_terms(f, 0, p);
  expect_vec(t.obstacle, -72.0, 0.0);
  // total (4 - 72, 0) clipped to v_max 6
  expect_vec(t.total, -6.0, 0.0);
  // wall: 5 m from the west wall, range 15, k 40: 40 * 10^2 / 5^3 = 32 east
  f = frame_at(0, 5, 100);
  t = escape_terms(f, 0, p);
  expect_vec(t.wall, 32.0, 0.0);
}

// ---------------------------------------------------------------- walls

TEST(SlideAlongWalls, TurnsIntoWallPartAlongTheWall) {
  const ArenaParams arena;  // 200 x 200
  // 15 m from the north wall, keep 10, slide 20: fade 0.5. (1, 4) -> north
  // part 2, the rest of the speed sqrt(17 - 4) along the wall (east).
  Vec2 v = slide_along_walls(Vec2(1, 4), Vec2(100, 185), 0.0, arena, 10, 20);
  expect_vec(v, std::sqrt(13.0), 2.0);
  // at keep: nothing into the wall, the full speed along it
  v = slide_along_walls(Vec2(-1, 4), Vec2(100, 190), 0.0, arena, 10, 20);
  expect_vec(v, -std::sqrt(17.0), 0.0);
  // straight into the wall: the side the target is heading to (west here)
  v = slide_along_walls(Vec2(0, 4), Vec2(100, 195), kPi - 0.5, arena, 10, 20);
  expect_vec(v, -4.0, 0.0);
  // away from the wall, or beyond slide: unchanged
  expect_vec(slide_along_walls(Vec2(1, -4), Vec2(100, 195), 0.0, arena, 10, 20), 1, -4);
  expect_vec(slide_along_walls(Vec2(1, 4), Vec2(100, 170), 0.0, arena, 10, 20), 1, 4);
  // into a corner (both walls at keep): nothing left, nothing restored
  expect_vec(slide_along_walls(Vec2(3, 4), Vec2(192, 192), 0.0, arena, 10, 20), 0, 0);
  // off (slide 0): unchanged even at the wall
  expect_vec(slide_along_walls(Vec2(0, 4), Vec2(100, 199), 0.0, arena, 10, 0), 0, 4);
}

TEST(EscapeTerms, PursuerBehindDoesNotPressTheTargetIntoTheWall) {
  Params p;  // wall_keep 10, wall_slide 20, wall_range 15
  p.target.escape = EscapeMode::Formation;
  p.target.heading_deg = 0.0;             // escape east, along the wall
  SensorFrame f = frame_at(0, 100, 190);  // 10 m from the north wall
  f.heading = kPi / 2.0 - 0.3;            // nose north-north-east
  f.uavs = {det(1, 100, 185)};            // a pursuer 5 m south of it
  const EscapeTerms t = escape_terms(f, 0, p);
  // the flee (2.1 m/s north) would press the target into the wall ...
  expect_vec(t.flee, 0.0, 60.0 * (1.0 / 5.0 - 1.0 / 40.0) / 5.0);
  // ... but nothing of the desired velocity points north (only the wall
  // term's push south, 1 m/s, is left), and its speed |(4, 2.1)| goes
  // along the wall
  EXPECT_LE(t.total.y(), 0.0);
  expect_vec(t.total, std::hypot(4.0, t.flee.y()), -1.0);
  // the command turns the target's nose away from the wall (clockwise)
  const Command c = escape_command(f, 0, p);
  EXPECT_GT(c.v, 0.0);
  EXPECT_LT(c.omega, 0.0);
}

TEST(EscapeTerms, EscapeHeadingIsReflectedOffAWall) {
  Params p;  // wall_keep 10, wall_slide 20
  p.target.escape = EscapeMode::Formation;
  p.target.heading_deg = 90.0;  // escape (0, 4), north
  // 10 m from the north wall (wall_keep): reversed, (0, -4)
  expect_vec(escape_terms(frame_at(0, 100, 190), 0, p).escape, 0.0, -4.0);
  // 15 m (midway): the part into the wall is gone
  expect_vec(escape_terms(frame_at(0, 100, 185), 0, p).escape, 0.0, 0.0);
  // 25 m: unchanged; heading away from a near wall: unchanged
  expect_vec(escape_terms(frame_at(0, 100, 175), 0, p).escape, 0.0, 4.0);
  expect_vec(escape_terms(frame_at(0, 100, 5), 0, p).escape, 0.0, 4.0);
  // off
  p.target.wall_slide = 0.0;
  expect_vec(escape_terms(frame_at(0, 100, 190), 0, p).escape, 0.0, 4.0);
}

TEST(EscapeCommand, RespectsLimitsOverRandomFrames) {
  Params p;
  Rng rng(11, 3);
  for (int mode = 0; mode < 3; ++mode) {
    p.target.escape = static_cast<EscapeMode>(mode);
    for (int k = 0; k < 2000; ++k) {
      const int index = k % 3;
      SensorFrame f = frame_at(index, rng.uniform(-5, 205), rng.uniform(-5, 205));
      f.heading = rng.uniform(-kPi, kPi);
      f.tick = k;
      const int n_uavs = static_cast<int>(rng.uniform(0, 4));
      for (int u = 0; u < n_uavs; ++u) {
        f.uavs.push_back(det(u + 1, f.position.x() + rng.uniform(-40, 40), f.position.y() + rng.uniform(-40, 40)));
      }
      for (int j = 0; j < 3; ++j) {
        if (j == index || rng.uniform() < 0.5) continue;
        f.targets.push_back(
            det(target_id(j), f.position.x() + rng.uniform(-30, 30), f.position.y() + rng.uniform(-30, 30)));
      }
      if (rng.uniform() < 0.5) {
        ObstacleDetection o;
        o.radius = 10;
        o.position = f.position + Vec2(rng.uniform(-25, 25), rng.uniform(-25, 25));
        f.obstacles.push_back(o);
      }
      const Command c = escape_command(f, index, p);
      ASSERT_EQ(c.uav_id, target_id(index));
      ASSERT_EQ(c.tick, k);
      ASSERT_TRUE(std::isfinite(c.v) && std::isfinite(c.omega));
      ASSERT_GE(c.v, 0.0);
      ASSERT_LE(c.v, p.target.v_max + 1e-12);
      ASSERT_LE(std::abs(c.omega), c.v / p.target.r_min + 1e-12);
    }
  }
}

}  // namespace
}  // namespace roundup::target
