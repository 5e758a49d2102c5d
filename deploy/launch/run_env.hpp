// What every process of a roundup-launch run shares through its
// environment: the Fast DDS transport (ROUNDUP_DDS_TRANSPORT) and, with
// --discovery-server, the discovery server the launcher starts and every
// process becomes a client of (ROS_DISCOVERY_SERVER).
#pragma once

#include <optional>
#include <string>

#include "child.hpp"
#include "launch_plan.hpp"

namespace roundup::launch {

/// The roundup-discovery-server process of a run (none without an address).
class DiscoveryServer {
 public:
  /// Start it when plan.ds_ip is set and point ROS_DISCOVERY_SERVER at it.
  /// An exit code if it could not start (the error is printed).
  std::optional<int> start(const RunPlan& plan, bool batch);
  /// Say whether it stopped during the run, and stop it.
  void stop();

 private:
  Child server_;
};

/// The participant lease of every process of the run (plan.scale.lease_s):
/// put in ROUNDUP_DDS_LEASE_S for the children unless the user set it there
/// (plan_launch read it), and said on stderr, when it is not the default.
void set_lease(const RunPlan& plan);

/// ROUNDUP_DDS_TRANSPORT for plan.transport (shm: unset, Fast DDS's
/// default), said on stderr when the launcher `chosen` UDP for the roster.
void set_transport(const RunPlan& plan, bool chosen);

}  // namespace roundup::launch
