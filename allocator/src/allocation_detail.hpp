// Helpers the allocation's sources share (not part of the library's API).
#pragma once

#include <cstdint>
#include <vector>

#include "roundup/allocator/allocation.hpp"

namespace roundup::allocator::detail {

/// Pursuers and predicted targets, both sorted by ascending id.
struct Prepared {
  std::vector<PursuerState> pursuers;
  std::vector<TargetTrack> targets;  ///< position = predicted position
};

/// Sorts copies by id, rejects duplicate ids and non-finite positions (a
/// contract violation: the fused picture has one track per id), and replaces
/// each target's position by its prediction at now + lookahead.
Prepared prepare(const std::vector<PursuerState>& pursuers, const std::vector<TargetTrack>& targets, int64_t now_tick,
                 double dt, double lookahead, const char* caller);

/// Slots and goals are kept slot_margin inside the walls.
Vec2 clamp_into_arena(const Vec2& q, const AllocationParams& ap, const ArenaParams& arena);

/// (17) centre of mass of the mission UAVs (summed in id order).
Vec2 swarm_centroid(const std::vector<PursuerState>& pursuers);

/// A pursuer without a slot: it stays where it is.
Assignment unassigned(const PursuerState& p);

}  // namespace roundup::allocator::detail
