// What every roundup process main shares: SIGINT/SIGTERM handled on a
// thread of their own (sigwait), which calls the application's stop(); the
// one try/catch that turns an exception into a clear message and an exit
// code (STYLE.md "Shape of a process").
#pragma once

#include <exception>
#include <functional>
#include <memory>
#include <string>

#include <spdlog/spdlog.h>

#include "roundup/common/logging.hpp"

namespace roundup {

/// Exit codes of the world, agent and target processes.
enum ExitCode : int {
  kExitSuccess = 0,       ///< world: mission succeeded; agent/target: run ended normally
  kExitMissionFailed = 1, ///< world: mission failed
  kExitBadInput = 2,      ///< bad usage, bad scenario, id not in the roster
  kExitPeerLost = 4,      ///< the world (or a needed peer) disappeared or never came
  kExitInternal = 5,      ///< an unexpected error (message on stderr)
};

/// Block SIGINT/SIGTERM in the calling thread, so that every thread it
/// starts afterwards (Fast DDS's included) inherits the mask and the signals
/// reach only run_process's signal thread. Call it first in main, before any
/// DDS entity exists: a signal delivered to a DDS thread would kill the
/// process with its default action.
void block_stop_signals();

/// Block SIGINT/SIGTERM, run `run` on this thread while a signal thread
/// waits for them and calls `stop`. Exceptions from `run` are logged and
/// give kExitInternal (std::invalid_argument: kExitBadInput).
int run_process(const std::function<int()>& run, const std::function<void()>& stop);

/// The tail every process main shares: block the stop signals, set up the
/// log ("agent 3", level), build the application (its constructor creates
/// the DDS entities; a failure is logged and gives kExitInternal), then run
/// it with run_process. App has int run() and void stop().
template <class App>
int run_app(const std::string& log_name, const std::string& level,
            const std::function<std::unique_ptr<App>()>& make) {
  block_stop_signals();  // before any DDS thread exists
  setup_logging(log_name, level);
  std::unique_ptr<App> app;
  try {
    app = make();
  } catch (const std::exception& e) {
    spdlog::error("cannot start: {}", e.what());
    return kExitInternal;
  }
  return run_process([&] { return app->run(); }, [&] { app->stop(); });
}

}  // namespace roundup
