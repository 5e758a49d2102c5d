// Perception fusion (docs/design.md "Fusion"): per target the
// freshest observation wins, equal stamps go to the lower observer id, so the
// same set of observations offered in any order gives the same picture.
#include "roundup/allocator/fusion.hpp"

#include <cstring>
#include <iterator>
#include <tuple>

#include "roundup/common/rng.hpp"

namespace roundup::allocator {

namespace {

uint64_t bits(double x) {
  uint64_t b = 0;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

/// Strict "a beats b" order: newer stamp, then lower observer id, then (only
/// for two different observations with the same stamp and observer, which a
/// well-behaved observer never sends) the smaller bit pattern, so the result
/// never depends on the order of the offers.
bool beats(const TargetTrack& a, const TargetTrack& b) {
  if (a.stamp_tick != b.stamp_tick) return a.stamp_tick > b.stamp_tick;
  if (a.observer_id != b.observer_id) return a.observer_id < b.observer_id;
  return std::make_tuple(bits(a.position.x()), bits(a.position.y()), bits(a.velocity.x()), bits(a.velocity.y())) <
         std::make_tuple(bits(b.position.x()), bits(b.position.y()), bits(b.velocity.x()), bits(b.velocity.y()));
}

}  // namespace

void FusedPicture::offer(int observer_id, const TargetObservation& obs) {
  // A non-finite observation would poison the allocation; it is ignored.
  if (!finite(obs.position) || !finite(obs.velocity)) return;
  TargetTrack t;
  t.id = obs.target_id;
  t.position = obs.position;
  t.velocity = obs.velocity;
  t.stamp_tick = obs.stamp_tick;
  t.observer_id = observer_id;
  auto it = tracks_.find(t.id);
  if (it == tracks_.end()) {
    tracks_.emplace(t.id, t);
  } else if (beats(t, it->second)) {
    it->second = t;
  }
}

void FusedPicture::expire(int64_t now_tick, int64_t timeout_ticks) {
  const int64_t oldest = now_tick - timeout_ticks;
  for (auto it = tracks_.begin(); it != tracks_.end();) {
    it = it->second.stamp_tick < oldest ? tracks_.erase(it) : std::next(it);
  }
}

std::vector<TargetTrack> FusedPicture::tracks() const {
  std::vector<TargetTrack> out;
  out.reserve(tracks_.size());
  for (const auto& kv : tracks_) out.push_back(kv.second);  // std::map: ascending id
  return out;
}

uint64_t FusedPicture::digest() const {
  Fnv1a h;
  for (const auto& kv : tracks_) {
    const TargetTrack& t = kv.second;
    h.add(static_cast<int32_t>(t.id));
    h.add(static_cast<int64_t>(t.stamp_tick));
    h.add(static_cast<int32_t>(t.observer_id));
    h.add(bits(t.position.x()));
    h.add(bits(t.position.y()));
    h.add(bits(t.velocity.x()));
    h.add(bits(t.velocity.y()));
  }
  return h.value();
}

}  // namespace roundup::allocator
