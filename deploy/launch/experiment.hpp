// roundup-experiment: scenarios x variants x methods x seeds with the
// one-process runner (run_in_process, the same cores as the DDS processes),
// in parallel on threads, into results.csv (one row per run) and a Markdown
// table (one row per scenario, variant and method) with Wilson 95 %
// confidence intervals.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace roundup::launch {

/// A named set of overrides (--set KEY=VALUE), e.g. "speed-0.5" with
/// target.v_max=5. The variant "default" has none.
struct Variant {
  std::string name = "default";
  std::vector<std::string> sets;
};

struct ExperimentSpec {
  std::vector<std::string> scenarios;  ///< YAML files
  std::vector<std::string> methods{"hungarian", "auction", "greedy"};
  std::vector<Variant> variants{Variant{}};
  uint64_t first_seed = 1;
  int seeds = 100;
  int jobs = 2;                   ///< worker threads
  std::vector<std::string> sets;  ///< applied to every run, before the variant's
};

/// One run's figures (a row of results.csv).
struct RunRow {
  std::string scenario, variant, method;
  uint64_t seed = 0;
  bool success = false;
  std::optional<double> time_to_roundup;     ///< s
  int collisions = 0;                        ///< involving a mission UAV
  long switches = 0;                         ///< allocation switches, all mission UAVs
  std::optional<double> path_length;         ///< m, mean over mission UAVs
  std::optional<double> smoothness;          ///< rad, mean total turning of a mission UAV
  std::optional<double> clearance_uav;       ///< m, minimum UAV-UAV distance (surfaces)
  std::optional<double> clearance_obstacle;  ///< m, minimum UAV-obstacle distance
  std::optional<double> agreement;           ///< claim agreement rate
  std::optional<double> oracle_gap;          ///< mean optimality gap against the oracle
  double wall_s = 0;
  std::string failure;  ///< why it failed (empty on success)
};

/// The figures of one run from its summary.json text.
RunRow row_from_summary(const std::string& summary_json, const std::string& scenario, const std::string& variant,
                        const std::string& method, uint64_t seed);

/// Wilson score interval for k successes in n trials (z = 1.96).
struct Interval {
  double lo = 0, hi = 0;
};
Interval wilson(long k, long n, double z = 1.959963984540054);

std::string csv_header();
std::string csv_line(const RunRow& r);

/// Markdown table, one row per (scenario, variant, method) in first-seen
/// order: runs, success rate with its Wilson 95 % interval, time to roundup
/// mean +- std over the successful runs, runs with a collision, switches per
/// run, path length, smoothness, minimum clearances, agreement, oracle gap.
std::string markdown_table(const std::vector<RunRow>& rows);

/// Two-sided exact sign test (binomial, p = 1/2) for `wins` against
/// `losses` discordant pairs: the probability of a split at least this
/// uneven if the two sides were equally good. 1 when there are none.
double sign_test_p(long wins, long losses);

/// Paired comparison of every variant against the first one, per scenario
/// and method, on the seeds both ran: runs only the variant won (it
/// succeeded, the first variant failed), runs only the first one won, the
/// exact sign test's p-value, and the same for runs with a collision; a
/// total row per variant over all scenarios. A change to a chaotic system
/// flips single seeds both ways, so the difference of two success rates
/// says little by itself; the discordant pairs say whether it is more than
/// that. Empty when there is only one variant.
std::string paired_table(const std::vector<RunRow>& rows);

/// Bar chart (SVG) of the success rate with its Wilson 95 % interval: one
/// group of bars per scenario (and variant), one bar per method.
std::string success_chart_svg(const std::vector<RunRow>& rows, const std::string& title);

/// Runs everything; `progress(done, total)` is called after each run (from
/// the worker threads, serialised). Rows come back in spec order.
std::vector<RunRow> run_experiment(const ExperimentSpec& spec, const std::function<void(int, int)>& progress = {});

}  // namespace roundup::launch
