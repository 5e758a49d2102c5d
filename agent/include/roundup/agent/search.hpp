// Searching for targets nobody senses (ours; the paper assumes the targets
// are sensed): a coverage map of when each cell of the arena was last inside
// some mission UAV's sensing range, and the goals of the searching pursuers
// on it (docs/design.md "Allocation").
#pragma once

#include <cstdint>
#include <vector>

#include "roundup/common/geometry.hpp"
#include "roundup/common/params.hpp"

namespace roundup::agent {

class CoverageMap {
 public:
  /// Cells of `cell` metres over the arena; a cell counts as seen by a UAV
  /// when its centre is within `sensing_range` of it.
  CoverageMap(const ArenaParams& arena, double cell, double sensing_range);

  /// Marks every cell within sensing range of `position` as seen at `tick`.
  void observe(const Vec2& position, int64_t tick);

  /// Seconds since cell (cx, cy) was last seen, at most `cap` (never seen:
  /// `cap`).
  double age(int cx, int cy, int64_t tick, double dt, double cap) const;

  /// Goals of the searchers at these positions, in the order given (the
  /// callers give them by ascending id): each takes the cell of the highest
  /// age minus travel time (age capped at `age_cap`, travel at `speed`), and
  /// the cells within sensing range of the goals taken before it are left
  /// to those searchers. Every UAV with the same map and the same searchers
  /// computes the same goals.
  std::vector<Vec2> goals(const std::vector<Vec2>& searchers, int64_t tick, double dt, double speed,
                          double age_cap) const;

  int columns() const { return nx_; }
  int rows() const { return ny_; }
  Vec2 centre(int cx, int cy) const;

 private:
  double cell_;
  double range_;
  int nx_, ny_;
  std::vector<int64_t> seen_;  // tick a cell was last seen, -1 = never, row by row
  std::size_t index(int cx, int cy) const {
    return static_cast<std::size_t>(cy) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(cx);
  }
};

}  // namespace roundup::agent
