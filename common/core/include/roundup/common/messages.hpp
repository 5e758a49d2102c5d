// Plain C++ mirrors of the IDL messages (idl/roundup.idl), used by the cores
// so that world, agent and target logic never include DDS. The DDS layer
// (common/dds/include/roundup/dds/convert.hpp) converts between the two.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "roundup/common/geometry.hpp"

namespace roundup {

enum class Role : uint8_t { Mission = 0, Target = 1 };

struct RosterEntry {
  int uav_id = 0;
  Role role = Role::Mission;
};

/// One sensed UAV (mission or target), noisy.
struct Detection {
  int uav_id = 0;
  Vec2 position{0, 0};  ///< m
  Vec2 velocity{0, 0};  ///< m/s
};

/// One sensed obstacle, noisy centre.
struct ObstacleDetection {
  int obstacle_id = 0;
  Vec2 position{0, 0};  ///< m
  Vec2 velocity{0, 0};  ///< m/s
  double radius = 0.0;  ///< m
  bool dynamic = false;
};

/// One UAV's sensor frame for one tick: what it alone can know.
struct SensorFrame {
  int uav_id = 0;
  int64_t tick = 0;
  int64_t sim_time_ns = 0;
  Vec2 position{0, 0};                       ///< own position, noisy, m
  double heading = 0;                        ///< own heading, noisy, rad
  double speed = 0;                          ///< own speed, m/s
  std::vector<Detection> targets;            ///< target UAVs within sensing range (never itself)
  std::vector<Detection> uavs;               ///< mission UAVs within sensing range (never itself)
  std::vector<ObstacleDetection> obstacles;  ///< obstacles whose surface is within range
};

/// Command ticks that are not ticks: the start-up hello (also a restarted
/// process's), and a running process that the world declared lost saying
/// it is still here (dds::StillHere).
constexpr int64_t kHelloTick = -1;
constexpr int64_t kStillHereTick = -2;

/// (v, omega) for one tick, or one of the two signals above.
struct Command {
  int uav_id = 0;
  int64_t tick = 0;
  double v = 0;      ///< m/s
  double omega = 0;  ///< rad/s
};

struct TargetObservation {
  int target_id = 0;
  int64_t stamp_tick = 0;  ///< tick at which it was sensed
  Vec2 position{0, 0};
  Vec2 velocity{0, 0};
};

/// The part of a mission UAV's claim that its peers use (the whole claim
/// goes to the world on roundup/claim; the peers read this copy inside the
/// perception of the same tick).
struct ClaimSummary {
  uint32_t version = 0;
  uint64_t input_digest = 0;
  uint64_t allocation_digest = 0;
  int target_id = -1;
  int cluster = -1;  ///< key of its cluster: its smallest target id (-1 = none)
  int slot = -1;
  double cost = 0;
};

/// What a UAV knows of another pursuer (relay, uav.comm_range): from that
/// pursuer's own perception of `tick`, `hops` radio hops away (0 = heard
/// directly).
struct RelayedUav {
  int uav_id = 0;
  int64_t tick = 0;
  int hops = 0;
  Vec2 position{0, 0};
  double heading = 0;
  ClaimSummary claim;
};

/// One target track as a pursuer (`source`) observed it, passed on.
struct RelayedTrack {
  int source = 0;
  TargetObservation observation;
};

/// Method auction: the slot a pursuer held by its own bid of `tick`, passed
/// on `hops` radio hops (its prices cross the graph by the max-consensus of
/// the bids themselves, so only the holding needs relaying).
struct RelayedBid {
  int uav_id = 0;
  int64_t tick = 0;
  int hops = 0;
  uint64_t layout = 0;
  int cluster_key = -1;
  int slot = -1;
  double price = 0;
};

/// What one mission UAV perceives itself at a tick (not its fused picture),
/// with its claim of that tick in short, and (range- or loss-limited radio
/// only, else empty) what it knows of the other pursuers and the targets.
struct Perception {
  int uav_id = 0;
  int64_t tick = 0;
  Vec2 position{0, 0};
  double heading = 0;
  std::vector<TargetObservation> targets;
  ClaimSummary claim;
  std::vector<RelayedUav> relayed_uavs;      ///< ascending id, at most one per pursuer
  std::vector<RelayedTrack> relayed_tracks;  ///< ascending target id, at most one per target
  std::vector<RelayedBid> relayed_bids;      ///< method auction: ascending id, at most one per pursuer
};

/// One mission UAV's allocation at a tick.
struct Claim {
  int uav_id = 0;
  int64_t tick = 0;
  uint32_t version = 0;
  uint64_t input_digest = 0;
  uint64_t allocation_digest = 0;
  int target_id = -1;
  int cluster = -1;  ///< key of its cluster: its smallest target id (-1 = none)
  int slot = -1;
  Vec2 slot_position{0, 0};
  double cost = 0;
  uint8_t escape_mode = 0;
  /// Slot conflicts of the previous period this UAV resolved by the rule
  /// (decision.cpp) in this allocation.
  uint32_t conflicts_resolved = 0;
  uint32_t auction_round = 0;  ///< method auction: rounds since its layout began
  uint64_t auction_bids = 0;   ///< method auction: bids this UAV placed so far
  /// Explain: the cost of every candidate slot for this UAV (the cost
  /// matrix row it used), and why its target changed, if it did.
  struct SlotCost {
    int cluster = -1;
    int slot = -1;
    double cost = 0;
  };
  std::vector<SlotCost> candidates;
  std::string change_reason;  ///< empty when the target did not change
};

/// One slot's price in an auction.
struct SlotPrice {
  int cluster_key = -1;
  int slot = -1;
  double price = 0;  ///< metres (the unit of the cost)
};

/// roundup/bid: one mission UAV's auction bid of one round (method auction).
struct Bid {
  int uav_id = 0;
  int64_t tick = 0;
  uint64_t layout = 0;   ///< digest of the slot layout the prices refer to
  uint32_t round = 0;    ///< rounds since this layout's auction began
  int cluster_key = -1;  ///< the slot it holds (-1 = none)
  int slot = -1;
  double price = 0;               ///< what it paid for it
  std::vector<SlotPrice> prices;  ///< its view of every slot's price
};

struct TargetStatus {
  int target_id = 0;
  bool captured = false;
  bool landed = false;
  int64_t captured_tick = -1;
};

enum class MissionState : uint8_t { Waiting = 0, Running = 1, Succeeded = 2, Failed = 3 };

struct Status {
  int64_t tick = 0;
  MissionState state = MissionState::Waiting;
  std::vector<TargetStatus> targets;
  std::string reason;
};

/// A run event; `detail` is a JSON object text.
struct Event {
  int64_t tick = 0;
  int64_t sim_time_ns = 0;
  std::string kind;  ///< capture, capture_lost, collision, uav_lost, uav_joined, ...
  int uav_id = -1;
  std::string detail = "{}";
};

}  // namespace roundup
