// roundup-launch: runs one mission as separate processes. All logic is in
// launcher.cpp.
#include <signal.h>

#include <iostream>
#include <stdexcept>

#include <CLI/CLI.hpp>

#include "launcher.hpp"
#include "roundup/common/cli.hpp"

namespace {
void on_signal(int) { roundup::launch::request_stop(); }
}  // namespace

int main(int argc, char** argv) {
  roundup::launch::LaunchOptions opt;
  unsigned long long seed = 0;
  std::string method, clock;
  CLI::App app{"roundup-launch: run one roundup mission, every UAV and the world as its own process over "
               "Fast DDS.\nExit code: 0 mission succeeded, 1 mission failed, 2 bad usage or scenario, "
               "3 a process crashed."};
  app.add_option("scenario", opt.scenario, "scenario YAML file (see deploy/scenarios/)")->required();
  auto* seed_opt = app.add_option("--seed", seed, "random seed (overrides the scenario's)");
  auto* method_opt = app.add_option("--method", method, "allocation method")
                         ->check(CLI::IsMember({"hungarian", "greedy", "auction"}));
  auto* clock_opt = app.add_option("--clock", clock, "clock mode")->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--out", opt.out_dir, "output folder (default runs/<scenario>-seed<N>-<method>)");
  app.add_option("--domain", opt.domain, "DDS domain id (default 0)")->check(CLI::Range(0, 232));
  app.add_option("--set", opt.overrides, "override a parameter: KEY=VALUE, KEY a dotted YAML path (repeatable)");
  app.add_option("--startup-timeout", opt.startup_timeout, "seconds for every process to discover its peers")
      ->check(CLI::PositiveNumber);
  app.add_flag("--bench", opt.bench, "print ticks/s, discovery time, CPU and peak memory per process");
  app.add_flag("--quiet", opt.quiet, "no progress line");
  roundup::add_profile_option(app);
  auto* ds_opt = app.add_option("--discovery-server", opt.discovery_server,
                 "start a Fast DDS discovery server at IP[:PORT] (default 127.0.0.1:11811+domain) and make "
                 "every process its client instead of multicast discovery")
      ->expected(0, 1);
  app.add_option("--bin-dir", opt.bin_dir, "folder of roundup-world/-agent/-target (default: next to this)");
  std::vector<std::string> kills, terms, restarts, stops, conts;
  app.add_option("--kill", kills, "SIGKILL a process at simulated time T: ROLE:ID@T, ROLE agent|target|world "
                                  "(world@T), repeatable");
  app.add_option("--term", terms, "SIGTERM a process at simulated time T: ROLE:ID@T, repeatable");
  app.add_option("--restart", restarts, "start a killed/terminated process again at simulated time T: "
                                        "ROLE:ID@T, repeatable");
  app.add_option("--stop", stops, "SIGSTOP an agent or target at simulated time T (it stalls: alive but "
                                  "silent): ROLE:ID@T, repeatable");
  app.add_option("--cont", conts, "SIGCONT a stopped process at simulated time T: ROLE:ID@T, repeatable");
  app.add_option("--chaos", opt.chaos, "N random mission-agent kills during the run (see --chaos-window)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--chaos-seed", opt.chaos_seed, "seed of --chaos (the same seed gives the same kills)");
  std::string window;
  app.add_option("--chaos-window", window, "FROM:TO simulated seconds of the --chaos kills "
                                           "(default 0.1:0.25 x time.t_max)");
  app.add_option("--transport", opt.transport,
                 "DDS transport of every process: shm (shared memory + UDP, default) or udp (UDP only)")
      ->check(CLI::IsMember({"shm", "udp"}));
  app.add_option("--sched", opt.sched,
                 "scheduling policy of the processes: batch (SCHED_BATCH, default: a process woken by a sample "
                 "does not preempt the running one) or normal")
      ->check(CLI::IsMember({"batch", "normal"}));
  app.add_flag("--plan", opt.plan_only, "check the scenario and the faults, print the fault plan, spawn nothing");
  app.add_option("--world-lost-wait", opt.world_lost_wait,
                 "after the world died: seconds the others have to exit by themselves")
      ->check(CLI::PositiveNumber);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : roundup::launch::kLaunchBadInput;
  }
  try {
    using roundup::launch::Fault;
    for (const auto& k : kills) opt.faults.push_back(roundup::launch::parse_fault(Fault::Kill, k));
    for (const auto& k : terms) opt.faults.push_back(roundup::launch::parse_fault(Fault::Term, k));
    for (const auto& k : restarts) opt.faults.push_back(roundup::launch::parse_fault(Fault::Restart, k));
    for (const auto& k : stops) opt.faults.push_back(roundup::launch::parse_fault(Fault::Stop, k));
    for (const auto& k : conts) opt.faults.push_back(roundup::launch::parse_fault(Fault::Cont, k));
  } catch (const std::invalid_argument& e) {
    std::cerr << "roundup-launch: error: " << e.what() << "\n";
    return roundup::launch::kLaunchBadInput;
  }
  if (!window.empty()) {
    const auto colon = window.find(':');
    try {
      std::size_t a = 0, b = 0;
      if (colon == std::string::npos) throw std::invalid_argument("no ':'");
      opt.chaos_from = std::stod(window.substr(0, colon), &a);
      opt.chaos_to = std::stod(window.substr(colon + 1), &b);
      if (a != colon || b != window.size() - colon - 1 || opt.chaos_from < 0 || opt.chaos_to < 0)
        throw std::invalid_argument("not two numbers");
    } catch (const std::exception&) {
      std::cerr << "roundup-launch: error: --chaos-window '" << window
                << "': expected FROM:TO, two simulated times in s >= 0, e.g. 5:15\n";
      return roundup::launch::kLaunchBadInput;
    }
  }
  if (*ds_opt && opt.discovery_server.empty()) opt.discovery_server = "127.0.0.1";
  if (*seed_opt) opt.seed = seed;
  if (*method_opt) opt.method = method;
  if (*clock_opt) opt.clock = clock;
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  return roundup::launch::launch(opt);
}
