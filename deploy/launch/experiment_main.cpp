// roundup-experiment: the study - scenarios x variants x methods x seeds with
// the one-process runner, in parallel, into results.csv and results.md.
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <thread>

#include <CLI/CLI.hpp>

#include "experiment.hpp"
#include "roundup/common/scenario.hpp"

namespace roundup::launch {
namespace {

namespace fs = std::filesystem;
using steady = std::chrono::steady_clock;

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, sep))
    if (!item.empty()) out.push_back(item);
  return out;
}

// The command line, before the study's own checks.
struct Args {
  std::vector<std::string> inputs, variants;
  std::string methods = "hungarian,auction,greedy", out;
};

// An exit code if the command line is not one to run (help, usage error).
std::optional<int> parse_args(int argc, char** argv, ExperimentSpec& spec, Args& a) {
  spec.jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  CLI::App app{
      "roundup-experiment: scenarios x variants x methods x seeds in one process per core "
      "(the cores of roundup-sim), into OUT/results.csv and OUT/results.md"};
  app.add_option("scenarios", a.inputs, "scenario YAML files, or folders of them")->required();
  app.add_option("--out", a.out, "output folder")->required();
  app.add_option("--methods", a.methods, "comma-separated: hungarian, auction, greedy")->capture_default_str();
  app.add_option("--seeds", spec.seeds, "seeds per cell")->check(CLI::Range(1, 100000))->capture_default_str();
  app.add_option("--first-seed", spec.first_seed, "first seed")->capture_default_str();
  app.add_option("--jobs", spec.jobs, "worker threads")->check(CLI::Range(1, 256))->capture_default_str();
  app.add_option("--set", spec.sets, "override KEY=VALUE for every run (repeatable)");
  app.add_option("--variant", a.variants,
                 "NAME:KEY=VALUE[;KEY=VALUE...] - a row group with these overrides (repeatable); "
                 "without any, one variant 'default'");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  return std::nullopt;
}

// Scenario files and folders of them (their .yaml files, sorted), methods
// and variants into `spec`; an exit code if one is malformed.
std::optional<int> build_spec(const Args& a, ExperimentSpec& spec) {
  for (const auto& in : a.inputs) {
    if (fs::is_directory(in)) {
      std::vector<std::string> files;
      for (const auto& e : fs::directory_iterator(in))
        if (e.path().extension() == ".yaml") files.push_back(e.path().string());
      std::sort(files.begin(), files.end());
      spec.scenarios.insert(spec.scenarios.end(), files.begin(), files.end());
    } else {
      spec.scenarios.push_back(in);
    }
  }
  spec.methods = split(a.methods, ',');
  for (const auto& m : spec.methods)
    if (m != "hungarian" && m != "auction" && m != "greedy") {
      std::cerr << "roundup-experiment: error: --methods: unknown method '" << m
                << "' (allowed: hungarian, auction, greedy)\n";
      return 2;
    }
  if (a.variants.empty()) return std::nullopt;
  spec.variants.clear();
  for (const auto& v : a.variants) {
    const auto colon = v.find(':');
    if (colon == std::string::npos || colon == 0) {
      std::cerr << "roundup-experiment: error: --variant '" << v << "': expected NAME:KEY=VALUE[;KEY=VALUE...]\n";
      return 2;
    }
    spec.variants.push_back(Variant{v.substr(0, colon), split(v.substr(colon + 1), ';')});
  }
  return std::nullopt;
}

// The progress bar on stderr: redrawn in place on a terminal, a line per
// 10 % in logs.
class Progress {
 public:
  explicit Progress(steady::time_point t0) : t0_(t0), tty_(isatty(STDERR_FILENO) != 0) {}
  bool tty() const { return tty_; }
  void operator()(int done, int all) {
    const double el = std::chrono::duration<double>(steady::now() - t0_).count();
    const int pct = 100 * done / all;
    if (!tty_ && pct / 10 == last_pct_ / 10 && done != all) return;
    last_pct_ = pct;
    const int width = 30, fill = width * done / all;
    const double eta = done ? el * (all - done) / done : 0;
    std::cerr << (tty_ ? "\r" : "") << "[" << std::string(static_cast<std::size_t>(fill), '#')
              << std::string(static_cast<std::size_t>(width - fill), '.') << "] " << done << "/" << all << " runs, "
              << static_cast<int>(el) << " s, ETA " << static_cast<int>(eta) << " s" << (tty_ ? "   " : "\n")
              << std::flush;
  }

 private:
  steady::time_point t0_;
  bool tty_;
  int last_pct_ = -1;
};

void write_results_md(const fs::path& path, int argc, char** argv, const ExperimentSpec& spec, int total, double wall,
                      const std::vector<RunRow>& rows, const std::string& table, const std::string& paired) {
  std::ofstream md(path);
  md << "# roundup-experiment results\n\n";
  md << "Command: `roundup-experiment";
  for (int i = 1; i < argc; ++i) md << ' ' << argv[i];
  md << "`\n\n"
     << total << " runs, seeds " << spec.first_seed << ".." << spec.first_seed + spec.seeds - 1 << ", " << spec.jobs
     << " threads, " << static_cast<int>(wall) << " s wall. Success: mission succeeded "
     << "(every target captured as the scenario's on_capture requires, no collision, before t_max); "
     << "95 % CI: Wilson score interval; time: mean ± std over successful runs; clearances: minimum over "
     << "all runs; agreement: mean claim agreement rate; oracle gap: mean over runs of the mean "
     << "optimality gap against the world's exact allocation on ground truth.\n\n";
  md << table;
  if (!paired.empty())
    md << "\n## Paired against variant " << rows.front().variant << "\n\n"
       << "The same scenario, method and seed under each variant and under the first one: the runs only "
       << "one of the two succeeded in (or had a collision in), and the two-sided exact sign test on those "
       << "discordant runs (a small p: more than the seed-to-seed flips any change to the method causes).\n\n"
       << paired;
}

// results.csv, results.md and success.svg in `out`; the tables on stdout.
int write_outputs(const std::string& out, int argc, char** argv, const ExperimentSpec& spec, int total,
                  steady::time_point t0, const std::vector<RunRow>& rows) {
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) {
    std::cerr << "roundup-experiment: error: cannot create " << out << ": " << ec.message() << "\n";
    return 3;
  }
  {
    std::ofstream csv(fs::path(out) / "results.csv");
    csv << csv_header() << "\n";
    for (const auto& r : rows) csv << csv_line(r) << "\n";
  }
  const double wall = std::chrono::duration<double>(steady::now() - t0).count();
  const std::string table = markdown_table(rows);
  const std::string paired = paired_table(rows);  // empty with one variant
  write_results_md(fs::path(out) / "results.md", argc, argv, spec, total, wall, rows, table, paired);
  {
    std::ofstream svg(fs::path(out) / "success.svg");
    svg << success_chart_svg(rows, "Success rate by scenario and method (" + std::to_string(spec.seeds) + " seeds)");
  }
  std::cout << table;
  if (!paired.empty()) std::cout << "\n" << paired;
  std::cerr << "roundup-experiment: " << rows.size() << " runs in " << static_cast<int>(wall) << " s; wrote "
            << (fs::path(out) / "results.csv").string() << ", results.md and success.svg"
            << "\n";
  return 0;
}

int experiment_main(int argc, char** argv) {
  ExperimentSpec spec;
  Args a;
  if (const auto code = parse_args(argc, argv, spec, a)) return *code;
  if (const auto code = build_spec(a, spec)) return *code;
  const int total = static_cast<int>(spec.scenarios.size() * spec.variants.size() * spec.methods.size()) * spec.seeds;
  std::cerr << "roundup-experiment: " << spec.scenarios.size() << " scenarios x " << spec.variants.size()
            << " variants x " << spec.methods.size() << " methods x " << spec.seeds << " seeds = " << total
            << " runs on " << spec.jobs << " threads\n";
  const auto t0 = steady::now();
  Progress progress(t0);
  std::vector<RunRow> rows;
  try {
    rows = run_experiment(spec, [&](int done, int all) { progress(done, all); });
  } catch (const ScenarioError& e) {
    std::cerr << "\nroundup-experiment: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "\nroundup-experiment: error: " << e.what() << "\n";
    return 3;
  }
  if (progress.tty()) std::cerr << "\n";
  return write_outputs(a.out, argc, argv, spec, total, t0, rows);
}

}  // namespace
}  // namespace roundup::launch

int main(int argc, char** argv) { return roundup::launch::experiment_main(argc, argv); }
