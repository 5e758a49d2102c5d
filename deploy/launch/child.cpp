#include "child.hpp"

#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace roundup::launch {

namespace fs = std::filesystem;
using steady = std::chrono::steady_clock;

// The kernel's per-thread run time in /proc/PID/task/*/schedstat, ns.
double cpu_so_far_s(pid_t pid) {
  std::error_code ec;
  const fs::path tasks = fs::path("/proc") / std::to_string(pid) / "task";
  double ns = 0;
  bool any = false;
  for (const auto& t : fs::directory_iterator(tasks, ec)) {
    std::ifstream f(t.path() / "schedstat");
    double run_ns = 0;
    if (f >> run_ns) {
      ns += run_ns;
      any = true;
    }
  }
  return any ? ns * 1e-9 : -1.0;
}

std::string sched_name(pid_t pid) {
  switch (sched_getscheduler(pid)) {
    case SCHED_OTHER:
      return "normal";
    case SCHED_BATCH:
      return "batch";
    case SCHED_IDLE:
      return "idle";
    case -1:
      return "";
    default:
      return "realtime";
  }
}

// In a process group of its own so that Ctrl-C reaches only the launcher,
// which stops the children itself.
pid_t spawn(const std::vector<std::string>& argv, const std::string& log, bool batch) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    setpgid(0, 0);
    // If the launcher itself is killed, its children get SIGTERM too.
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
      close(fd);
    }
    // SCHED_BATCH (Linux, no privilege needed): a process woken by a
    // sample does not preempt the one running, which goes on to its next
    // wait; on 2 cores with 13 processes that halves the context switches
    // of a lockstep run and raises the tick rate (docs/benchmarks.md,
    // "Scheduling"). A failure only costs speed: said in the child's log
    // (write(2): only async-signal-safe calls between fork and exec).
    if (batch) {
      const struct sched_param sp {};
      if (sched_setscheduler(0, SCHED_BATCH, &sp) != 0) {
        static const char msg[] = "roundup-launch: cannot set SCHED_BATCH; running with the default policy\n";
        [[maybe_unused]] const ssize_t n = write(2, msg, sizeof msg - 1);
      }
    }
    execv(args[0], args.data());
    std::fprintf(stderr, "cannot execute %s: %s\n", args[0], std::strerror(errno));
    _exit(127);
  }
  return pid;
}

void start(Child& c, bool batch) {
  c.pid = spawn(c.argv, c.log, batch);
  c.running = c.pid > 0;
}

bool reap(Child& c, bool block) {
  if (!c.running) return false;
  int status = 0;
  struct rusage ru {};
  const pid_t r = wait4(c.pid, &status, block ? 0 : WNOHANG, &ru);
  if (r != c.pid) return false;
  c.running = false;
  if (WIFEXITED(status)) c.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) c.signal = WTERMSIG(status);
  c.cpu_s = static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
            1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
  c.max_rss_kb = ru.ru_maxrss;
  return true;
}

void stop_all(std::vector<Child>& children, double grace_s) {
  for (auto& c : children)
    if (c.running) {
      kill(c.pid, SIGTERM);
      if (c.stopped) kill(c.pid, SIGCONT);  // --stop without --cont: it acts on SIGTERM once continued
      c.stopped = false;
      c.stopped_by_us = true;
    }
  const auto until = steady::now() + std::chrono::duration<double>(grace_s);
  while (steady::now() < until) {
    bool any = false;
    for (auto& c : children) {
      reap(c, false);
      any = any || c.running;
    }
    if (!any) return;
    usleep(20000);
  }
  for (auto& c : children)
    if (c.running) {
      kill(c.pid, SIGKILL);
      reap(c, true);
    }
}

std::string describe_exit(const Child& c) {
  if (c.signal) return std::string("killed by signal ") + strsignal(c.signal);
  return "exit code " + std::to_string(c.exit_code);
}

std::string tail(const std::string& path, int lines) {
  std::ifstream in(path);
  std::vector<std::string> all;
  for (std::string l; std::getline(in, l);) all.push_back(l);
  std::string out;
  for (std::size_t i = all.size() > static_cast<std::size_t>(lines) ? all.size() - lines : 0; i < all.size(); ++i)
    out += "    " + all[i] + "\n";
  return out;
}

}  // namespace roundup::launch
