// The mission-UAV process: the DDS side of AgentCore. Reads the scenario,
// the clock, its own sensor frames (content-filtered by id) and peers'
// perception and claim; writes command, perception and claim.
#pragma once

#include <atomic>
#include <memory>
#include <string>

#include "roundup/dds/node.hpp"

namespace roundup::agent {

struct AgentOptions {
  int id = 1;                     ///< mission UAV id (1..n)
  int domain = 0;                 ///< DDS domain
  double startup_timeout = 30.0;  ///< s to get the scenario and discover every peer
  double world_lost_exit = 3.0;   ///< s after the world is lost before exiting
};

class AgentApp : public dds::NodeApp {
 public:
  /// Creates the DDS entities; throws if one cannot be created.
  explicit AgentApp(const AgentOptions& opt);
  /// Runs the mission; returns a process exit code (process.hpp).
  int run();

 private:
  AgentOptions opt_;
};

}  // namespace roundup::agent
