#include "roundup/agent/relay_table.hpp"

#include <algorithm>

namespace roundup::agent {

void RelayTable::hear(const Perception& p, const std::vector<RelayedUav>& uavs,
                      const std::vector<RelayedTrack>& tracks) {
  offer(RelayedUav{p.uav_id, p.tick, 0, p.position, p.heading, p.claim});
  for (const auto& obs : p.targets) offer(RelayedTrack{p.uav_id, obs});
  for (RelayedUav u : uavs) {
    ++u.hops;
    offer(u);
  }
  for (const auto& t : tracks) offer(t);
}

void RelayTable::offer(const RelayedUav& u) {
  if (u.uav_id == self_) return;
  auto [it, inserted] = uavs_.try_emplace(u.uav_id, u);
  if (inserted) return;
  const RelayedUav& old = it->second;
  if (u.tick > old.tick || (u.tick == old.tick && u.hops < old.hops)) it->second = u;
}

void RelayTable::offer(const RelayedTrack& t) {
  auto [it, inserted] = tracks_.try_emplace(t.observation.target_id, t);
  if (inserted) return;
  const RelayedTrack& old = it->second;
  const int64_t s = t.observation.stamp_tick, s_old = old.observation.stamp_tick;
  if (s > s_old || (s == s_old && t.source < old.source)) it->second = t;
}

void RelayTable::age(int64_t now, const std::vector<int>& live_ids) {
  const auto live = [&](int id) { return std::binary_search(live_ids.begin(), live_ids.end(), id); };
  const int64_t oldest = now - max_age_ticks_;
  for (auto it = uavs_.begin(); it != uavs_.end();)
    it = (it->second.tick < oldest || !live(it->first)) ? uavs_.erase(it) : std::next(it);
  for (auto it = tracks_.begin(); it != tracks_.end();)
    it = (it->second.observation.stamp_tick < oldest || !live(it->first)) ? tracks_.erase(it) : std::next(it);
}

std::vector<RelayedUav> RelayTable::uavs() const {
  std::vector<RelayedUav> out;
  out.reserve(uavs_.size());
  for (const auto& [id, u] : uavs_) out.push_back(u);
  return out;
}

std::vector<RelayedTrack> RelayTable::tracks() const {
  std::vector<RelayedTrack> out;
  out.reserve(tracks_.size());
  for (const auto& [id, t] : tracks_) out.push_back(t);
  return out;
}

}  // namespace roundup::agent
