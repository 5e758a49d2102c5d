// Coverage map and searchers' goals (agent/search.hpp).
#include "roundup/agent/search.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace roundup::agent {

CoverageMap::CoverageMap(const ArenaParams& arena, double cell, double sensing_range)
    : cell_(cell),
      range_(sensing_range),
      nx_(std::max(1, static_cast<int>(std::ceil(arena.width / cell)))),
      ny_(std::max(1, static_cast<int>(std::ceil(arena.height / cell)))),
      seen_(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_), -1) {}

Vec2 CoverageMap::centre(int cx, int cy) const { return Vec2((cx + 0.5) * cell_, (cy + 0.5) * cell_); }

void CoverageMap::observe(const Vec2& p, int64_t tick) {
  if (!std::isfinite(p.x()) || !std::isfinite(p.y())) return;
  const int x0 = std::max(0, static_cast<int>(std::floor((p.x() - range_) / cell_)));
  const int x1 = std::min(nx_ - 1, static_cast<int>(std::floor((p.x() + range_) / cell_)));
  const int y0 = std::max(0, static_cast<int>(std::floor((p.y() - range_) / cell_)));
  const int y1 = std::min(ny_ - 1, static_cast<int>(std::floor((p.y() + range_) / cell_)));
  const double r2 = range_ * range_;
  for (int cy = y0; cy <= y1; ++cy)
    for (int cx = x0; cx <= x1; ++cx)
      if ((centre(cx, cy) - p).squaredNorm() <= r2) seen_[index(cx, cy)] = std::max(seen_[index(cx, cy)], tick);
}

double CoverageMap::age(int cx, int cy, int64_t tick, double dt, double cap) const {
  const int64_t s = seen_[index(cx, cy)];
  if (s < 0) return cap;
  return std::min(cap, static_cast<double>(tick - s) * dt);
}

std::vector<Vec2> CoverageMap::goals(const std::vector<Vec2>& searchers, int64_t tick, double dt, double speed,
                                     double age_cap) const {
  std::vector<Vec2> out;
  out.reserve(searchers.size());
  const double r2 = range_ * range_;
  for (const Vec2& pos : searchers) {
    double best = -std::numeric_limits<double>::infinity();
    Vec2 goal = pos;
    for (int cy = 0; cy < ny_; ++cy)
      for (int cx = 0; cx < nx_; ++cx) {
        const Vec2 c = centre(cx, cy);
        bool taken = false;
        for (const Vec2& g : out)
          if ((c - g).squaredNorm() <= r2) {
            taken = true;
            break;
          }
        if (taken) continue;
        const double score = age(cx, cy, tick, dt, age_cap) - (c - pos).norm() / speed;
        if (score > best) {  // strict: ties to the first cell in row order
          best = score;
          goal = c;
        }
      }
    out.push_back(goal);
  }
  return out;
}

}  // namespace roundup::agent
