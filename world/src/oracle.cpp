// The oracle (docs/design.md "Oracle"): each allocation period the world
// solves the allocation on ground truth and scores the UAVs' claimed slots
// on it; it also keeps the true clusters and escape mode of every tick for
// the claim-agreement metric.
#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "roundup/allocator/allocation.hpp"
#include "roundup/common/radio.hpp"
#include "world_impl.hpp"

namespace roundup::world {

namespace {

/// Ground truth of one tick: the live mission UAVs and targets.
struct Truth {
  std::vector<allocator::PursuerState> pursuers;
  std::vector<allocator::TargetTrack> targets;
};

Truth truth_of(const std::vector<Body>& bodies, const std::map<int, int>& previous, int64_t tick) {
  Truth t;
  for (const Body& b : bodies) {
    if (!b.alive || b.lost || b.landed) continue;
    if (b.role == Role::Mission) {
      const auto prev = previous.find(b.id);
      t.pursuers.push_back(allocator::PursuerState{b.id, b.position, prev == previous.end() ? -1 : prev->second});
    } else {
      allocator::TargetTrack tt;
      tt.id = b.id;
      tt.position = b.position;
      tt.velocity = b.speed * Vec2(std::cos(b.heading), std::sin(b.heading));
      tt.stamp_tick = tick;
      t.targets.push_back(tt);
    }
  }
  return t;
}

/// Digest of the true clusters (sizes and member ids).
uint64_t clusters_digest(const std::vector<std::vector<int>>& groups, const std::vector<allocator::TargetTrack>& ts) {
  Fnv1a h;
  for (const auto& g : groups) {
    h.add(static_cast<int32_t>(g.size()));
    for (int i : g) h.add(static_cast<int32_t>(ts[static_cast<std::size_t>(i)].id));
  }
  return h.value();
}

/// Scores the claimed slots against the optimum of the true slot problem.
void score_claims(OracleRecord& oracle, const allocator::SlotProblem& truth,
                  const std::vector<allocator::Pin>& claimed) {
  const allocator::Score sc = allocator::score_against(truth, claimed);
  if (!sc.feasible) {
    std::string kind = "slot not in the true layout";
    if (sc.reason.find("two UAVs") != std::string::npos)
      kind = "two UAVs on one slot";
    else if (sc.reason.find("without a slot") != std::string::npos)
      kind = "a UAV without a slot";
    ++oracle.unscored[kind];
    return;
  }
  double opt = 0;
  const std::vector<int> col = allocator::solve_assignment(truth.cost);
  for (std::size_t i = 0; i < col.size(); ++i)
    if (col[i] >= 0) opt += truth.cost(static_cast<Eigen::Index>(i), col[i]);
  const double gap = opt > 1e-9 ? std::max(0.0, sc.cost - opt) / opt : 0.0;
  ++oracle.scored;
  if (sc.cost <= opt + 1e-6) ++oracle.optimal;
  oracle.gap_sum += gap;
  oracle.gap_max = std::max(oracle.gap_max, gap);
}

}  // namespace

void World::score_allocation() {
  Impl& im = *impl_;
  const Truth truth_now = truth_of(bodies_, im.oracle_previous, tick_);
  const auto& ps = truth_now.pursuers;
  const auto& ts = truth_now.targets;
  {
    const auto groups = allocator::cluster_targets(ts, p_.allocation.r_form);
    im.truth_groups[tick_] = clusters_digest(groups, ts);
    im.truth_mode[tick_] = static_cast<int>(allocator::classify(groups));
  }
  if (p_.uav.comm_range > 0) {
    std::vector<std::pair<int, Vec2>> at;
    for (const auto& pu : ps) at.emplace_back(pu.id, pu.position);
    im.radio_groups[tick_] = radio_components(std::move(at), p_.uav.comm_range);
  }
  const auto claims_it = im.claims.find(tick_);
  if (claims_it == im.claims.end() || ps.empty() || ts.empty()) return;
  const auto& by_uav = claims_it->second;
  for (const auto& p : ps)
    if (!by_uav.count(p.id)) return;  // incomplete: not a period we can score
  ++im.oracle.periods;
  const allocator::SlotProblem truth =
      allocator::build_slot_problem(ps, ts, tick_, p_.time.dt, p_.allocation, p_.arena);
  std::vector<allocator::Pin> claimed;
  for (const auto& p : ps) {
    const Impl::ClaimRec& c = by_uav.at(p.id);
    claimed.push_back(allocator::Pin{p.id, c.cluster, c.slot});
  }
  for (const auto& p : ps) {
    const int t = by_uav.at(p.id).target;
    if (t >= 0) im.oracle_previous[p.id] = t;
  }
  score_claims(im.oracle, truth, claimed);
}

}  // namespace roundup::world
