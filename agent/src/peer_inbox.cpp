#include "roundup/agent/peer_inbox.hpp"

#include <algorithm>
#include <utility>

namespace roundup::agent {

PeerInbox::PeerInbox(int self, bool lockstep, bool auction, double peer_wait)
    : self_(self), lockstep_(lockstep), auction_(auction), peer_wait_(peer_wait) {}

void PeerInbox::put_clock(int64_t tick, std::vector<int> live) {
  clocks_[tick] = std::move(live);
  while (clocks_.size() > 8) clocks_.erase(clocks_.begin());
}

bool PeerInbox::peer(int id) const { return id != self_ && !is_target_id(id); }

bool PeerInbox::live_at(int64_t tick, int id) const {
  const auto it = clocks_.find(tick);
  return it == clocks_.end() || std::binary_search(it->second.begin(), it->second.end(), id);
}

PeerInbox::ClockChoice PeerInbox::clock_for(int64_t k, double waited_s) const {
  auto it = clocks_.find(k);
  bool substitute = false;
  // Realtime: the newest clock will do. Lockstep: the clock of tick k, or,
  // if it has not come within peer_wait (lost or displaced), the newest one
  // before it, so that a missing clock never stalls the run.
  if (it == clocks_.end() && !clocks_.empty() && (!lockstep_ || waited_s >= peer_wait_)) {
    if (!lockstep_) {
      it = std::prev(clocks_.end());
    } else {
      it = clocks_.upper_bound(k);
      it = it == clocks_.begin() ? clocks_.end() : std::prev(it);
      substitute = it != clocks_.end();
    }
  }
  if (it == clocks_.end()) return {};
  return ClockChoice{&it->second, it->first, substitute};
}

bool PeerInbox::complete(int64_t k, const std::vector<int>& live) const {
  if (!lockstep_ || k <= 0) return true;
  bool complete = true;
  for (int id : live) {
    if (!peer(id) || !live_at(k - 1, id)) continue;
    const auto pe = perceptions_.find(id);
    const auto b = bids_.find(id);
    if (pe == perceptions_.end() || !pe->second.at(k - 1) || (auction_ && (b == bids_.end() || !b->second.at(k - 1))))
      complete = false;
  }
  return complete;
}

bool PeerInbox::ready(int64_t k, const std::vector<int>& live, double waited_s) const {
  return complete(k, live) || !lockstep_ || waited_s >= peer_wait_;
}

PeerInbox::Gathered PeerInbox::gather(int64_t k, const std::vector<int>& live) const {
  Gathered g;
  for (int id : live) {
    if (!peer(id)) continue;
    const auto pit = perceptions_.find(id);
    const Perception* pe = pit == perceptions_.end() ? nullptr : pit->second.latest_at_or_before(k - 1);
    if ((!pe || pe->tick != k - 1) && k > 0 && lockstep_ && live_at(k - 1, id)) g.late.push_back(id);
    if (pe) g.perceptions.push_back(*pe);
    if (auction_) {
      const auto bit = bids_.find(id);
      if (const Bid* b = bit == bids_.end() ? nullptr : bit->second.latest_at_or_before(k - 1)) g.bids.push_back(*b);
    }
  }
  return g;
}

}  // namespace roundup::agent
