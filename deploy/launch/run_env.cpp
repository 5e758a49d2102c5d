#include "run_env.hpp"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <vector>

#include "roundup/dds/participant.hpp"

namespace roundup::launch {

namespace fs = std::filesystem;

// Started first, so that every process (this one included) becomes its
// client through ROS_DISCOVERY_SERVER, which Fast DDS reads when a
// participant with SIMPLE discovery is created (the server id 0 is the first
// entry).
std::optional<int> DiscoveryServer::start(const RunPlan& plan, bool batch) {
  server_.name = "discovery server";
  if (plan.ds_ip.empty()) return std::nullopt;
  // Our own server: fast-discovery-server of Fast DDS 2.9.1 crashes on
  // the roundup types (deploy/tools/discovery_server.cpp says why).
  const std::string exe = (fs::path(plan.bin) / "roundup-discovery-server").string();
  if (access(exe.c_str(), X_OK) != 0) {
    std::cerr << "roundup-launch: error: " << exe << " not found or not executable\n";
    return kLaunchCrashed;
  }
  server_.log = (fs::path(plan.out_dir) / "logs" / "discovery-server.log").string();
  server_.argv = {exe, "--ip", plan.ds_ip, "--port", std::to_string(plan.ds_port)};
  launch::start(server_, batch);
  const std::string uri = plan.ds_ip + ":" + std::to_string(plan.ds_port);
  setenv("ROS_DISCOVERY_SERVER", uri.c_str(), 1);
  std::cerr << "roundup-launch: discovery server " << uri << " (pid " << server_.pid << ")\n";
  usleep(200000);
  if (reap(server_, false)) {
    std::cerr << "roundup-launch: error: the discovery server " << describe_exit(server_) << "; its log " << server_.log
              << " ends with:\n"
              << tail(server_.log, 5);
    return kLaunchCrashed;
  }
  return std::nullopt;
}

void DiscoveryServer::stop() {
  if (server_.running && reap(server_, false))
    std::cerr << "roundup-launch: the discovery server had stopped during the run (" << describe_exit(server_)
              << "); its log " << server_.log << " ends with:\n"
              << tail(server_.log, 5);
  std::vector<Child> s{server_};
  stop_all(s, 2.0);
  server_ = s.front();
}

void set_lease(const RunPlan& plan) {
  const char* user = std::getenv("ROUNDUP_DDS_LEASE_S");
  const bool from_user = user && *user;
  if (!from_user && plan.scale.lease_s <= dds::NodeOptions{}.lease_s) return;  // the default: nothing to say
  if (!from_user) setenv("ROUNDUP_DDS_LEASE_S", std::to_string(plan.scale.lease_s).c_str(), 1);
  std::cerr << "roundup-launch: " << plan.children.size() << " DDS processes on this host, so a participant lease of "
            << std::fixed << std::setprecision(1) << plan.scale.lease_s << " s"
            << (from_user ? " (ROUNDUP_DDS_LEASE_S)" : "") << " and a start-up timeout of " << std::setprecision(0)
            << plan.scale.startup_timeout_s << " s\n";
  std::cerr.unsetf(std::ios::floatfield);
}

// Every process of the run reads it (common/dds/src/participant.cpp).

void set_transport(const RunPlan& plan, bool chosen) {
  if (chosen && plan.transport == "udp")
    std::cerr << "roundup-launch: " << plan.children.size() << " DDS processes on this host, so UDP only (over "
              << kSharedMemoryMaxProcesses
              << " processes Fast DDS's shared memory aborts; --transport shm to try it)\n";
  if (plan.transport == "udp")
    setenv("ROUNDUP_DDS_TRANSPORT", "udp", 1);
  else
    unsetenv("ROUNDUP_DDS_TRANSPORT");
}

}  // namespace roundup::launch
