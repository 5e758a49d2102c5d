// Committed turn (ours; docs/design.md "Safety layer"): the way out of
// hovering for a unicycle whose short way round is blocked.
#pragma once

#include "roundup/agent/control_input.hpp"
#include "roundup/common/geometry.hpp"
#include "roundup/common/params.hpp"

namespace roundup::agent {

/// A unicycle cannot turn while it hovers (|omega| <= v / R_min), and the
/// safety layer hovers when every command towards the law's desired
/// direction would close in on an obstacle: with that direction behind the
/// UAV and the short way round blocked, the long way round is safe but
/// leads away from it at first, so it ranks below hovering, tick after tick
/// (seen as pursuers hovering for the rest of the run next to a static
/// obstacle, their target left with two). After cp.turn_after s of
/// hovering while the law wants to move (desired speed above
/// cp.hover_below) with the desired direction more than 60 deg off the
/// heading, it commits to the long way round until the heading is within
/// 60 deg of the desired direction, the law stops asking, or 8 s have
/// passed. A tick on which no safe command turns the committed way (the
/// safety layer hovered again) switches the side.
class TurnCommitment {
 public:
  /// Before the safety layer: the turn to commit to this tick (-1, 0, +1).
  /// `heading_error` is the desired direction minus the heading, wrapped
  /// to (-pi, pi]; `dt` the control tick, s.
  int before(double heading_error, double desired_speed, const ControlParams& cp, double dt);
  /// After it: the command the safety layer gave.
  void after(const UnicycleCommand& cmd, double desired_speed, const ControlParams& cp);
  int side() const { return side_; }

  static constexpr double kAligned = kPi / 3;  ///< rad: within this it is done
  static constexpr double kMaxTime = 8.0;      ///< s: a commitment lasts at most this long

 private:
  double hovered_ = 0.0;    ///< s hovering while the law wants to move
  double committed_ = 0.0;  ///< s into the current commitment
  double dt_ = 0.1;
  int side_ = 0;
};

}  // namespace roundup::agent
