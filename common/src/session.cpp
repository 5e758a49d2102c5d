#include "roundup/common/session.hpp"

#include <chrono>

#include "roundup.h"
#include "roundup/common/scenario.hpp"

namespace roundup::dds {

std::vector<RosterEntry> make_roster(const Params& p) {
  std::vector<RosterEntry> r;
  for (int i = 0; i < p.uav.count; ++i) r.push_back(RosterEntry{mission_id(i), Role::Mission});
  for (int j = 0; j < p.target.count; ++j) r.push_back(RosterEntry{target_id(j), Role::Target});
  return r;
}

msg::Scenario to_msg(const ScenarioInfo& s) {
  msg::Scenario m;
  m.name(s.params.name.substr(0, 64));
  m.seed(s.params.seed);
  m.clock_mode(s.params.clock == ClockMode::Lockstep ? 0 : 1);
  m.method(s.params.method == Method::Hungarian ? 0 : 1);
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

bool wait_until(Node& node, const std::function<bool()>& ready, double timeout_s,
                const std::atomic<bool>& stop) {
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

std::optional<ScenarioInfo> wait_for_scenario(Node& node, fdds::DataReader* reader,
                                              double timeout_s, const std::atomic<bool>& stop) {
  std::vector<msg::Scenario> got;
  wait_until(node, [&] { return take_all(reader, got) > 0 || !got.empty(); }, timeout_s, stop);
  if (got.empty()) return std::nullopt;
  const msg::Scenario& m = got.back();
  ScenarioInfo info;
  info.yaml = m.params_yaml();
  info.params = parse_scenario(info.yaml, "roundup/scenario");
  info.roster = make_roster(info.params);
  return info;
}

}  // namespace roundup::dds
