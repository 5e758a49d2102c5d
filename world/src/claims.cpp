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

}  // namespace

ClaimAgreement claim_agreement(const ClaimsByTick& claims, int64_t claims_received, const std::vector<Body>& bodies,
                               const std::map<int, int64_t>& lost_tick, const std::map<int64_t, uint64_t>& truth_groups,
                               const std::map<int64_t, int>& truth_mode, int period_ticks) {
  ClaimAgreement ag;
  ag.claims_received = claims_received;
  std::map<int64_t, bool> agreed_at;   // tick -> agreed, in the true mode
  std::map<int64_t, Slots> contested;  // tick -> slots claimed twice or more
  for (const auto& [tick, by_uav] : claims) {
    ++ag.ticks_with_claims;
    const std::vector<int> expected = expected_at(tick, bodies, lost_tick);
    if (expected.empty()) continue;
    bool complete = true;
    for (int id : expected) complete = complete && by_uav.count(id) > 0;
    if (!complete) continue;
    Slots twice;
    agreed_at[tick] = check_tick(ag, by_uav, expected, truth_mode, tick, twice);
    if (!twice.empty()) contested[tick] = std::move(twice);
  }
  count_conflicts(ag, claims, contested);
  ag.changes = changes_of(lost_tick, truth_groups, agreed_at, period_ticks);
  return ag;
}

}  // namespace detail

}  // namespace roundup::world
