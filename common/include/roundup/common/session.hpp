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
#include "roundup/common/validate.hpp"

namespace roundup::msg {
class Scenario;
}

namespace roundup::dds {

struct ScenarioInfo {
  Params params;
  std::vector<RosterEntry> roster;
  std::string yaml;
};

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

/// What a UAV process needs to join a run, and the outcome of joining.
struct JoinSpec {
  int uav_id = 0;
  Role role = Role::Mission;
  int domain = 0;
  double timeout_s = 30.0;  ///< for the scenario and the discovery together
  /// true once every endpoint this process needs has matched
  std::function<bool(const ScenarioInfo&)> discovered;
  /// what is still missing, for the error message
  std::function<std::string(const ScenarioInfo&)> missing;
  /// true once the run has started (the first clock sample is there). Until
  /// then the hello is written again every 0.25 s: the matched counts above
  /// include any observer's readers (roundup-echo, roundup-record, other DDS
  /// tools), so the first hello may go out before the world's own command
  /// reader matched, and a volatile sample never reaches a reader matched
  /// later. Empty: the hello is written once.
  std::function<bool()> started;
};

struct Joined {
  std::optional<ScenarioInfo> info;  ///< set when the process may start
  int exit_code = 0;                 ///< otherwise: what run() returns (process.hpp)
};

/// Join a run as UAV `uav_id`: wait for the scenario, check the id is in its
/// roster with `role`, wait until `discovered`, then say hello (a command
/// with tick -1) so that the world can start. Each failure is logged for a
/// person (no world on the domain, id not in the roster, a peer missing).
Joined join_run(Node& node, fdds::DataReader* scenario_r, fdds::DataWriter* command_w, const JoinSpec& spec,
                const std::atomic<bool>& stop);

/// The edge check of one sample: `content` is what validate() said about
/// it; its writer must belong to the participant named `expected` (the
/// world, "roundup-agent-N", ...). A rejection is counted in `log` and
/// logged once per topic and source. Returns true if the sample is accepted.
bool accept_sample(const Node& node, RejectLog& log, const char* topic, Reject content, int uav_id,
                   const fdds::InstanceHandle_t& from, const std::string& expected);

/// The participant a UAV's samples must come from: "roundup-agent-N" or
/// "roundup-target-N".
std::string uav_participant(int uav_id);

}  // namespace roundup::dds
