// What roundup-launch records about injected faults and their consequences:
// when each was injected (tick, wall clock), when the world declared the UAV
// lost (its clock's live ids, its events), when the claims of the survivors
// agreed again, when a restarted process rejoined and was allocated, how
// the other processes ended after a killed world. write() adds it to the
// run's events.ndjson and summary.json ("faults", "fault_summary").
#pragma once

#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "faults.hpp"
#include "roundup/common/params.hpp"

namespace roundup::launch {

using steady_time = std::chrono::steady_clock::time_point;

struct FaultRecord {
  Fault fault;
  int64_t tick = -1;  ///< newest clock tick the launcher had seen when it injected
  steady_time wall{};
  pid_t pid = -1;  ///< the process signalled, or the new one of a restart
};

/// How a child ended, for the report.
struct ChildExit {
  std::string name;
  pid_t pid;
  bool running;
  int exit_code;
  int signal;
  bool injected;
  bool replaced;
};

class FaultLog {
 public:
  explicit FaultLog(const Params& p) : p_(p) {}
  /// One clock sample: tick k with its live ids, seen at `wall`.
  void clock(int64_t tick, const std::vector<int>& live, steady_time wall);
  /// One claim: mission UAV `id` at `tick` with its allocation digest.
  void claim(int id, int64_t tick, uint64_t digest, int target);
  void injected(const FaultRecord& r) { records_.push_back(r); }
  void exited(const std::string& name, pid_t pid, steady_time wall);
  /// Restarts of `name` so far.
  int restarts(const std::string& name) const;
  /// Seconds from `ref` to the exit of (name, pid); -1 if not seen.
  double exit_after(const std::string& name, pid_t pid, steady_time ref) const;
  /// Merge the record into OUT/summary.json and OUT/events.ndjson (creating
  /// a summary if the world, killed, wrote none).
  void write(const std::string& out_dir, const std::vector<Fault>& planned, const std::vector<ChildExit>& exits,
             bool world_killed, std::size_t n_injected) const;

 private:
  class Report;  // reads the record against the world's events (fault_log.cpp)
  struct ClaimRec {
    uint64_t digest;
    int target;
  };
  Params p_;
  std::map<int64_t, std::vector<int>> live_;  // tick -> live ids
  std::map<int64_t, steady_time> seen_;       // tick -> when the launcher saw it first
  std::map<int64_t, std::map<int, ClaimRec>> claims_;
  std::vector<FaultRecord> records_;
  std::map<pid_t, steady_time> exits_;
};

}  // namespace roundup::launch
