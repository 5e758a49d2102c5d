// Method `greedy`, the paper's "traditional" baseline: each pursuer takes
// its nearest target, no capacity, no coordination.
#include <limits>
#include <utility>
#include <vector>

#include "allocation_detail.hpp"
#include "roundup/allocator/allocation.hpp"

namespace roundup::allocator {

using detail::clamp_into_arena;
using detail::prepare;
using detail::Prepared;
using detail::unassigned;

// The paper's "traditional" method, honestly: each pursuer on its own takes
// its nearest (predicted) target; no capacity, no coordination, no memory of
// its previous target. Its goal is the point at r_enc from that target on the
// side the pursuer comes from. Assignment::cost is the distance to that goal.
Allocation allocate_greedy(const std::vector<PursuerState>& pursuers, const std::vector<TargetTrack>& targets,
                           int64_t now_tick, double dt, const AllocationParams& ap, const ArenaParams& arena) {
  const Prepared in = prepare(pursuers, targets, now_tick, dt, ap.lookahead, "allocate_greedy");
  const auto& ps = in.pursuers;
  const auto& ts = in.targets;
  Allocation out;
  if (ts.empty()) {
    for (const auto& p : ps) out.assignments.push_back(unassigned(p));
    return out;
  }
  // Reported escape mode: the same recognition as hungarian's.
  out.mode = classify(cluster_targets(ts, ap.r_form));

  std::vector<std::size_t> choice(ps.size());
  std::vector<int> count(ts.size(), 0);
  for (std::size_t i = 0; i < ps.size(); ++i) {
    double best = std::numeric_limits<double>::infinity();
    std::size_t arg = 0;
    for (std::size_t t = 0; t < ts.size(); ++t) {  // ascending id: ties keep the smaller
      const double d = (ts[t].position - ps[i].position).norm();
      if (d < best) {
        best = d;
        arg = t;
      }
    }
    choice[i] = arg;
    ++count[arg];
  }
  // One singleton cluster per chosen target, ordered by target id.
  std::vector<int> cluster_of(ts.size(), -1);
  for (std::size_t t = 0; t < ts.size(); ++t) {
    if (count[t] == 0) continue;
    Cluster cl;
    cl.target_ids = {ts[t].id};
    cl.centre = ts[t].position;
    cl.ring_radius = ap.r_enc;
    cl.capacity = count[t];
    cluster_of[t] = static_cast<int>(out.clusters.size());
    out.clusters.push_back(std::move(cl));
  }
  std::vector<int> next_slot(ts.size(), 0);
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const auto& p = ps[i];
    const auto& t = ts[choice[i]];
    const Vec2 d = p.position - t.position;
    const double dn = d.norm();
    const Vec2 dir = dn > 0.0 ? Vec2(d / dn) : Vec2(1.0, 0.0);
    Assignment a;
    a.pursuer_id = p.id;
    a.target_id = t.id;
    a.cluster = cluster_of[choice[i]];
    a.slot = next_slot[choice[i]]++;  // rank by id among those choosing t
    a.slot_position = clamp_into_arena(t.position + ap.r_enc * dir, ap, arena);
    a.cost = (a.slot_position - p.position).norm();
    out.total_cost += a.cost;
    out.assignments.push_back(a);
  }
  return out;
}

}  // namespace roundup::allocator
