// The allocation's shared parts: the prepared inputs (sorted, predicted),
// the arena clamp, the swarm centroid, and the allocation's digest. The
// steps live in clustering.cpp ((15)-(16), (25)), slot_problem.cpp (slots
// and costs (23)), hungarian.cpp ((24)-(26), the conflict rule's pins, the
// oracle's score) and greedy.cpp (the "traditional" baseline).
//
// Determinism: every function sorts its inputs by id before use, so the
// result (and its digest) is the same for any input order. That is what lets
// every mission UAV run the allocation locally and agree with its peers when
// their fused pictures agree.
#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

#include "allocation_detail.hpp"
#include "roundup/allocator/allocation.hpp"
#include "roundup/common/rng.hpp"

namespace roundup::allocator {

namespace {

double clamp_axis(double x, double margin, double extent) {
  const double lo = margin;
  const double hi = extent - margin;
  if (lo > hi) return 0.5 * extent;  // arena narrower than two margins
  return std::clamp(x, lo, hi);
}

}  // namespace

namespace detail {

/// Sorts copies by id, rejects duplicate ids and non-finite positions (a
/// contract violation: the fused picture has one track per id), and replaces
/// each target's position by its prediction at now + lookahead.
Prepared prepare(const std::vector<PursuerState>& pursuers, const std::vector<TargetTrack>& targets, int64_t now_tick,
                 double dt, double lookahead, const char* caller) {
  Prepared p{pursuers, targets};
  std::sort(p.pursuers.begin(), p.pursuers.end(),
            [](const PursuerState& a, const PursuerState& b) { return a.id < b.id; });
  std::sort(p.targets.begin(), p.targets.end(), [](const TargetTrack& a, const TargetTrack& b) { return a.id < b.id; });
  for (std::size_t i = 0; i < p.pursuers.size(); ++i) {
    const auto& s = p.pursuers[i];
    if (i > 0 && p.pursuers[i - 1].id == s.id) {
      throw std::invalid_argument(std::string(caller) + ": duplicate pursuer id " + std::to_string(s.id));
    }
    if (!finite(s.position)) {
      throw std::invalid_argument(std::string(caller) + ": non-finite position of pursuer " + std::to_string(s.id));
    }
  }
  for (std::size_t i = 0; i < p.targets.size(); ++i) {
    auto& t = p.targets[i];
    if (i > 0 && p.targets[i - 1].id == t.id) {
      throw std::invalid_argument(std::string(caller) + ": duplicate target id " + std::to_string(t.id));
    }
    const double horizon = static_cast<double>(now_tick - t.stamp_tick) * dt + lookahead;
    t.position = t.position + t.velocity * horizon;
    if (!finite(t.position)) {
      throw std::invalid_argument(std::string(caller) + ": non-finite predicted position of target " +
                                  std::to_string(t.id));
    }
  }
  return p;
}

/// Slots and goals are kept slot_margin inside the walls.
Vec2 clamp_into_arena(const Vec2& q, const AllocationParams& ap, const ArenaParams& arena) {
  return Vec2(clamp_axis(q.x(), ap.slot_margin, arena.width), clamp_axis(q.y(), ap.slot_margin, arena.height));
}

/// (17) centre of mass of the mission UAVs (summed in id order).
Vec2 swarm_centroid(const std::vector<PursuerState>& pursuers) {
  Vec2 s(0, 0);
  for (const auto& p : pursuers) s += p.position;
  return pursuers.empty() ? s : Vec2(s / static_cast<double>(pursuers.size()));
}

Assignment unassigned(const PursuerState& p) {
  Assignment a;
  a.pursuer_id = p.id;
  a.slot_position = p.position;
  return a;
}

}  // namespace detail

uint64_t Allocation::digest() const {
  Fnv1a h;
  for (const auto& a : assignments) {
    const int key = (a.cluster >= 0 && a.cluster < static_cast<int>(clusters.size()))
                        ? clusters[static_cast<std::size_t>(a.cluster)].key()
                        : -1;
    h.add(static_cast<int32_t>(a.pursuer_id));
    h.add(static_cast<int32_t>(key));
    h.add(static_cast<int32_t>(a.slot));
  }
  return h.value();
}

const Assignment* Allocation::find(int pursuer_id) const {
  for (const auto& a : assignments) {
    if (a.pursuer_id == pursuer_id) return &a;
  }
  return nullptr;
}

}  // namespace roundup::allocator
