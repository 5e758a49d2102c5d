// What roundup-launch adds to the world's outputs after a run and says on
// the terminal: the agents' and targets' rejected samples in summary.json,
// the mission's outcome and figures, and with --bench the benchmark table
// and bench.json.
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "child.hpp"
#include "launch_plan.hpp"
#include "launcher.hpp"
#include "supervisor.hpp"

namespace roundup::launch {

/// OUT/summary.json as the world (and the fault log) wrote it; null if
/// there is none (an unreadable one is said on stderr).
nlohmann::json read_summary(const std::string& out_dir);

/// The rejections of every process but the world (the world's are in the
/// summary already), from the last marker line of each log, as
/// summary["rejected_samples_by_process"]; summary.json is rewritten if
/// there are any.
void add_rejected_samples(nlohmann::json& summary, const std::string& out_dir, const std::vector<Child>& children,
                          std::size_t world_i);

/// "mission SUCCEEDED (...)" and the run's figures; `world_log` is named
/// when there is no summary.
void print_summary(std::ostream& out, const nlohmann::json& summary, const std::string& out_dir,
                   const std::string& world_log);

/// bench.json: ticks/s, discovery, launch -> first status, CPU per tick of
/// the run itself (when known), CPU and peak memory per process.
nlohmann::json bench_record(const LaunchOptions& opt, const Params& p, const nlohmann::json& summary,
                            const RunTimes& times, const std::vector<Child>& children);
/// The benchmark table of `bench` (bench_record).
void print_bench(std::ostream& out, const nlohmann::json& bench, const LaunchOptions& opt, const Params& p,
                 const std::vector<Child>& children);

/// The summary additions, the terminal text and (--bench) bench.json.
void report_run(const LaunchOptions& opt, const RunPlan& plan, const Supervisor& sup);

}  // namespace roundup::launch
