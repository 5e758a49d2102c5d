// Perception fusion (docs/design.md "Fusion"): a mission UAV's
// fused picture of the targets from its own and its peers' observations.
#pragma once

#include <cstdint>
#include <map>
#include <vector>

#include "roundup/allocator/allocation.hpp"
#include "roundup/common/messages.hpp"

namespace roundup::allocator {

/// The fused picture. Per target the freshest observation wins; equal
/// stamps are broken by the lower observer id, so the same set of inputs,
/// offered in any order, gives the same picture.
class FusedPicture {
 public:
  /// Offer one observation made by mission UAV `observer_id`.
  void offer(int observer_id, const TargetObservation& obs);
  /// Drop tracks whose stamp is older than `now_tick - timeout_ticks`.
  void expire(int64_t now_tick, int64_t timeout_ticks);
  /// Forget one target (for instance after it landed).
  void erase(int target_id) { tracks_.erase(target_id); }
  /// Tracks ascending by target id.
  std::vector<TargetTrack> tracks() const;
  /// FNV-1a over every track (id, stamp, observer, position, velocity bits).
  uint64_t digest() const;
  bool empty() const { return tracks_.empty(); }
  bool has(int target_id) const { return tracks_.count(target_id) > 0; }

 private:
  std::map<int, TargetTrack> tracks_;
};

}  // namespace roundup::allocator
