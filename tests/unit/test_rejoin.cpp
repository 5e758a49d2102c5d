// World::rejoin (a restarted UAV process): a lost UAV is live again where it
// hovers, or where it was removed; nothing else can rejoin.
#include <gtest/gtest.h>

#include <algorithm>

#include "roundup/common/params.hpp"
#include "roundup/world/world.hpp"

namespace roundup::world {
namespace {

bool live(const World& w, int id) {
  const auto ids = w.live_ids();
  return std::binary_search(ids.begin(), ids.end(), id);
}

int count_events(World& w, const std::string& kind, int id) {
  int n = 0;
  for (const auto& e : w.take_new_events()) n += (e.kind == kind && e.uav_id == id) ? 1 : 0;
  return n;
}

TEST(Rejoin, LostUavIsLiveAgainWhereItHovers) {
  Params p;
  p.uav.count = 4;
  p.target.count = 1;
  World w(p);
  w.take_new_events();
  EXPECT_FALSE(w.rejoin(2, "not lost"));  // a live UAV cannot rejoin
  w.mark_lost(2, "test");
  EXPECT_FALSE(live(w, 2));
  const Vec2 at = w.body(2).position;
  for (int k = 0; k < 5; ++k) w.step({});
  EXPECT_EQ(w.body(2).position, at);  // hovers
  EXPECT_TRUE(w.rejoin(2, "restarted"));
  EXPECT_TRUE(live(w, 2));
  EXPECT_FALSE(w.body(2).lost);
  EXPECT_EQ(w.body(2).position, at);
  EXPECT_EQ(count_events(w, "uav_rejoined", 2), 1);
  EXPECT_FALSE(w.rejoin(2, "twice"));
  EXPECT_FALSE(w.rejoin(77, "not in the roster"));
}

TEST(Rejoin, RemovedUavComesBackWhereItWasRemoved) {
  Params p;
  p.uav.count = 4;
  p.target.count = 1;
  p.runtime.lost_remove_after = 0.3;
  World w(p);
  w.mark_lost(3, "test");
  for (int k = 0; k < 5; ++k) w.step({});
  ASSERT_FALSE(w.body(3).alive);  // removed
  const Vec2 at = w.body(3).position;
  w.take_new_events();
  EXPECT_TRUE(w.rejoin(3, "restarted"));
  EXPECT_TRUE(w.body(3).alive);
  EXPECT_TRUE(live(w, 3));
  EXPECT_EQ(w.body(3).position, at);
  EXPECT_EQ(count_events(w, "uav_rejoined", 3), 1);
}

}  // namespace
}  // namespace roundup::world
