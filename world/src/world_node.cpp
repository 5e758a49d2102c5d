#include "roundup/world/world_node.hpp"

#include <algorithm>
#include <chrono>
#include <map>
#include <set>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "roundup.h"
#include "roundup/common/dds_convert.hpp"
#include "roundup/common/process.hpp"
#include "roundup/common/scenario.hpp"
#include "roundup/common/session.hpp"
#include "roundup/common/stats.hpp"
#include "roundup/common/validate.hpp"
#include "roundup/world/world.hpp"

namespace roundup::world {

using dds::TopicKind;
namespace fdds = dds::fdds;
using steady = std::chrono::steady_clock;

namespace {

double seconds_since(steady::time_point t) {
  return std::chrono::duration<double>(steady::now() - t).count();
}


// Whether a participant of the roster's agents and targets is still on the
// domain (each leaves once it has taken the final clock; a killed one
// lingers until its lease expires).
bool roster_present(const dds::Node& node, const std::vector<RosterEntry>& roster) {
  std::set<std::string> names;
  for (const auto& e : roster) names.insert(dds::uav_participant(e.uav_id));
  for (const auto& n : node.peers())
    if (names.count(n) > 0) return true;
  return false;
}

}  // namespace

WorldApp::WorldApp(const WorldOptions& opt)
    : NodeApp(opt.domain, dds::participant_name("world")), opt_(opt) {}

int WorldApp::run() {
  const auto t_start = steady::now();
  dds::ScenarioInfo info;
  info.params = load_scenario(opt_.scenario_path, opt_.overrides);
  info.yaml = to_yaml(info.params);
  const Params& p = info.params;
  World world(p);  // throws with a clear message if the starts do not fit
  info.roster = world.roster();  // the world's roster is the one published

  dds::Node& node = *node_;
  auto* scenario_w = node.writer(TopicKind::Scenario);
  auto* clock_w = node.writer(TopicKind::Clock);
  auto* state_w = node.writer(TopicKind::State);
  auto* event_w = node.writer(TopicKind::Event);
  auto* status_w = node.writer(TopicKind::Status);
  auto* command_r = node.reader(TopicKind::Command);
  auto* claim_r = node.reader(TopicKind::Claim);
  {
    msg::Scenario sm = dds::to_msg(info);
    scenario_w->write(&sm);
  }
  const int n_uavs = static_cast<int>(info.roster.size());
  // One sensor writer per UAV, each in that UAV's partition (dds_node.hpp).
  for (const auto& e : info.roster) node.writer(TopicKind::Sensor, e.uav_id);
  spdlog::info("scenario '{}': mission UAVs {}, targets {}, obstacles {} static + {} dynamic, seed {}, "
               "{} clock, method {}; waiting for {} processes on domain {}",
               p.name, p.uav.count, p.target.count, p.obstacles.static_count, p.obstacles.dynamic_count,
               p.seed, to_string(p.clock), to_string(p.method), n_uavs, opt_.domain);

  // Start-up: every UAV process says hello (a command with tick -1) once it
  // has discovered what it needs; the world's writers must match them all.
  std::set<int> hello;
  std::vector<msg::Command> cmd_in;
  std::vector<msg::Claim> claim_in;
  std::set<int> roster_ids;
  for (const auto& e : info.roster) roster_ids.insert(e.uav_id);
  // Validation at the edge (validate.hpp): every command and claim is
  // checked before it reaches the core; rejections are counted per kind.
  Edge edge = Edge::from(p, info.roster);
  RejectLog rejects;
  std::vector<fdds::InstanceHandle_t> cmd_from, claim_from;
  const auto take_commands = [&] {
    cmd_in.clear();
    cmd_from.clear();
    std::vector<msg::Command> raw;
    const std::size_t n = dds::take_all(command_r, raw, cmd_from);
    std::vector<fdds::InstanceHandle_t> from;
    for (std::size_t i = 0; i < raw.size(); ++i) {
      const Reject r = validate(dds::from_msg(raw[i]), edge);
      if (dds::accept_sample(node, rejects, "command", r, raw[i].uav_id(), cmd_from[i],
                             dds::uav_participant(raw[i].uav_id()))) {
        cmd_in.push_back(raw[i]);
        from.push_back(cmd_from[i]);
      }
    }
    cmd_from.swap(from);
    return n;
  };
  const auto take_claims = [&] {
    claim_in.clear();
    claim_from.clear();
    std::vector<msg::Claim> raw;
    const std::size_t n = dds::take_all(claim_r, raw, claim_from);
    for (std::size_t i = 0; i < raw.size(); ++i) {
      const Reject r = validate(dds::from_msg(raw[i]), edge);
      if (dds::accept_sample(node, rejects, "claim", r, raw[i].uav_id(), claim_from[i],
                             dds::uav_participant(raw[i].uav_id())))
        claim_in.push_back(raw[i]);
    }
    return n;
  };
  const auto all_ready = [&] {
    take_commands();
    for (const auto& c : cmd_in)
      if (c.tick() == kHelloTick && roster_ids.count(c.uav_id())) hello.insert(c.uav_id());
    bool sensors = true;
    for (const auto& e : info.roster) sensors = sensors && dds::matched(node.writer(TopicKind::Sensor, e.uav_id)) >= 1;
    return static_cast<int>(hello.size()) == n_uavs && sensors &&
           dds::matched(clock_w) >= n_uavs;
  };
  if (!dds::wait_until(node, all_ready, opt_.startup_timeout, stop_)) {
    if (stop_) return kExitMissionFailed;
    std::string missing;
    for (int id : roster_ids)
      if (!hello.count(id)) missing += (missing.empty() ? "" : ", ") + std::to_string(id);
    spdlog::error("start-up incomplete after {:.0f} s: no ready message from UAV(s) {}; "
                  "are their processes running on domain {}?",
                  opt_.startup_timeout, missing, opt_.domain);
    return kExitPeerLost;
  }
  const double discovery_s = seconds_since(t_start);
  spdlog::info("all {} processes ready after {:.3f} s; starting", n_uavs, discovery_s);

  const bool lockstep = p.clock == ClockMode::Lockstep;
  // Claims are drained whenever commands arrive; they need not wake the loop.
  node.set_wakeup(claim_r, false);
  const auto period = std::chrono::duration<double>(p.time.dt / p.runtime.time_scale);
  std::vector<double> tick_ms;       // world compute per tick
  std::vector<double> wait_ms;       // lockstep: wait for commands per tick
  uint64_t samples_in = 0, samples_out = 1, deadline_missed = 0, stalled_ticks = 0;
  const auto publish_events = [&] {
    for (const auto& e : world.take_new_events()) {
      msg::Event em = dds::to_msg(e);
      event_w->write(&em);
      ++samples_out;
      if (e.kind == "capture" || e.kind == "collision" || e.kind == "uav_lost" || e.kind == "mission_end" ||
          e.kind == "target_landed" || e.kind == "capture_lost" || e.kind == "uav_rejoined" ||
          e.kind == "uav_removed")
        spdlog::info("t={:.1f} s {}{}: {}", static_cast<double>(e.sim_time_ns) * 1e-9, e.kind,
                     e.uav_id >= 0 ? " uav " + std::to_string(e.uav_id) : std::string(), e.detail);
    }
  };
  const auto publish_status = [&] {
    msg::Status sm = dds::to_msg(world.status());
    status_w->write(&sm);
    ++samples_out;
  };
  // A UAV whose participant left (clean exit) is lost at once. One whose
  // lease expired is lost unless its command of the tick still arrives
  // within kDropGrace (lockstep): a stalled receive path here (Fast DDS 2.9.1
  // shared memory can stall for a second or two when a peer is killed -9)
  // expires the leases of live peers too, and their queued commands come in
  // right after. Realtime has no per-tick command to wait for: lost at once.
  constexpr double kDropGrace = 0.25;
  std::map<int, steady::time_point> dropped;  // id -> when its lease expired
  // A UAV lost because it went silent (no command within tick_deadline, or
  // its lease expired) may only have stalled: a loaded machine, a stopped
  // process (roundup-launch --stop). Such a process, running again, sees
  // the clock leave it out and says it is still here (a command with tick
  // kStillHereTick, dds::StillHere); it is taken back from the next tick,
  // as a restarted one is. A killed process says nothing and stays lost;
  // one that left the domain (a clean exit) is not taken back this way.
  std::set<int> silent_lost;
  const auto lose = [&](int id, const std::string& reason, bool silent) {
    world.mark_lost(id, reason);
    if (silent) silent_lost.insert(id);
  };
  const auto handle_peers = [&] {
    for (const auto& ev : node.take_peer_events()) {
      std::string role;
      int id = -1;
      if (!dds::parse_participant_name(ev.name, role, id)) continue;
      if ((role == "agent" || role == "target") && roster_ids.count(id)) {
        if (ev.kind == dds::PeerEvent::Discovered) {
          if (dropped.erase(id))
            spdlog::warn("uav {}: its participant is back after its lease expired (it had only stalled)", id);
          continue;
        }
        const auto live = world.live_ids();
        if (!std::binary_search(live.begin(), live.end(), id)) continue;
        if (ev.kind == dds::PeerEvent::Dropped && lockstep)
          dropped.emplace(id, steady::now());
        else if (ev.kind == dds::PeerEvent::Dropped)
          lose(id, "participant lease expired", true);
        else
          lose(id, "process left the domain", false);
      }
    }
  };
  const auto drop_due = [&](int id) {
    const auto it = dropped.find(id);
    return it != dropped.end() && seconds_since(it->second) >= kDropGrace;
  };

  // Claims are recorded in (tick, uav id) order just before each step, so
  // that the events they raise (allocation switches) come out in the same
  // order as in the one-process runner, whatever order they arrived in.
  std::vector<Claim> pending_claims;
  const auto record_pending_claims = [&] {
    std::sort(pending_claims.begin(), pending_claims.end(), [](const Claim& a, const Claim& b) {
      return a.tick != b.tick ? a.tick < b.tick : a.uav_id < b.uav_id;
    });
    for (const auto& c : pending_claims) world.record_claim(c);
    pending_claims.clear();
  };
  const auto t_run = steady::now();
  auto next_tick = steady::now();
  std::map<int, Command> latest;  // realtime: newest command per UAV
  while (!world.finished() && !stop_.load()) {
    const auto t0 = steady::now();
    const std::vector<SensorFrame> frames = world.sense();
    const std::vector<int> live = world.live_ids();
    // The clock first: it reaches every process before its frame (one
    // writer participant, one receive queue per process), so the UAV
    // processes wake on their frame alone and find the clock there.
    msg::Clock cm;
    cm.tick(world.tick());
    cm.sim_time_ns(world.sim_time_ns());
    cm.roster_version(static_cast<uint32_t>(live.size()));
    for (int id : live) cm.live_ids().push_back(static_cast<uint16_t>(id));
    clock_w->write(&cm);
    for (const auto& f : frames) {
      msg::SensorFrame m = dds::to_msg(f);
      node.writer(TopicKind::Sensor, f.uav_id)->write(&m);
    }
    // Ground truth for observers only: skipped while nobody subscribes.
    const bool observed = dds::matched(state_w) > 0;
    for (const auto& b : world.bodies()) {
      if (!observed) break;
      msg::State s;
      s.uav_id(static_cast<uint16_t>(b.id));
      s.tick(world.tick());
      s.role(static_cast<uint8_t>(b.role));
      s.position().x(b.position.x());
      s.position().y(b.position.y());
      s.heading(b.heading);
      s.speed(b.speed);
      s.alive(b.alive);
      s.assigned_target(b.assigned_target);
      state_w->write(&s);
    }
    samples_out += frames.size() + 1 + (observed ? world.bodies().size() : 0);
    const double sense_ms = std::chrono::duration<double, std::milli>(steady::now() - t0).count();

    // Collect this tick's commands: lockstep waits for every live UAV (at
    // most tick_deadline), realtime until the next wall-clock tick.
    std::map<int, Command> cmds;
    const auto t_wait = steady::now();
    auto deadline = lockstep ? t_wait + std::chrono::duration<double>(p.runtime.tick_deadline)
                             : next_tick + period;
    int extensions = 0;
    const std::set<int> expected(live.begin(), live.end());
    edge.tick = world.tick();
    while (!stop_.load()) {
      samples_in += take_commands() + take_claims();
      for (const auto& c : claim_in) pending_claims.push_back(dds::from_msg(c));
      for (const auto& c : cmd_in) {
        if (c.tick() == kStillHereTick) {
          if (silent_lost.erase(c.uav_id()) &&
              world.rejoin(c.uav_id(), "its process had only stalled: it said it is still here"))
            spdlog::warn("t={:.1f} s uav {} rejoined (declared lost, its process had only stalled and said it "
                         "is still here); live from tick {}",
                         world.time(), c.uav_id(), world.tick() + 1);
          continue;
        }
        if (c.tick() == kHelloTick) {  // a hello during the run: a restarted process rejoins
          silent_lost.erase(c.uav_id());
          if (roster_ids.count(c.uav_id()) && world.rejoin(c.uav_id(), "its process started again"))
            spdlog::info("t={:.1f} s uav {} rejoined (its process started again); live from tick {}",
                         world.time(), c.uav_id(), world.tick() + 1);
          continue;
        }
        const Command cmd = dds::from_msg(c);
        if (lockstep && cmd.tick == world.tick()) cmds[cmd.uav_id] = cmd;
        if (!lockstep && cmd.tick >= 0) latest[cmd.uav_id] = cmd;
      }
      handle_peers();
      if (lockstep) {
        bool all = true;
        // Only the UAVs sensed this tick: one that rejoined meanwhile
        // has no frame of this tick yet.
        std::size_t n = 0, silent = 0;
        for (int id : world.live_ids()) {
          if (!expected.count(id)) continue;
          ++n;
          if (cmds.count(id)) continue;
          ++silent;
          if (!drop_due(id)) all = false;
        }
        // More than half silent at once is a stalled transport rather than
        // that many deaths (see below): wait for the deadline.
        if (all && !(silent * 2 > n && extensions < 2)) break;
      }
      const auto now = steady::now();
      bool graced = false;
      if (!dropped.empty() && lockstep) {
        // Wake up when the earliest grace ends.
        for (const auto& [id, t] : dropped) {
          const auto end = t + std::chrono::duration_cast<steady::duration>(std::chrono::duration<double>(kDropGrace));
          if (end > now && end < deadline && !cmds.count(id)) {
            node.wait(end - now);
            graced = true;
            break;
          }
        }
        if (graced) continue;  // check again: the grace may be over, or its command there
      }
      if (now >= deadline) {
        // More than half of the UAVs without a command of this tick: the
        // transport (or this process) stalled, which a kill -9 of a peer can
        // do for a second or two in Fast DDS 2.9.1's shared memory; that is
        // not that many UAVs lost at once. Wait at most twice more, then
        // declare them lost: this never dead-locks.
        std::size_t n = 0, silent = 0;
        for (int id : world.live_ids())
          if (expected.count(id)) {
            ++n;
            silent += cmds.count(id) ? 0 : 1;
          }
        if (lockstep && silent * 2 > n && extensions < 2) {
          ++extensions;
          ++stalled_ticks;
          spdlog::warn("tick {}: {} of {} UAVs silent for {:.1f} s: the transport stalled; waiting {:.1f} s "
                       "more ({} of 2)",
                       world.tick(), silent, n, p.runtime.tick_deadline * extensions, p.runtime.tick_deadline,
                       extensions);
          deadline = now + std::chrono::duration<double>(p.runtime.tick_deadline);
          continue;
        }
        break;
      }
      node.wait(deadline - now);
    }
    if (stop_.load()) break;
    if (lockstep) {
      for (int id : world.live_ids()) {
        if (!expected.count(id)) continue;
        if (cmds.count(id)) {
          // Its last command came in after its lease expired: it is lost if
          // the next one does not come within the grace either.
          const auto d = dropped.find(id);
          if (d != dropped.end()) d->second = steady::now();
          continue;
        }
        if (dropped.erase(id))
          lose(id, "participant lease expired", true);
        else
          lose(id,
               "no command for tick " + std::to_string(world.tick()) + " within " +
                   fmt::format("{:.1f}", p.runtime.tick_deadline) + " s",
               true);
      }
      wait_ms.push_back(std::chrono::duration<double, std::milli>(steady::now() - t_wait).count());
    } else {
      // Zero-order hold: a UAV without a new command keeps its last one.
      for (const auto& [id, c] : latest) cmds[id] = c;
      latest.clear();
      next_tick += std::chrono::duration_cast<steady::duration>(period);
    }
    {
      // Deadline QoS on roundup/command: a UAV without a command for 2 s.
      fdds::RequestedDeadlineMissedStatus st;
      command_r->get_requested_deadline_missed_status(st);
      if (st.total_count_change > 0) {
        deadline_missed += static_cast<uint64_t>(st.total_count_change);
        msg::Command key;
        int id = -1;
        if (command_r->get_key_value(&key, st.last_instance_handle) == ReturnCode_t::RETCODE_OK) id = key.uav_id();
        spdlog::warn("deadline missed on roundup/command{}: no command for 2 s", id >= 0 ? " by uav " + std::to_string(id) : "");
      }
    }
    record_pending_claims();
    const auto t1 = steady::now();
    const int64_t before = world.tick();
    world.step(cmds);
    tick_ms.push_back(sense_ms + std::chrono::duration<double, std::milli>(steady::now() - t1).count());
    publish_events();
    if (before % 10 == 0 || world.finished()) publish_status();
  }
  const double run_s = seconds_since(t_run);
  // Drain late claims of the last tick, then tell everyone the run is over.
  take_claims();
  for (const auto& c : claim_in) pending_claims.push_back(dds::from_msg(c));
  record_pending_claims();
  publish_events();
  publish_status();
  msg::Clock fin;
  fin.tick(world.tick());
  fin.sim_time_ns(world.sim_time_ns());
  fin.finished(true);
  clock_w->write(&fin);

  const double ticks = static_cast<double>(world.tick());
  world.set_extra("wall_time_s", nlohmann::json(run_s).dump());
  world.set_extra("discovery_s", nlohmann::json(discovery_s).dump());
  world.set_extra("ticks_per_second", nlohmann::json(run_s > 0 ? ticks / run_s : 0.0).dump());
  world.set_extra("world_compute_ms_per_tick",
                  nlohmann::json({{"p50", percentile(tick_ms, 0.5)}, {"p99", percentile(tick_ms, 0.99)}}).dump());
  if (lockstep)
    world.set_extra("lockstep_wait_ms_per_tick",
                    nlohmann::json({{"p50", percentile(wait_ms, 0.5)}, {"p99", percentile(wait_ms, 0.99)}}).dump());
  world.set_extra("dds_samples",
                  nlohmann::json({{"world_written", samples_out}, {"world_received", samples_in}}).dump());
  world.set_extra("interrupted", stop_.load() ? "true" : "false");
  if (stop_.load() && !world.finished()) world.set_extra("outcome", "\"interrupted\"");
  world.set_extra("command_deadlines_missed", std::to_string(deadline_missed));
  world.set_extra("rejected_samples", rejects.json());
  world.set_extra("lockstep_stall_extensions", std::to_string(stalled_ticks));
  if (rejects.total() > 0) spdlog::warn("rejected {} samples at the edge: {}", rejects.total(), rejects.text());
  const bool ok = world.state() == MissionState::Succeeded;
  spdlog::info("mission {} after {:.1f} s simulated ({} ticks in {:.2f} s wall, {:.0f} ticks/s)",
               ok ? "succeeded" : "failed", world.time(), world.tick(), run_s, run_s > 0 ? ticks / run_s : 0.0);
  // Let the readers acknowledge the final clock, status and events, and the
  // agents and targets leave (they do once they have taken the final
  // clock), then leave the domain, and only then write the outputs: the
  // record is written with the DDS memory (entity pools, the shared-memory
  // segment) given back, so that it does not raise the world's peak memory
  // (it used to add ~0.6 MB on top of the run's, docs/benchmarks.md).
  clock_w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
  event_w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(1, 0));
  status_w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(1, 0));
  dds::wait_until(node, [&] { return !roster_present(node, info.roster); }, 2.0, stop_);
  node.close();
  if (!opt_.out_dir.empty()) {
    world.write_outputs(opt_.out_dir);
    spdlog::info("outputs written to {}", opt_.out_dir);
  }
  return ok ? kExitSuccess : kExitMissionFailed;
}

}  // namespace roundup::world
