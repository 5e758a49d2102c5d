#include "launch_plan.hpp"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <stdexcept>

#include "roundup/common/scenario.hpp"
#include "roundup/dds/node.hpp"
#include "roundup/dds/participant.hpp"
#include "roundup/world/world.hpp"

namespace roundup::launch {

namespace fs = std::filesystem;

namespace {

std::string self_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : exe.parent_path().string();
}

}  // namespace

bool parse_server_address(const std::string& s, int domain, std::string& ip, int& port) {
  const auto colon = s.rfind(':');
  ip = s.substr(0, colon);
  port = 11811 + domain;
  if (colon != std::string::npos) {
    const std::string p = s.substr(colon + 1);
    if (p.empty() || p.find_first_not_of("0123456789") != std::string::npos || p.size() > 5) return false;
    port = std::stoi(p);
    if (port < 1 || port > 65535) return false;
  }
  if (ip.empty() || ip.find_first_not_of("0123456789.") != std::string::npos) return false;
  int dots = 0;
  for (char c : ip) dots += c == '.';
  return dots == 3;
}

std::vector<std::string> scenario_overrides(const LaunchOptions& opt) {
  std::vector<std::string> overrides = opt.overrides;
  if (opt.seed) overrides.push_back("seed=" + std::to_string(*opt.seed));
  if (opt.method) overrides.push_back("method=" + *opt.method);
  if (opt.clock) overrides.push_back("clock=" + *opt.clock);
  return overrides;
}

std::string output_folder(const LaunchOptions& opt, const Params& p) {
  return opt.out_dir.empty() ? "runs/" + p.name + "-seed" + std::to_string(p.seed) + "-" + to_string(p.method)
                             : opt.out_dir;
}

ScaleSettings scale_settings(int processes, double startup_timeout_given, double world_lost_wait_given,
                             double lease_given) {
  ScaleSettings s;
  s.lease_s = lease_given > 0 ? lease_given : std::max(1.5, 0.06 * processes);
  s.startup_timeout_s = startup_timeout_given > 0 ? startup_timeout_given : std::max(30.0, 2.0 * processes);
  s.world_lost_wait_s = std::max(world_lost_wait_given, s.lease_s + 5.0);
  return s;
}

std::string transport_for(int processes, const std::string& given) {
  if (!given.empty()) return given;
  return processes > kSharedMemoryMaxProcesses ? "udp" : "shm";
}

std::vector<Child> child_commands(const LaunchOptions& opt, const RunPlan& plan) {
  std::vector<Child> children;
  const std::string dom = std::to_string(opt.domain);
  const std::string timeout = std::to_string(plan.scale.startup_timeout_s);
  const auto add = [&](const std::string& name, const std::string& file, std::vector<std::string> argv) {
    Child c;
    c.name = name;
    c.log = (fs::path(plan.out_dir) / "logs" / (file + ".log")).string();
    c.argv = std::move(argv);
    children.push_back(c);
  };
  const fs::path bin(plan.bin);
  add("world", "world",
      {(bin / "roundup-world").string(), plan.resolved, "--domain", dom, "--out", plan.out_dir, "--startup-timeout",
       timeout});
  for (int i = 0; i < plan.p.uav.count; ++i)
    add("agent " + std::to_string(mission_id(i)), "agent-" + std::to_string(mission_id(i)),
        {(bin / "roundup-agent").string(), "--id", std::to_string(mission_id(i)), "--domain", dom, "--startup-timeout",
         timeout});
  for (int j = 0; j < plan.p.target.count; ++j)
    add("target " + std::to_string(target_id(j)), "target-" + std::to_string(target_id(j)),
        {(bin / "roundup-target").string(), "--id", std::to_string(target_id(j)), "--domain", dom, "--startup-timeout",
         timeout});
  return children;
}

void print_fault_plan(std::ostream& out, const std::vector<Fault>& faults) {
  out << "fault plan (" << faults.size() << "):\n";
  for (const auto& f : faults)
    out << "  " << to_string(f.kind) << " " << process_name(f) << " @ " << f.at_s << " s" << (f.chaos ? " (chaos)" : "")
        << "\n";
}

std::optional<int> load_run(const LaunchOptions& opt, RunPlan& plan) {
  try {
    plan.p = load_scenario(opt.scenario, scenario_overrides(opt));
  } catch (const ScenarioError& e) {
    std::cerr << "roundup-launch: error: " << e.what() << "\n";
    return kLaunchBadInput;
  }
  // The starts must fit (the world would fail the same way after the spawn).
  try {
    world::World placement(plan.p);
  } catch (const std::exception& e) {
    std::cerr << "roundup-launch: error: " << opt.scenario << ": " << e.what() << "\n";
    return kLaunchBadInput;
  }
  std::vector<Fault> faults = opt.faults;
  try {
    const auto chaos = chaos_faults(opt.chaos, opt.chaos_seed, plan.p, opt.chaos_from, opt.chaos_to);
    faults.insert(faults.end(), chaos.begin(), chaos.end());
    plan.faults = check_faults(faults, plan.p);
  } catch (const std::invalid_argument& e) {
    std::cerr << "roundup-launch: error: " << e.what() << "\n";
    return kLaunchBadInput;
  }
  return std::nullopt;
}

std::optional<int> prepare_output(const LaunchOptions& opt, RunPlan& plan) {
  plan.out_dir = output_folder(opt, plan.p);
  std::error_code ec;
  fs::create_directories(fs::path(plan.out_dir) / "logs", ec);
  if (ec) {
    std::cerr << "roundup-launch: error: cannot create output folder '" << plan.out_dir << "': " << ec.message()
              << "\n";
    return kLaunchBadInput;
  }
  plan.resolved = (fs::path(plan.out_dir) / "scenario.yaml").string();
  {
    std::ofstream f(plan.resolved);
    f << "# The scenario of this run with every parameter resolved (roundup-launch).\n" << to_yaml(plan.p);
  }
  fs::remove(fs::path(plan.out_dir) / "summary.json", ec);
  return std::nullopt;
}

std::optional<int> check_environment(const LaunchOptions& opt, RunPlan& plan) {
  if (!opt.discovery_server.empty() &&
      !parse_server_address(opt.discovery_server, opt.domain, plan.ds_ip, plan.ds_port)) {
    std::cerr << "roundup-launch: error: --discovery-server '" << opt.discovery_server
              << "' is not IPv4[:PORT] (e.g. 127.0.0.1:11811)\n";
    return kLaunchBadInput;
  }
  try {  // a bad --profile / FASTRTPS_DEFAULT_PROFILES_FILE is bad input: nothing is spawned
    dds::NodeOptions probe;
    probe.name = dds::participant_name("launch");
    dds::participant_qos(probe);
  } catch (const std::invalid_argument& e) {
    std::cerr << "roundup-launch: error: " << e.what() << "\n";
    return kLaunchBadInput;
  }
  plan.bin = opt.bin_dir.empty() ? self_dir() : opt.bin_dir;
  for (const char* b : {"roundup-world", "roundup-agent", "roundup-target"})
    if (access((fs::path(plan.bin) / b).c_str(), X_OK) != 0) {
      std::cerr << "roundup-launch: error: " << (fs::path(plan.bin) / b).string() << " not found or not executable\n";
      return kLaunchCrashed;
    }
  return std::nullopt;
}

std::optional<int> plan_launch(const LaunchOptions& opt, RunPlan& plan) {
  if (auto code = load_run(opt, plan)) return code;
  if (opt.plan_only) {
    print_fault_plan(std::cout, plan.faults);
    return kLaunchSuccess;
  }
  if (auto code = prepare_output(opt, plan)) return code;
  if (auto code = check_environment(opt, plan)) return code;
  // A lease the user set (ROUNDUP_DDS_LEASE_S) is every process's; a bad one is an error before anything starts.
  double user_lease = 0;
  if (const char* v = std::getenv("ROUNDUP_DDS_LEASE_S"); v && *v) {
    try {
      user_lease = dds::with_environment(dds::NodeOptions{}).lease_s;
    } catch (const std::invalid_argument& e) {
      std::cerr << "roundup-launch: error: " << e.what() << "\n";
      return kLaunchBadInput;
    }
  }
  const int processes = 1 + plan.p.uav.count + plan.p.target.count;
  plan.scale = scale_settings(processes, opt.startup_timeout, opt.world_lost_wait, user_lease);
  plan.transport = transport_for(processes, opt.transport);
  plan.children = child_commands(opt, plan);
  return std::nullopt;
}

}  // namespace roundup::launch
