// One-process runner: the same world, agent and target cores as the DDS
// processes, driven in lockstep over an in-memory bus. Each mission UAV's
// decision at tick k sees exactly what it sees over DDS in lockstep: its own
// frame of tick k and every live peer's perception and claim of tick k-1.
#pragma once

#include <functional>
#include <string>

#include "roundup/common/messages.hpp"
#include "roundup/common/params.hpp"

namespace roundup::launch {

struct SimResult {
  bool success = false;
  double time_to_roundup = -1;  ///< s, -1 if none
  long ticks = 0;
  double wall_s = 0;
  std::string summary_json;
};

/// What the mission UAVs publish at each tick, as they publish it (for the
/// message-size benchmark); any member may be empty.
struct SimTap {
  std::function<void(const Perception&)> perception;
  std::function<void(const Claim&)> claim;
  std::function<void(const Bid&)> bid;
};

/// Runs the mission; writes the output folder when out_dir is not empty.
SimResult run_in_process(const Params& p, const std::string& out_dir, const SimTap& tap = {});

}  // namespace roundup::launch
