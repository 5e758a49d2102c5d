#include "roundup/common/validate.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace roundup {

const char* to_string(Reject r) {
  switch (r) {
    case Reject::Ok:
      return "ok";
    case Reject::NotFinite:
      return "not_finite";
    case Reject::OutOfArena:
      return "out_of_arena";
    case Reject::UnknownId:
      return "unknown_id";
    case Reject::WrongRole:
      return "wrong_role";
    case Reject::DuplicateId:
      return "duplicate_id";
    case Reject::ForeignSource:
      return "foreign_source";
    case Reject::StaleTick:
      return "stale_tick";
    case Reject::FutureTick:
      return "future_tick";
    case Reject::Oversized:
      return "oversized";
    case Reject::OutOfRange:
      return "out_of_range";
  }
  return "unknown";
}

Edge Edge::from(const Params& p, const std::vector<RosterEntry>& roster) {
  Edge e;
  e.arena_width = p.arena.width;
  e.arena_height = p.arena.height;
  e.roster = roster;
  std::sort(e.roster.begin(), e.roster.end(),
            [](const RosterEntry& a, const RosterEntry& b) { return a.uav_id < b.uav_id; });
  e.obstacle_count = p.obstacles.static_count + p.obstacles.dynamic_count;
  for (const auto& r : e.roster) (r.role == Role::Mission ? e.mission_count : e.target_count)++;
  return e;
}

bool Edge::role_of(int id, Role& role) const {
  const auto it =
      std::lower_bound(roster.begin(), roster.end(), id, [](const RosterEntry& a, int v) { return a.uav_id < v; });
  if (it == roster.end() || it->uav_id != id) return false;
  role = it->role;
  return true;
}

namespace {

bool is_finite(double v) { return std::isfinite(v); }
bool is_finite(const Vec2& v) { return std::isfinite(v.x()) && std::isfinite(v.y()); }

// First failing check wins; the order is the kinds' order of importance.
#define ROUNDUP_CHECK(cond, reason) \
  do {                              \
    if (!(cond)) return (reason);   \
  } while (0)

Reject position(const Vec2& v, const Edge& e) {
  if (!is_finite(v)) return Reject::NotFinite;
  if (v.x() < -e.margin || v.y() < -e.margin || v.x() > e.arena_width + e.margin || v.y() > e.arena_height + e.margin)
    return Reject::OutOfArena;
  return Reject::Ok;
}

Reject tick_window(int64_t tick, const Edge& e) {
  if (tick < 0) return Reject::OutOfRange;
  if (e.tick < 0) return Reject::Ok;
  if (tick < e.tick - e.behind) return Reject::StaleTick;
  if (tick > e.tick + e.ahead) return Reject::FutureTick;
  return Reject::Ok;
}

Reject id_role(int id, Role want, const Edge& e) {
  Role r;
  if (!e.role_of(id, r)) return Reject::UnknownId;
  if (r != want) return Reject::WrongRole;
  return Reject::Ok;
}

// A slot named by its cluster key (a target id, -1 = none) and its index
// (-1 = none; the IDL bounds the roster, and so the slots, at 256).
Reject slot_ref(int cluster, int slot, const Edge& e) {
  if (cluster != -1)
    if (Reject r = id_role(cluster, Role::Target, e); r != Reject::Ok) return r;
  ROUNDUP_CHECK(slot >= -1 && slot < 256, Reject::OutOfRange);
  return Reject::Ok;
}

}  // namespace

Reject validate(const Command& c, const Edge& e) {
  Role r;
  ROUNDUP_CHECK(e.role_of(c.uav_id, r), Reject::UnknownId);
  ROUNDUP_CHECK(is_finite(c.v) && is_finite(c.omega), Reject::NotFinite);
  if (c.tick == kHelloTick || c.tick == kStillHereTick) return Reject::Ok;
  return tick_window(c.tick, e);
}

Reject validate(const Claim& c, const Edge& e) {
  if (Reject r = id_role(c.uav_id, Role::Mission, e); r != Reject::Ok) return r;
  ROUNDUP_CHECK(is_finite(c.cost) && is_finite(c.slot_position), Reject::NotFinite);
  if (c.target_id != -1)
    if (Reject r = id_role(c.target_id, Role::Target, e); r != Reject::Ok) return r;
  if (Reject r = slot_ref(c.cluster, c.slot, e); r != Reject::Ok) return r;
  ROUNDUP_CHECK(c.escape_mode <= 2, Reject::OutOfRange);
  if (c.slot >= 0)
    if (Reject r = position(c.slot_position, e); r != Reject::Ok) return r;
  ROUNDUP_CHECK(c.candidates.size() <= 256, Reject::Oversized);
  for (const auto& k : c.candidates) {
    ROUNDUP_CHECK(is_finite(k.cost), Reject::NotFinite);
    if (Reject r = slot_ref(k.cluster, k.slot, e); r != Reject::Ok) return r;
  }
  return tick_window(c.tick, e);
}

Reject validate(const Bid& b, const Edge& e) {
  if (Reject r = id_role(b.uav_id, Role::Mission, e); r != Reject::Ok) return r;
  ROUNDUP_CHECK(is_finite(b.price), Reject::NotFinite);
  if (Reject r = slot_ref(b.cluster_key, b.slot, e); r != Reject::Ok) return r;
  ROUNDUP_CHECK(b.prices.size() <= 256, Reject::Oversized);
  for (const auto& sp : b.prices) {
    ROUNDUP_CHECK(is_finite(sp.price), Reject::NotFinite);
    if (Reject r = slot_ref(sp.cluster_key, sp.slot, e); r != Reject::Ok) return r;
  }
  return tick_window(b.tick, e);
}

namespace {

// A claim in short: the same checks as the claim's.
Reject claim_summary(const ClaimSummary& c, const Edge& e) {
  ROUNDUP_CHECK(is_finite(c.cost), Reject::NotFinite);
  if (c.target_id != -1)
    if (Reject r = id_role(c.target_id, Role::Target, e); r != Reject::Ok) return r;
  if (Reject r = slot_ref(c.cluster, c.slot, e); r != Reject::Ok) return r;
  return Reject::Ok;
}

// What a perception relays: one entry per roster UAV and target at most,
// none newer than the perception itself (older ones are the relay's point).
Reject relayed(const Perception& p, const Edge& e) {
  ROUNDUP_CHECK(p.relayed_uavs.size() <= static_cast<std::size_t>(e.mission_count), Reject::Oversized);
  ROUNDUP_CHECK(p.relayed_tracks.size() <= static_cast<std::size_t>(e.target_count), Reject::Oversized);
  for (const auto& u : p.relayed_uavs) {
    if (Reject r = id_role(u.uav_id, Role::Mission, e); r != Reject::Ok) return r;
    ROUNDUP_CHECK(u.tick <= p.tick, Reject::FutureTick);
    ROUNDUP_CHECK(u.hops >= 0 && u.hops <= e.mission_count, Reject::OutOfRange);
    ROUNDUP_CHECK(is_finite(u.heading), Reject::NotFinite);
    if (Reject r = position(u.position, e); r != Reject::Ok) return r;
    if (Reject r = claim_summary(u.claim, e); r != Reject::Ok) return r;
  }
  for (const auto& t : p.relayed_tracks) {
    if (Reject r = id_role(t.source, Role::Mission, e); r != Reject::Ok) return r;
    if (Reject r = id_role(t.observation.target_id, Role::Target, e); r != Reject::Ok) return r;
    ROUNDUP_CHECK(t.observation.stamp_tick <= p.tick, Reject::FutureTick);
    ROUNDUP_CHECK(is_finite(t.observation.velocity), Reject::NotFinite);
    if (Reject r = position(t.observation.position, e); r != Reject::Ok) return r;
  }
  ROUNDUP_CHECK(p.relayed_bids.size() <= static_cast<std::size_t>(e.mission_count), Reject::Oversized);
  for (const auto& b : p.relayed_bids) {
    if (Reject r = id_role(b.uav_id, Role::Mission, e); r != Reject::Ok) return r;
    ROUNDUP_CHECK(b.tick <= p.tick, Reject::FutureTick);
    ROUNDUP_CHECK(b.hops >= 0 && b.hops <= e.mission_count, Reject::OutOfRange);
    ROUNDUP_CHECK(is_finite(b.price), Reject::NotFinite);
    if (Reject r = slot_ref(b.cluster_key, b.slot, e); r != Reject::Ok) return r;
  }
  return Reject::Ok;
}

}  // namespace

Reject validate(const Perception& p, const Edge& e) {
  if (Reject r = id_role(p.uav_id, Role::Mission, e); r != Reject::Ok) return r;
  ROUNDUP_CHECK(is_finite(p.heading), Reject::NotFinite);
  if (Reject r = position(p.position, e); r != Reject::Ok) return r;
  ROUNDUP_CHECK(p.targets.size() <= static_cast<std::size_t>(e.target_count), Reject::Oversized);
  for (const auto& t : p.targets) {
    if (Reject r = id_role(t.target_id, Role::Target, e); r != Reject::Ok) return r;
    ROUNDUP_CHECK(is_finite(t.velocity), Reject::NotFinite);
    if (Reject r = position(t.position, e); r != Reject::Ok) return r;
    ROUNDUP_CHECK(t.stamp_tick <= p.tick, Reject::FutureTick);
    ROUNDUP_CHECK(t.stamp_tick >= p.tick - e.behind, Reject::StaleTick);
  }
  if (Reject r = claim_summary(p.claim, e); r != Reject::Ok) return r;
  if (Reject r = relayed(p, e); r != Reject::Ok) return r;
  return tick_window(p.tick, e);
}

Reject validate(const SensorFrame& f, int own_id, const Edge& e) {
  ROUNDUP_CHECK(f.uav_id == own_id, Reject::UnknownId);
  Role own;
  ROUNDUP_CHECK(e.role_of(own_id, own), Reject::UnknownId);
  ROUNDUP_CHECK(is_finite(f.heading) && is_finite(f.speed), Reject::NotFinite);
  if (Reject r = position(f.position, e); r != Reject::Ok) return r;
  ROUNDUP_CHECK(f.targets.size() <= static_cast<std::size_t>(e.target_count), Reject::Oversized);
  ROUNDUP_CHECK(f.uavs.size() <= static_cast<std::size_t>(e.mission_count), Reject::Oversized);
  ROUNDUP_CHECK(f.obstacles.size() <= static_cast<std::size_t>(e.obstacle_count), Reject::Oversized);
  for (const auto* list : {&f.targets, &f.uavs})
    for (const auto& d : *list) {
      if (Reject r = id_role(d.uav_id, list == &f.targets ? Role::Target : Role::Mission, e); r != Reject::Ok) return r;
      ROUNDUP_CHECK(d.uav_id != own_id, Reject::OutOfRange);
      ROUNDUP_CHECK(is_finite(d.velocity), Reject::NotFinite);
      if (Reject r = position(d.position, e); r != Reject::Ok) return r;
    }
  for (const auto& o : f.obstacles) {
    ROUNDUP_CHECK(o.obstacle_id >= 1 && o.obstacle_id <= e.obstacle_count, Reject::UnknownId);
    ROUNDUP_CHECK(is_finite(o.radius) && is_finite(o.velocity), Reject::NotFinite);
    ROUNDUP_CHECK(o.radius > 0 && o.radius <= std::max(e.arena_width, e.arena_height), Reject::OutOfRange);
    if (Reject r = position(o.position, e); r != Reject::Ok) return r;
  }
  return tick_window(f.tick, e);
}

Reject validate_clock(int64_t tick, const std::vector<int>& live_ids, const Edge& e) {
  ROUNDUP_CHECK(tick >= 0, Reject::OutOfRange);
  ROUNDUP_CHECK(e.tick < 0 || tick >= e.tick - e.behind, Reject::StaleTick);
  ROUNDUP_CHECK(live_ids.size() <= e.roster.size(), Reject::Oversized);
  for (std::size_t i = 0; i < live_ids.size(); ++i) {
    Role r;
    ROUNDUP_CHECK(e.role_of(live_ids[i], r), Reject::UnknownId);
    ROUNDUP_CHECK(i == 0 || live_ids[i - 1] < live_ids[i], Reject::OutOfRange);
  }
  return Reject::Ok;
}

#undef ROUNDUP_CHECK

bool RejectLog::add(const std::string& topic, Reject r, const std::string& source) {
  auto& c = counts_[topic];
  ++c[static_cast<std::size_t>(r)];
  ++total_;
  return logged_.insert({topic, source}).second;
}

std::string RejectLog::json() const {
  std::ostringstream s;
  s << "{";
  bool first_topic = true;
  for (const auto& [topic, c] : counts_) {
    s << (first_topic ? "" : ",") << "\"" << topic << "\":{";
    first_topic = false;
    bool first = true;
    for (std::size_t k = 1; k < kRejectKinds; ++k)
      if (c[k]) {
        s << (first ? "" : ",") << "\"" << to_string(static_cast<Reject>(k)) << "\":" << c[k];
        first = false;
      }
    s << "}";
  }
  s << "}";
  return s.str();
}

std::string RejectLog::text() const {
  std::ostringstream s;
  bool first_topic = true;
  for (const auto& [topic, c] : counts_) {
    s << (first_topic ? "" : "; ") << topic << ":";
    first_topic = false;
    for (std::size_t k = 1; k < kRejectKinds; ++k)
      if (c[k]) s << " " << to_string(static_cast<Reject>(k)) << " " << c[k];
  }
  return s.str();
}

}  // namespace roundup
