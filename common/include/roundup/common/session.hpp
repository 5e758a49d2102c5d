// Start-up steps every process of a run shares: getting the scenario (a
// late joiner gets it too: reliable + transient-local), waiting with a
// deadline for discovery, and the roster.
#pragma once

#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "roundup/common/dds_node.hpp"
#include "roundup/common/messages.hpp"
#include "roundup/common/params.hpp"

namespace roundup::msg {
class Scenario;
}

namespace roundup::dds {

struct ScenarioInfo {
  Params params;
  std::vector<RosterEntry> roster;
  std::string yaml;
};

/// The roster of a scenario: mission UAVs 1..n, then targets 101..100+m.
std::vector<RosterEntry> make_roster(const Params& p);

/// The scenario sample the world publishes.
msg::Scenario to_msg(const ScenarioInfo& s);

/// Wait (WaitSet, no polling) for the scenario on `reader`; nullopt on
/// timeout or stop. Throws ScenarioError if its text does not validate.
std::optional<ScenarioInfo> wait_for_scenario(Node& node, fdds::DataReader* reader,
                                              double timeout_s, const std::atomic<bool>& stop);

/// Wait until `ready()` holds, `stop` is set or `timeout_s` passes (node
/// events wake it). Returns ready().
bool wait_until(Node& node, const std::function<bool()>& ready, double timeout_s,
                const std::atomic<bool>& stop);

}  // namespace roundup::dds
