// The plan of one roundup-launch run, made from its options before anything
// is spawned: the resolved scenario, the checked fault plan, the output
// folder, the discovery server address and every child's command line. Each
// step prints its own error and says the exit code to end with.
#pragma once

#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "child.hpp"
#include "faults.hpp"
#include "launcher.hpp"
#include "roundup/common/params.hpp"

namespace roundup::launch {

/// What grows with the number of DDS processes on one host (docs/design.md
/// "Start-up, loss and rejoin"): their start-up keeps both cores busy for
/// seconds, longer than the 1.5 s lease that spots a killed peer quickly.
struct ScaleSettings {
  double lease_s = 1.5;             ///< participant lease of every process (ROUNDUP_DDS_LEASE_S)
  double startup_timeout_s = 30.0;  ///< for every process to discover its peers
  double world_lost_wait_s = 10.0;  ///< after the world died, for the others to notice and exit
};
/// Lease `lease_given` if > 0 (ROUNDUP_DDS_LEASE_S), else 1.5 s up to 25
/// processes and 0.06 s per process beyond (131: 7.9 s); start-up timeout
/// `startup_timeout_given` if > 0, else 30 s or 2 s per process if more; the
/// world-lost wait at least the lease + 5 s.
ScaleSettings scale_settings(int processes, double startup_timeout_given, double world_lost_wait_given,
                             double lease_given = 0);

/// The transport `given` (--transport), or if none: shared memory + UDP up to
/// kSharedMemoryMaxProcesses processes on the host, UDP alone beyond (Fast
/// DDS 2.9.1's shared-memory transport aborted processes of a 131-process
/// start-up on a lock timeout, docs/design.md "At scale").
constexpr int kSharedMemoryMaxProcesses = 100;
std::string transport_for(int processes, const std::string& given);

struct RunPlan {
  Params p;                   ///< the scenario with every override applied
  std::vector<Fault> faults;  ///< --kill/--term/... and --chaos, checked, by time
  std::string out_dir;        ///< the run's output folder
  std::string resolved;       ///< OUT/scenario.yaml, what the world reads
  std::string bin;            ///< folder of the roundup-* binaries
  std::string ds_ip;          ///< discovery server address ("" = none)
  int ds_port = 0;
  std::vector<Child> children;  ///< world, mission UAVs, targets: not started yet
  ScaleSettings scale;          ///< lease and timeouts for this many processes
  std::string transport;        ///< shm | udp, from transport_for()
};

/// The --set overrides, then --seed, --method and --clock as overrides.
std::vector<std::string> scenario_overrides(const LaunchOptions& opt);
/// --out, or runs/<name>-seed<seed>-<method>.
std::string output_folder(const LaunchOptions& opt, const Params& p);
/// The command lines and log files of the world, every mission UAV and
/// every target, in that order (the order they are spawned in).
std::vector<Child> child_commands(const LaunchOptions& opt, const RunPlan& plan);
/// The --plan listing of the faults.
void print_fault_plan(std::ostream& out, const std::vector<Fault>& faults);

/// The scenario (validated, its starts placed) and the faults against it.
std::optional<int> load_run(const LaunchOptions& opt, RunPlan& plan);
/// The output folder with logs/, the resolved scenario.yaml, no old summary.json.
std::optional<int> prepare_output(const LaunchOptions& opt, RunPlan& plan);
/// The --discovery-server address, the Fast DDS profile and the binaries.
std::optional<int> check_environment(const LaunchOptions& opt, RunPlan& plan);

/// Every step above and the children's command lines; with --plan, prints
/// the fault plan and ends there (kLaunchSuccess). An exit code means: end
/// the run with it (the error is printed); nullopt: spawn.
std::optional<int> plan_launch(const LaunchOptions& opt, RunPlan& plan);

}  // namespace roundup::launch
