// The referee's geometry on constructed configurations (docs/design.md
// "Referee": at least 3 pursuers within R_capture, largest angular
// gap seen from the target below 180 degrees).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "roundup/world/referee.hpp"

namespace roundup::world {
namespace {

Vec2 at_bearing(const Vec2& c, double deg, double r) {
  return c + r * Vec2(std::cos(deg2rad(deg)), std::sin(deg2rad(deg)));
}

TEST(LargestAngularGap, ThreeEvenlySpacedPursuersLeave120Degrees) {
  const Vec2 c(50, 50);
  const std::vector<Vec2> pts{at_bearing(c, 10, 10), at_bearing(c, 130, 12), at_bearing(c, 250, 8)};
  EXPECT_NEAR(largest_angular_gap(c, pts), deg2rad(120), 1e-9);
}

TEST(LargestAngularGap, GapAcrossMinusPiIsFound) {
  const Vec2 c(0, 0);
  // Bearings 170, -170 (= 190) and 0: gaps 170, 20, 170 degrees.
  const std::vector<Vec2> pts{at_bearing(c, 170, 5), at_bearing(c, -170, 5), at_bearing(c, 0, 5)};
  EXPECT_NEAR(largest_angular_gap(c, pts), deg2rad(170), 1e-9);
  // Bearings 100 and -100: gaps 160 (across +-180) and 200.
  EXPECT_NEAR(largest_angular_gap(c, {at_bearing(c, 100, 5), at_bearing(c, -100, 5)}), deg2rad(200), 1e-9);
}

TEST(LargestAngularGap, FewerThanTwoPointsIsFullCircle) {
  EXPECT_DOUBLE_EQ(largest_angular_gap(Vec2(0, 0), {}), 2 * kPi);
  EXPECT_DOUBLE_EQ(largest_angular_gap(Vec2(0, 0), {Vec2(3, 4)}), 2 * kPi);
}

TEST(Enclosed, ThreePursuersAt120DegreesEnclose) {
  const Vec2 t(100, 100);
  const std::vector<Vec2> p{at_bearing(t, 90, 10), at_bearing(t, 210, 10), at_bearing(t, 330, 10)};
  EXPECT_TRUE(enclosed(t, p, 25.0, 3));
}

TEST(Enclosed, ThreePursuersInA170DegreeArcDoNot) {
  const Vec2 t(100, 100);
  const std::vector<Vec2> p{at_bearing(t, 0, 10), at_bearing(t, 85, 10), at_bearing(t, 170, 10)};
  EXPECT_FALSE(enclosed(t, p, 25.0, 3));
}

TEST(Enclosed, TwoPursuersNeverEnclose) {
  const Vec2 t(100, 100);
  EXPECT_FALSE(enclosed(t, {at_bearing(t, 0, 10), at_bearing(t, 179, 10)}, 25.0, 3));
  // Even when the rule is relaxed to 2, two bearings always leave >= 180 deg.
  EXPECT_FALSE(enclosed(t, {at_bearing(t, 0, 10), at_bearing(t, 179, 10)}, 25.0, 2));
}

TEST(Enclosed, OnePursuerBeyondTheRadiusDoesNotCount) {
  const Vec2 t(100, 100);
  const std::vector<Vec2> p{at_bearing(t, 90, 10), at_bearing(t, 210, 10), at_bearing(t, 330, 26)};
  EXPECT_FALSE(enclosed(t, p, 25.0, 3));
  // ... and a fourth one inside the radius restores the enclosure.
  std::vector<Vec2> q = p;
  q.push_back(at_bearing(t, 320, 20));
  EXPECT_TRUE(enclosed(t, q, 25.0, 3));
}

TEST(Enclosed, ExactlyHalfCircleGapIsNotInside) {
  const Vec2 t(0, 0);
  // Bearings 0, 90 and 180: the target lies on the hull's edge.
  const std::vector<Vec2> p{Vec2(10, 0), Vec2(0, 10), Vec2(-10, 0)};
  EXPECT_NEAR(largest_angular_gap(t, p), kPi, 1e-12);
  EXPECT_FALSE(enclosed(t, p, 25.0, 3));
  // A hair past the edge is inside.
  const std::vector<Vec2> q{Vec2(10, -0.01), Vec2(0, 10), Vec2(-10, -0.01)};
  EXPECT_TRUE(enclosed(t, q, 25.0, 3));
}

TEST(Enclosed, MorePursuersRequiredThanPresent) {
  const Vec2 t(0, 0);
  const std::vector<Vec2> p{at_bearing(t, 90, 10), at_bearing(t, 210, 10), at_bearing(t, 330, 10)};
  EXPECT_FALSE(enclosed(t, p, 25.0, 4));
}

}  // namespace
}  // namespace roundup::world
