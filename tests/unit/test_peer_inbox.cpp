// PeerInbox (agent/peer_inbox.hpp): what a mission UAV waits for before it
// decides at tick k, without DDS.
#include "roundup/agent/peer_inbox.hpp"

#include <gtest/gtest.h>

namespace roundup::agent {
namespace {

Perception perception(int id, int64_t tick) {
  Perception p;
  p.uav_id = id;
  p.tick = tick;
  return p;
}

Bid bid(int id, int64_t tick) {
  Bid b;
  b.uav_id = id;
  b.tick = tick;
  return b;
}

constexpr double kWait = 0.5;

TEST(ByTick, KeepsTheLastEightAndFindsTheLatestAtOrBefore) {
  ByTick<Perception> b;
  for (int64_t t = 0; t < 12; t += 2) b.put(perception(1, t));  // 0 2 ... 10
  ASSERT_NE(b.at(4), nullptr);
  EXPECT_EQ(b.at(5), nullptr);
  EXPECT_EQ(b.latest_at_or_before(5)->tick, 4);
  EXPECT_EQ(b.latest_at_or_before(100)->tick, 10);
  for (int64_t t = 12; t < 30; ++t) b.put(perception(1, t));
  EXPECT_EQ(b.items.size(), 8u);
  EXPECT_EQ(b.at(10), nullptr);
  EXPECT_EQ(b.latest_at_or_before(21), nullptr);
}

TEST(PeerInbox, NoClockNoDecision) {
  const PeerInbox in(1, true, false, kWait);
  EXPECT_EQ(in.clock_for(3, 10.0).live, nullptr);
}

TEST(PeerInbox, LockstepTakesTheClockOfTheFrameTick) {
  PeerInbox in(1, true, false, kWait);
  in.put_clock(4, {1, 2, 101});
  in.put_clock(5, {1, 2, 3, 101});
  const auto c = in.clock_for(5, 0.0);
  ASSERT_NE(c.live, nullptr);
  EXPECT_EQ(c.tick, 5);
  EXPECT_FALSE(c.substitute);
  EXPECT_EQ(c.live->size(), 4u);
}

TEST(PeerInbox, LockstepWaitsPeerWaitForAMissingClockThenTakesTheNewestBefore) {
  PeerInbox in(1, true, false, kWait);
  in.put_clock(3, {1, 2});
  in.put_clock(7, {1, 2, 3});
  EXPECT_EQ(in.clock_for(5, 0.1).live, nullptr);  // still waiting
  const auto c = in.clock_for(5, kWait);
  ASSERT_NE(c.live, nullptr);
  EXPECT_EQ(c.tick, 3);
  EXPECT_TRUE(c.substitute);
  // none before it: nothing to go on
  EXPECT_EQ(in.clock_for(2, 10.0).live, nullptr);
}

TEST(PeerInbox, RealtimeTakesTheNewestClockAtOnce) {
  PeerInbox in(1, false, false, kWait);
  in.put_clock(3, {1, 2});
  in.put_clock(7, {1, 2, 3});
  const auto c = in.clock_for(5, 0.0);
  ASSERT_NE(c.live, nullptr);
  EXPECT_EQ(c.tick, 7);
  EXPECT_FALSE(c.substitute);
  // realtime never waits for peers
  EXPECT_TRUE(in.ready(5, *c.live, 0.0));
}

TEST(PeerInbox, KeepsTheLastEightClocks) {
  PeerInbox in(1, true, false, kWait);
  for (int64_t t = 0; t < 20; ++t) in.put_clock(t, {1});
  EXPECT_EQ(in.clock_for(11, 0.0).live, nullptr);  // dropped; 12..19 kept, none before 11
  EXPECT_EQ(in.clock_for(12, 0.0).tick, 12);
}

TEST(PeerInbox, LockstepWaitsForEveryLivePeersPreviousTickPerception) {
  PeerInbox in(1, true, false, kWait);
  const std::vector<int> live{1, 2, 3, 101};
  in.put_clock(4, live);
  in.put_clock(5, live);
  EXPECT_TRUE(in.complete(0, live));  // tick 0: nothing to wait for
  EXPECT_FALSE(in.complete(5, live));
  in.put(perception(2, 4));
  EXPECT_FALSE(in.complete(5, live));
  EXPECT_FALSE(in.ready(5, live, 0.4));
  EXPECT_TRUE(in.ready(5, live, kWait));  // waited long enough
  in.put(perception(3, 3));               // not tick 4's
  EXPECT_FALSE(in.complete(5, live));
  in.put(perception(3, 4));
  EXPECT_TRUE(in.complete(5, live));  // targets and itself are not waited for
}

TEST(PeerInbox, APeerThatRejoinedAtTickKIsNotWaitedFor) {
  PeerInbox in(1, true, false, kWait);
  in.put_clock(4, {1, 2});
  in.put_clock(5, {1, 2, 3});
  in.put(perception(2, 4));
  EXPECT_TRUE(in.complete(5, {1, 2, 3}));
  // without the clock of k-1, every peer live at k counts
  PeerInbox no_prev(1, true, false, kWait);
  no_prev.put_clock(5, {1, 2, 3});
  no_prev.put(perception(2, 4));
  EXPECT_FALSE(no_prev.complete(5, {1, 2, 3}));
}

TEST(PeerInbox, AuctionWaitsForTheBidsToo) {
  PeerInbox in(1, true, true, kWait);
  const std::vector<int> live{1, 2};
  in.put_clock(4, live);
  in.put(perception(2, 4));
  EXPECT_FALSE(in.complete(5, live));
  in.put(bid(2, 4));
  EXPECT_TRUE(in.complete(5, live));
}

TEST(PeerInbox, GatherTakesEachLivePeersLatestAndNamesTheLateOnes) {
  PeerInbox in(1, true, true, kWait);
  const std::vector<int> live{1, 2, 3, 4, 101};
  in.put_clock(9, {1, 2, 3, 101});  // 4 rejoined at 10
  in.put_clock(10, live);
  in.put(perception(1, 9));  // its own: never gathered
  in.put(perception(2, 9));
  in.put(perception(2, 10));  // newer than k-1: not taken
  in.put(perception(3, 7));   // late
  in.put(bid(2, 9));
  in.put(bid(3, 8));
  in.put(perception(5, 9));  // not live
  const auto g = in.gather(10, live);
  ASSERT_EQ(g.perceptions.size(), 2u);
  EXPECT_EQ(g.perceptions[0].uav_id, 2);
  EXPECT_EQ(g.perceptions[0].tick, 9);
  EXPECT_EQ(g.perceptions[1].uav_id, 3);
  EXPECT_EQ(g.perceptions[1].tick, 7);
  ASSERT_EQ(g.bids.size(), 2u);
  EXPECT_EQ(g.bids[1].tick, 8);
  EXPECT_EQ(g.late, std::vector<int>{3});  // 4 was not live at 9
}

TEST(PeerInbox, GatherTakesNoBidsWithoutAuctionAndNamesNoneLateInRealtime) {
  PeerInbox in(1, false, false, kWait);
  in.put_clock(10, {1, 2});
  in.put(bid(2, 9));
  const auto g = in.gather(10, {1, 2});
  EXPECT_TRUE(g.perceptions.empty());
  EXPECT_TRUE(g.bids.empty());
  EXPECT_TRUE(g.late.empty());
}

}  // namespace
}  // namespace roundup::agent
