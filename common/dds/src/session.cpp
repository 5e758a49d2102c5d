#include "roundup/dds/session.hpp"

#include <algorithm>
#include <chrono>

#include <spdlog/spdlog.h>

#include "roundup.h"
#include "roundup/common/scenario.hpp"
#include "roundup/dds/convert.hpp"
#include "roundup/dds/process.hpp"

namespace roundup::dds {

msg::Scenario to_msg(const ScenarioInfo& s) {
  msg::Scenario m;
  m.name(s.params.name.substr(0, 64));
  m.seed(s.params.seed);
  m.clock_mode(s.params.clock == ClockMode::Lockstep ? 0 : 1);
  m.method(static_cast<uint8_t>(s.params.method));
  m.arena_width(s.params.arena.width);
  m.arena_height(s.params.arena.height);
  m.dt(s.params.time.dt);
  for (const auto& e : s.roster) {
    msg::RosterEntry re;
    re.uav_id(static_cast<uint16_t>(e.uav_id));
    re.role(static_cast<uint8_t>(e.role));
    m.roster().push_back(re);
  }
  m.params_yaml(s.yaml);
  return m;
}

bool wait_until(Node& node, const std::function<bool()>& ready, double timeout_s, const std::atomic<bool>& stop) {
  using clock = std::chrono::steady_clock;
  const auto deadline = clock::now() + std::chrono::duration<double>(timeout_s);
  while (!stop.load()) {
    if (ready()) return true;
    const auto now = clock::now();
    if (now >= deadline) break;
    // Discovery matches raise no data-available status, so bound each wait.
    node.wait(std::min<std::chrono::duration<double>>(deadline - now, std::chrono::milliseconds(20)));
  }
  return ready();
}

std::optional<ScenarioInfo> wait_for_scenario(Node& node, fdds::DataReader* reader, double timeout_s,
                                              const std::atomic<bool>& stop) {
  std::vector<msg::Scenario> got;
  wait_until(
      node, [&] { return take_all(reader, got) > 0 || !got.empty(); }, timeout_s, stop);
  if (got.empty()) return std::nullopt;
  const msg::Scenario& m = got.back();
  ScenarioInfo info;
  info.yaml = m.params_yaml();
  info.params = parse_scenario(info.yaml, "roundup/scenario");
  for (const auto& e : m.roster())  // as the world published it
    info.roster.push_back(RosterEntry{e.uav_id(), static_cast<Role>(e.role())});
  return info;
}

Joined join_run(Node& node, fdds::DataReader* scenario_r, fdds::DataWriter* command_w, const JoinSpec& spec,
                const std::atomic<bool>& stop) {
  using steady = std::chrono::steady_clock;
  const auto t_start = steady::now();
  Joined out;
  auto info = wait_for_scenario(node, scenario_r, spec.timeout_s, stop);
  if (!info) {
    out.exit_code = stop ? kExitSuccess : kExitPeerLost;
    if (!stop)
      spdlog::error("no scenario on domain {} within {:.0f} s: is roundup-world running on this domain?", spec.domain,
                    spec.timeout_s);
    return out;
  }
  const Params& p = info->params;
  const bool in_roster = std::any_of(info->roster.begin(), info->roster.end(), [&](const RosterEntry& e) {
    return e.uav_id == spec.uav_id && e.role == spec.role;
  });
  if (!in_roster) {
    if (spec.role == Role::Mission)
      spdlog::error("uav {} is not a mission UAV of scenario '{}' (it has mission UAVs {}..{})", spec.uav_id, p.name,
                    mission_id(0), mission_id(p.uav.count - 1));
    else
      spdlog::error("uav {} is not a target of scenario '{}' (it has targets {}..{})", spec.uav_id, p.name,
                    target_id(0), target_id(p.target.count - 1));
    out.exit_code = kExitBadInput;
    return out;
  }
  const double left = spec.timeout_s - std::chrono::duration<double>(steady::now() - t_start).count();
  if (!wait_until(
          node, [&] { return spec.discovered(*info); }, left, stop)) {
    out.exit_code = stop ? kExitSuccess : kExitPeerLost;
    if (!stop) spdlog::error("discovery incomplete after {:.0f} s: {}", spec.timeout_s, spec.missing(*info));
    return out;
  }
  spdlog::info("scenario '{}' (seed {}, {} clock, method {}); every peer discovered in {:.3f} s", p.name, p.seed,
               to_string(p.clock), to_string(p.method), std::chrono::duration<double>(steady::now() - t_start).count());
  msg::Command hello = to_msg(Command{spec.uav_id, kHelloTick, 0.0, 0.0});
  command_w->write(&hello);
  // The world keeps a set of hellos and ignores tick -1 once running, so a
  // repeated hello is harmless (JoinSpec::started says why it is needed).
  if (spec.started) {
    const auto until = t_start + std::chrono::duration<double>(spec.timeout_s);
    while (!stop.load() && steady::now() < until && !wait_until(node, spec.started, 0.25, stop))
      command_w->write(&hello);
  }
  out.info = std::move(info);
  return out;
}

bool StillHere::on_clock(int64_t tick, const std::vector<int>& live, clock::time_point now) {
  if (tick < newest_) return false;  // an older clock, taken late: the newest one rules
  newest_ = tick;
  const bool in = std::binary_search(live.begin(), live.end(), self_);
  if (in) {
    if (asking_) spdlog::info("tick {}: the world took this UAV back; live again", tick);
    asking_ = false;
    was_live_ = true;
    return false;
  }
  if (!was_live_) return false;
  stale_through_ = tick;
  if (!asking_) {
    spdlog::warn(
        "tick {}: the world declared this UAV lost, but its process runs (it had stalled); "
        "saying it is still here until it is taken back",
        tick);
    asking_ = true;
    last_sent_ = now;
    return true;
  }
  if (std::chrono::duration<double>(now - last_sent_).count() < every_s_) return false;
  last_sent_ = now;
  return true;
}

void StillHere::on_clock(int64_t tick, const std::vector<int>& live, fdds::DataWriter* command_w) {
  if (!on_clock(tick, live, clock::now())) return;
  msg::Command still_here = to_msg(Command{self_, kStillHereTick, 0.0, 0.0});
  command_w->write(&still_here);
}

bool StallWatch::past_lease(clock::time_point now) {
  gap_s_ = started_ ? std::chrono::duration<double>(now - last_).count() : 0.0;
  started_ = true;
  last_ = now;
  if (gap_s_ < lease_s_) return false;
  spdlog::warn(
      "this process did not run for {:.1f} s (stopped, or starved of CPU), longer than its participant "
      "lease ({:.1f} s): the other processes have dropped it",
      gap_s_, lease_s_);
  return true;
}

std::string uav_participant(int uav_id) { return participant_name(is_target_id(uav_id) ? "target" : "agent", uav_id); }

bool accept_sample(const Node& node, RejectLog& log, const char* topic, Reject content, int uav_id,
                   const fdds::InstanceHandle_t& from, const std::string& expected) {
  Reject r = content;
  if (r == Reject::Ok) {
    switch (node.check_source(from, expected)) {
      case SourceCheck::Ok:
        return true;
      case SourceCheck::Duplicate:
        r = Reject::DuplicateId;
        break;
      case SourceCheck::Foreign:
        r = Reject::ForeignSource;
        break;
    }
  }
  const std::string source = node.source_name(from);
  if (log.add(topic, r, source))
    spdlog::warn(
        "rejected a {} sample (uav {}) from {}: {}; further rejections from this source are "
        "counted, not logged",
        topic, uav_id, source, to_string(r));
  return false;
}

}  // namespace roundup::dds
