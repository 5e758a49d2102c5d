// roundup-launch: runs one mission as separate processes. The command line
// here; the run in launcher.cpp.
#include <signal.h>

#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "launcher.hpp"
#include "roundup/dds/cli.hpp"

namespace {

using roundup::launch::Fault;
using roundup::launch::LaunchOptions;

void on_signal(int) { roundup::launch::request_stop(); }

// What the command line gives besides LaunchOptions' own fields.
struct Cli {
  unsigned long long seed = 0;
  std::string method, clock, window;
  std::vector<std::string> kills, terms, restarts, stops, conts;
  CLI::Option* seed_opt = nullptr;
  CLI::Option* method_opt = nullptr;
  CLI::Option* clock_opt = nullptr;
  CLI::Option* ds_opt = nullptr;
};

void add_run_options(CLI::App& app, LaunchOptions& opt, Cli& cli) {
  app.add_option("scenario", opt.scenario, "scenario YAML file (see deploy/scenarios/)")->required();
  cli.seed_opt = app.add_option("--seed", cli.seed, "random seed (overrides the scenario's)");
  cli.method_opt = app.add_option("--method", cli.method, "allocation method")
                       ->check(CLI::IsMember({"hungarian", "greedy", "auction"}));
  cli.clock_opt = app.add_option("--clock", cli.clock, "clock mode")->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--out", opt.out_dir, "output folder (default runs/<scenario>-seed<N>-<method>)");
  app.add_option("--domain", opt.domain, "DDS domain id (default 0)")->check(CLI::Range(0, 232));
  app.add_option("--set", opt.overrides, "override a parameter: KEY=VALUE, KEY a dotted YAML path (repeatable)");
  app.add_option("--startup-timeout", opt.startup_timeout,
                 "seconds for every process to discover its peers (default 30, or 2 per process when there are "
                 "more than 15)")
      ->check(CLI::PositiveNumber);
  app.add_flag("--bench", opt.bench, "print ticks/s, discovery time, CPU and peak memory per process");
  app.add_flag("--quiet", opt.quiet, "no progress line");
  roundup::add_profile_option(app);
  cli.ds_opt =
      app.add_option("--discovery-server", opt.discovery_server,
                     "start a Fast DDS discovery server at IP[:PORT] (default 127.0.0.1:11811+domain) and make "
                     "every process its client instead of multicast discovery")
          ->expected(0, 1);
  app.add_option("--bin-dir", opt.bin_dir, "folder of roundup-world/-agent/-target (default: next to this)");
}

void add_fault_options(CLI::App& app, LaunchOptions& opt, Cli& cli) {
  app.add_option("--kill", cli.kills,
                 "SIGKILL a process at simulated time T: ROLE:ID@T, ROLE agent|target|world "
                 "(world@T), repeatable");
  app.add_option("--term", cli.terms, "SIGTERM a process at simulated time T: ROLE:ID@T, repeatable");
  app.add_option("--restart", cli.restarts,
                 "start a killed/terminated process again at simulated time T: "
                 "ROLE:ID@T, repeatable");
  app.add_option("--stop", cli.stops,
                 "SIGSTOP an agent or target at simulated time T (it stalls: alive but "
                 "silent): ROLE:ID@T, repeatable");
  app.add_option("--cont", cli.conts, "SIGCONT a stopped process at simulated time T: ROLE:ID@T, repeatable");
  app.add_option("--chaos", opt.chaos, "N random mission-agent kills during the run (see --chaos-window)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--chaos-seed", opt.chaos_seed, "seed of --chaos (the same seed gives the same kills)");
  app.add_option("--chaos-window", cli.window,
                 "FROM:TO simulated seconds of the --chaos kills "
                 "(default 0.1:0.25 x time.t_max)");
}

void add_child_options(CLI::App& app, LaunchOptions& opt) {
  app.add_option("--transport", opt.transport,
                 "DDS transport of every process: shm (shared memory + UDP, the default up to 100 processes) "
                 "or udp (UDP only, the default beyond)")
      ->check(CLI::IsMember({"shm", "udp"}));
  app.add_option("--sched", opt.sched,
                 "scheduling policy of the processes: batch (SCHED_BATCH, default: a process woken by a sample "
                 "does not preempt the running one) or normal")
      ->check(CLI::IsMember({"batch", "normal"}));
  app.add_flag("--plan", opt.plan_only, "check the scenario and the faults, print the fault plan, spawn nothing");
  app.add_option("--world-lost-wait", opt.world_lost_wait,
                 "after the world died: seconds the others have to exit by themselves")
      ->check(CLI::PositiveNumber);
}

// --kill/--term/--restart/--stop/--cont into opt.faults; false (said) if one is malformed.
bool parse_faults(const Cli& cli, LaunchOptions& opt) {
  try {
    for (const auto& k : cli.kills) opt.faults.push_back(roundup::launch::parse_fault(Fault::Kill, k));
    for (const auto& k : cli.terms) opt.faults.push_back(roundup::launch::parse_fault(Fault::Term, k));
    for (const auto& k : cli.restarts) opt.faults.push_back(roundup::launch::parse_fault(Fault::Restart, k));
    for (const auto& k : cli.stops) opt.faults.push_back(roundup::launch::parse_fault(Fault::Stop, k));
    for (const auto& k : cli.conts) opt.faults.push_back(roundup::launch::parse_fault(Fault::Cont, k));
  } catch (const std::invalid_argument& e) {
    std::cerr << "roundup-launch: error: " << e.what() << "\n";
    return false;
  }
  return true;
}

// --chaos-window FROM:TO; false (said) if malformed.
bool parse_chaos_window(const std::string& window, LaunchOptions& opt) {
  if (window.empty()) return true;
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
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  LaunchOptions opt;
  Cli cli;
  CLI::App app{
      "roundup-launch: run one roundup mission, every UAV and the world as its own process over "
      "Fast DDS.\nExit code: 0 mission succeeded, 1 mission failed, 2 bad usage or scenario, "
      "3 a process crashed."};
  add_run_options(app, opt, cli);
  add_fault_options(app, opt, cli);
  add_child_options(app, opt);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : roundup::launch::kLaunchBadInput;
  }
  if (!parse_faults(cli, opt) || !parse_chaos_window(cli.window, opt)) return roundup::launch::kLaunchBadInput;
  if (*cli.ds_opt && opt.discovery_server.empty()) opt.discovery_server = "127.0.0.1";
  if (*cli.seed_opt) opt.seed = cli.seed;
  if (*cli.method_opt) opt.method = cli.method;
  if (*cli.clock_opt) opt.clock = cli.clock;
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  return roundup::launch::launch(opt);
}
