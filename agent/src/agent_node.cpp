#include "roundup/agent/agent_node.hpp"

#include <algorithm>
#include <chrono>
#include <map>
#include <optional>
#include <set>
#include <utility>

#include <spdlog/spdlog.h>

#include "roundup.h"
#include "roundup/agent/decision.hpp"
#include "roundup/agent/peer_inbox.hpp"
#include "roundup/common/stats.hpp"
#include "roundup/common/validate.hpp"
#include "roundup/dds/convert.hpp"
#include "roundup/dds/process.hpp"
#include "roundup/dds/session.hpp"

namespace roundup::agent {

using dds::TopicKind;
using steady = std::chrono::steady_clock;

AgentApp::AgentApp(const AgentOptions& opt) : NodeApp(opt.domain, dds::participant_name("agent", opt.id)), opt_(opt) {}

namespace {

// How long the loop waits for the next sample before it looks again (a
// lost world, a stop request): samples and peer events wake it.
constexpr std::chrono::milliseconds kIdleWait{100};

double seconds_since(steady::time_point t) { return std::chrono::duration<double>(steady::now() - t).count(); }

std::vector<int> live_ids(const msg::Clock& c) { return std::vector<int>(c.live_ids().begin(), c.live_ids().end()); }

/// The topics of the agent process.
struct Endpoints {
  explicit Endpoints(dds::Node& node, int id)
      : scenario_r(node.reader(TopicKind::Scenario)),
        clock_r(node.reader(TopicKind::Clock)),
        sensor_r(node.reader(TopicKind::Sensor, id)),
        perception_r(node.reader(TopicKind::Perception)),
        command_w(node.writer(TopicKind::Command)),
        perception_w(node.writer(TopicKind::Perception)),
        claim_w(node.writer(TopicKind::Claim)),
        bid_r(node.reader(TopicKind::Bid)),
        bid_w(node.writer(TopicKind::Bid)) {}
  dds::fdds::DataReader* scenario_r;
  dds::fdds::DataReader* clock_r;
  dds::fdds::DataReader* sensor_r;
  dds::fdds::DataReader* perception_r;
  dds::fdds::DataWriter* command_w;
  dds::fdds::DataWriter* perception_w;
  dds::fdds::DataWriter* claim_w;
  // Bids exist in every run (so that discovery does not depend on the
  // method) but carry samples only with method auction.
  dds::fdds::DataReader* bid_r;
  dds::fdds::DataWriter* bid_w;
};

/// Joining the run: the scenario, every endpoint matched, the hello.
struct JoinedRun {
  dds::Joined joined;
  /// A process that starts during a run (a restart) needs only the mission
  /// UAVs still live: the newest clock while discovering tells which.
  std::optional<std::vector<int>> running_live;
  /// Samples rejected at the edge, from the first clock taken on: the loop
  /// goes on counting in it.
  RejectLog rejects;
};

JoinedRun join(dds::Node& node, const Endpoints& ep, const AgentOptions& opt, const std::atomic<bool>& stop) {
  JoinedRun out;
  dds::JoinSpec spec;
  spec.uav_id = opt.id;
  spec.role = Role::Mission;
  spec.domain = opt.domain;
  spec.timeout_s = opt.startup_timeout;
  // Every mission UAV's perception (its own included), the world's sensor
  // and clock writers, and the world's command and claim readers. An agent
  // writes its claim for the world (and DDS tools) only: its peers read it
  // in short inside its perception (docs/design.md "Topics and QoS").
  const std::string world_name = dds::participant_name("world");
  spec.discovered = [&](const dds::ScenarioInfo& s) {
    const Edge edge = Edge::from(s.params, s.roster);
    const auto check = [&](const msg::Clock& c) {
      return dds::Checked<msg::Clock>{c, c.finished() ? Reject::Ok : validate_clock(c.tick(), live_ids(c), edge), -1,
                                      world_name};
    };
    dds::take_checked<msg::Clock>(ep.clock_r, node, out.rejects, "clock", check, [&](msg::Clock c, const auto&) {
      if (!c.finished()) out.running_live = live_ids(c);
    });
    int n = s.params.uav.count;
    if (out.running_live) {
      n = 1;
      for (int id : *out.running_live) n += (id != opt.id && !is_target_id(id)) ? 1 : 0;
    }
    const bool bids =
        s.params.method != Method::Auction || (dds::matched(ep.bid_r) >= n && dds::matched(ep.bid_w) >= n);
    return dds::matched(ep.perception_r) >= n && dds::matched(ep.perception_w) >= n && dds::matched(ep.claim_w) >= 1 &&
           dds::matched(ep.sensor_r) >= 1 && dds::matched(ep.clock_r) >= 1 && dds::matched(ep.command_w) >= 1 && bids;
  };
  spec.missing = [&](const dds::ScenarioInfo& s) {
    return fmt::format("matched {} of {} mission UAVs' perception writers, world sensor writer {}, clock {}",
                       dds::matched(ep.perception_r), s.params.uav.count, dds::matched(ep.sensor_r),
                       dds::matched(ep.clock_r));
  };
  spec.started = [&] { return ep.clock_r->get_unread_count() > 0; };
  out.joined = dds::join_run(node, ep.scenario_r, ep.command_w, spec, stop);
  return out;
}

/// Own sensor frames waiting for a decision, by tick, and when the oldest
/// pending one came.
class FrameQueue {
 public:
  void put(SensorFrame f) {
    frames_[f.tick] = std::move(f);
    if (frames_.size() == 1) arrived_ = steady::now();
    // never more than a few are pending
    while (frames_.size() > 64) frames_.erase(std::prev(frames_.end()));
  }
  /// Drops the frames of `tick` and before.
  void drop_through(int64_t tick) { frames_.erase(frames_.begin(), frames_.upper_bound(tick)); }
  void keep_newest() {
    if (frames_.size() > 1) frames_.erase(frames_.begin(), std::prev(frames_.end()));
  }
  bool empty() const { return frames_.empty(); }
  const SensorFrame& oldest() const { return frames_.begin()->second; }
  void pop() {
    frames_.erase(frames_.begin());
    if (!frames_.empty()) arrived_ = steady::now();
  }
  /// s (wall) since the oldest pending frame came.
  double waited_s() const { return seconds_since(arrived_); }

 private:
  std::map<int64_t, SensorFrame> frames_;
  steady::time_point arrived_{};
};

/// The world's roster changes, as every survivor sees them (the clock's
/// live ids): logged once per change, the allocation follows at once.
class LiveLog {
 public:
  explicit LiveLog(int self) : self_(self) {}
  void on_clock(int64_t tick, const std::vector<int>& live) {
    if (tick <= last_tick_) return;
    if (last_tick_ >= 0) {
      for (int id : last_)  // this UAV itself: dds::StillHere says it
        if (id != self_ && !std::binary_search(live.begin(), live.end(), id))
          spdlog::warn("tick {}: uav {} is no longer live (declared lost by the world); allocating without it", tick,
                       id);
      for (int id : live)
        if (!std::binary_search(last_.begin(), last_.end(), id))
          spdlog::info("tick {}: uav {} is live again; allocating with it", tick, id);
    }
    last_ = live;
    last_tick_ = tick;
  }

 private:
  int self_;
  std::vector<int> last_;
  int64_t last_tick_ = -1;
};

/// The world process as the peer events tell: gone (its lease expired or
/// it exited) and since when, or back.
class WorldWatch {
 public:
  void on_events(dds::Node& node) {
    const std::string world = dds::participant_name("world");
    for (const auto& ev : node.take_peer_events()) {
      if (ev.name == world && ev.kind != dds::PeerEvent::Discovered) {
        spdlog::warn("the world process left the domain ({}); stopping commands",
                     ev.kind == dds::PeerEvent::Dropped ? "lease expired" : "it exited");
        lost_ = true;
        lost_at_ = steady::now();
      } else if (ev.name == world && lost_) {
        // A world that stalled past its lease (a blocked transport) and came
        // back is not dead: go on (docs/design.md "Start-up, loss and rejoin").
        spdlog::warn("the world process is back after {:.1f} s; going on", seconds_since(lost_at_));
        lost_ = false;
      } else if (ev.kind == dds::PeerEvent::Dropped) {
        spdlog::info("peer {} lost (lease expired)", ev.name);
      }
    }
  }
  /// True once the world has been gone for longer than `limit_s`.
  bool gone_for(double limit_s) const { return lost_ && seconds_since(lost_at_) > limit_s; }

 private:
  bool lost_ = false;
  // a flag and a time: gcc 12 warns on optional<time_point>
  steady::time_point lost_at_{};
};

/// The decisions' counters and warnings, reported at the end of the run.
class RunReport {
 public:
  void on_decision(int64_t k, const DecisionOutput& out, double compute_ms) {
    compute_ms_.push_back(compute_ms);
    for (int peer : out.digest_disagreements)
      if (warned_disagree_.insert(peer).second)
        spdlog::error(
            "tick {}: uav {} had the same input digest as this UAV at tick {} but another "
            "allocation (a determinism bug; reported once per peer)",
            k, peer, k - 1);
    if (out.peers_out_of_range > 0) ++out_of_range_ticks_;
  }
  void on_peer_samples(std::size_t perceptions, std::size_t bids) {
    perceptions_ += perceptions;
    bids_ += bids;
  }
  void log(const RejectLog& rejects, const Params& p) const {
    if (rejects.total() > 0) {
      spdlog::warn("rejected {} samples at the edge: {}", rejects.total(), rejects.text());
      // For roundup-launch, which adds it to summary.json (rejected_samples_by_process).
      spdlog::info("{}{}", kRejectedSamplesMarker, rejects.json());
    }
    if (out_of_range_ticks_ > 0)
      spdlog::info("{} ticks with peers beyond comm_range {:.0f} m (not heard)", out_of_range_ticks_, p.uav.comm_range);
    if (!compute_ms_.empty())
      spdlog::info("{} decisions, compute per tick p50 {:.3f} ms, p99 {:.3f} ms", compute_ms_.size(),
                   percentile(compute_ms_, 0.5), percentile(compute_ms_, 0.99));
    // deploy/bench-scale.sh adds these up over the agents (deliveries per tick).
    spdlog::info("peer samples received: {} perceptions, {} bids", perceptions_, bids_);
  }

 private:
  std::vector<double> compute_ms_;
  std::set<int> warned_disagree_;
  int64_t out_of_range_ticks_ = 0;
  std::size_t perceptions_ = 0;  // peer samples taken, accepted or not (own included)
  std::size_t bids_ = 0;
};

/// The run loop of one mission UAV after it joined: take the samples,
/// decide when its frame and its peers' messages are there, publish.
class AgentLoop {
 public:
  AgentLoop(dds::Node& node, const Endpoints& ep, const AgentOptions& opt, const dds::ScenarioInfo& info,
            bool restart_known, RejectLog rejects)
      : node_(node),
        ep_(ep),
        opt_(opt),
        p_(info.params),
        core_(opt.id, p_),
        inbox_(opt.id, p_.clock == ClockMode::Lockstep, p_.method == Method::Auction, p_.runtime.peer_wait),
        live_log_(opt.id),
        still_here_(opt.id),
        edge_(Edge::from(p_, info.roster)),
        rejects_(std::move(rejects)),
        world_name_(dds::participant_name("world")),
        first_clock_(!restart_known),
        stall_(node.options().lease_s) {
    // Peers' messages are only needed once this UAV's frame is there: they
    // wake the loop only while it waits for a late peer. The readers start
    // attached (Node::reader), hence the detach here. The clock keeps
    // waking it, so that clocks are taken as they come: with forged clocks
    // around, waiting for the frame would leave the world's clock to share
    // the reader's history (8 samples) with them for longer.
    wake_on_peers(false);
  }

  int run(const std::atomic<bool>& stop) {
    while (!stop.load()) {
      if (stall_.past_lease(steady::now()) && !finished_) return kRunAgain;
      // Every sample is checked at the edge (validate.hpp): content, and
      // that it comes from the participant that may write it.
      take_clocks();
      take_frames();
      take_peers();
      world_.on_events(node_);
      if (finished_) {
        spdlog::info("the world ended the run");
        break;
      }
      if (world_.gone_for(opt_.world_lost_exit)) {
        spdlog::error("no world for {:.1f} s: exiting (exit code {}, peer lost)", opt_.world_lost_exit,
                      static_cast<int>(kExitPeerLost));
        return kExitPeerLost;
      }
      if (act()) {
        wake_on_peers(false);
        continue;
      }
      wake_on_peers(!frames_.empty());
      // Event-driven: new samples or a peer event wake us; the timeout only
      // bounds the lockstep wait for a late peer.
      node_.wait(frames_.empty() ? kIdleWait : std::chrono::milliseconds(5));
    }
    report_.log(rejects_, p_);
    return kExitSuccess;
  }

 private:
  bool lockstep() const { return p_.clock == ClockMode::Lockstep; }

  void wake_on_peers(bool on) {
    if (on == peers_wake_) return;
    node_.set_wakeup(ep_.perception_r, on);
    node_.set_wakeup(ep_.bid_r, on);
    peers_wake_ = on;
  }

  void take_clocks() {
    const auto check = [&](const msg::Clock& c) {
      return dds::Checked<msg::Clock>{c, validate_clock(c.tick(), live_ids(c), edge_), -1, world_name_};
    };
    dds::take_checked<msg::Clock>(ep_.clock_r, node_, rejects_, "clock", check, [&](msg::Clock c, const auto&) {
      std::vector<int> live = live_ids(c);
      if (c.finished()) finished_ = true;
      // A restart not known from the discovery: the first clock tells (a
      // run starts at tick 0).
      if (first_clock_ && !c.finished() && c.tick() > 0)
        spdlog::info("joined a run under way (a restart): {} UAVs live", live.size());
      first_clock_ = false;
      if (!c.finished()) {
        live_log_.on_clock(c.tick(), live);
        still_here_.on_clock(c.tick(), live, ep_.command_w);
      }
      edge_.tick = std::max(edge_.tick, c.tick());
      inbox_.put_clock(c.tick(), std::move(live));
    });
  }

  void take_frames() {
    const auto check = [&](const msg::SensorFrame& m) {
      SensorFrame f = dds::from_msg(m);
      const Reject r = validate(f, opt_.id, edge_);
      const int id = f.uav_id;
      return dds::Checked<SensorFrame>{std::move(f), r, id, world_name_};
    };
    dds::take_checked<msg::SensorFrame>(ep_.sensor_r, node_, rejects_, "sensor", check,
                                        [&](SensorFrame f, const auto&) { frames_.put(std::move(f)); });
    // Declared lost while it ran (a stall): the frames of before are stale,
    // and in lockstep each would wait peer_wait for peers that moved on.
    frames_.drop_through(still_here_.stale_through());
  }

  void take_peers() {
    const auto check_perception = [&](const msg::Perception& raw) {
      Perception m = dds::from_msg(raw);
      const Reject r = validate(m, edge_);
      const int id = m.uav_id;
      return dds::Checked<Perception>{std::move(m), r, id, dds::uav_participant(id)};
    };
    const std::size_t perceptions =
        dds::take_checked<msg::Perception>(ep_.perception_r, node_, rejects_, "perception", check_perception,
                                           [&](Perception m, const auto&) { inbox_.put(m); });
    const auto check_bid = [&](const msg::Bid& raw) {
      Bid m = dds::from_msg(raw);
      const Reject r = validate(m, edge_);
      const int id = m.uav_id;
      return dds::Checked<Bid>{std::move(m), r, id, dds::uav_participant(id)};
    };
    const std::size_t bids = dds::take_checked<msg::Bid>(ep_.bid_r, node_, rejects_, "bid", check_bid,
                                                         [&](Bid m, const auto&) { inbox_.put(m); });
    report_.on_peer_samples(perceptions, bids);
  }

  /// Decides on the oldest pending frame if its clock and its peers'
  /// messages are there (or waited for long enough). True if it did.
  bool act() {
    // Realtime: act on the newest frame only; lockstep: on each in order.
    if (!lockstep()) frames_.keep_newest();
    if (frames_.empty()) return false;
    const SensorFrame& frame = frames_.oldest();
    const int64_t k = frame.tick;
    const PeerInbox::ClockChoice clock = inbox_.clock_for(k, frames_.waited_s());
    if (clock.substitute && warned_clock_.insert(k).second && warned_clock_.size() <= 3)
      spdlog::warn("tick {}: no clock for this tick within {:.1f} s; using the one of tick {}", k, p_.runtime.peer_wait,
                   clock.tick);
    if (!clock.live) return false;
    // Lockstep: wait for every live peer's tick k-1 messages, at most peer_wait.
    if (!inbox_.ready(k, *clock.live, frames_.waited_s())) return false;
    decide(frame, *clock.live);
    frames_.pop();
    return true;
  }

  void decide(const SensorFrame& frame, const std::vector<int>& live) {
    const int64_t k = frame.tick;
    PeerInbox::Gathered peers = inbox_.gather(k, live);
    for (int id : peers.late)
      if (warned_late_.insert(id).second)
        spdlog::warn(
            "tick {}: uav {}'s perception of tick {} did not arrive within {:.1f} s; "
            "using its latest (warned once per peer)",
            k, id, k - 1, p_.runtime.peer_wait);
    DecisionInput in;
    in.frame = frame;
    in.live_ids = live;
    in.peer_perceptions = std::move(peers.perceptions);
    in.peer_bids = std::move(peers.bids);
    const auto t0 = steady::now();
    const DecisionOutput out = core_.step(in);
    report_.on_decision(k, out, std::chrono::duration<double, std::milli>(steady::now() - t0).count());
    publish(out);
  }

  void publish(const DecisionOutput& out) {
    msg::Perception pm = dds::to_msg(out.perception);
    msg::Claim cm = dds::to_msg(out.claim);
    msg::Command cmd = dds::to_msg(out.command);
    // The order is on purpose: the claim before the command, so that the
    // world (which drains claims when commands come) has it before it
    // steps, as in the one-process runner; the perception (8 peer
    // deliveries, read only at the next tick) after the command, so that
    // the world's wait for the commands does not include them.
    ep_.claim_w->write(&cm);
    ep_.command_w->write(&cmd);
    ep_.perception_w->write(&pm);
    if (out.has_bid) {
      msg::Bid bm = dds::to_msg(out.bid);
      ep_.bid_w->write(&bm);
    }
  }

  dds::Node& node_;
  const Endpoints& ep_;
  const AgentOptions& opt_;
  const Params& p_;
  AgentCore core_;
  PeerInbox inbox_;
  FrameQueue frames_;
  LiveLog live_log_;
  WorldWatch world_;
  RunReport report_;
  dds::StillHere still_here_;
  Edge edge_;
  RejectLog rejects_;
  const std::string world_name_;
  bool first_clock_;
  bool finished_ = false;
  bool peers_wake_ = true;
  std::set<int> warned_late_;
  std::set<int64_t> warned_clock_;
  dds::StallWatch stall_;
};

}  // namespace

int AgentApp::run() {
  const Endpoints ep(*node_, opt_.id);
  JoinedRun j = join(*node_, ep, opt_, stop_);
  if (!j.joined.info) return j.joined.exit_code;
  // A restart: known here if a clock came while discovering the peers;
  // otherwise the first clock of the loop tells.
  if (j.running_live) spdlog::info("joined a run under way (a restart): {} UAVs live", j.running_live->size());
  AgentLoop loop(*node_, ep, opt_, *j.joined.info, j.running_live.has_value(), std::move(j.rejects));
  return loop.run(stop_);
}

}  // namespace roundup::agent
