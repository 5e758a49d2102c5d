#include "launcher.hpp"

#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iomanip>
#include <iterator>
#include <sstream>

#include <nlohmann/json.hpp>

#include "roundup.h"
#include "roundup/common/dds_convert.hpp"
#include "roundup/common/dds_node.hpp"
#include "roundup/common/process.hpp"
#include "roundup/common/scenario.hpp"
#include "roundup/common/validate.hpp"
#include "roundup/world/world.hpp"
#include "fault_log.hpp"

namespace roundup::launch {

namespace fs = std::filesystem;
using steady = std::chrono::steady_clock;

namespace {

std::atomic<bool> g_stop{false};

struct Child {
  std::string name;   // "world", "agent 3", "target 101"
  std::string log;    // its log file
  std::vector<std::string> argv;
  pid_t pid = -1;
  bool running = false;
  bool stopped_by_us = false;
  bool injected = false;  // killed or terminated by an injected fault: not a crash
  bool replaced = false;  // a later --restart runs in its place
  bool stopped = false;   // SIGSTOPped by --stop, not continued since
  int exit_code = -1; // when it exited normally
  int signal = 0;     // when it was killed by a signal
  double cpu_s = 0;
  long max_rss_kb = 0;
  std::string sched;  // its scheduling policy, as the kernel reported it once the run had started
  double cpu_at_run_s = -1;  // its CPU time when the first status came (start-up done), -1 = unknown
  double cpu_at_end_s = -1;  // ... when the status said the mission ended (before the outputs are written)
};

// CPU time of a running process so far, all its threads (the kernel's
// per-thread run time in /proc/PID/task/*/schedstat, ns), -1 if it is gone.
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

// The name of a process's scheduling policy (--sched), "" if it is gone.
std::string sched_name(pid_t pid) {
  switch (sched_getscheduler(pid)) {
    case SCHED_OTHER: return "normal";
    case SCHED_BATCH: return "batch";
    case SCHED_IDLE: return "idle";
    case -1: return "";
    default: return "realtime";
  }
}

std::string self_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : exe.parent_path().string();
}

// fork + exec with stdout/stderr into `log`, in a process group of its own
// so that Ctrl-C reaches only the launcher, which stops the children itself.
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

// Reap `c` if it has exited; returns true if it did.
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

// Stop every running child: SIGTERM, then SIGKILL after `grace_s`.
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

bool lock_held(const fs::path& lock_file) {
  const int fd = open(lock_file.c_str(), O_RDWR);
  if (fd < 0) return false;
  const bool held = flock(fd, LOCK_EX | LOCK_NB) != 0;
  if (!held) flock(fd, LOCK_UN);
  close(fd);
  return held;
}

}  // namespace

int clean_shm(int domain, bool segments) {
  // Fast DDS's shared-memory ports of a domain are named after its RTPS
  // ports, 7400 + 250 * domain + offset. A port file whose lock file is
  // missing or unlocked belongs to no live process: a process of this run
  // was killed before it could remove it. Segments (fastrtps_<hex>) carry
  // their own lock file; `fastdds shm clean` removes the unlocked ones.
  const long lo = 7400 + 250L * domain, hi = lo + 250;
  int removed = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/dev/shm", ec)) {
    const std::string name = e.path().filename().string();
    const std::string prefix = "fastrtps_port";
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string digits = name.substr(prefix.size());
    if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos) continue;
    const long port = std::stol(digits);
    if (port < lo || port >= hi) continue;
    const fs::path base = e.path();
    if (lock_held(base.string() + "_el") || lock_held(base.string() + "_sl")) continue;
    for (const std::string& f : {base.string(), base.string() + "_el", base.string() + "_sl",
                                 std::string("/dev/shm/sem.") + name + "_mutex"})
      if (fs::remove(f, ec)) ++removed;
  }
  if (segments && std::system("command -v fastdds >/dev/null 2>&1") == 0 &&
      std::system("fastdds shm clean >/dev/null 2>&1") != 0) {
    // a failed clean leaves only unlocked segments behind; the next run retries
  }
  return removed;
}

void request_stop() { g_stop.store(true); }

bool parse_server_address(const std::string& s, int domain, std::string& ip, int& port) {
  const auto colon = s.rfind(':');
  ip = s.substr(0, colon);
  port = 11811 + domain;
  if (colon != std::string::npos) {
    const std::string p = s.substr(colon + 1);
    if (p.empty() || p.find_first_not_of("0123456789") != std::string::npos || p.size() > 5) return false;
    port = std::stoi(p);
    if (port < 1 || port > 65535) return false;
  }
  if (ip.empty() || ip.find_first_not_of("0123456789.") != std::string::npos) return false;
  int dots = 0;
  for (char c : ip) dots += c == '.';
  return dots == 3;
}


int launch(const LaunchOptions& opt) {
  // 1. The scenario, validated before anything is spawned.
  std::vector<std::string> overrides = opt.overrides;
  if (opt.seed) overrides.push_back("seed=" + std::to_string(*opt.seed));
  if (opt.method) overrides.push_back("method=" + *opt.method);
  if (opt.clock) overrides.push_back("clock=" + *opt.clock);
  Params p;
  try {
    p = load_scenario(opt.scenario, overrides);
  } catch (const ScenarioError& e) {
    std::cerr << "roundup-launch: error: " << e.what() << "\n";
    return kLaunchBadInput;
  }
  // The starts must fit (the world would fail the same way after the spawn).
  try {
    world::World placement(p);
  } catch (const std::exception& e) {
    std::cerr << "roundup-launch: error: " << opt.scenario << ": " << e.what() << "\n";
    return kLaunchBadInput;
  }
  std::vector<Fault> faults = opt.faults;
  try {
    const auto chaos = chaos_faults(opt.chaos, opt.chaos_seed, p, opt.chaos_from, opt.chaos_to);
    faults.insert(faults.end(), chaos.begin(), chaos.end());
    faults = check_faults(faults, p);
  } catch (const std::invalid_argument& e) {
    std::cerr << "roundup-launch: error: " << e.what() << "\n";
    return kLaunchBadInput;
  }
  if (opt.plan_only) {
    std::cout << "fault plan (" << faults.size() << "):\n";
    for (const auto& f : faults)
      std::cout << "  " << to_string(f.kind) << " " << process_name(f) << " @ " << f.at_s << " s"
                << (f.chaos ? " (chaos)" : "") << "\n";
    return kLaunchSuccess;
  }
  const std::string out_dir = opt.out_dir.empty()
                                  ? "runs/" + p.name + "-seed" + std::to_string(p.seed) + "-" + to_string(p.method)
                                  : opt.out_dir;
  std::error_code ec;
  fs::create_directories(fs::path(out_dir) / "logs", ec);
  if (ec) {
    std::cerr << "roundup-launch: error: cannot create output folder '" << out_dir << "': " << ec.message() << "\n";
    return kLaunchBadInput;
  }
  const std::string resolved = (fs::path(out_dir) / "scenario.yaml").string();
  {
    std::ofstream f(resolved);
    f << "# The scenario of this run with every parameter resolved (roundup-launch).\n" << to_yaml(p);
  }
  fs::remove(fs::path(out_dir) / "summary.json", ec);

  std::string ds_ip;
  int ds_port = 0;
  if (!opt.discovery_server.empty() && !parse_server_address(opt.discovery_server, opt.domain, ds_ip, ds_port)) {
    std::cerr << "roundup-launch: error: --discovery-server '" << opt.discovery_server
              << "' is not IPv4[:PORT] (e.g. 127.0.0.1:11811)\n";
    return kLaunchBadInput;
  }
  try {  // a bad --profile / FASTRTPS_DEFAULT_PROFILES_FILE is bad input: nothing is spawned
    dds::NodeOptions probe;
    probe.name = dds::participant_name("launch");
    dds::participant_qos(probe);
  } catch (const std::invalid_argument& e) {
    std::cerr << "roundup-launch: error: " << e.what() << "\n";
    return kLaunchBadInput;
  }
  const std::string bin = opt.bin_dir.empty() ? self_dir() : opt.bin_dir;
  for (const char* b : {"roundup-world", "roundup-agent", "roundup-target"})
    if (access((fs::path(bin) / b).c_str(), X_OK) != 0) {
      std::cerr << "roundup-launch: error: " << (fs::path(bin) / b).string() << " not found or not executable\n";
      return kLaunchCrashed;
    }

  // 1a. Shared-memory files of this domain left by an earlier run whose
  // launcher was killed (kill -9 gives it no chance to clean up at its end;
  // its children exit, but Fast DDS 2.9.1 leaves their port files, which
  // `fastdds shm clean` does not remove). Only port files no live process
  // holds; the data segments wait for the clean-up at the end (a few hundred
  // ms of `fastdds shm clean`).
  if (const int n = clean_shm(opt.domain, false); n > 0)
    std::cerr << "roundup-launch: removed " << n << " shared-memory files of DDS domain " << opt.domain
              << " left by an earlier run that was killed\n";

  // 1b. The discovery server, when asked for: started first, and every
  // process (this one included) becomes its client through
  // ROS_DISCOVERY_SERVER, which Fast DDS reads when a participant with
  // SIMPLE discovery is created (the server id 0 is the first entry).
  Child server;
  server.name = "discovery server";
  if (!ds_ip.empty()) {
    // Our own server: fast-discovery-server of Fast DDS 2.9.1 crashes on
    // the roundup types (deploy/tools/discovery_server.cpp says why).
    const std::string exe = (fs::path(bin) / "roundup-discovery-server").string();
    if (access(exe.c_str(), X_OK) != 0) {
      std::cerr << "roundup-launch: error: " << exe << " not found or not executable\n";
      return kLaunchCrashed;
    }
    server.log = (fs::path(out_dir) / "logs" / "discovery-server.log").string();
    server.pid = spawn({exe, "--ip", ds_ip, "--port", std::to_string(ds_port)}, server.log, opt.sched == "batch");
    server.running = server.pid > 0;
    const std::string uri = ds_ip + ":" + std::to_string(ds_port);
    setenv("ROS_DISCOVERY_SERVER", uri.c_str(), 1);
    std::cerr << "roundup-launch: discovery server " << uri << " (pid " << server.pid << ")\n";
    usleep(200000);
    if (reap(server, false)) {
      std::cerr << "roundup-launch: error: the discovery server " << describe_exit(server) << "; its log "
                << server.log << " ends with:\n"
                << tail(server.log, 5);
      return kLaunchCrashed;
    }
  }
  const auto stop_server = [&] {
    if (server.running && reap(server, false))
      std::cerr << "roundup-launch: the discovery server had stopped during the run (" << describe_exit(server)
                << "); its log " << server.log << " ends with:\n"
                << tail(server.log, 5);
    std::vector<Child> s{server};
    stop_all(s, 2.0);
    server = s.front();
  };


  // The transport of every process of the run (dds_node.cpp reads it).
  if (opt.transport == "udp")
    setenv("ROUNDUP_DDS_TRANSPORT", "udp", 1);
  else
    unsetenv("ROUNDUP_DDS_TRANSPORT");

  // 2. The launcher's own participant: it reads the status for progress and,
  // when faults are planned, the clock (to inject them at their sim time,
  // and to see when the world declares a UAV lost) and the claims (to see
  // when the allocation agrees again).
  dds::NodeOptions no;
  no.domain = opt.domain;
  no.name = dds::participant_name("launch");
  std::unique_ptr<dds::Node> node;
  dds::fdds::DataReader* status_r = nullptr;
  dds::fdds::DataReader* clock_r = nullptr;
  dds::fdds::DataReader* claim_r = nullptr;
  try {
    node = std::make_unique<dds::Node>(no);
    status_r = node->reader(dds::TopicKind::Status);
    if (!faults.empty()) {
      clock_r = node->reader(dds::TopicKind::Clock);
      claim_r = node->reader(dds::TopicKind::Claim);
      node->set_wakeup(claim_r, false);
    }
  } catch (const std::exception& e) {
    std::cerr << "roundup-launch: error: " << e.what() << "\n";
    stop_server();
    return kLaunchCrashed;
  }

  // 3. Spawn: world first, then the mission UAVs, then the targets.
  std::vector<Child> children;
  const std::string dom = std::to_string(opt.domain);
  const std::string timeout = std::to_string(opt.startup_timeout);
  const auto start_child = [&](Child& c) {
    c.pid = spawn(c.argv, c.log, opt.sched == "batch");
    c.running = c.pid > 0;
  };
  const auto add = [&](const std::string& name, const std::string& file, std::vector<std::string> argv) {
    Child c;
    c.name = name;
    c.log = (fs::path(out_dir) / "logs" / (file + ".log")).string();
    c.argv = std::move(argv);
    start_child(c);
    children.push_back(c);
  };
  const auto t_launch = steady::now();
  add("world", "world",
      {(fs::path(bin) / "roundup-world").string(), resolved, "--domain", dom, "--out", out_dir,
       "--startup-timeout", timeout});
  for (int i = 0; i < p.uav.count; ++i)
    add("agent " + std::to_string(mission_id(i)), "agent-" + std::to_string(mission_id(i)),
        {(fs::path(bin) / "roundup-agent").string(), "--id", std::to_string(mission_id(i)), "--domain", dom,
         "--startup-timeout", timeout});
  for (int j = 0; j < p.target.count; ++j)
    add("target " + std::to_string(target_id(j)), "target-" + std::to_string(target_id(j)),
        {(fs::path(bin) / "roundup-target").string(), "--id", std::to_string(target_id(j)), "--domain", dom,
         "--startup-timeout", timeout});

  std::cerr << "roundup-launch: scenario '" << p.name << "' seed " << p.seed << ", method " << to_string(p.method)
            << ", " << to_string(p.clock) << " clock, DDS domain " << opt.domain << "\n"
            << "  processes:";
  for (const auto& c : children) std::cerr << " " << c.name << "=" << c.pid;
  std::cerr << "\n  output: " << out_dir << "\n";
  if (!faults.empty()) {
    std::cerr << "  faults:";
    for (const auto& f : faults)
      std::cerr << " " << to_string(f.kind) << " " << process_name(f) << " @ " << f.at_s << " s"
                << (f.chaos ? " (chaos)" : "");
    std::cerr << "\n";
  }

  // 4. Supervise until the world exits (or Ctrl-C), injecting the faults.
  const bool tty = isatty(2);
  double first_status_s = -1;
  int64_t first_status_tick = -1, end_status_tick = -1;
  Status last;
  bool have_status = false;
  bool crashed = false;
  auto last_print = steady::now();
  std::vector<msg::Status> in;
  std::vector<msg::Clock> clock_in;
  std::vector<msg::Claim> claim_in;
  const std::size_t world_i = 0;  // children[0]; an index, since restarts append
  FaultLog flog(p);
  std::size_t next_fault = 0;
  int64_t tick_seen = -1;
  const auto find_child = [&](const std::string& name) -> Child* {
    for (auto it = children.rbegin(); it != children.rend(); ++it)
      if (it->name == name && !it->replaced) return &*it;
    return nullptr;
  };
  const auto inject = [&](const Fault& f) {
    FaultRecord rec;
    rec.fault = f;
    rec.tick = tick_seen;
    rec.wall = steady::now();
    Child* c = find_child(process_name(f));
    if (f.kind == Fault::Restart) {
      if (c) {
        c->replaced = true;
        Child n;
        n.name = c->name;
        n.argv = c->argv;
        const std::string base = fs::path(c->log).stem().string();
        const std::string stem = base.substr(0, base.find(".restart"));
        n.log = (fs::path(out_dir) / "logs" / (stem + ".restart" + std::to_string(flog.restarts(n.name) + 1) + ".log"))
                    .string();
        start_child(n);
        rec.pid = n.pid;
        children.push_back(n);
      }
    } else if (c && c->running && (f.kind == Fault::Stop || f.kind == Fault::Cont)) {
      // Not `injected`: a stopped process that is continued ends as any other.
      kill(c->pid, f.kind == Fault::Stop ? SIGSTOP : SIGCONT);
      c->stopped = f.kind == Fault::Stop;
      rec.pid = c->pid;
    } else if (c && c->running) {
      kill(c->pid, f.kind == Fault::Kill ? SIGKILL : SIGTERM);
      c->injected = true;
      rec.pid = c->pid;
    }
    std::cerr << (tty ? "\n" : "") << "roundup-launch: fault: " << to_string(f.kind) << " " << process_name(f)
              << " (pid " << rec.pid << ") at t = " << std::fixed << std::setprecision(1)
              << static_cast<double>(std::max<int64_t>(tick_seen, 0)) * p.time.dt << " s (tick " << tick_seen
              << ")" << std::defaultfloat << "\n";
    flog.injected(rec);
  };
  while (children[world_i].running) {
    if (g_stop.load()) {
      std::cerr << "\nroundup-launch: interrupted, stopping every process\n";
      // The world first, so that it can still write the outputs.
      Child& world = children[world_i];
      kill(world.pid, SIGTERM);
      world.stopped_by_us = true;
      const auto until = steady::now() + std::chrono::seconds(5);
      while (world.running && steady::now() < until) {
        reap(world, false);
        usleep(20000);
      }
      break;
    }
    node->wait(std::chrono::milliseconds(100));
    in.clear();
    dds::take_all(status_r, in);
    if (!in.empty()) {
      last = dds::from_msg(in.back());
      have_status = true;
      if (first_status_s < 0) {
        first_status_s = std::chrono::duration<double>(steady::now() - t_launch).count();
        first_status_tick = last.tick;
        for (auto& c : children)
          if (c.running) {
            c.sched = sched_name(c.pid);
            c.cpu_at_run_s = cpu_so_far_s(c.pid);
          }
      }
      if (end_status_tick < 0 && (last.state == MissionState::Succeeded || last.state == MissionState::Failed)) {
        end_status_tick = last.tick;
        for (auto& c : children)
          if (c.running) c.cpu_at_end_s = cpu_so_far_s(c.pid);
      }
    }
    if (clock_r) {
      clock_in.clear();
      claim_in.clear();
      dds::take_all(clock_r, clock_in);
      dds::take_all(claim_r, claim_in);
      const auto now = steady::now();
      for (const auto& c : clock_in) {
        if (c.finished()) continue;
        tick_seen = std::max<int64_t>(tick_seen, c.tick());
        flog.clock(c.tick(), std::vector<int>(c.live_ids().begin(), c.live_ids().end()), now);
      }
      for (const auto& c : claim_in) flog.claim(c.uav_id(), c.tick(), c.allocation_digest(), c.target_id());
      // A fault at T is injected once the clock has passed T.
      while (next_fault < faults.size() && tick_seen >= 0 &&
             static_cast<double>(tick_seen) * p.time.dt >= faults[next_fault].at_s - 1e-9)
        inject(faults[next_fault++]);
    }
    for (std::size_t i = 0; i < children.size(); ++i) {
      Child& c = children[i];
      if (reap(c, false)) {
        flog.exited(c.name, c.pid, steady::now());
        // A killed process's port files, so that a restart (which may get
        // the same participant id and port) does not open a dead port.
        if (c.injected && c.signal == SIGKILL) clean_shm(opt.domain, false);
        if (i != world_i && !c.stopped_by_us && !c.injected && (c.signal || c.exit_code != 0)) {
          crashed = true;
          std::cerr << (tty ? "\n" : "") << "roundup-launch: " << c.name << " (pid " << c.pid << ") "
                    << describe_exit(c) << " during the run; its log " << c.log << " ends with:\n"
                    << tail(c.log, 5);
        }
      }
    }
    if (!opt.quiet && have_status &&
        (tty || std::chrono::duration<double>(steady::now() - last_print).count() >= 2.0)) {
      int captured = 0;
      for (const auto& t : last.targets) captured += (t.captured || t.landed) ? 1 : 0;
      char line[160];
      std::snprintf(line, sizeof line, "  t = %5.1f s / %.0f s   targets captured %d/%zu", last.tick * p.time.dt,
                    p.time.t_max, captured, last.targets.size());
      std::cerr << (tty ? "\r" : "") << line << (tty ? "" : "\n") << std::flush;
      last_print = steady::now();
    }
  }
  if (tty && !opt.quiet) std::cerr << "\n";
  if (children[world_i].running) stop_all(children, 2.0);  // interrupted and the world did not stop in time
  Child& world = children[world_i];
  const bool world_injected = world.injected;
  const auto t_world_end = steady::now();
  // Agents and targets exit by themselves when the world ends the run; when
  // the world died, once they noticed (lease) and waited --world-lost-exit.
  const auto until = steady::now() + std::chrono::duration<double>(world_injected ? opt.world_lost_wait : 3.0);
  for (bool any = true; any && steady::now() < until;) {
    any = false;
    for (auto& c : children) {
      if (reap(c, false)) flog.exited(c.name, c.pid, steady::now());
      any = any || c.running;
    }
    if (any) usleep(20000);
  }
  if (world_injected) {
    std::cerr << "roundup-launch: the world was " << (world.signal == SIGKILL ? "killed" : "terminated")
              << " by an injected fault; the other processes:\n";
    for (auto& c : children) {
      if (&c == &world || c.replaced || c.injected) continue;
      if (c.running)
        std::cerr << "  " << c.name << " still running after " << opt.world_lost_wait << " s: stopping it\n";
      else
        std::cerr << "  " << c.name << " exited by itself, " << describe_exit(c) << ", "
                  << std::fixed << std::setprecision(1) << flog.exit_after(c.name, c.pid, t_world_end)
                  << std::defaultfloat << " s after the world\n";
    }
  }
  stop_all(children, 2.0);
  node.reset();
  stop_server();
  if (const int n = clean_shm(opt.domain); n > 0)
    std::cerr << "roundup-launch: removed " << n << " shared-memory files left by killed processes\n";

  // 5. Outcome.
  for (auto& c : children)
    if (&c != &world && !c.stopped_by_us && !c.injected && (c.signal || c.exit_code != 0) && !crashed &&
        !(world_injected && c.exit_code == kExitPeerLost)) {
      crashed = true;
      std::cerr << "roundup-launch: " << c.name << " " << describe_exit(c) << "; see " << c.log << "\n"
                << tail(c.log, 5);
    }
  int code = kLaunchFailed;
  if (world_injected) {
    code = kLaunchFailed;  // no outcome: the mission did not succeed
  } else if (world.signal || (world.exit_code != 0 && world.exit_code != 1)) {
    std::cerr << "roundup-launch: the world " << describe_exit(world) << "; its log " << world.log
              << " ends with:\n"
              << tail(world.log, 8);
    code = world.exit_code == 2 ? kLaunchBadInput : kLaunchCrashed;
  } else {
    code = world.exit_code == 0 ? kLaunchSuccess : kLaunchFailed;
  }
  if (g_stop.load() && code == kLaunchSuccess) code = kLaunchFailed;
  if (crashed && code != kLaunchBadInput) code = kLaunchCrashed;

  if (!faults.empty()) {
    std::vector<ChildExit> exits;
    for (const auto& c : children)
      exits.push_back(ChildExit{c.name, c.pid, c.running, c.exit_code, c.signal, c.injected, c.replaced});
    flog.write(out_dir, faults, exits, world_injected, next_fault);
  }

  const fs::path summary_path = fs::path(out_dir) / "summary.json";
  nlohmann::json summary;
  if (std::ifstream f(summary_path); f) {
    try {
      f >> summary;
    } catch (const std::exception& e) {
      std::cerr << "roundup-launch: cannot read " << summary_path.string() << ": " << e.what() << "\n";
    }
  }
  // The agents' and targets' rejections (the world's are in summary.json
  // already): from the last marker line of each log.
  if (summary.is_object()) {
    nlohmann::json by_process = nlohmann::json::object();
    for (const auto& c : children) {
      if (&c == &world) continue;
      std::ifstream log(c.log);
      std::string line, marked;
      while (std::getline(log, line))
        if (const auto at = line.find(kRejectedSamplesMarker); at != std::string::npos)
          marked = line.substr(at + std::strlen(kRejectedSamplesMarker));
      if (marked.empty()) continue;
      const auto j = nlohmann::json::parse(marked, nullptr, false);
      if (!j.is_discarded()) by_process[c.name] = j;
    }
    if (!by_process.empty()) {
      summary["rejected_samples_by_process"] = by_process;
      std::ofstream f(summary_path, std::ios::trunc);
      f << summary.dump(2) << "\n";
    }
  }
  if (!summary.is_null()) {
    const auto num = [&](const char* k) -> std::string {
      if (!summary.contains(k) || summary[k].is_null()) return "-";
      std::ostringstream s;
      s.precision(3);
      s << std::fixed << summary[k].get<double>();
      return s.str();
    };
    std::cout << "mission " << (summary.value("success", false) ? "SUCCEEDED" : "FAILED");
    if (summary.contains("outcome")) std::cout << " (" << summary["outcome"].get<std::string>() << ")";
    if (summary.contains("fault_summary")) {
      const auto& fsum = summary["fault_summary"];
      std::cout << "\n  faults: " << fsum.value("injected", 0) << " injected, UAVs lost "
                << fsum.value("uavs_lost", 0);
      if (const int back = fsum.value("uavs_rejoined", 0); back > 0)
        std::cout << " (" << back << " of them rejoined)";
      std::cout << ", max detection " << fsum["max_detection_wall_s"].dump()
                << " s wall / " << fsum["max_detection_latency_s"].dump() << " s sim, re-agreed within "
                << fsum["max_realloc_ticks"].dump() << " ticks";
      const int planned = fsum.value("planned", 0), injected = fsum.value("injected", 0);
      if (injected < planned)
        std::cout << "\n  note: " << planned - injected << " of the " << planned
                  << " planned faults were not injected: the run ended before their time";
    }
    std::cout << "\n  time to roundup: " << num("time_to_roundup") << " s"
              << "   simulated: " << num("sim_time") << " s in " << num("wall_time_s") << " s wall ("
              << num("ticks_per_second") << " ticks/s)\n";
    if (summary.contains("collisions")) std::cout << "  collisions: " << summary["collisions"].dump() << "\n";
    if (summary.contains("min_clearance")) std::cout << "  min clearance (m): " << summary["min_clearance"].dump() << "\n";
    if (summary.contains("capture_time")) std::cout << "  capture time per target (s): " << summary["capture_time"].dump() << "\n";
    std::cout << "  outputs: " << out_dir << "/{summary.json,trajectories.csv,events.ndjson,trajectories.svg,snapshots.svg}\n";
  } else {
    std::cout << "mission FAILED: no summary was written (see " << world.log << ")\n";
  }

  if (opt.bench) {
    nlohmann::json bench;
    bench["scenario"] = p.name;
    bench["ticks_per_second"] = summary.value("ticks_per_second", 0.0);
    bench["discovery_s"] = summary.value("discovery_s", -1.0);
    bench["launch_to_first_status_s"] = first_status_s;
    bench["sched"] = opt.sched;
    bench["transport"] = opt.transport;
    std::cout << "\nbenchmark (" << p.uav.count << " mission UAVs vs " << p.target.count << " targets, "
              << to_string(p.clock) << ", scheduling " << opt.sched << ", transport " << opt.transport << ")\n";
    std::printf("  lockstep ticks per second: %.0f\n", bench["ticks_per_second"].get<double>());
    std::printf("  discovery (world start -> every process ready): %.3f s\n", bench["discovery_s"].get<double>());
    std::printf("  launch -> first status: %.3f s\n", first_status_s);
    // CPU per tick of the run itself (start-up left out): for the same
    // scenario it is the same work on any machine, so a figure well above
    // the usual one says the host was contended (docs/benchmarks.md).
    // From the first status to the last (the outputs the world writes after
    // the run are not in it).
    double run_cpu = 0;
    bool cpu_known = first_status_tick >= 0 && end_status_tick > first_status_tick;
    for (const auto& c : children) {
      if (c.replaced || c.injected) continue;
      if (c.cpu_at_run_s < 0 || c.cpu_at_end_s < 0) cpu_known = false;
      else run_cpu += c.cpu_at_end_s - c.cpu_at_run_s;
    }
    const int64_t run_ticks = end_status_tick - first_status_tick;
    if (cpu_known && run_ticks > 0) {
      bench["cpu_ms_per_tick"] = 1000.0 * run_cpu / static_cast<double>(run_ticks);
      bench["cpu_ticks"] = {first_status_tick, end_status_tick};
      std::printf("  CPU per tick while running, all processes: %.2f ms (ticks %lld-%lld)\n",
                  bench["cpu_ms_per_tick"].get<double>(), static_cast<long long>(first_status_tick),
                  static_cast<long long>(first_status_tick + run_ticks));
    }
    std::printf("  %-12s %10s %14s\n", "process", "CPU (s)", "peak RSS (MB)");
    double max_rss = 0;
    for (const auto& c : children) {
      std::printf("  %-12s %10.3f %14.1f\n", c.name.c_str(), c.cpu_s, c.max_rss_kb / 1024.0);
      bench["processes"].push_back(
          {{"name", c.name}, {"cpu_s", c.cpu_s}, {"max_rss_mb", c.max_rss_kb / 1024.0}, {"sched", c.sched}});
      max_rss = std::max(max_rss, c.max_rss_kb / 1024.0);
    }
    bench["max_rss_mb"] = max_rss;
    std::ofstream(fs::path(out_dir) / "bench.json") << bench.dump(2) << "\n";
  }
  return code;
}

}  // namespace roundup::launch
