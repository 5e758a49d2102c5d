// The mission UAV's decision step: a pure function of its inputs (own sensor
// frame, peers' messages, parameters, its previous decision) ->
// (command, perception, claim). The DDS node (agent_node.hpp) and the tests
// drive it; it never sees ground truth.
//
// Timing (docs/design.md "Clocks: lockstep and realtime"): at tick k a UAV fuses the
// perceptions of tick k-1 of every live mission UAV, its own included, so
// that UAVs with the same messages build the same picture and therefore the
// same allocation; it controls with its own frame of tick k.
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "roundup/agent/control.hpp"
#include "roundup/agent/relay_table.hpp"
#include "roundup/agent/search.hpp"
#include "roundup/allocator/allocation.hpp"
#include "roundup/allocator/auction.hpp"
#include "roundup/allocator/fusion.hpp"
#include "roundup/common/messages.hpp"
#include "roundup/common/params.hpp"

namespace roundup::agent {

struct DecisionInput {
  SensorFrame frame;          ///< own frame of tick k
  std::vector<int> live_ids;  ///< UAVs the world integrates at tick k
  /// Peers' latest (tick k-1 in lockstep), each with its claim of that tick
  /// in short (Perception::claim): the claims the allocation hears.
  std::vector<Perception> peer_perceptions;
  std::vector<Bid> peer_bids;  ///< method auction: peers' latest bids
};

struct DecisionOutput {
  Command command;
  Perception perception;
  Claim claim;
  bool allocated = false;            ///< an allocation was computed this tick
  allocator::Allocation allocation;  ///< the one in force
  ControlTerms terms;
  bool safety_override = false;  ///< the safety layer replaced the law's command
  uint64_t input_digest = 0;
  bool has_bid = false;  ///< method auction: publish `bid`
  Bid bid;
  /// Peers whose claim of the previous tick had this UAV's input digest but
  /// another allocation digest: a determinism failure (expected 0).
  std::vector<int> digest_disagreements;
  /// Peers not heard this tick because they are beyond uav.comm_range.
  int peers_out_of_range = 0;
};

class AgentCore {
 public:
  AgentCore(int uav_id, const Params& params);

  DecisionOutput step(const DecisionInput& in);

  int id() const { return id_; }
  const allocator::Allocation& allocation() const { return allocation_; }
  const allocator::FusedPicture& picture() const { return picture_; }
  /// Tests only: what it claimed at the previous tick (hysteresis, conflict rule).
  void set_previous_claim_for_test(const Claim& c) { own_previous_claim_ = c; }

 private:
  /// Which peers it hears at one tick: live, within uav.comm_range of it,
  /// their message not lost (comm_range 0 and comm_loss 0: every live peer).
  struct Hearing {
    int self;
    const std::vector<int>* live_ids;  ///< sorted
    bool limited;                      ///< comm_range > 0 or comm_loss > 0
    std::set<int> heard;               ///< when limited: over the radio or through others
    std::set<int> radio;               ///< when limited: over the radio this tick
    bool live(int id) const;
    bool hears(int id) const;
    /// Heard over the radio this tick (not only through others).
    bool hears_directly(int id) const;
  };
  /// What it heard of the pursuers for this tick's allocation.
  struct Heard {
    std::vector<allocator::PursuerState> pursuers;  ///< ascending id, with their previous targets
    std::vector<Claim> claims;                      ///< its own previous one and the peers'
    std::vector<Bid> bids;                          ///< method auction
  };

  Hearing hear(const DecisionInput& in, int& out_of_range) const;
  /// Relay: keeps only the peers it hears, updates the relay table from
  /// them, and adds the pursuers it knows of only through others (as heard),
  /// the relayed tracks (to the picture) and their bids (method auction).
  void relay(DecisionInput& in, Hearing& h);
  /// Step 1: offers the perceptions to the picture (and the coverage map);
  /// returns them, ascending id.
  std::vector<const Perception*> fuse(const DecisionInput& in, const Hearing& h);
  /// Step 2: the pursuers, claims and bids it heard; digest disagreements go to `out`.
  Heard gather(const DecisionInput& in, const Hearing& h, const std::vector<const Perception*>& perceptions,
               DecisionOutput& out) const;
  void update_search_reserve(const std::vector<int>& live_ids);
  /// The input digest of the claim (an auction's includes the bids it heard).
  uint64_t decision_digest(const Heard& heard) const;
  /// Steps 3-4, once per allocation period.
  void allocate_if_due(const Heard& heard, int64_t k, DecisionOutput& out);
  allocator::Allocation allocate(const std::vector<allocator::PursuerState>& pursuers,
                                 const std::vector<allocator::TargetTrack>& tracks, int64_t tick,
                                 const std::vector<Claim>& heard_claims, const std::vector<Bid>& heard_bids,
                                 DecisionOutput& out);
  SensorFrame filter_own_position(const SensorFrame& raw);
  /// Control with its own frame: the law, the smoothing or slot tracking,
  /// the turn commitment and the safety layer. Terms go to `out`.
  Command command(const SensorFrame& frame, const std::vector<allocator::PursuerState>& pursuers, DecisionOutput& out);
  ControlInput control_input(const SensorFrame& frame, const std::vector<allocator::PursuerState>& pursuers) const;
  /// The control input's sensed part: itself, its neighbours, the obstacles.
  ControlInput sensed_input(const SensorFrame& frame) const;
  const allocator::Allocation& allocation_in_force() const;
  Vec2 search_goal(const SensorFrame& frame, const std::vector<allocator::PursuerState>& pursuers,
                   const allocator::Allocation& A) const;
  /// The mean velocity of the cluster's members in its picture.
  Vec2 cluster_velocity(const allocator::Cluster& cluster) const;
  SwarmView team_view(const allocator::Allocation& A, const allocator::Assignment& mine, const SensorFrame& frame,
                      const std::vector<allocator::PursuerState>& pursuers) const;
  /// Step 5: its own perception and claim.
  Perception perception(const SensorFrame& frame) const;
  Claim claim(int64_t k, uint64_t digest) const;
  /// Why its target changed since its previous claim (empty: it did not).
  std::string change_reason(const Claim& now) const;

  int id_;
  Params p_;
  allocator::FusedPicture picture_;
  allocator::Allocation allocation_;
  bool has_allocation_ = false;
  uint32_t version_ = 0;
  std::optional<Perception> own_previous_;
  std::optional<Claim> own_previous_claim_;
  std::deque<Vec2> desired_history_;                // for the optional Bezier smoothing
  std::optional<Vec2> own_estimate_;                // filtered own position
  double last_v_ = 0.0;                             // m/s, its last commanded speed
  double last_omega_ = 0.0;                         // rad/s, and turn rate
  double last_heading_ = 0.0;                       // rad, its heading when it gave that command
  int64_t estimate_tick_ = 0;                       // the tick of own_estimate_
  TurnCommitment turn_;                             // the long way round after hovering (control.turn_after)
  allocator::AuctionBidder bidder_;                 // method auction
  std::optional<allocator::Allocation> last_held_;  // auction: the last allocation in which it held a slot
  std::vector<Claim::SlotCost> candidates_;         // explain: its cost row of the last allocation
  uint32_t conflicts_resolved_ = 0;                 // of the last allocation
  Vec2 frame_position_{0, 0};                       // own position at this tick
  int search_reserve_ = 0;                          // pursuers held back to search (step 3)
  std::optional<CoverageMap> coverage_;  // where the swarm has looked (none: allocation.search_cell 0, no search)
  RelayTable relay_;                     // relayed pursuers and tracks (comm_range or comm_loss > 0)
};

/// The conflict rule (docs/design.md "Allocation"): among the
/// claims of the previous period (the UAV's own and the peers' it hears), a
/// slot (cluster key, slot index) claimed by two or more UAVs goes to the
/// claimant with the lowest claimed cost, ties to the lowest id. Returns
/// one pin per contested slot, ordered by (cluster key, slot); every UAV
/// that hears the same claims computes the same pins.
std::vector<allocator::Pin> resolve_conflicts(const std::vector<Claim>& claims);

/// The part of a claim that travels inside the perception, and back: a
/// claim with only those fields (uav id and tick from the perception).
ClaimSummary summary_of(const Claim& c);
Claim claim_of(const Perception& p);

/// Input digest: FNV-1a of the fused picture and of the pursuers' states.
uint64_t input_digest(const allocator::FusedPicture& picture, const std::vector<allocator::PursuerState>& pursuers);

}  // namespace roundup::agent
