// One process roundup-launch spawned (world, mission UAV, target, discovery
// server): how it was started, how it ended, and the POSIX calls that start,
// reap and stop it.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace roundup::launch {

struct Child {
  std::string name;  // "world", "agent 3", "target 101"
  std::string log;   // its log file
  std::vector<std::string> argv;
  pid_t pid = -1;
  bool running = false;
  bool stopped_by_us = false;
  bool injected = false;  // killed or terminated by an injected fault: not a crash
  bool replaced = false;  // a later --restart runs in its place
  bool stopped = false;   // SIGSTOPped by --stop, not continued since
  int exit_code = -1;     // when it exited normally
  int signal = 0;         // when it was killed by a signal
  double cpu_s = 0;
  long max_rss_kb = 0;
  std::string sched;         // its scheduling policy, as the kernel reported it once the run had started
  double cpu_at_run_s = -1;  // its CPU time when the first status came (start-up done), -1 = unknown
  double cpu_at_end_s = -1;  // ... when the status said the mission ended (before the outputs are written)
};

/// CPU time of a running process so far, all its threads, -1 if it is gone.
double cpu_so_far_s(pid_t pid);
/// The name of a process's scheduling policy (--sched), "" if it is gone.
std::string sched_name(pid_t pid);

/// fork + exec of argv with stdout/stderr into `log`, in a process group of
/// its own; `batch`: under SCHED_BATCH.
pid_t spawn(const std::vector<std::string>& argv, const std::string& log, bool batch);
/// Start `c` from its argv and log (sets pid and running).
void start(Child& c, bool batch);
/// Reap `c` if it has exited (`block`: wait for it); returns true if it did.
bool reap(Child& c, bool block);
/// Stop every running child: SIGTERM, then SIGKILL after `grace_s`.
void stop_all(std::vector<Child>& children, double grace_s);

/// "exit code N" or "killed by signal NAME".
std::string describe_exit(const Child& c);
/// The last `lines` lines of a file, each indented by four spaces.
std::string tail(const std::string& path, int lines);

}  // namespace roundup::launch
