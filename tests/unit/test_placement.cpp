// Placement's parts (placement.hpp): the target formations and sub-groups,
// and place_world() as the World starts from it.
#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

#include "roundup/world/placement.hpp"
#include "roundup/world/world.hpp"

namespace roundup::world {
namespace {

TEST(FormationOffsets, CompactAndCentred) {
  for (int n : {1, 2, 3, 7}) {
    const std::vector<Vec2> off = formation_offsets(n, 8.0);
    ASSERT_EQ(off.size(), static_cast<std::size_t>(n));
    Vec2 centroid(0, 0);
    for (const Vec2& v : off) centroid += v;
    EXPECT_LT(centroid.norm(), 1e-9) << n;
    // Neighbours `spacing` apart, nobody closer.
    double closest = 1e9;
    for (std::size_t i = 0; i < off.size(); ++i)
      for (std::size_t j = i + 1; j < off.size(); ++j) closest = std::min(closest, (off[i] - off[j]).norm());
    if (n > 1) {
      EXPECT_NEAR(closest, 8.0, 1e-9) << n;
    }
  }
}

TEST(TargetGroups, ByEscapeMode) {
  TargetParams tp;
  tp.count = 4;
  tp.escape = EscapeMode::Dispersed;
  EXPECT_EQ(target_groups(tp), (std::vector<int>{1, 1, 1, 1}));
  tp.escape = EscapeMode::Formation;
  EXPECT_EQ(target_groups(tp), (std::vector<int>{4}));
  tp.escape = EscapeMode::Group;
  EXPECT_EQ(target_groups(tp), (std::vector<int>{3, 1}));  // default: all but one, and one
  tp.groups = {2, 2};
  EXPECT_EQ(target_groups(tp), (std::vector<int>{2, 2}));
  tp.groups = {2, 1};
  EXPECT_THROW(target_groups(tp), std::runtime_error);
  tp.groups = {4, 0};
  EXPECT_THROW(target_groups(tp), std::runtime_error);
  tp.count = 0;
  EXPECT_TRUE(target_groups(tp).empty());
}

TEST(PlaceWorld, IsWhatTheWorldStartsFrom) {
  Params p;
  p.seed = 7;
  const Placement placed = place_world(p);
  const World w(p);
  ASSERT_EQ(placed.bodies.size(), w.bodies().size());
  for (std::size_t k = 0; k < placed.bodies.size(); ++k) {
    EXPECT_EQ(placed.bodies[k].id, w.bodies()[k].id);
    EXPECT_EQ(placed.bodies[k].position, w.bodies()[k].start);
    EXPECT_EQ(placed.bodies[k].heading, w.bodies()[k].heading);
  }
  ASSERT_EQ(placed.obstacles.size(), w.obstacles().size());
  for (std::size_t k = 0; k < placed.obstacles.size(); ++k)
    EXPECT_EQ(placed.obstacles[k].position, w.obstacles()[k].position);
}

}  // namespace
}  // namespace roundup::world
