// roundup-launch: spawns the world, every mission UAV and every target of
// one run as separate processes on this host, shows progress, stops them all
// cleanly at the end or on Ctrl-C, and reports the outcome.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "faults.hpp"
#include "shm.hpp"  // clean_shm

namespace roundup::launch {

/// Exit codes of roundup-launch (README "Exit codes").
enum LaunchExit : int {
  kLaunchSuccess = 0,   ///< mission succeeded
  kLaunchFailed = 1,    ///< mission failed (or interrupted with Ctrl-C)
  kLaunchBadInput = 2,  ///< bad usage or bad scenario; nothing was spawned
  kLaunchCrashed = 3,   ///< a process crashed or could not start
};

struct LaunchOptions {
  std::string scenario;  ///< scenario YAML path
  std::optional<unsigned long long> seed;
  std::optional<std::string> method;  ///< hungarian | greedy
  std::optional<std::string> clock;   ///< lockstep | realtime
  std::string out_dir;                ///< default runs/<name>-seed<seed>-<method>
  int domain = 0;
  std::vector<std::string> overrides;     ///< --set KEY=VALUE
  bool bench = false;                     ///< print the benchmark table
  bool quiet = false;                     ///< no progress line
  double startup_timeout = 0;             ///< s; 0 = scaled with the roster (scale_settings)
  std::string bin_dir;                    ///< where the roundup-* binaries are ("" = next to this one)
  std::vector<Fault> faults;              ///< --kill / --term / --restart
  int chaos = 0;                          ///< --chaos N: random mission-agent kills
  uint64_t chaos_seed = 1;                ///< --chaos-seed S
  double chaos_from = -1, chaos_to = -1;  ///< --chaos-window FROM:TO (s; < 0: default)
  /// After the world is gone: how long the agents and targets have to notice
  /// (participant lease) and exit by themselves (their --world-lost-exit)
  /// before the launcher stops them.
  double world_lost_wait = 10.0;
  std::string transport;        ///< shm (shared memory + UDP) | udp | "": shm, udp past 100 processes
  std::string sched = "batch";  ///< Linux scheduling policy of the children: batch (SCHED_BATCH) | normal
  bool plan_only = false;       ///< --plan: print the checked fault plan, spawn nothing
  /// IP:PORT of a Fast DDS discovery server the launcher starts itself
  /// (fast-discovery-server -i 0) and makes every process a client of
  /// (ROS_DISCOVERY_SERVER); "" = the discovery of the profile (multicast).
  std::string discovery_server;
};

/// "IP:PORT" or "IP" (port 11811 + domain) -> (ip, port); false if malformed.
bool parse_server_address(const std::string& s, int domain, std::string& ip, int& port);

/// Runs one mission; returns a LaunchExit code.
int launch(const LaunchOptions& opt);

/// Ask a running launch() to stop its children (signal-safe: sets a flag).
void request_stop();

}  // namespace roundup::launch
