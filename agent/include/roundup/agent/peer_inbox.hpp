// What a mission UAV has heard from the world's clock and from its peers,
// and what it waits for before it decides (docs/design.md "Clocks: lockstep
// and realtime"). Pure: the DDS node (agent_node.cpp) feeds it the samples
// it accepted at the edge and the wall time it has waited.
//
// Lockstep: at tick k a UAV waits for the tick k-1 perception (and, method
// auction, bid) of every mission UAV live at k and at k-1, at most
// runtime.peer_wait after its own frame of tick k came; then it goes on with
// each peer's latest. The live set is the clock's of tick k; if that clock
// has not come within peer_wait either, the newest one before it. Realtime:
// no waiting, the newest clock.
#pragma once

#include <cstdint>
#include <iterator>
#include <map>
#include <vector>

#include "roundup/common/messages.hpp"
#include "roundup/common/params.hpp"

namespace roundup::agent {

/// Messages of one peer, by tick (the last few only).
template <class T>
struct ByTick {
  static constexpr std::size_t kKept = 8;
  std::map<int64_t, T> items;
  void put(const T& v) {
    items[v.tick] = v;
    while (items.size() > kKept) items.erase(items.begin());
  }
  const T* at(int64_t tick) const {
    auto it = items.find(tick);
    return it == items.end() ? nullptr : &it->second;
  }
  const T* latest_at_or_before(int64_t tick) const {
    auto it = items.upper_bound(tick);
    if (it == items.begin()) return nullptr;
    return &std::prev(it)->second;
  }
};

class PeerInbox {
 public:
  /// `self`: this UAV's id; `auction`: peers' bids are waited for too;
  /// `peer_wait`: s (wall), runtime.peer_wait.
  PeerInbox(int self, bool lockstep, bool auction, double peer_wait);

  /// A clock of the run: its tick and sorted live ids (the last 8 kept).
  void put_clock(int64_t tick, std::vector<int> live);
  void put(const Perception& p) { perceptions_[p.uav_id].put(p); }
  void put(const Bid& b) { bids_[b.uav_id].put(b); }

  /// The clock a frame of tick k acts on, `waited_s` after the frame came.
  struct ClockChoice {
    const std::vector<int>* live = nullptr;  ///< nullptr: none yet (wait)
    int64_t tick = -1;                       ///< the clock's tick
    bool substitute = false;                 ///< lockstep: not tick k's own (it did not come in time)
  };
  ClockChoice clock_for(int64_t k, double waited_s) const;

  /// Lockstep: every mission UAV of `live` that was live at k-1 too (one
  /// that rejoined at k sent nothing for k-1) has sent its k-1 messages.
  bool complete(int64_t k, const std::vector<int>& live) const;
  /// May it decide at tick k now: complete, realtime, or waited peer_wait.
  bool ready(int64_t k, const std::vector<int>& live, double waited_s) const;

  /// Each live peer's latest messages of tick k-1 or before, ascending id.
  struct Gathered {
    std::vector<Perception> perceptions;
    std::vector<Bid> bids;  ///< method auction
    /// Lockstep: peers live at k-1 whose perception of k-1 is missing.
    std::vector<int> late;
  };
  Gathered gather(int64_t k, const std::vector<int>& live) const;

  double peer_wait() const { return peer_wait_; }

 private:
  /// A mission UAV other than this one.
  bool peer(int id) const;
  /// Live at tick `tick` by its clock (true when that clock is not here).
  bool live_at(int64_t tick, int id) const;

  int self_;
  bool lockstep_;
  bool auction_;
  double peer_wait_;
  std::map<int64_t, std::vector<int>> clocks_;  // tick -> live ids
  std::map<int, ByTick<Perception>> perceptions_;
  std::map<int, ByTick<Bid>> bids_;
};

}  // namespace roundup::agent
