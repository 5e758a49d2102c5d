// The slot problem's API (layout digest, columns, pins, scoring against a
// truth) and method auction: on random instances with capacities the
// synchronous auction settles within its round bound and is within
// n * epsilon of the exact optimum (Bertsekas); its result is conflict-free.
#include <gtest/gtest.h>
#include <map>

#include <algorithm>
#include <cmath>
#include <set>
#include <vector>

#include "roundup/allocator/allocation.hpp"
#include "roundup/allocator/auction.hpp"
#include "roundup/common/rng.hpp"

namespace roundup::allocator {
namespace {

const ArenaParams kArena{};

AllocationParams still_params() {
  AllocationParams ap;
  ap.lookahead = 0.0;
  return ap;
}

struct Instance {
  std::vector<PursuerState> pursuers;
  std::vector<TargetTrack> targets;
};

/// n pursuers and m targets uniform in the arena, previous targets at random.
Instance random_instance(uint64_t seed, int n, int m) {
  Rng rng(seed, 7);
  Instance in;
  for (int j = 0; j < m; ++j) {
    TargetTrack t;
    t.id = 101 + j;
    t.position = Vec2(rng.uniform(20, 180), rng.uniform(20, 180));
    in.targets.push_back(t);
  }
  for (int i = 0; i < n; ++i) {
    PursuerState p;
    p.id = i + 1;
    p.position = Vec2(rng.uniform(0, 200), rng.uniform(0, 200));
    p.previous_target = rng.uniform(0, 1) < 0.5 ? -1 : 101 + static_cast<int>(rng.uniform(0, m - 0.001));
    in.pursuers.push_back(p);
  }
  return in;
}

TEST(SlotProblem, SearchReserveLeavesOnlySparePursuersWithoutASlot) {
  // 9 pursuers, 2 known targets, k = 3: 3 spare. A reserve of 3 leaves 6
  // slots; a larger one is clamped to the spare pursuers; with 3 known
  // targets there is none to spare.
  const Instance two = random_instance(11, 9, 2);
  const AllocationParams ap = still_params();
  EXPECT_EQ(build_slot_problem(two.pursuers, two.targets, 0, 0.1, ap, kArena).slots.size(), 9u);
  EXPECT_EQ(build_slot_problem(two.pursuers, two.targets, 0, 0.1, ap, kArena, 3).slots.size(), 6u);
  EXPECT_EQ(build_slot_problem(two.pursuers, two.targets, 0, 0.1, ap, kArena, 9).slots.size(), 6u);
  const Instance three = random_instance(12, 9, 3);
  EXPECT_EQ(build_slot_problem(three.pursuers, three.targets, 0, 0.1, ap, kArena, 3).slots.size(), 9u);
  // The exact assignment leaves exactly the reserve unassigned, each known
  // target with its k pursuers.
  const Allocation a = allocate_hungarian(two.pursuers, two.targets, 0, 0.1, ap, kArena, {}, 3);
  int free = 0;
  std::map<int, int> per_target;
  for (const auto& x : a.assignments) {
    if (x.cluster < 0)
      ++free;
    else
      ++per_target[x.target_id];
  }
  EXPECT_EQ(free, 3);
  EXPECT_EQ(per_target[101], 3);
  EXPECT_EQ(per_target[102], 3);
}

double optimum(const SlotProblem& pr) {
  const auto col = solve_assignment(pr.cost);
  double c = 0;
  for (std::size_t i = 0; i < col.size(); ++i)
    if (col[i] >= 0) c += pr.cost(static_cast<Eigen::Index>(i), col[i]);
  return c;
}

std::vector<Pin> pins_of(const Allocation& a) {
  std::vector<Pin> out;
  for (const auto& x : a.assignments)
    out.push_back(
        Pin{x.pursuer_id, x.cluster >= 0 ? a.clusters[static_cast<std::size_t>(x.cluster)].key() : -1, x.slot});
  return out;
}

// ------------------------------------------------------------ slot problem

TEST(SlotProblem, ColumnsFollowClustersAndCapacities) {
  const Instance in = random_instance(3, 9, 3);
  const SlotProblem pr = build_slot_problem(in.pursuers, in.targets, 0, 0.1, still_params(), kArena);
  ASSERT_EQ(pr.slots.size(), 9u);
  int col = 0;
  for (const auto& cl : pr.frame.clusters)
    for (int q = 0; q < cl.capacity; ++q) EXPECT_EQ(pr.column(cl.key(), q), col++);
  EXPECT_EQ(pr.column(pr.frame.clusters[0].key(), pr.frame.clusters[0].capacity), -1);
  EXPECT_EQ(pr.column(999, 0), -1);
  EXPECT_EQ(pr.row(4), 3);
  EXPECT_EQ(pr.row(42), -1);
}

TEST(SlotProblem, LayoutDigestIgnoresPositionsButNotStructure) {
  Instance in = random_instance(4, 9, 3);
  const auto ap = still_params();
  const uint64_t d0 = build_slot_problem(in.pursuers, in.targets, 0, 0.1, ap, kArena).layout_digest();
  in.pursuers[0].position += Vec2(3, -2);  // same clusters and capacities
  EXPECT_EQ(build_slot_problem(in.pursuers, in.targets, 0, 0.1, ap, kArena).layout_digest(), d0);
  in.targets[1].position = in.targets[0].position + Vec2(5, 0);  // 101 and 102 now one cluster
  EXPECT_NE(build_slot_problem(in.pursuers, in.targets, 0, 0.1, ap, kArena).layout_digest(), d0);
}

TEST(SlotProblem, HungarianIsTheOptimumOfItsProblem) {
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    const Instance in = random_instance(seed, 7 + static_cast<int>(seed % 5), 2 + static_cast<int>(seed % 3));
    const auto ap = still_params();
    const SlotProblem pr = build_slot_problem(in.pursuers, in.targets, 0, 0.1, ap, kArena);
    const Allocation a = allocate_hungarian(in.pursuers, in.targets, 0, 0.1, ap, kArena);
    EXPECT_NEAR(a.total_cost, optimum(pr), 1e-9) << seed;
    if (pr.cost.rows() <= 8) {
      EXPECT_NEAR(a.total_cost, brute_force_min_cost(pr.cost), 1e-9) << seed;
    }
  }
}

// ------------------------------------------------------------------- pins

TEST(Pins, APinnedPursuerGetsItsSlotAndTheRestIsOptimal) {
  const Instance in = random_instance(11, 6, 2);
  const auto ap = still_params();
  const SlotProblem pr = build_slot_problem(in.pursuers, in.targets, 0, 0.1, ap, kArena);
  const Allocation free = allocate_hungarian(in.pursuers, in.targets, 0, 0.1, ap, kArena);
  // Pin pursuer 1 to a slot it does not take in the free optimum.
  const Assignment* f1 = free.find(1);
  ASSERT_NE(f1, nullptr);
  int want = -1;
  for (int j = 0; j < static_cast<int>(pr.slots.size()); ++j)
    if (!(pr.slots[static_cast<std::size_t>(j)].cluster == f1->cluster &&
          pr.slots[static_cast<std::size_t>(j)].index == f1->slot))
      want = j;
  ASSERT_GE(want, 0);
  const Slot& ws = pr.slots[static_cast<std::size_t>(want)];
  const int key = pr.frame.clusters[static_cast<std::size_t>(ws.cluster)].key();
  const Allocation pinned = allocate_hungarian(in.pursuers, in.targets, 0, 0.1, ap, kArena, {Pin{1, key, ws.index}});
  const Assignment* p1 = pinned.find(1);
  ASSERT_NE(p1, nullptr);
  EXPECT_EQ(pinned.clusters[static_cast<std::size_t>(p1->cluster)].key(), key);
  EXPECT_EQ(p1->slot, ws.index);
  // Brute force over the others with that pair fixed.
  Eigen::MatrixXd rest(5, 5);
  for (int i = 1, r = 0; i < 6; ++i, ++r)
    for (int j = 0, c = 0; j < 6; ++j) {
      if (j == want) continue;
      rest(r, c++) = pr.cost(i, j);
    }
  EXPECT_NEAR(pinned.total_cost, pr.cost(0, want) + brute_force_min_cost(rest), 1e-9);
  EXPECT_GE(pinned.total_cost, free.total_cost - 1e-9);
}

TEST(Pins, UnknownOrRepeatedPinsAreIgnored) {
  const Instance in = random_instance(12, 6, 2);
  const auto ap = still_params();
  const Allocation free = allocate_hungarian(in.pursuers, in.targets, 0, 0.1, ap, kArena);
  const Allocation odd = allocate_hungarian(in.pursuers, in.targets, 0, 0.1, ap, kArena,
                                            {Pin{77, 101, 0}, Pin{1, 999, 0}, Pin{2, 101, 99}});
  EXPECT_EQ(odd.digest(), free.digest());
}

// ------------------------------------------------------------------ score

TEST(Score, OptimumScoresItsCostAndDefectsAreNamed) {
  const Instance in = random_instance(21, 9, 3);
  const auto ap = still_params();
  const SlotProblem truth = build_slot_problem(in.pursuers, in.targets, 0, 0.1, ap, kArena);
  const Allocation best = allocate_hungarian(in.pursuers, in.targets, 0, 0.1, ap, kArena);
  Score s = score_against(truth, pins_of(best));
  ASSERT_TRUE(s.feasible) << s.reason;
  EXPECT_NEAR(s.cost, optimum(truth), 1e-9);

  auto dup = pins_of(best);
  dup[1].cluster_key = dup[0].cluster_key;
  dup[1].slot = dup[0].slot;
  s = score_against(truth, dup);
  EXPECT_FALSE(s.feasible);
  EXPECT_NE(s.reason.find("two UAVs claim slot"), std::string::npos) << s.reason;

  auto missing = pins_of(best);
  missing[2].cluster_key = 555;
  s = score_against(truth, missing);
  EXPECT_FALSE(s.feasible);
  EXPECT_NE(s.reason.find("not in the true layout"), std::string::npos) << s.reason;

  auto idle = pins_of(best);
  idle[3].slot = -1;
  s = score_against(truth, idle);
  EXPECT_FALSE(s.feasible);
  EXPECT_NE(s.reason.find("without a slot"), std::string::npos) << s.reason;
}

// ---------------------------------------------------------------- auction

void expect_conflict_free_and_complete(const Allocation& a, std::size_t slots) {
  std::set<std::pair<int, int>> seen;
  std::size_t held = 0;
  for (const auto& x : a.assignments) {
    if (x.cluster < 0) continue;
    ++held;
    EXPECT_TRUE(seen.insert({x.cluster, x.slot}).second) << "slot " << x.slot << " twice";
  }
  EXPECT_EQ(held, std::min(slots, a.assignments.size()));
}

TEST(Auction, SettlesWithinNEpsilonOfTheOptimum) {
  AuctionParams ap_auction;
  ap_auction.epsilon = 0.5;
  ap_auction.max_rounds = 1000;  // no epsilon doubling here: the classic bound holds
  for (uint64_t seed = 1; seed <= 40; ++seed) {
    const int n = 6 + static_cast<int>(seed % 10);
    const int m = 2 + static_cast<int>(seed % 3);
    const Instance in = random_instance(seed, n, m);
    const SlotProblem pr = build_slot_problem(in.pursuers, in.targets, 0, 0.1, still_params(), kArena);
    const AuctionRun run = run_auction(pr, ap_auction, 5000);
    ASSERT_TRUE(run.settled) << "seed " << seed;
    expect_conflict_free_and_complete(run.allocation, pr.slots.size());
    const double opt = optimum(pr);
    EXPECT_GE(run.allocation.total_cost, opt - 1e-9) << seed;
    EXPECT_LE(run.allocation.total_cost, opt + n * ap_auction.epsilon + 1e-9) << seed;
    EXPECT_EQ(run.messages, static_cast<uint64_t>(run.rounds) * static_cast<uint64_t>(n));
  }
}

TEST(Auction, EpsilonDoublingBoundsTheRounds) {
  AuctionParams tiny;
  tiny.epsilon = 1e-3;  // tiny steps: a price war of many rounds
  tiny.max_rounds = 10;
  AuctionParams slow = tiny;
  slow.max_rounds = 1000000;
  const Instance in = random_instance(5, 15, 5);
  const SlotProblem pr = build_slot_problem(in.pursuers, in.targets, 0, 0.1, still_params(), kArena);
  const AuctionRun bounded = run_auction(pr, tiny, 100000);
  const AuctionRun classic = run_auction(pr, slow, 100000);
  ASSERT_TRUE(bounded.settled);
  ASSERT_TRUE(classic.settled);
  EXPECT_LE(bounded.rounds, classic.rounds);
  expect_conflict_free_and_complete(bounded.allocation, pr.slots.size());
}

TEST(Auction, ANewLayoutStartsANewAuction) {
  Instance in = random_instance(8, 9, 3);
  const auto ap = still_params();
  AuctionBidder b(1, AuctionParams{});
  const SlotProblem p1 = build_slot_problem(in.pursuers, in.targets, 0, 0.1, ap, kArena);
  const BidMessage m1 = b.round(p1, {}, 0);
  EXPECT_EQ(m1.round, 1u);
  EXPECT_GE(m1.slot, 0);
  EXPECT_EQ(m1.layout, p1.layout_digest());
  in.targets[1].position = in.targets[0].position + Vec2(5, 0);
  const SlotProblem p2 = build_slot_problem(in.pursuers, in.targets, 1, 0.1, ap, kArena);
  ASSERT_NE(p2.layout_digest(), p1.layout_digest());
  const BidMessage m2 = b.round(p2, {}, 1);
  EXPECT_EQ(m2.round, 1u);
  EXPECT_EQ(m2.layout, p2.layout_digest());
}

TEST(Auction, OutbidBidderMovesOnAndTiesGoToTheLowerId) {
  // Two pursuers at the same point, one target: both first want the same slot.
  Instance in;
  TargetTrack t;
  t.id = 101;
  t.position = Vec2(100, 100);
  in.targets.push_back(t);
  for (int i = 1; i <= 3; ++i) {
    PursuerState p;
    p.id = i;
    p.position = Vec2(60, 100);
    in.pursuers.push_back(p);
  }
  const SlotProblem pr = build_slot_problem(in.pursuers, in.targets, 0, 0.1, still_params(), kArena);
  std::vector<AuctionBidder> bs;
  for (int i = 1; i <= 3; ++i) bs.emplace_back(i, AuctionParams{});
  std::vector<BidMessage> last;
  for (auto& b : bs) last.push_back(b.round(pr, {}, 0));
  // Same costs, same prices: all bid the same slot at the same price.
  EXPECT_EQ(last[0].slot, last[1].slot);
  EXPECT_EQ(last[0].price, last[1].price);
  std::vector<BidMessage> next;
  for (auto& b : bs) next.push_back(b.round(pr, last, 1));
  EXPECT_EQ(next[0].slot, last[0].slot);  // uav 1 keeps it (lowest id)
  EXPECT_NE(next[1].slot, last[1].slot);  // the others moved on
  EXPECT_NE(next[2].slot, last[2].slot);
}

TEST(Auction, IgnoresBidsOfAnotherLayoutAndNonFinitePrices) {
  const Instance in = random_instance(9, 9, 3);
  const SlotProblem pr = build_slot_problem(in.pursuers, in.targets, 0, 0.1, still_params(), kArena);
  AuctionBidder a(1, AuctionParams{});
  AuctionBidder b(1, AuctionParams{});
  BidMessage alien;
  alien.uav_id = 2;
  alien.layout = pr.layout_digest() + 1;
  alien.cluster_key = pr.frame.clusters[0].key();
  alien.slot = 0;
  alien.price = 1e9;
  BidMessage nan_bid = alien;
  nan_bid.layout = pr.layout_digest();
  nan_bid.price = std::nan("");
  nan_bid.prices = {SlotPrice{alien.cluster_key, 0, std::nan("")}};
  const BidMessage ra = a.round(pr, {alien, nan_bid}, 0);
  const BidMessage rb = b.round(pr, {}, 0);
  EXPECT_EQ(ra.slot, rb.slot);
  EXPECT_EQ(ra.cluster_key, rb.cluster_key);
  EXPECT_DOUBLE_EQ(ra.price, rb.price);
}

}  // namespace
}  // namespace roundup::allocator
