// launch(): plan the run, start the discovery server and the launcher's
// own participant, spawn and supervise the children, decide the outcome,
// report it.
#include "launcher.hpp"

#include <atomic>
#include <iostream>
#include <memory>

#include "launch_plan.hpp"
#include "observer.hpp"
#include "outcome.hpp"
#include "run_env.hpp"
#include "run_summary.hpp"
#include "supervisor.hpp"

namespace roundup::launch {

namespace {

std::atomic<bool> g_stop{false};

// Shared-memory files of this domain left by an earlier run whose launcher
// was killed (kill -9 gives it no chance to clean up at its end; its
// children exit, but Fast DDS 2.9.1 leaves their port files, which `fastdds
// shm clean` does not remove). Only port files no live process holds; the
// data segments wait for the clean-up at the end (a few hundred ms of
// `fastdds shm clean`).
void clean_earlier_run(int domain) {
  if (const int n = clean_shm(domain, false); n > 0)
    std::cerr << "roundup-launch: removed " << n << " shared-memory files of DDS domain " << domain
              << " left by an earlier run that was killed\n";
}

}  // namespace

void request_stop() { g_stop.store(true); }

int launch(const LaunchOptions& given) {
  RunPlan plan;
  if (const auto code = plan_launch(given, plan)) return *code;
  LaunchOptions opt = given;  // with the transport chosen, for the run and its report
  opt.transport = plan.transport;
  set_lease(plan);
  clean_earlier_run(opt.domain);
  DiscoveryServer server;
  if (const auto code = server.start(plan, opt.sched == "batch")) return *code;
  set_transport(plan, given.transport.empty());
  std::unique_ptr<RunObserver> observer;
  try {
    observer = std::make_unique<RunObserver>(opt.domain, !plan.faults.empty());
  } catch (const std::exception& e) {
    std::cerr << "roundup-launch: error: " << e.what() << "\n";
    server.stop();
    return kLaunchCrashed;
  }

  Supervisor sup(opt, plan, *observer);
  sup.spawn_all();
  sup.supervise(g_stop);
  sup.wind_down();
  observer->close();
  server.stop();
  if (const int n = clean_shm(opt.domain); n > 0)
    std::cerr << "roundup-launch: removed " << n << " shared-memory files left by killed processes\n";

  const int code = decide_outcome(sup.children(), Supervisor::kWorld, g_stop.load(), sup.crashed(), std::cerr);
  sup.record_faults();
  report_run(opt, plan, sup);
  return code;
}

}  // namespace roundup::launch
