// The radio model of a range- and loss-limited swarm: whether one message
// on one link is lost (docs/design.md "Fusion"). Pure, so the receiver's
// decision core applies it the same way in roundup-sim and over DDS.
#pragma once

#include <cstdint>

#include "roundup/common/rng.hpp"

namespace roundup {

/// Whether receiver `receiver` loses sender `sender`'s message of tick `tick`:
/// a hash of (seed, sender, receiver, tick) mapped to [0, 1) falls below
/// `loss` (uav.comm_loss); a hash, not a stream, so no process keeps state.
inline bool link_lost(uint64_t seed, int sender, int receiver, int64_t tick, double loss) {
  if (loss <= 0.0) return false;
  uint64_t h = splitmix64(seed ^ 0x7261646f6c6f7373ull);  // "radioloss"
  h = splitmix64(h ^ static_cast<uint64_t>(static_cast<uint32_t>(sender)));
  h = splitmix64(h ^ (static_cast<uint64_t>(static_cast<uint32_t>(receiver)) << 32));
  h = splitmix64(h ^ static_cast<uint64_t>(tick));
  const double u = static_cast<double>(h >> 11) * 0x1.0p-53;  // uniform in [0, 1)
  return u < loss;
}

}  // namespace roundup
