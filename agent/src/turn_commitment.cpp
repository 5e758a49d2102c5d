// Committed turn of the safety layer (ours; turn_commitment.hpp).
#include "roundup/agent/turn_commitment.hpp"

#include <cmath>

namespace roundup::agent {

int TurnCommitment::before(double heading_error, double desired_speed, const ControlParams& cp, double dt) {
  dt_ = dt;
  if (cp.turn_after <= 0.0) {
    side_ = 0;
    hovered_ = 0.0;
    return 0;
  }
  if (side_ != 0) {
    committed_ += dt;
    // 1e-9: the times are sums of ticks, compared with multiples of one
    if (std::abs(heading_error) < kAligned || committed_ >= kMaxTime - 1e-9 || desired_speed <= cp.hover_below) {
      side_ = 0;
      committed_ = 0.0;
    }
  }
  if (side_ == 0 && hovered_ >= cp.turn_after - 1e-9 && std::abs(heading_error) > kAligned) {
    side_ = heading_error >= 0.0 ? -1 : 1;  // the long way round
    committed_ = 0.0;
    hovered_ = 0.0;
  }
  return side_;
}

void TurnCommitment::after(const UnicycleCommand& cmd, double desired_speed, const ControlParams& cp) {
  if (cp.turn_after <= 0.0) return;
  const bool hovering = cmd.v <= 0.0;
  // No safe command turned the committed way: the other way next tick.
  if (side_ != 0 && hovering) side_ = -side_;
  hovered_ = (hovering && desired_speed > cp.hover_below) ? hovered_ + dt_ : 0.0;
}

}  // namespace roundup::agent
