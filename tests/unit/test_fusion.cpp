// Perception fusion: freshest observation wins, equal stamps go to the lower
// observer id, the picture does not depend on the order of the offers.
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <utility>
#include <vector>

#include "roundup/allocator/fusion.hpp"
#include "roundup/common/radio.hpp"
#include "roundup/common/rng.hpp"
#include "roundup_test/samples.hpp"

namespace roundup::allocator {
namespace {

using test::obs;

TEST(Fusion, FreshestObservationWins) {
  FusedPicture f;
  f.offer(3, obs(101, 10, 1, 1));
  f.offer(1, obs(101, 12, 2, 2));
  f.offer(2, obs(101, 11, 3, 3));  // older than the one kept: ignored
  const auto t = f.tracks();
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0].id, 101);
  EXPECT_EQ(t[0].stamp_tick, 12);
  EXPECT_EQ(t[0].observer_id, 1);
  EXPECT_EQ(t[0].position, Vec2(2, 2));
}

TEST(Fusion, EqualStampGoesToLowerObserver) {
  FusedPicture f;
  f.offer(5, obs(101, 10, 5, 5));
  f.offer(2, obs(101, 10, 2, 2));
  f.offer(7, obs(101, 10, 7, 7));
  const auto t = f.tracks();
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0].observer_id, 2);
  EXPECT_EQ(t[0].position, Vec2(2, 2));
}

TEST(Fusion, TracksAscendingById) {
  FusedPicture f;
  EXPECT_TRUE(f.empty());
  f.offer(1, obs(103, 1, 0, 0));
  f.offer(1, obs(101, 1, 0, 0));
  f.offer(2, obs(102, 1, 0, 0, 1, 2));
  const auto t = f.tracks();
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t[0].id, 101);
  EXPECT_EQ(t[1].id, 102);
  EXPECT_EQ(t[2].id, 103);
  EXPECT_EQ(t[1].velocity, Vec2(1, 2));
  EXPECT_FALSE(f.empty());
}

TEST(Fusion, OrderOfOffersDoesNotMatter) {
  Rng rng(31);
  std::vector<std::pair<int, TargetObservation>> offers;
  for (int i = 0; i < 40; ++i) {
    const int observer = 1 + static_cast<int>(rng.uniform() * 5);
    const int id = 101 + static_cast<int>(rng.uniform() * 3);
    const int64_t stamp = static_cast<int64_t>(rng.uniform() * 4);  // many equal stamps
    offers.emplace_back(
        observer, obs(id, stamp, rng.uniform(0, 200), rng.uniform(0, 200), rng.uniform(-1, 1), rng.uniform(-1, 1)));
  }
  // Same stamp and observer but different data (a misbehaving observer).
  offers.emplace_back(1, obs(104, 9, 1, 1));
  offers.emplace_back(1, obs(104, 9, 2, 2));
  FusedPicture ref;
  for (const auto& [o, ob] : offers) ref.offer(o, ob);
  for (int trial = 0; trial < 50; ++trial) {
    for (std::size_t i = offers.size() - 1; i > 0; --i) {
      std::swap(offers[i], offers[rng.next() % (i + 1)]);
    }
    FusedPicture f;
    for (const auto& [o, ob] : offers) f.offer(o, ob);
    ASSERT_EQ(f.digest(), ref.digest());
  }
  // And the winner is what the rule says, checked against the raw offers.
  for (const auto& t : ref.tracks()) {
    for (const auto& [o, ob] : offers) {
      if (ob.target_id != t.id) continue;
      EXPECT_TRUE(ob.stamp_tick < t.stamp_tick || (ob.stamp_tick == t.stamp_tick && o >= t.observer_id));
    }
  }
}

TEST(Fusion, ExpireDropsOldTracks) {
  FusedPicture f;
  f.offer(1, obs(101, 10, 0, 0));
  f.offer(1, obs(102, 50, 0, 0));
  f.offer(1, obs(103, 45, 0, 0));
  f.expire(95, 50);  // keeps stamps >= 45
  auto t = f.tracks();
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[0].id, 102);
  EXPECT_EQ(t[1].id, 103);
  f.expire(96, 50);
  t = f.tracks();
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0].id, 102);
  f.erase(102);
  EXPECT_TRUE(f.empty());
}

TEST(Fusion, DigestSeesEveryField) {
  FusedPicture base;
  base.offer(2, obs(101, 10, 1, 2, 3, 4));
  const uint64_t d = base.digest();
  auto digest_of = [](int observer, const TargetObservation& o) {
    FusedPicture f;
    f.offer(observer, o);
    return f.digest();
  };
  EXPECT_EQ(digest_of(2, obs(101, 10, 1, 2, 3, 4)), d);
  EXPECT_NE(digest_of(3, obs(101, 10, 1, 2, 3, 4)), d);
  EXPECT_NE(digest_of(2, obs(102, 10, 1, 2, 3, 4)), d);
  EXPECT_NE(digest_of(2, obs(101, 11, 1, 2, 3, 4)), d);
  EXPECT_NE(digest_of(2, obs(101, 10, 1.0000001, 2, 3, 4)), d);
  EXPECT_NE(digest_of(2, obs(101, 10, 1, 2, 3, 4.5)), d);
  EXPECT_NE(FusedPicture().digest(), d);
}

TEST(Fusion, NonFiniteObservationsAreIgnored) {
  FusedPicture f;
  f.offer(1, obs(101, 5, 1, 1));
  f.offer(1, obs(101, 9, std::numeric_limits<double>::quiet_NaN(), 1));
  f.offer(1, obs(102, 9, 1, 1, std::numeric_limits<double>::infinity(), 0));
  const auto t = f.tracks();
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0].stamp_tick, 5);
}

}  // namespace
}  // namespace roundup::allocator

// The radio model's loss: deterministic, per link and tick, near its rate,
// and nothing lost at 0.
TEST(RadioLoss, DeterministicPerLinkAndNearItsRate) {
  int lost = 0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    EXPECT_FALSE(roundup::link_lost(7, 1, 2, k, 0.0));
    const bool l = roundup::link_lost(7, 1, 2, k, 0.2);
    EXPECT_EQ(l, roundup::link_lost(7, 1, 2, k, 0.2));
    lost += l ? 1 : 0;
  }
  EXPECT_NEAR(lost / static_cast<double>(n), 0.2, 0.02);
  int differ = 0;  // the two directions of a link and another seed fail independently
  for (int k = 0; k < 1000; ++k) {
    differ += roundup::link_lost(7, 1, 2, k, 0.5) != roundup::link_lost(7, 2, 1, k, 0.5) ? 1 : 0;
    differ += roundup::link_lost(7, 1, 2, k, 0.5) != roundup::link_lost(8, 1, 2, k, 0.5) ? 1 : 0;
  }
  EXPECT_GT(differ, 700);
}

// The radio graph's components: a chain links through its middle, a pair
// apart is its own component, the order is by smallest id whatever the input
// order, and range 0 links everybody.
TEST(RadioComponents, ChainsLinkPairsApartStaySeparate) {
  const std::vector<std::pair<int, roundup::Vec2>> uavs{{6, {300, 0}}, {3, {90, 0}}, {1, {0, 0}},
                                                        {5, {260, 0}}, {2, {45, 0}}, {4, {135, 0}}};
  const auto c = roundup::radio_components(uavs, 50.0);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[0], (std::vector<int>{1, 2, 3, 4}));
  EXPECT_EQ(c[1], (std::vector<int>{5, 6}));
  EXPECT_EQ(roundup::radio_components(uavs, 0.0).size(), 1u);
  EXPECT_EQ(roundup::radio_components(uavs, 10.0).size(), 6u);
  EXPECT_TRUE(roundup::radio_components({}, 50.0).empty());
}
