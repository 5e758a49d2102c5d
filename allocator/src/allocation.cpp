// Target allocation of the main paper, sections 3.2-3.3 (DESIGN.md "The
// allocation (decentralized)", steps 2-4): escape-mode recognition (15)-(16),
// capacities (25), ring slots around each cluster's predicted centre, and the
// exact min-cost assignment (23)-(26). Also the "traditional" greedy baseline.
//
// Determinism: every function sorts its inputs by id before use, so the
// result (and its digest) is the same for any input order. That is what lets
// every mission UAV run the allocation locally and agree with its peers when
// their fused pictures agree.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "roundup/allocator/allocation.hpp"
#include "roundup/common/rng.hpp"

namespace roundup::allocator {

namespace {

/// Pursuers and predicted targets, both sorted by ascending id.
struct Prepared {
  std::vector<PursuerState> pursuers;
  std::vector<TargetTrack> targets;  ///< position = predicted position
};

/// Sorts copies by id, rejects duplicate ids and non-finite positions (a
/// contract violation: the fused picture has one track per id), and replaces
/// each target's position by its prediction at now + lookahead.
Prepared prepare(const std::vector<PursuerState>& pursuers,
                 const std::vector<TargetTrack>& targets, int64_t now_tick, double dt,
                 double lookahead, const char* caller) {
  Prepared p{pursuers, targets};
  std::sort(p.pursuers.begin(), p.pursuers.end(),
            [](const PursuerState& a, const PursuerState& b) { return a.id < b.id; });
  std::sort(p.targets.begin(), p.targets.end(),
            [](const TargetTrack& a, const TargetTrack& b) { return a.id < b.id; });
  for (std::size_t i = 0; i < p.pursuers.size(); ++i) {
    const auto& s = p.pursuers[i];
    if (i > 0 && p.pursuers[i - 1].id == s.id) {
      throw std::invalid_argument(std::string(caller) + ": duplicate pursuer id " +
                                  std::to_string(s.id));
    }
    if (!finite(s.position)) {
      throw std::invalid_argument(std::string(caller) + ": non-finite position of pursuer " +
                                  std::to_string(s.id));
    }
  }
  for (std::size_t i = 0; i < p.targets.size(); ++i) {
    auto& t = p.targets[i];
    if (i > 0 && p.targets[i - 1].id == t.id) {
      throw std::invalid_argument(std::string(caller) + ": duplicate target id " +
                                  std::to_string(t.id));
    }
    const double horizon = static_cast<double>(now_tick - t.stamp_tick) * dt + lookahead;
    t.position = t.position + t.velocity * horizon;
    if (!finite(t.position)) {
      throw std::invalid_argument(std::string(caller) +
                                  ": non-finite predicted position of target " +
                                  std::to_string(t.id));
    }
  }
  return p;
}

double clamp_axis(double x, double margin, double extent) {
  const double lo = margin;
  const double hi = extent - margin;
  if (lo > hi) return 0.5 * extent;  // arena narrower than two margins
  return std::clamp(x, lo, hi);
}

/// Slots and goals are kept slot_margin inside the walls.
Vec2 clamp_into_arena(const Vec2& q, const AllocationParams& ap, const ArenaParams& arena) {
  return Vec2(clamp_axis(q.x(), ap.slot_margin, arena.width),
              clamp_axis(q.y(), ap.slot_margin, arena.height));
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

}  // namespace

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

// (15)-(16): two targets closer than or at R_form are linked; clusters are the
// connected components (single linkage, so a chain of targets each within
// R_form of the next is one formation).
std::vector<std::vector<int>> cluster_targets(const std::vector<TargetTrack>& targets,
                                              double r_form) {
  const int n = static_cast<int>(targets.size());
  std::vector<int> parent(static_cast<std::size_t>(n));
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&parent](int x) {
    while (parent[static_cast<std::size_t>(x)] != x) {
      parent[static_cast<std::size_t>(x)] =
          parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
      x = parent[static_cast<std::size_t>(x)];
    }
    return x;
  };
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      // (16) Euclidean distance between targets i and j
      const double d = (targets[static_cast<std::size_t>(i)].position -
                        targets[static_cast<std::size_t>(j)].position)
                           .norm();
      if (d <= r_form) {
        const int a = root(i);
        const int b = root(j);
        if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
      }
    }
  }
  std::vector<std::vector<int>> groups;
  std::vector<int> group_of_root(static_cast<std::size_t>(n), -1);
  for (int i = 0; i < n; ++i) {
    const int r = root(i);
    if (group_of_root[static_cast<std::size_t>(r)] < 0) {
      group_of_root[static_cast<std::size_t>(r)] = static_cast<int>(groups.size());
      groups.emplace_back();
    }
    groups[static_cast<std::size_t>(group_of_root[static_cast<std::size_t>(r)])].push_back(i);
  }
  // Indices are ascending by construction; order groups by smallest target id
  // (then by first index, only relevant with duplicate ids).
  auto min_id = [&targets](const std::vector<int>& g) {
    int m = targets[static_cast<std::size_t>(g.front())].id;
    for (int i : g) m = std::min(m, targets[static_cast<std::size_t>(i)].id);
    return m;
  };
  std::sort(groups.begin(), groups.end(),
            [&min_id](const std::vector<int>& a, const std::vector<int>& b) {
              const int ka = min_id(a);
              const int kb = min_id(b);
              return ka != kb ? ka < kb : a.front() < b.front();
            });
  return groups;
}

EscapeMode classify(const std::vector<std::vector<int>>& groups) {
  const bool all_singletons = std::all_of(groups.begin(), groups.end(),
                                          [](const std::vector<int>& g) { return g.size() <= 1; });
  if (all_singletons) return EscapeMode::Dispersed;  // includes 0 or 1 target
  if (groups.size() == 1) return EscapeMode::Formation;
  return EscapeMode::Group;
}

// (25) capacities.
//
// Enough pursuers (n >= k * sum m_c): every cluster gets k * m_c; each extra
// pursuer, one at a time, goes to the cluster with the largest m_c / capacity
// (most targets per pursuer; ties: smaller index).
//
// Too few pursuers (n < k * sum m_c) - POLICY:
//   clusters are served fully (k * m_c each) in ascending distance_rank order
//   (closest first, ties: smaller index) while pursuers remain. The first
//   cluster that cannot be fully served gets the remainder if the remainder
//   is at least k (k pursuers are the minimum to enclose one target);
//   otherwise the remainder is added to the last fully served cluster (more
//   pursuers on a ring that can actually close). If no cluster could be
//   fully served (the closest one alone needs more than n), the closest
//   cluster gets all n. Clusters after that get 0. The policy does not skip
//   ahead to a farther, smaller cluster: the closest targets are rounded up
//   first, the rest wait (with on_capture = land the freed pursuers go on).
//
// Invariant: the capacities sum to n whenever there is at least one cluster.
std::vector<int> capacities(const std::vector<int>& cluster_sizes, int n_pursuers, int k,
                            const std::vector<double>& distance_rank) {
  if (k < 1) throw std::invalid_argument("capacities: k must be >= 1");
  if (n_pursuers < 0) throw std::invalid_argument("capacities: negative number of pursuers");
  if (distance_rank.size() != cluster_sizes.size()) {
    throw std::invalid_argument("capacities: distance_rank and cluster_sizes differ in size");
  }
  const std::size_t nc = cluster_sizes.size();
  long long demand = 0;
  for (int m : cluster_sizes) {
    if (m < 1) throw std::invalid_argument("capacities: a cluster has no target");
    demand += static_cast<long long>(k) * m;
  }
  std::vector<int> cap(nc, 0);
  if (nc == 0) return cap;

  if (n_pursuers >= demand) {
    for (std::size_t c = 0; c < nc; ++c) cap[c] = k * cluster_sizes[c];
    for (long long extra = n_pursuers - demand; extra > 0; --extra) {
      std::size_t best = 0;
      for (std::size_t c = 1; c < nc; ++c) {
        // m_c / cap_c > m_best / cap_best, exactly, in integers
        if (static_cast<long long>(cluster_sizes[c]) * cap[best] >
            static_cast<long long>(cluster_sizes[best]) * cap[c]) {
          best = c;
        }
      }
      ++cap[best];
    }
    return cap;
  }

  std::vector<std::size_t> order(nc);
  std::iota(order.begin(), order.end(), std::size_t{0});
  auto rank = [&distance_rank](std::size_t c) {
    const double r = distance_rank[c];
    return std::isnan(r) ? std::numeric_limits<double>::infinity() : r;
  };
  std::sort(order.begin(), order.end(), [&rank](std::size_t a, std::size_t b) {
    const double ra = rank(a);
    const double rb = rank(b);
    return ra != rb ? ra < rb : a < b;
  });
  int remaining = n_pursuers;
  int last_full = -1;
  for (std::size_t c : order) {
    const int need = k * cluster_sizes[c];
    if (remaining >= need) {
      cap[c] = need;
      remaining -= need;
      last_full = static_cast<int>(c);
      continue;
    }
    if (remaining >= k || last_full < 0) {
      cap[c] = remaining;
    } else {
      cap[static_cast<std::size_t>(last_full)] += remaining;
    }
    remaining = 0;
    break;
  }
  return cap;
}

SlotProblem build_slot_problem(const std::vector<PursuerState>& pursuers,
                               const std::vector<TargetTrack>& targets, int64_t now_tick,
                               double dt, const AllocationParams& ap, const ArenaParams& arena,
                               int search_reserve) {
  Prepared in = prepare(pursuers, targets, now_tick, dt, ap.lookahead, "build_slot_problem");
  SlotProblem pr;
  pr.pursuers = std::move(in.pursuers);
  pr.targets = std::move(in.targets);
  const auto& ps = pr.pursuers;
  const auto& ts = pr.targets;
  Allocation& out = pr.frame;
  if (ts.empty()) {
    pr.cost.resize(static_cast<Eigen::Index>(ps.size()), 0);
    return pr;
  }

  // (15)-(16) escape mode from the predicted positions.
  pr.groups = cluster_targets(ts, ap.r_form);
  out.mode = classify(pr.groups);
  const Vec2 swarm = swarm_centroid(ps);  // (17)

  std::vector<int> sizes;
  std::vector<double> rank;
  for (const auto& g : pr.groups) {
    Cluster cl;
    Vec2 sum(0, 0);
    for (int i : g) {
      cl.target_ids.push_back(ts[static_cast<std::size_t>(i)].id);  // ascending: ts sorted
      sum += ts[static_cast<std::size_t>(i)].position;
    }
    cl.centre = sum / static_cast<double>(g.size());
    for (int i : g) {
      cl.spread = std::max(cl.spread, (ts[static_cast<std::size_t>(i)].position - cl.centre).norm());
    }
    cl.ring_radius = ap.r_enc + cl.spread;
    sizes.push_back(static_cast<int>(g.size()));
    rank.push_back((swarm - cl.centre).norm());
    out.clusters.push_back(std::move(cl));
  }

  // (25) capacities, then capacity slots evenly on each ring, the first one
  // on the side facing the swarm centroid.
  // Pursuers held back to search: never those the known targets need.
  const long long needed = static_cast<long long>(ap.k) * static_cast<long long>(ts.size());
  const int spare = static_cast<int>(std::max<long long>(0, static_cast<long long>(ps.size()) - needed));
  const int reserve = std::clamp(search_reserve, 0, spare);
  const std::vector<int> cap = capacities(sizes, static_cast<int>(ps.size()) - reserve, ap.k, rank);
  for (std::size_t c = 0; c < out.clusters.size(); ++c) {
    auto& cl = out.clusters[c];
    cl.capacity = cap[c];
    const Vec2 d = swarm - cl.centre;
    const double theta0 = (d.x() == 0.0 && d.y() == 0.0) ? 0.0 : std::atan2(d.y(), d.x());
    for (int q = 0; q < cl.capacity; ++q) {
      const double th = theta0 + 2.0 * kPi * q / cl.capacity;
      const Vec2 raw = cl.centre + cl.ring_radius * Vec2(std::cos(th), std::sin(th));
      pr.slots.push_back(Slot{static_cast<int>(c), q, clamp_into_arena(raw, ap, arena)});
    }
  }

  // (23) cost W: distance to the slot, plus the hysteresis for leaving the
  // previous target. A previous target that is no longer in the picture
  // (landed, expired) costs nothing to leave: adding the penalty to every
  // slot would only bias which pursuers are left without a slot.
  std::vector<int> all_ids;  // ascending: ts sorted
  for (const auto& t : ts) all_ids.push_back(t.id);
  const auto n = static_cast<Eigen::Index>(ps.size());
  const auto s = static_cast<Eigen::Index>(pr.slots.size());
  pr.cost.resize(n, s);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& p = ps[static_cast<std::size_t>(i)];
    const bool has_prev = p.previous_target >= 0 &&
                          std::binary_search(all_ids.begin(), all_ids.end(), p.previous_target);
    for (Eigen::Index j = 0; j < s; ++j) {
      const Slot& sl = pr.slots[static_cast<std::size_t>(j)];
      double w = (p.position - sl.position).norm();
      if (has_prev) {
        const auto& ids = out.clusters[static_cast<std::size_t>(sl.cluster)].target_ids;
        if (!std::binary_search(ids.begin(), ids.end(), p.previous_target)) w += ap.hysteresis;
      }
      pr.cost(i, j) = w;
    }
  }
  return pr;
}

uint64_t SlotProblem::layout_digest() const {
  Fnv1a h;
  h.add(static_cast<int32_t>(frame.mode));
  for (const auto& cl : frame.clusters) {
    h.add(static_cast<int32_t>(cl.target_ids.size()));
    for (int id : cl.target_ids) h.add(static_cast<int32_t>(id));
    h.add(static_cast<int32_t>(cl.capacity));
  }
  return h.value();
}

int SlotProblem::column(int cluster_key, int slot) const {
  int offset = 0;
  for (const auto& cl : frame.clusters) {
    if (cl.key() == cluster_key) return (slot >= 0 && slot < cl.capacity) ? offset + slot : -1;
    offset += cl.capacity;
  }
  return -1;
}

int SlotProblem::row(int pursuer_id) const {
  for (std::size_t i = 0; i < pursuers.size(); ++i)
    if (pursuers[i].id == pursuer_id) return static_cast<int>(i);
  return -1;
}

Allocation make_allocation(const SlotProblem& pr, const std::vector<int>& column_of_row) {
  Allocation out = pr.frame;
  out.assignments.clear();
  out.total_cost = 0;
  for (std::size_t i = 0; i < pr.pursuers.size(); ++i) {
    const auto& p = pr.pursuers[i];
    const int j = i < column_of_row.size() ? column_of_row[i] : -1;
    if (j < 0 || j >= static_cast<int>(pr.slots.size())) {
      out.assignments.push_back(unassigned(p));
      continue;
    }
    const Slot& sl = pr.slots[static_cast<std::size_t>(j)];
    Assignment a;
    a.pursuer_id = p.id;
    a.cluster = sl.cluster;
    a.slot = sl.index;
    a.slot_position = sl.position;
    a.cost = pr.cost(static_cast<Eigen::Index>(i), j);
    // Its target: the previous one while that is a member of this cluster
    // (ours: the hysteresis of (23) is about leaving the previous target, and
    // a label that followed the geometry flipped between the members of a
    // formation every few ticks, over 100 "switches" per run that were no
    // reassignment; docs/design-notes.md, "Target of a pursuer in a
    // cluster"); else the member nearest to the slot (ties: smaller id,
    // members ascending).
    const auto& members = pr.groups[static_cast<std::size_t>(sl.cluster)];
    double best = std::numeric_limits<double>::infinity();
    for (int i_t : members) {
      const auto& t = pr.targets[static_cast<std::size_t>(i_t)];
      if (t.id == p.previous_target) {
        a.target_id = t.id;
        break;
      }
      const double d = (t.position - sl.position).norm();
      if (d < best) {
        best = d;
        a.target_id = t.id;
      }
    }
    out.total_cost += a.cost;
    out.assignments.push_back(a);
  }
  return out;
}

Allocation allocate_hungarian(const std::vector<PursuerState>& pursuers,
                              const std::vector<TargetTrack>& targets, int64_t now_tick,
                              double dt, const AllocationParams& ap, const ArenaParams& arena,
                              const std::vector<Pin>& pins, int search_reserve) {
  SlotProblem pr = build_slot_problem(pursuers, targets, now_tick, dt, ap, arena, search_reserve);
  if (pr.slots.empty()) return make_allocation(pr, {});
  // Pins: the pinned pursuer can take only its slot, nobody else can take it.
  // Infinite costs only remove pairs; the optimum over what is left is exact.
  Eigen::MatrixXd cost = pr.cost;
  std::vector<bool> row_pinned(pr.pursuers.size(), false);
  std::vector<bool> col_pinned(pr.slots.size(), false);
  constexpr double inf = std::numeric_limits<double>::infinity();
  for (const Pin& pin : pins) {
    const int i = pr.row(pin.pursuer_id);
    const int j = pr.column(pin.cluster_key, pin.slot);
    if (i < 0 || j < 0 || row_pinned[static_cast<std::size_t>(i)] ||
        col_pinned[static_cast<std::size_t>(j)])
      continue;
    row_pinned[static_cast<std::size_t>(i)] = true;
    col_pinned[static_cast<std::size_t>(j)] = true;
    const double keep = cost(i, j);
    cost.row(i).setConstant(inf);
    cost.col(j).setConstant(inf);
    cost(i, j) = keep;
  }
  // (24)-(26) exact min-cost assignment, pursuers (ascending id) as rows.
  return make_allocation(pr, solve_assignment(cost));
}

Score score_against(const SlotProblem& truth, const std::vector<Pin>& claimed) {
  Score sc;
  std::vector<int> col(truth.pursuers.size(), -1);
  std::vector<bool> used(truth.slots.size(), false);
  for (const Pin& c : claimed) {
    const int i = truth.row(c.pursuer_id);
    if (i < 0) continue;  // not a pursuer of the truth (lost)
    if (c.cluster_key < 0 || c.slot < 0) continue;  // no slot claimed
    const int j = truth.column(c.cluster_key, c.slot);
    if (j < 0) {
      sc.reason = "uav " + std::to_string(c.pursuer_id) + " claims slot " + std::to_string(c.slot) +
                  " of cluster " + std::to_string(c.cluster_key) + ", not in the true layout";
      return sc;
    }
    if (used[static_cast<std::size_t>(j)]) {
      sc.reason = "two UAVs claim slot " + std::to_string(c.slot) + " of cluster " +
                  std::to_string(c.cluster_key);
      return sc;
    }
    used[static_cast<std::size_t>(j)] = true;
    col[static_cast<std::size_t>(i)] = j;
  }
  const auto free_slots = std::count(used.begin(), used.end(), false);
  const auto idle = std::count(col.begin(), col.end(), -1);
  if (free_slots > 0 && idle > 0) {
    sc.reason = std::to_string(idle) + " UAV(s) without a slot while " + std::to_string(free_slots) +
                " slot(s) are free";
    return sc;
  }
  sc.feasible = true;
  for (std::size_t i = 0; i < col.size(); ++i)
    if (col[i] >= 0) sc.cost += truth.cost(static_cast<Eigen::Index>(i), col[i]);
  return sc;
}

// The paper's "traditional" method, honestly: each pursuer on its own takes
// its nearest (predicted) target; no capacity, no coordination, no memory of
// its previous target. Its goal is the point at r_enc from that target on the
// side the pursuer comes from. Assignment::cost is the distance to that goal.
Allocation allocate_greedy(const std::vector<PursuerState>& pursuers,
                           const std::vector<TargetTrack>& targets, int64_t now_tick, double dt,
                           const AllocationParams& ap, const ArenaParams& arena) {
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
