// Spawns the children of a planned run (world first, then the mission UAVs,
// then the targets), supervises them until the world exits or Ctrl-C,
// injects the planned faults when the run's clock passes their time, and
// winds the run down: the others exit by themselves, or are stopped.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <vector>

#include "child.hpp"
#include "fault_log.hpp"
#include "launch_plan.hpp"
#include "launcher.hpp"
#include "observer.hpp"
#include "roundup/common/messages.hpp"

namespace roundup::launch {

/// When the run's status showed it running and ended (for --bench).
struct RunTimes {
  double first_status_s = -1;  ///< launch -> first status, wall s
  int64_t first_status_tick = -1;
  int64_t end_status_tick = -1;  ///< the first status saying the mission ended
};

class Supervisor {
 public:
  Supervisor(const LaunchOptions& opt, const RunPlan& plan, RunObserver& obs);

  /// Spawn the planned children and print what was started.
  void spawn_all();
  /// Until the world exits or `stop` is set (then the world is stopped
  /// first, so that it can still write the outputs).
  void supervise(const std::atomic<bool>& stop);
  /// The others exit by themselves (after a killed world: once they noticed);
  /// said after a killed world; every one left is stopped.
  void wind_down();
  /// events.ndjson and summary.json additions of the fault log (with faults).
  void record_faults() const;

  const std::vector<Child>& children() const { return children_; }
  static constexpr std::size_t kWorld = 0;  ///< children()[0]; an index, since restarts append
  /// A child other than the world crashed during the run (said already).
  bool crashed() const { return crashed_; }
  const RunTimes& times() const { return times_; }

 private:
  void print_start() const;
  void stop_world();
  void take_status();
  void take_clock_and_inject();
  void reap_during_run();
  void print_progress();
  void inject(const Fault& f);
  void restart(Child& old, FaultRecord& rec);
  Child* find_child(const std::string& name);
  void wait_for_others(double wait_s);
  void report_after_world(std::chrono::steady_clock::time_point t_world_end) const;

  const LaunchOptions& opt_;
  const RunPlan& plan_;
  RunObserver& obs_;
  const bool tty_;
  const bool batch_;
  std::vector<Child> children_;
  FaultLog flog_;
  std::chrono::steady_clock::time_point t_launch_{};
  std::chrono::steady_clock::time_point last_print_{};
  RunTimes times_;
  Status last_;
  bool have_status_ = false;
  bool crashed_ = false;
  std::size_t next_fault_ = 0;
  int64_t tick_seen_ = -1;
  std::vector<msg::Status> status_in_;
  std::vector<msg::Clock> clock_in_;
  std::vector<msg::Claim> claim_in_;
};

}  // namespace roundup::launch
