// roundup-launch's pure parts (deploy/launch): the plan from the options
// (overrides, output folder, command lines, discovery server address), the
// exit code from how the children ended, the summary text and the bench
// record. Nothing is spawned.
#include <gtest/gtest.h>

#include <csignal>
#include <sstream>

#include "launch_plan.hpp"
#include "outcome.hpp"
#include "roundup/dds/process.hpp"
#include "run_summary.hpp"

namespace roundup::launch {
namespace {

using nlohmann::json;

Child ended(const std::string& name, int exit_code, int signal = 0) {
  Child c;
  c.name = name;
  c.log = "/nonexistent/" + name + ".log";
  c.exit_code = exit_code;
  c.signal = signal;
  return c;
}

TEST(LaunchPlan, OverridesInOrder) {
  LaunchOptions opt;
  opt.overrides = {"uav.count=3"};
  EXPECT_EQ(scenario_overrides(opt), std::vector<std::string>{"uav.count=3"});
  opt.seed = 7;
  opt.method = "greedy";
  opt.clock = "realtime";
  EXPECT_EQ(scenario_overrides(opt),
            (std::vector<std::string>{"uav.count=3", "seed=7", "method=greedy", "clock=realtime"}));
}

TEST(LaunchPlan, OutputFolder) {
  LaunchOptions opt;
  Params p;
  p.name = "smoke";
  p.seed = 4;
  EXPECT_EQ(output_folder(opt, p), "runs/smoke-seed4-" + std::string(to_string(p.method)));
  opt.out_dir = "elsewhere";
  EXPECT_EQ(output_folder(opt, p), "elsewhere");
}

TEST(LaunchPlan, ChildCommandLines) {
  LaunchOptions opt;
  opt.domain = 7;
  opt.startup_timeout = 12.5;
  RunPlan plan;
  plan.p.uav.count = 2;
  plan.p.target.count = 1;
  plan.out_dir = "out";
  plan.resolved = "out/scenario.yaml";
  plan.bin = "/b";
  plan.scale = scale_settings(4, opt.startup_timeout, opt.world_lost_wait);
  const auto children = child_commands(opt, plan);
  ASSERT_EQ(children.size(), 4u);
  EXPECT_EQ(children[0].name, "world");
  EXPECT_EQ(children[0].log, "out/logs/world.log");
  EXPECT_EQ(children[0].argv, (std::vector<std::string>{"/b/roundup-world", "out/scenario.yaml", "--domain", "7",
                                                        "--out", "out", "--startup-timeout", "12.500000"}));
  EXPECT_EQ(children[1].name, "agent 1");
  EXPECT_EQ(children[2].log, "out/logs/agent-2.log");
  EXPECT_EQ(children[2].argv, (std::vector<std::string>{"/b/roundup-agent", "--id", "2", "--domain", "7",
                                                        "--startup-timeout", "12.500000"}));
  EXPECT_EQ(children[3].name, "target " + std::to_string(target_id(0)));
  EXPECT_EQ(children[3].argv[0], "/b/roundup-target");
  for (const auto& c : children) EXPECT_FALSE(c.running);
}

// The lease and the timeouts grow with the processes on the host: the
// defaults up to 25 (lease) and 15 (start-up), then 0.06 s of lease and 2 s
// of start-up per process;
// a start-up timeout given is kept; the world-lost wait outlasts the lease.
// Shared memory up to 100 processes, UDP beyond, unless --transport says.
TEST(LaunchPlan, TransportIsUdpBeyondAHundredProcessesUnlessGiven) {
  EXPECT_EQ(transport_for(13, ""), "shm");
  EXPECT_EQ(transport_for(100, ""), "shm");
  EXPECT_EQ(transport_for(101, ""), "udp");
  EXPECT_EQ(transport_for(131, "shm"), "shm");
  EXPECT_EQ(transport_for(13, "udp"), "udp");
}

TEST(LaunchPlan, LeaseAndTimeoutsScaleWithTheProcesses) {
  const ScaleSettings small = scale_settings(13, 0, 10);
  EXPECT_DOUBLE_EQ(small.lease_s, 1.5);
  EXPECT_DOUBLE_EQ(small.startup_timeout_s, 30.0);
  EXPECT_DOUBLE_EQ(small.world_lost_wait_s, 10.0);
  EXPECT_DOUBLE_EQ(scale_settings(25, 0, 10).lease_s, 1.5);
  const ScaleSettings big = scale_settings(131, 0, 10);
  EXPECT_NEAR(big.lease_s, 7.86, 1e-9);
  EXPECT_DOUBLE_EQ(big.startup_timeout_s, 262.0);
  EXPECT_NEAR(big.world_lost_wait_s, 12.86, 1e-9);
  EXPECT_DOUBLE_EQ(scale_settings(131, 20, 30).startup_timeout_s, 20.0);
  EXPECT_DOUBLE_EQ(scale_settings(131, 20, 30).world_lost_wait_s, 30.0);
  const ScaleSettings user = scale_settings(131, 0, 10, 9.0);  // ROUNDUP_DDS_LEASE_S=9
  EXPECT_DOUBLE_EQ(user.lease_s, 9.0);
  EXPECT_DOUBLE_EQ(user.world_lost_wait_s, 14.0);
}

TEST(LaunchPlan, DiscoveryServerAddress) {
  std::string ip;
  int port = 0;
  EXPECT_TRUE(parse_server_address("127.0.0.1", 3, ip, port));
  EXPECT_EQ(ip, "127.0.0.1");
  EXPECT_EQ(port, 11814);
  EXPECT_TRUE(parse_server_address("10.0.0.2:4000", 3, ip, port));
  EXPECT_EQ(ip, "10.0.0.2");
  EXPECT_EQ(port, 4000);
  for (const char* bad : {"", "localhost", "1.2.3", "1.2.3.4:", "1.2.3.4:0", "1.2.3.4:70000", "1.2.3.4:x"})
    EXPECT_FALSE(parse_server_address(bad, 0, ip, port)) << bad;
}

TEST(LaunchPlan, LoadRunChecksScenarioAndFaults) {
  LaunchOptions opt;
  opt.scenario = std::string(ROUNDUP_SCENARIO_DIR) + "/smoke.yaml";
  opt.seed = 5;
  opt.faults = {parse_fault(Fault::Kill, "agent:1@3"), parse_fault(Fault::Term, "agent:2@1")};
  RunPlan plan;
  EXPECT_FALSE(load_run(opt, plan).has_value());
  EXPECT_EQ(plan.p.seed, 5u);
  ASSERT_EQ(plan.faults.size(), 2u);
  EXPECT_EQ(plan.faults[0].id, 2);  // by time
  std::ostringstream out;
  print_fault_plan(out, plan.faults);
  EXPECT_EQ(out.str(), "fault plan (2):\n  term agent 2 @ 1 s\n  kill agent 1 @ 3 s\n");

  opt.faults = {parse_fault(Fault::Kill, "agent:99@3")};
  EXPECT_EQ(load_run(opt, plan), std::optional<int>(kLaunchBadInput));
  opt.faults.clear();
  opt.overrides = {"no.such.key=1"};
  EXPECT_EQ(load_run(opt, plan), std::optional<int>(kLaunchBadInput));
  opt.overrides.clear();
  opt.scenario = "/nonexistent.yaml";
  EXPECT_EQ(load_run(opt, plan), std::optional<int>(kLaunchBadInput));
}

TEST(LaunchOutcome, WorldDecides) {
  EXPECT_EQ(launch_exit_code(ended("world", 0), false, false), kLaunchSuccess);
  EXPECT_EQ(launch_exit_code(ended("world", 1), false, false), kLaunchFailed);
  EXPECT_EQ(launch_exit_code(ended("world", 2), false, false), kLaunchBadInput);
  EXPECT_EQ(launch_exit_code(ended("world", 5), false, false), kLaunchCrashed);
  EXPECT_EQ(launch_exit_code(ended("world", -1, SIGSEGV), false, false), kLaunchCrashed);
  Child killed = ended("world", -1, SIGKILL);
  killed.injected = true;
  EXPECT_FALSE(world_crashed(killed));
  EXPECT_EQ(launch_exit_code(killed, false, false), kLaunchFailed);
}

TEST(LaunchOutcome, InterruptAndCrashOverride) {
  EXPECT_EQ(launch_exit_code(ended("world", 0), true, false), kLaunchFailed);
  EXPECT_EQ(launch_exit_code(ended("world", 0), false, true), kLaunchCrashed);
  EXPECT_EQ(launch_exit_code(ended("world", 1), false, true), kLaunchCrashed);
  EXPECT_EQ(launch_exit_code(ended("world", 2), false, true), kLaunchBadInput);  // bad input stays
}

TEST(LaunchOutcome, UnexpectedExits) {
  std::vector<Child> cs{ended("world", 0), ended("agent 1", 0), ended("agent 2", 0)};
  EXPECT_EQ(first_unexpected_exit(cs, 0), -1);
  cs[2].exit_code = kExitPeerLost;
  EXPECT_EQ(first_unexpected_exit(cs, 0), 2);
  cs[0].injected = true;  // the world was killed: losing it is expected
  EXPECT_EQ(first_unexpected_exit(cs, 0), -1);
  cs[1].signal = SIGABRT;
  EXPECT_EQ(first_unexpected_exit(cs, 0), 1);
  cs[1].stopped_by_us = true;
  EXPECT_EQ(first_unexpected_exit(cs, 0), -1);

  cs = {ended("world", 0), ended("agent 1", 3)};
  std::ostringstream err;
  EXPECT_EQ(decide_outcome(cs, 0, false, false, err), kLaunchCrashed);
  EXPECT_EQ(err.str(), "roundup-launch: agent 1 exit code 3; see /nonexistent/agent 1.log\n");
  err.str("");
  EXPECT_EQ(decide_outcome(cs, 0, false, true, err), kLaunchCrashed);
  EXPECT_EQ(err.str(), "");  // said during the run already
}

TEST(LaunchSummary, Text) {
  std::ostringstream out;
  print_summary(out, json(), "o", "o/logs/world.log");
  EXPECT_EQ(out.str(), "mission FAILED: no summary was written (see o/logs/world.log)\n");
  out.str("");
  const json s = {{"success", true},  {"outcome", "captured"},  {"time_to_roundup", 12.3456},
                  {"sim_time", 13.0}, {"wall_time_s", nullptr}, {"collisions", 0}};
  print_summary(out, s, "o", "");
  EXPECT_EQ(out.str(),
            "mission SUCCEEDED (captured)\n  time to roundup: 12.346 s   simulated: 13.000 s in - s wall (- ticks/s)\n"
            "  collisions: 0\n"
            "  outputs: o/{summary.json,trajectories.csv,events.ndjson,trajectories.svg,snapshots.svg}\n");
  out.str("");
  const json f = {{"success", false},
                  {"fault_summary",
                   {{"planned", 3},
                    {"injected", 2},
                    {"uavs_lost", 2},
                    {"uavs_rejoined", 1},
                    {"max_detection_wall_s", 1.5},
                    {"max_detection_latency_s", nullptr},
                    {"max_realloc_ticks", 4}}}};
  print_summary(out, f, "o", "");
  EXPECT_EQ(out.str().substr(0, out.str().find("\n  time")),
            "mission FAILED\n  faults: 2 injected, UAVs lost 2 (1 of them rejoined), max detection 1.5 s wall / null "
            "s sim, re-agreed within 4 ticks\n  note: 1 of the 3 planned faults were not injected: the run ended "
            "before their time");
}

TEST(LaunchSummary, BenchCpuPerTickOnlyWhenKnown) {
  LaunchOptions opt;
  Params p;
  p.name = "smoke";
  std::vector<Child> cs{ended("world", 0), ended("agent 1", 0)};
  for (auto& c : cs) {
    c.cpu_s = 2.0;
    c.max_rss_kb = 2048;
    c.cpu_at_run_s = 1.0;
    c.cpu_at_end_s = 1.5;
  }
  RunTimes t;
  t.first_status_s = 0.8;
  t.first_status_tick = 10;
  t.end_status_tick = 110;
  const json summary = {{"ticks_per_second", 250.0}, {"discovery_s", 0.4}};
  json b = bench_record(opt, p, summary, t, cs);
  EXPECT_DOUBLE_EQ(b["cpu_ms_per_tick"].get<double>(), 10.0);  // 1 s CPU over 100 ticks
  EXPECT_EQ(b["cpu_ticks"], json({10, 110}));
  EXPECT_DOUBLE_EQ(b["max_rss_mb"].get<double>(), 2.0);
  EXPECT_EQ(b["processes"].size(), 2u);
  std::ostringstream out;
  print_bench(out, b, opt, p, cs);
  EXPECT_NE(out.str().find("  CPU per tick while running, all processes: 10.00 ms (ticks 10-110)\n"),
            std::string::npos);
  EXPECT_NE(out.str().find("  world             2.000            2.0\n"), std::string::npos);
  cs[1].cpu_at_end_s = -1;  // gone before the end: unknown
  b = bench_record(opt, p, summary, t, cs);
  EXPECT_FALSE(b.contains("cpu_ms_per_tick"));
  cs[1].injected = true;  // a killed one is left out
  b = bench_record(opt, p, summary, t, cs);
  EXPECT_DOUBLE_EQ(b["cpu_ms_per_tick"].get<double>(), 5.0);
}

// No summary (start-up incomplete, the world killed) or one whose figures
// are null: the benchmark still has its per-process figures and says what
// is missing, instead of aborting on a json type error.
TEST(LaunchSummary, BenchWithoutASummarySaysSoAndDoesNotThrow) {
  LaunchOptions opt;
  Params p;
  p.name = "smoke";
  std::vector<Child> cs{ended("world", 1), ended("agent 1", 0)};
  RunTimes t;
  for (const json& summary : {json(), json{{"ticks_per_second", nullptr}, {"discovery_s", "late"}}}) {
    SCOPED_TRACE(summary.dump());
    json b;
    ASSERT_NO_THROW(b = bench_record(opt, p, summary, t, cs));
    EXPECT_DOUBLE_EQ(b["ticks_per_second"].get<double>(), 0.0);
    EXPECT_DOUBLE_EQ(b["discovery_s"].get<double>(), -1.0);
    EXPECT_EQ(b["processes"].size(), 2u);
    std::ostringstream out;
    ASSERT_NO_THROW(print_bench(out, b, opt, p, cs));
    EXPECT_NE(out.str().find("discovery (world start -> every process ready): not reached"), std::string::npos);
    EXPECT_EQ(out.str().find("the world wrote no summary") != std::string::npos, summary.is_null());
  }
}

}  // namespace
}  // namespace roundup::launch
