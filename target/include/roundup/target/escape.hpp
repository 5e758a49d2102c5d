// Target escape behaviour (docs/design.md "Targets"): repulsion
// from sensed pursuers, obstacles and walls, plus the mode's escape heading
// (dispersed: each its own, away from the others; formation: one common
// heading with cohesion; group: per sub-group). Pure, no DDS.
#pragma once

#include <vector>

#include "roundup/common/messages.hpp"
#include "roundup/common/params.hpp"

namespace roundup::target {

/// Sub-group of each target index (0..count-1) for the scenario's escape
/// mode: dispersed = one group per target, formation = one group, group =
/// params.target.groups (default {count-1, 1}).
std::vector<int> group_of_targets(const TargetParams& tp);

/// Escape heading (rad) of target `index`: formation / group headings are
/// shared by a group (target.heading_deg, or drawn from the seed per group);
/// dispersed headings are drawn per target.
double escape_heading(const Params& p, int index);

struct EscapeTerms {
  Vec2 flee{0, 0};
  Vec2 escape{0, 0};
  Vec2 cohesion{0, 0};
  Vec2 separation{0, 0};
  Vec2 obstacle{0, 0};
  Vec2 wall{0, 0};
  /// change made by slide_along_walls to the sum of the other terms (ours)
  Vec2 wall_slide{0, 0};
  Vec2 total{0, 0};
};

/// `v` with its components into walls closer than `slide` m faded out (none
/// left at `keep` m) and the speed given up turned along the wall (one wall
/// only; in a corner nothing is restored). Ours; see escape.cpp.
Vec2 slide_along_walls(const Vec2& v, const Vec2& x, double heading, const ArenaParams& arena, double keep,
                       double slide);

/// Escape terms from one sensor frame of target `index`.
EscapeTerms escape_terms(const SensorFrame& frame, int index, const Params& p);

/// The command of one tick (|omega| <= v / r_min, v <= v_max).
Command escape_command(const SensorFrame& frame, int index, const Params& p);

}  // namespace roundup::target
