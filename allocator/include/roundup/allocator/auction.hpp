// Method `auction`: a distributed auction on the slots of the allocation,
// after the coverage paper's single-task single-robot auction (ST-SR-IA,
// ../shared/papers/coverage-cao-2025.txt) and Bertsekas' auction algorithm
// with consensus on the prices (as in consensus-based auctions), extended to
// k pursuers per target by bidding on the k * m_c ring slots of each cluster.
//
// Every mission UAV holds one AuctionBidder. Once per tick (one auction
// round) it reads its peers' bids of the previous tick, merges their prices
// (element-wise maximum: prices only rise), finds out whether it was outbid,
// and, when it holds no slot, bids for the slot of best net value
// (-cost - price) by raising that slot's price by (best - second best + eps).
// It uses only its own row of the cost matrix: no UAV solves the others'
// problem. With fixed costs the rounds are bounded and the result is within
// n * eps of the optimum (Bertsekas 1988); costs here drift as the UAVs and
// targets move, so a holder also lets its slot go when another one has
// become better by more than max(eps, release), and eps doubles after every max_rounds
// rounds without quiescence (so an auction always settles).
//
// Pure C++, no DDS: agent/ moves BidMessages over the `roundup/bid` topic,
// roundup-sim and the tests over memory.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "roundup/allocator/allocation.hpp"
#include "roundup/common/messages.hpp"

namespace roundup::allocator {

/// One UAV's bid of one round, as published (layout = SlotProblem::layout_digest).
using BidMessage = ::roundup::Bid;
using SlotPrice = ::roundup::SlotPrice;

struct AuctionParams {
  double epsilon = 0.5;  ///< m, minimum bid increment
  int max_rounds = 30;   ///< rounds without quiescence before eps doubles
  /// m, a holder lets its slot go when another slot's net value is better
  /// by more than max(eps, release); sensing noise moves every cost by a
  /// metre or two per tick, and a smaller margin makes the auction churn.
  double release = 5.0;
};

class AuctionBidder {
 public:
  AuctionBidder(int uav_id, const AuctionParams& params);

  /// One round at `tick` on this UAV's problem (its own row is used),
  /// given the peers' latest bids. Returns the bid to publish.
  BidMessage round(const SlotProblem& problem, const std::vector<BidMessage>& peer_bids, int64_t tick);

  /// The allocation as this UAV knows it after the last round: its own
  /// slot, and each peer's slot from the peer's last bid (when it still
  /// wins that slot). Rows without a slot are unassigned.
  Allocation allocation(const SlotProblem& problem) const;

  /// True when, after the last round, every pursuer of the problem holds a
  /// distinct slot and nobody was outbid or bid (the auction is quiescent).
  bool settled() const { return settled_; }
  uint32_t round_in_layout() const { return round_; }
  double epsilon() const { return eps_; }
  /// Bids this UAV has placed (price raises), over the whole run.
  uint64_t bids_placed() const { return bids_; }

 private:
  /// A new auction on a new layout, warm started from the last one.
  void start_layout(const SlotProblem& pr, uint64_t layout);
  /// The peers' prices (max-consensus) and holders (their own last bids).
  void merge_peers(const SlotProblem& pr, const std::vector<BidMessage>& peers);
  /// Outbid, release, or a new bid on its own row; true if anything changed.
  bool bid(const SlotProblem& pr);
  /// Quiescence, and eps doubling after max_rounds rounds without it.
  void update_settled(const SlotProblem& pr, bool active);
  BidMessage message(const SlotProblem& pr, int64_t tick) const;

  int id_;
  AuctionParams params_;
  uint64_t layout_ = 0;
  bool has_layout_ = false;
  std::vector<double> price_;              ///< per column of the problem
  std::vector<std::pair<int, int>> keys_;  ///< per column: (cluster key, slot index)
  int held_ = -1;                          ///< column it holds
  double held_price_ = 0;
  std::vector<int> holder_;  ///< per column: who holds it (-1 = nobody)
  uint32_t round_ = 0;
  uint32_t quiet_since_ = 0;  ///< round at which the current run of activity began
  double eps_ = 0.5;
  bool settled_ = false;
  uint64_t bids_ = 0;
};

/// A synchronous auction of n bidders on one problem, every bidder hearing
/// every other (what the agents do over DDS, in memory): rounds until
/// quiescence or `round_limit`. For the tests and benchmarks.
struct AuctionRun {
  Allocation allocation;
  int rounds = 0;
  uint64_t bids = 0;
  uint64_t messages = 0;  ///< bid messages sent (one per bidder per round)
  bool settled = false;
};
AuctionRun run_auction(const SlotProblem& problem, const AuctionParams& params, int round_limit);

}  // namespace roundup::allocator
