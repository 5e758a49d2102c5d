// roundup-echo, roundup-record and roundup-replay: observe a roundup run
// like any DDS system (docs/operations.md). The mains (echo_main.cpp, ...)
// only parse the command line; each run_* returns the process exit code and
// returns early when `stop` becomes true (SIGINT / SIGTERM).
#pragma once

#include <atomic>
#include <string>
#include <vector>

namespace roundup::tools {

/// Exit codes of the tools.
enum ToolExit : int {
  kToolOk = 0,
  kToolIncomplete = 1,  ///< --count not reached / nothing recorded or replayed
  kToolBadInput = 2,    ///< bad usage, unknown topic, unreadable recording
  kToolInternal = 5,
};

struct EchoOptions {
  int domain = 0;
  std::string topic;     ///< "state" or "roundup/state"; "" with --list / --hz = all
  bool list = false;     ///< participants, topics, types and QoS
  bool hz = false;       ///< rate and bandwidth per topic
  bool json = false;     ///< --list / --hz as JSON
  int id = -1;           ///< only samples of this uav_id
  long count = -1;       ///< stop after this many samples (-1 = no limit)
  double duration = -1;  ///< stop after this many seconds (-1: --list 2 s, else no limit)
  double window = 1.0;   ///< --hz reporting period, s
};
int run_echo(const EchoOptions& opt, const std::atomic<bool>& stop);

struct RecordOptions {
  int domain = 0;
  std::string dir;
  std::vector<std::string> topics;  ///< empty = every topic
  double duration = -1;             ///< s, -1 = until stopped
  bool until_finished = false;      ///< stop 1 s after the run's last clock (finished) or final status
};
int run_record(const RecordOptions& opt, const std::atomic<bool>& stop);

struct ReplayOptions {
  int domain = 0;
  std::string dir;
  double rate = 1.0;                ///< 2 = twice as fast; 0 = as fast as possible
  double delay = 1.0;               ///< s to wait for discovery before the first sample
  std::vector<std::string> topics;  ///< empty = every recorded topic
  std::string render;               ///< if set: write trajectories.csv/.svg of the recording there (no DDS)
};
int run_replay(const ReplayOptions& opt, const std::atomic<bool>& stop);

struct DiscoveryServerOptions {
  std::string ip = "127.0.0.1";
  int port = 11811;
  int server_id = 0;
};
int run_discovery_server(const DiscoveryServerOptions& opt, const std::atomic<bool>& stop);

/// "state" / "roundup/state" -> the topic names to use; throws
/// std::invalid_argument naming an unknown topic and listing the known ones.
std::vector<std::string> resolve_topics(const std::vector<std::string>& names);

}  // namespace roundup::tools
