#include "roundup/agent/agent_node.hpp"

#include <algorithm>
#include <chrono>
#include <map>
#include <optional>
#include <set>

#include <spdlog/spdlog.h>

#include "roundup.h"
#include "roundup/agent/decision.hpp"
#include "roundup/common/dds_convert.hpp"
#include "roundup/common/process.hpp"
#include "roundup/common/session.hpp"
#include "roundup/common/stats.hpp"
#include "roundup/common/validate.hpp"

namespace roundup::agent {

using dds::TopicKind;
using steady = std::chrono::steady_clock;

AgentApp::AgentApp(const AgentOptions& opt)
    : NodeApp(opt.domain, dds::participant_name("agent", opt.id)), opt_(opt) {}

namespace {

// How long the loop waits for the next sample before it looks again (a
// lost world, a stop request): samples and peer events wake it.
constexpr std::chrono::milliseconds kIdleWait{100};

// Messages of one peer, by tick (the last few only).
template <class T>
struct ByTick {
  std::map<int64_t, T> items;
  void put(const T& v) {
    items[v.tick] = v;
    while (items.size() > 8) items.erase(items.begin());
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

}  // namespace

int AgentApp::run() {
  dds::Node& node = *node_;
  auto* scenario_r = node.reader(TopicKind::Scenario);
  auto* clock_r = node.reader(TopicKind::Clock);
  auto* sensor_r = node.reader(TopicKind::Sensor, opt_.id);
  auto* perception_r = node.reader(TopicKind::Perception);
  auto* command_w = node.writer(TopicKind::Command);
  auto* perception_w = node.writer(TopicKind::Perception);
  auto* claim_w = node.writer(TopicKind::Claim);
  // Bids exist in every run (so that discovery does not depend on the
  // method) but carry samples only with method auction.
  auto* bid_r = node.reader(TopicKind::Bid);
  auto* bid_w = node.writer(TopicKind::Bid);

  dds::JoinSpec spec;
  spec.uav_id = opt_.id;
  spec.role = Role::Mission;
  spec.domain = opt_.domain;
  spec.timeout_s = opt_.startup_timeout;
  // Every mission UAV's perception (its own included), the world's sensor
  // and clock writers, and the world's command and claim readers. An agent
  // writes its claim for the world (and DDS tools) only: its peers read it
  // in short inside its perception (docs/design-notes.md "Claims ride on
  // the perception").
  // A process that starts during a run (a restart) needs only the mission
  // UAVs still live: the newest clock tells which (itself counted).
  std::optional<std::vector<int>> running_live;
  std::vector<msg::Clock> early_clock;
  std::vector<dds::fdds::InstanceHandle_t> early_from;
  spec.discovered = [&](const dds::ScenarioInfo& s) {
    early_clock.clear();
    early_from.clear();
    dds::take_all(clock_r, early_clock, early_from);
    const Edge edge = Edge::from(s.params, s.roster);
    for (std::size_t i = 0; i < early_clock.size(); ++i) {
      const auto& c = early_clock[i];
      std::vector<int> live(c.live_ids().begin(), c.live_ids().end());
      if (!c.finished() && validate_clock(c.tick(), live, edge) == Reject::Ok &&
          node.check_source(early_from[i], dds::participant_name("world")) == dds::SourceCheck::Ok)
        running_live = std::move(live);
    }
    int n = s.params.uav.count;
    if (running_live) {
      n = 1;
      for (int id : *running_live) n += (id != opt_.id && !is_target_id(id)) ? 1 : 0;
    }
    const bool bids = s.params.method != Method::Auction ||
                      (dds::matched(bid_r) >= n && dds::matched(bid_w) >= n);
    return dds::matched(perception_r) >= n && dds::matched(perception_w) >= n && dds::matched(claim_w) >= 1 &&
           dds::matched(sensor_r) >= 1 && dds::matched(clock_r) >= 1 && dds::matched(command_w) >= 1 && bids;
  };
  spec.missing = [&](const dds::ScenarioInfo& s) {
    return fmt::format("matched {} of {} mission UAVs' perception writers, world sensor writer {}, clock {}",
                       dds::matched(perception_r), s.params.uav.count, dds::matched(sensor_r),
                       dds::matched(clock_r));
  };
  spec.started = [&] { return clock_r->get_unread_count() > 0; };
  const dds::Joined joined = dds::join_run(node, scenario_r, command_w, spec, stop_);
  if (!joined.info) return joined.exit_code;
  const Params& p = joined.info->params;
  // A restart: known here if a clock came while discovering the peers;
  // otherwise the first clock of the loop tells (a run starts at tick 0).
  if (running_live) spdlog::info("joined a run under way (a restart): {} UAVs live", running_live->size());
  bool first_clock = true;

  AgentCore core(opt_.id, p);
  std::map<int64_t, std::vector<int>> clocks;  // tick -> live ids
  std::map<int64_t, SensorFrame> frames;
  std::map<int, ByTick<Perception>> perceptions;
  std::map<int, ByTick<Bid>> bids;
  std::set<int> warned_disagree;
  int64_t out_of_range_ticks = 0;
  std::set<int> warned_late;
  std::set<int64_t> warned_clock;
  bool finished = false;
  // The world's roster changes, as every survivor sees them (the clock's
  // live ids): logged once per change, the allocation follows at once.
  std::vector<int> last_live;
  int64_t last_live_tick = -1;
  const auto log_live_changes = [&](int64_t tick, const std::vector<int>& live) {
    if (tick <= last_live_tick) return;
    if (last_live_tick >= 0) {
      for (int id : last_live)  // this UAV itself: dds::StillHere says it
        if (id != opt_.id && !std::binary_search(live.begin(), live.end(), id))
          spdlog::warn("tick {}: uav {} is no longer live (declared lost by the world); allocating without it",
                       tick, id);
      for (int id : live)
        if (!std::binary_search(last_live.begin(), last_live.end(), id))
          spdlog::info("tick {}: uav {} is live again; allocating with it", tick, id);
    }
    last_live = live;
    last_live_tick = tick;
  };
  dds::StillHere still_here(opt_.id);
  Edge edge = Edge::from(p, joined.info->roster);
  RejectLog rejects;
  std::vector<dds::fdds::InstanceHandle_t> from;
  const std::string world_name = dds::participant_name("world");
  bool world_lost = false;             // the world left the domain ...
  // ... at this time (a flag and a time: gcc 12 warns on optional<time_point>)
  steady::time_point world_lost_at{};
  steady::time_point frame_arrived{};  // when the oldest pending frame arrived
  std::vector<double> compute_ms;
  std::vector<msg::Clock> clock_in;
  std::vector<msg::SensorFrame> sensor_in;
  std::vector<msg::Perception> perception_in;
  std::vector<msg::Bid> bid_in;
  const bool auction = p.method == Method::Auction;
  const bool lockstep = p.clock == ClockMode::Lockstep;
  // Peers' messages are only needed once this UAV's frame is there: they
  // wake the loop only while it waits for a late peer. The readers start
  // attached (Node::reader), hence the detach below. The clock keeps
  // waking it, so that clocks are taken as they come: with forged clocks
  // around, waiting for the frame would leave the world's clock to share
  // the reader's history (8 samples) with them for longer.
  bool peers_wake = true;
  const auto wake_on_peers = [&](bool on) {
    if (on == peers_wake) return;
    node.set_wakeup(perception_r, on);
    node.set_wakeup(bid_r, on);
    peers_wake = on;
  };
  wake_on_peers(false);
  dds::StallWatch stall(node.options().lease_s);

  while (!stop_.load()) {
    if (stall.past_lease(steady::now()) && !finished) return kRunAgain;
    clock_in.clear();
    sensor_in.clear();
    perception_in.clear();
    bid_in.clear();
    from.clear();
    // Every sample is checked at the edge (validate.hpp): content, and that
    // it comes from the participant that may write it.
    dds::take_all(clock_r, clock_in, from);
    for (std::size_t i = 0; i < clock_in.size(); ++i) {
      const auto& c = clock_in[i];
      std::vector<int> live(c.live_ids().begin(), c.live_ids().end());
      if (!dds::accept_sample(node, rejects, "clock", validate_clock(c.tick(), live, edge), -1, from[i], world_name))
        continue;
      if (c.finished()) finished = true;
      if (first_clock && !running_live && !c.finished() && c.tick() > 0)
        spdlog::info("joined a run under way (a restart): {} UAVs live", live.size());
      first_clock = false;
      if (!c.finished()) {
        log_live_changes(c.tick(), live);
        still_here.on_clock(c.tick(), live, command_w);
      }
      edge.tick = std::max(edge.tick, c.tick());
      clocks[c.tick()] = std::move(live);
      while (clocks.size() > 8) clocks.erase(clocks.begin());
    }
    from.clear();
    dds::take_all(sensor_r, sensor_in, from);
    for (std::size_t i = 0; i < sensor_in.size(); ++i) {
      SensorFrame f = dds::from_msg(sensor_in[i]);
      if (!dds::accept_sample(node, rejects, "sensor", validate(f, opt_.id, edge), f.uav_id, from[i], world_name))
        continue;
      frames[f.tick] = std::move(f);
      if (frames.size() == 1) frame_arrived = steady::now();
      while (frames.size() > 64) frames.erase(std::prev(frames.end()));  // never more than a few are pending
    }
    // Declared lost while it ran (a stall): the frames of before are stale,
    // and in lockstep each would wait peer_wait for peers that moved on.
    frames.erase(frames.begin(), frames.upper_bound(still_here.stale_through()));
    from.clear();
    dds::take_all(perception_r, perception_in, from);
    for (std::size_t i = 0; i < perception_in.size(); ++i) {
      Perception m = dds::from_msg(perception_in[i]);
      if (dds::accept_sample(node, rejects, "perception", validate(m, edge), m.uav_id, from[i],
                             dds::uav_participant(m.uav_id)))
        perceptions[m.uav_id].put(m);
    }
    from.clear();
    dds::take_all(bid_r, bid_in, from);
    for (std::size_t i = 0; i < bid_in.size(); ++i) {
      Bid m = dds::from_msg(bid_in[i]);
      if (dds::accept_sample(node, rejects, "bid", validate(m, edge), m.uav_id, from[i],
                             dds::uav_participant(m.uav_id)))
        bids[m.uav_id].put(m);
    }
    for (const auto& ev : node.take_peer_events()) {
      if (ev.name == dds::participant_name("world") && ev.kind != dds::PeerEvent::Discovered) {
        spdlog::warn("the world process left the domain ({}); stopping commands",
                     ev.kind == dds::PeerEvent::Dropped ? "lease expired" : "it exited");
        world_lost = true;
        world_lost_at = steady::now();
      } else if (ev.name == dds::participant_name("world") && world_lost) {
        // A world that stalled past its lease (a blocked transport) and came
        // back is not dead: go on (docs/design-notes.md "Failures").
        spdlog::warn("the world process is back after {:.1f} s; going on",
                     std::chrono::duration<double>(steady::now() - world_lost_at).count());
        world_lost = false;
      } else if (ev.kind == dds::PeerEvent::Dropped) {
        spdlog::info("peer {} lost (lease expired)", ev.name);
      }
    }
    if (finished) {
      spdlog::info("the world ended the run");
      break;
    }
    if (world_lost &&
        std::chrono::duration<double>(steady::now() - world_lost_at).count() > opt_.world_lost_exit) {
      spdlog::error("no world for {:.1f} s: exiting (exit code {}, peer lost)", opt_.world_lost_exit,
                    static_cast<int>(kExitPeerLost));
      return kExitPeerLost;
    }

    // Realtime: act on the newest frame only; lockstep: on each in order.
    if (!lockstep && frames.size() > 1) frames.erase(frames.begin(), std::prev(frames.end()));
    bool acted = false;
    if (!frames.empty()) {
      const SensorFrame& frame = frames.begin()->second;
      const int64_t k = frame.tick;
      auto clock_it = clocks.find(k);
      // Realtime: the newest clock will do. Lockstep: the clock of tick k,
      // or, if it has not come within peer_wait (lost or displaced), the
      // newest one before it, so that a missing clock never stalls the run.
      if (clock_it == clocks.end() && !clocks.empty() &&
          (!lockstep || std::chrono::duration<double>(steady::now() - frame_arrived).count() >= p.runtime.peer_wait)) {
        if (!lockstep) {
          clock_it = std::prev(clocks.end());
        } else {
          clock_it = clocks.upper_bound(k);
          clock_it = clock_it == clocks.begin() ? clocks.end() : std::prev(clock_it);
        }
        if (lockstep && clock_it != clocks.end() && warned_clock.insert(k).second && warned_clock.size() <= 3)
          spdlog::warn("tick {}: no clock for this tick within {:.1f} s; using the one of tick {}", k,
                       p.runtime.peer_wait, clock_it->first);
      }
      if (clock_it != clocks.end()) {
        const std::vector<int>& live = clock_it->second;
        // Lockstep: wait for every live peer's tick k-1 messages, at most peer_wait.
        bool complete = true;
        if (lockstep && k > 0) {
          // Peers live at k-1 too: one that rejoined at k sent nothing for k-1.
          const auto prev = clocks.find(k - 1);
          for (int id : live) {
            if (id == opt_.id || is_target_id(id)) continue;
            if (prev != clocks.end() && !std::binary_search(prev->second.begin(), prev->second.end(), id)) continue;
            if (!perceptions[id].at(k - 1) || (auction && !bids[id].at(k - 1)))
              complete = false;
          }
        }
        const double waited = std::chrono::duration<double>(steady::now() - frame_arrived).count();
        if (complete || !lockstep || waited >= p.runtime.peer_wait) {
          DecisionInput in;
          in.frame = frame;
          in.live_ids = live;
          for (int id : live) {
            if (id == opt_.id || is_target_id(id)) continue;
            const Perception* pe = perceptions[id].latest_at_or_before(k - 1);
            const auto prev = clocks.find(k - 1);
            const bool was_live = prev == clocks.end() ||
                                  std::binary_search(prev->second.begin(), prev->second.end(), id);
            if ((!pe || pe->tick != k - 1) && k > 0 && lockstep && was_live && warned_late.insert(id).second)
              spdlog::warn("tick {}: uav {}'s perception of tick {} did not arrive within {:.1f} s; "
                           "using its latest (warned once per peer)",
                           k, id, k - 1, p.runtime.peer_wait);
            if (pe) in.peer_perceptions.push_back(*pe);
            if (auction)
              if (const Bid* b = bids[id].latest_at_or_before(k - 1)) in.peer_bids.push_back(*b);
          }
          const auto t0 = steady::now();
          const DecisionOutput out = core.step(in);
          compute_ms.push_back(std::chrono::duration<double, std::milli>(steady::now() - t0).count());
          msg::Perception pm = dds::to_msg(out.perception);
          msg::Claim cm = dds::to_msg(out.claim);
          msg::Command cmd = dds::to_msg(out.command);
          // The order is on purpose: the claim before the command, so that
          // the world (which drains claims when commands come) has it before
          // it steps, as in the one-process runner; the perception (8 peer
          // deliveries, read only at the next tick) after the command, so
          // that the world's wait for the commands does not include them.
          claim_w->write(&cm);
          command_w->write(&cmd);
          perception_w->write(&pm);
          if (out.has_bid) {
            msg::Bid bm = dds::to_msg(out.bid);
            bid_w->write(&bm);
          }
          for (int peer : out.digest_disagreements)
            if (warned_disagree.insert(peer).second)
              spdlog::error("tick {}: uav {} had the same input digest as this UAV at tick {} but another "
                            "allocation (a determinism bug; reported once per peer)",
                            k, peer, k - 1);
          if (out.peers_out_of_range > 0) ++out_of_range_ticks;
          frames.erase(frames.begin());
          if (!frames.empty()) frame_arrived = steady::now();
          acted = true;
        }
      }
    }
    if (acted) {
      wake_on_peers(false);
      continue;
    }
    wake_on_peers(!frames.empty());
    // Event-driven: new samples or a peer event wake us; the timeout only
    // bounds the lockstep wait for a late peer.
    node.wait(frames.empty() ? kIdleWait : std::chrono::milliseconds(5));
  }

  if (rejects.total() > 0) {
    spdlog::warn("rejected {} samples at the edge: {}", rejects.total(), rejects.text());
    // For roundup-launch, which adds it to summary.json (rejected_samples_by_process).
    spdlog::info("{}{}", kRejectedSamplesMarker, rejects.json());
  }
  if (out_of_range_ticks > 0)
    spdlog::info("{} ticks with peers beyond comm_range {:.0f} m (not heard)", out_of_range_ticks,
                 p.uav.comm_range);
  if (!compute_ms.empty())
    spdlog::info("{} decisions, compute per tick p50 {:.3f} ms, p99 {:.3f} ms", compute_ms.size(),
                 percentile(compute_ms, 0.5), percentile(compute_ms, 0.99));
  return kExitSuccess;
}

}  // namespace roundup::agent
