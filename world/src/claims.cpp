// Claims: what each mission UAV says it is doing (its allocation digest,
// target, slot). The world records them per tick, counts allocation
// switches, and at the end measures how well the UAVs agreed.
#include <algorithm>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "world_impl.hpp"

namespace roundup::world {

using nlohmann::json;

void World::record_claim(const Claim& c) {
  Impl& im = *impl_;
  const auto it = im.index.find(c.uav_id);
  if (it == im.index.end()) return;
  Body& b = bodies_[it->second];
  if (b.role != Role::Mission) return;
  ++im.claims_received;
  im.claims[c.tick][c.uav_id] =
      Impl::ClaimRec{c.allocation_digest, c.input_digest, c.target_id, c.cluster, c.slot, c.escape_mode, c.cost};
  if (p_.method == Method::Auction) im.auction_bids[c.uav_id] = std::max(im.auction_bids[c.uav_id], c.auction_bids);

  const auto last_tick = im.last_claim_tick.find(c.uav_id);
  if (last_tick != im.last_claim_tick.end() && c.tick < last_tick->second) return;  // out of order
  im.last_claim_tick[c.uav_id] = c.tick;
  b.assigned_target = c.target_id;
  if (c.target_id < 0) return;
  const auto last = im.last_target.find(c.uav_id);
  if (last != im.last_target.end() && last->second != c.target_id) {
    ++im.stats[c.uav_id].switches;
    emit(std::max<int64_t>(c.tick, 0), "allocation_switch", c.uav_id,
         json{{"from", last->second}, {"to", c.target_id}}.dump());
  }
  im.last_target[c.uav_id] = c.target_id;
}

namespace detail {

namespace {

using Slots = std::set<std::pair<int, int>>;  ///< (cluster, slot)

/// The mission UAVs expected to claim at `tick`: those not lost before it
/// (a UAV lost at tick L sends nothing for L).
std::vector<int> expected_at(int64_t tick, const std::vector<Body>& bodies, const std::map<int, int64_t>& lost_tick) {
  std::vector<int> expected;
  for (const Body& b : bodies) {
    if (b.role != Role::Mission) continue;
    const auto lt = lost_tick.find(b.id);
    if (lt == lost_tick.end() || lt->second > tick) expected.push_back(b.id);
  }
  return expected;
}

/// Checks one complete tick of claims into `ag`; returns whether it agreed
/// in the true escape mode; the slots claimed twice or more go to `contested`.
bool check_tick(ClaimAgreement& ag, const std::map<int, ClaimRec>& by_uav, const std::vector<int>& expected,
                const std::map<int64_t, int>& truth_mode, int64_t tick, Slots& contested) {
  ++ag.ticks_checked;
  const uint64_t digest = by_uav.at(expected.front()).digest;
  bool same_digest = true;
  bool slot_conflict = false;
  bool input_violation = false;
  bool true_mode = true;
  Slots slots;
  std::map<uint64_t, uint64_t> allocation_of_input;
  const auto tm = truth_mode.find(tick);
  for (int id : expected) {
    const ClaimRec& c = by_uav.at(id);
    same_digest = same_digest && c.digest == digest;
    if (c.cluster >= 0 && c.slot >= 0 && !slots.insert({c.cluster, c.slot}).second) {
      slot_conflict = true;
      contested.insert({c.cluster, c.slot});
    }
    const auto [it, fresh] = allocation_of_input.emplace(c.input, c.digest);
    if (!fresh && it->second != c.digest) input_violation = true;
    if (tm != truth_mode.end() && c.mode != tm->second) true_mode = false;
  }
  if (!same_digest) ++ag.digest_mismatch_ticks;
  if (slot_conflict) ++ag.slot_conflict_ticks;
  if (input_violation) ++ag.same_input_different_allocation;
  if (same_digest && !slot_conflict) ++ag.ticks_agreed;
  ag.agreed_at_end = (same_digest && !slot_conflict) ? ag.agreed_at_end + 1 : 0;
  return same_digest && !slot_conflict && true_mode;
}

/// Conflicts: each contested (tick, slot); resolved when that slot is not
/// contested at the next tick that has claims.
void count_conflicts(ClaimAgreement& ag, const ClaimsByTick& claims, const std::map<int64_t, Slots>& contested) {
  for (auto it = contested.begin(); it != contested.end(); ++it) {
    ag.conflicts_detected += static_cast<int64_t>(it->second.size());
    const auto next_claims = claims.upper_bound(it->first);
    if (next_claims == claims.end()) continue;
    const auto next = contested.find(next_claims->first);
    for (const auto& slot : it->second)
      if (next == contested.end() || !next->second.count(slot)) ++ag.conflicts_resolved;
  }
}

/// Changes the allocation must follow, and the periods until it agreed again.
std::vector<ClaimAgreement::Change> changes_of(const std::map<int, int64_t>& lost_tick,
                                               const std::map<int64_t, uint64_t>& truth_groups,
                                               const std::map<int64_t, bool>& agreed_at, int period_ticks) {
  std::vector<std::pair<int64_t, std::string>> changes;
  for (const auto& [id, t] : lost_tick) changes.emplace_back(t, "uav_lost");
  uint64_t prev = 0;
  bool first = true;
  for (const auto& [tick, g] : truth_groups) {
    if (!first && g != prev) changes.emplace_back(tick, "clusters_changed");
    prev = g;
    first = false;
  }
  std::sort(changes.begin(), changes.end());
  const int64_t period = std::max(1, period_ticks);
  std::vector<ClaimAgreement::Change> out;
  for (const auto& [t0, kind] : changes) {
    ClaimAgreement::Change ch;
    ch.tick = t0;
    ch.kind = kind;
    for (auto it = agreed_at.lower_bound(t0); it != agreed_at.end(); ++it)
      if (it->second) {
        ch.periods = (it->first - t0) / period;
        break;
      }
    out.push_back(ch);
  }
  return out;
}

/// Whether every radio component agrees within itself at one complete tick:
/// one allocation digest among its members, no slot claimed twice among them.
bool components_agree(const std::map<int, ClaimRec>& by_uav, const Components& groups) {
  for (const auto& members : groups) {
    Slots slots;
    const auto first = by_uav.find(members.front());
    if (first == by_uav.end()) return false;
    for (int id : members) {
      const auto c = by_uav.find(id);
      if (c == by_uav.end() || c->second.digest != first->second.digest) return false;
      if (c->second.cluster >= 0 && c->second.slot >= 0 && !slots.insert({c->second.cluster, c->second.slot}).second)
        return false;
    }
  }
  return true;
}

}  // namespace

ClaimAgreement::PerComponent component_agreement(const ClaimsByTick& claims, const std::map<int64_t, bool>& complete,
                                                 const std::map<int64_t, Components>& radio_groups) {
  ClaimAgreement::PerComponent pc;
  const Components* previous = nullptr;
  std::vector<int64_t> pending;  // change ticks not agreed since
  for (const auto& [tick, groups] : radio_groups) {
    const auto done = complete.find(tick);
    if (done == complete.end() || !done->second || groups.empty()) continue;
    ++pc.ticks_checked;
    pc.components_sum += static_cast<int64_t>(groups.size());
    pc.components_max = std::max(pc.components_max, static_cast<int>(groups.size()));
    if (previous && *previous != groups) {
      ++pc.graph_changes;
      pending.push_back(tick);
    }
    previous = &groups;
    if (!components_agree(claims.at(tick), groups)) continue;
    ++pc.ticks_agreed;
    for (int64_t t0 : pending) {
      pc.reagree_ticks_sum += tick - t0;
      pc.reagree_ticks_max = std::max(pc.reagree_ticks_max, tick - t0);
    }
    pending.clear();
  }
  pc.not_reagreed = static_cast<int64_t>(pending.size());
  return pc;
}

ClaimAgreement claim_agreement(const ClaimsByTick& claims, int64_t claims_received, const std::vector<Body>& bodies,
                               const std::map<int, int64_t>& lost_tick, const std::map<int64_t, uint64_t>& truth_groups,
                               const std::map<int64_t, int>& truth_mode, int period_ticks,
                               const std::map<int64_t, Components>& radio_groups) {
  ClaimAgreement ag;
  std::map<int64_t, bool> complete_at;  // tick -> every expected UAV claimed
  ag.claims_received = claims_received;
  std::map<int64_t, bool> agreed_at;   // tick -> agreed, in the true mode
  std::map<int64_t, Slots> contested;  // tick -> slots claimed twice or more
  for (const auto& [tick, by_uav] : claims) {
    ++ag.ticks_with_claims;
    const std::vector<int> expected = expected_at(tick, bodies, lost_tick);
    if (expected.empty()) continue;
    bool complete = true;
    for (int id : expected) complete = complete && by_uav.count(id) > 0;
    complete_at[tick] = complete;
    if (!complete) continue;
    Slots twice;
    agreed_at[tick] = check_tick(ag, by_uav, expected, truth_mode, tick, twice);
    if (!twice.empty()) contested[tick] = std::move(twice);
  }
  count_conflicts(ag, claims, contested);
  ag.changes = changes_of(lost_tick, truth_groups, agreed_at, period_ticks);
  ag.per_component = component_agreement(claims, complete_at, radio_groups);
  return ag;
}

}  // namespace detail

}  // namespace roundup::world
