#include "roundup/dds/process.hpp"

#include <pthread.h>
#include <signal.h>

#include <atomic>
#include <stdexcept>
#include <thread>

#include <spdlog/spdlog.h>

#include "roundup/common/scenario.hpp"

namespace roundup {

namespace {
sigset_t stop_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGUSR1);  // used only to end the signal thread
  return set;
}
}  // namespace

void block_stop_signals() {
  const sigset_t set = stop_signals();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

int run_process(const std::function<int()>& run, const std::function<void()>& stop) {
  block_stop_signals();
  const sigset_t set = stop_signals();
  std::atomic<bool> done{false};
  std::thread signals([&] {
    while (true) {
      int sig = 0;
      if (sigwait(&set, &sig) != 0) continue;
      if (done.load()) return;
      if (sig == SIGINT || sig == SIGTERM) {
        spdlog::info("received {}, stopping", sig == SIGINT ? "SIGINT" : "SIGTERM");
        stop();
      }
    }
  });
  int code = kExitInternal;
  try {
    code = run();
  } catch (const ScenarioError& e) {
    spdlog::error("{}", e.what());
    code = kExitBadInput;
  } catch (const std::invalid_argument& e) {
    spdlog::error("{}", e.what());
    code = kExitBadInput;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    code = kExitInternal;
  }
  done.store(true);
  pthread_kill(signals.native_handle(), SIGUSR1);
  signals.join();
  return code;
}

}  // namespace roundup
