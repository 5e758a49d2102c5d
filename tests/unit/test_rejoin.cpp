// World::rejoin (a restarted UAV process, or a stalled one that says it is
// still here): a lost UAV is live again where it hovers, or where it was
// removed; nothing else can rejoin. dds::StillHere: when a running process
// that the world left out says so, and which of its frames are stale.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>

#include "roundup/common/params.hpp"
#include "roundup/dds/session.hpp"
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

using Clock = std::chrono::steady_clock;

TEST(StillHere, AsksAtOnceWhenLeftOutThenEveryHalfSecondUntilLiveAgain) {
  dds::StillHere s(4, 0.5);
  const Clock::time_point t0{};
  const auto at = [&](double sec) {
    return t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(sec));
  };
  EXPECT_FALSE(s.on_clock(0, {1, 2, 3, 4}, at(0)));
  EXPECT_FALSE(s.on_clock(1, {1, 2, 3, 4}, at(0.01)));
  EXPECT_EQ(s.stale_through(), -1);
  EXPECT_TRUE(s.on_clock(2, {1, 2, 3}, at(0.02)));  // left out: at once
  EXPECT_TRUE(s.asking());
  EXPECT_EQ(s.stale_through(), 2);
  EXPECT_FALSE(s.on_clock(3, {1, 2, 3}, at(0.3)));  // not again within 0.5 s
  EXPECT_TRUE(s.on_clock(4, {1, 2, 3}, at(0.53)));  // 0.51 s after the first
  EXPECT_FALSE(s.on_clock(5, {1, 2, 3}, at(0.9)));
  EXPECT_EQ(s.stale_through(), 5);
  EXPECT_FALSE(s.on_clock(3, {1, 2, 3}, at(1.2)));  // an older clock taken late changes nothing
  EXPECT_EQ(s.stale_through(), 5);
  EXPECT_FALSE(s.on_clock(6, {1, 2, 3, 4}, at(1.3)));  // taken back
  EXPECT_FALSE(s.asking());
  EXPECT_EQ(s.stale_through(), 5);              // frames of tick 6 on are fresh
  EXPECT_TRUE(s.on_clock(9, {1, 2}, at(1.4)));  // lost again: asks at once again
}

TEST(StillHere, AProcessThatWasNeverLiveDoesNotAsk) {
  // A restarted process joins a run in which its UAV is lost: its hello
  // (not a still-here) brings it back.
  dds::StillHere s(3);
  EXPECT_FALSE(s.on_clock(40, {1, 2}, Clock::time_point{}));
  EXPECT_FALSE(s.on_clock(41, {1, 2}, Clock::time_point{} + std::chrono::seconds(5)));
  EXPECT_FALSE(s.asking());
  EXPECT_EQ(s.stale_through(), -1);
}

// A stall past the participant lease: the main loop's pass after it sees a
// gap of at least the lease (and only that pass); a busy loop never does.
TEST(StallWatch, TellsAPassThatCameALeaseOrMoreAfterThePreviousOne) {
  dds::StallWatch w(1.5);
  const Clock::time_point t0{};
  const auto at = [&](double sec) {
    return t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(sec));
  };
  EXPECT_FALSE(w.past_lease(at(100.0)));  // the first pass has no previous one
  EXPECT_DOUBLE_EQ(w.gap_s(), 0.0);
  EXPECT_FALSE(w.past_lease(at(100.1)));
  EXPECT_FALSE(w.past_lease(at(101.5)));  // 1.4 s: a short stall (StillHere's case)
  EXPECT_NEAR(w.gap_s(), 1.4, 1e-9);
  EXPECT_TRUE(w.past_lease(at(104.0)));  // 2.5 s: past the lease
  EXPECT_NEAR(w.gap_s(), 2.5, 1e-9);
  EXPECT_FALSE(w.past_lease(at(104.1)));  // measured from the pass before
  EXPECT_TRUE(w.past_lease(at(105.6)));   // exactly the lease counts
}

}  // namespace
}  // namespace roundup::world
