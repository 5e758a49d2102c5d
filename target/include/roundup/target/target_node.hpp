// The target-UAV process: reads the scenario, the clock and its own sensor
// frames (content-filtered by id); writes its command (escape behaviour).
#pragma once

#include <atomic>
#include <memory>

#include "roundup/dds/node.hpp"

namespace roundup::target {

struct TargetOptions {
  int id = 101;  ///< target id (101..100+m)
  int domain = 0;
  double startup_timeout = 30.0;
  double world_lost_exit = 3.0;
};

class TargetApp : public dds::NodeApp {
 public:
  explicit TargetApp(const TargetOptions& opt);
  int run();

 private:
  TargetOptions opt_;
};

}  // namespace roundup::target
