// The world process: the DDS side of World. Publishes the scenario, the
// clock, every UAV's sensor frame, ground-truth state, events and status;
// reads commands and claims; runs the lockstep or realtime tick loop;
// writes the run's output folder at the end.
#pragma once

#include <atomic>
#include <memory>
#include <string>

#include "roundup/dds/node.hpp"

namespace roundup::world {

struct WorldOptions {
  std::string scenario_path;           ///< resolved scenario YAML
  std::vector<std::string> overrides;  ///< --set key=value
  int domain = 0;
  std::string out_dir;            ///< where the run's outputs go ("" = none)
  double startup_timeout = 30.0;  ///< s for every process to report ready
};

class WorldApp : public dds::NodeApp {
 public:
  explicit WorldApp(const WorldOptions& opt);
  /// Returns 0 if the mission succeeded, 1 if it failed (process.hpp).
  int run();

 private:
  WorldOptions opt_;
};

}  // namespace roundup::world
