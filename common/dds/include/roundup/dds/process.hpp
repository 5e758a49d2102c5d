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

#include "roundup/dds/logging.hpp"
#include "roundup/dds/node.hpp"

namespace roundup {

/// Exit codes of the world, agent and target processes.
enum ExitCode : int {
  kExitSuccess = 0,        ///< world: mission succeeded; agent/target: run ended normally
  kExitMissionFailed = 1,  ///< world: mission failed
  kExitBadInput = 2,       ///< bad usage, bad scenario, id not in the roster
  kExitPeerLost = 4,       ///< the world (or a needed peer) disappeared or never came
  kExitInternal = 5,       ///< an unexpected error (message on stderr)
};

/// What App::run returns to be built again, with a new DDS participant: the
/// process stalled (SIGSTOP, a starved machine) past its participant lease,
/// so every other process dropped its participant (dds::StallWatch). The new
/// App joins the run under way as a restarted process does. Never an exit
/// code.
constexpr int kRunAgain = -1;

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
/// it with run_process. App has int run() and void stop(). A run that
/// returns kRunAgain is followed by a new App (the old one, its participant
/// included, is destroyed first); a stop signal that comes in between stays
/// pending (blocked) and stops the new one.
template <class App>
int run_app(const std::string& log_name, const std::string& level, const std::function<std::unique_ptr<App>()>& make) {
  block_stop_signals();  // before any DDS thread exists
  setup_logging(log_name, level);
  std::unique_ptr<App> app;
  for (;;) {
    if (app) {
      app.reset();  // the old participant leaves the domain first
      // Over UDPv4 only from now on (dds::use_udp_only says why).
      dds::use_udp_only();
      spdlog::info(
          "starting again with a new DDS participant (over UDP), to rejoin the run as a restarted "
          "process");
    }
    try {
      app = make();
    } catch (const std::exception& e) {
      spdlog::error("cannot start: {}", e.what());
      return kExitInternal;
    }
    const int code = run_process([&] { return app->run(); }, [&] { app->stop(); });
    if (code != kRunAgain) return code;
  }
}

}  // namespace roundup
