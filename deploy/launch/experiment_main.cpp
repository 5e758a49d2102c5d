// roundup-experiment: the study - scenarios x variants x methods x seeds with
// the one-process runner, in parallel, into results.csv and results.md.
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include <CLI/CLI.hpp>

#include "experiment.hpp"
#include "roundup/common/scenario.hpp"

namespace {

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, sep))
    if (!item.empty()) out.push_back(item);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace roundup::launch;
  namespace fs = std::filesystem;
  ExperimentSpec spec;
  std::vector<std::string> inputs, variants;
  std::string methods = "hungarian,auction,greedy", out;
  spec.jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  CLI::App app{"roundup-experiment: scenarios x variants x methods x seeds in one process per core "
               "(the cores of roundup-sim), into OUT/results.csv and OUT/results.md"};
  app.add_option("scenarios", inputs, "scenario YAML files, or folders of them")->required();
  app.add_option("--out", out, "output folder")->required();
  app.add_option("--methods", methods, "comma-separated: hungarian, auction, greedy")->capture_default_str();
  app.add_option("--seeds", spec.seeds, "seeds per cell")->check(CLI::Range(1, 100000))->capture_default_str();
  app.add_option("--first-seed", spec.first_seed, "first seed")->capture_default_str();
  app.add_option("--jobs", spec.jobs, "worker threads")->check(CLI::Range(1, 256))->capture_default_str();
  app.add_option("--set", spec.sets, "override KEY=VALUE for every run (repeatable)");
  app.add_option("--variant", variants,
                 "NAME:KEY=VALUE[;KEY=VALUE...] - a row group with these overrides (repeatable); "
                 "without any, one variant 'default'");
  CLI11_PARSE(app, argc, argv);

  for (const auto& in : inputs) {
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
  spec.methods = split(methods, ',');
  for (const auto& m : spec.methods)
    if (m != "hungarian" && m != "auction" && m != "greedy") {
      std::cerr << "roundup-experiment: error: --methods: unknown method '" << m
                << "' (allowed: hungarian, auction, greedy)\n";
      return 2;
    }
  if (!variants.empty()) {
    spec.variants.clear();
    for (const auto& v : variants) {
      const auto colon = v.find(':');
      if (colon == std::string::npos || colon == 0) {
        std::cerr << "roundup-experiment: error: --variant '" << v << "': expected NAME:KEY=VALUE[;KEY=VALUE...]\n";
        return 2;
      }
      spec.variants.push_back(Variant{v.substr(0, colon), split(v.substr(colon + 1), ';')});
    }
  }
  const int total = static_cast<int>(spec.scenarios.size() * spec.variants.size() * spec.methods.size()) * spec.seeds;
  std::cerr << "roundup-experiment: " << spec.scenarios.size() << " scenarios x " << spec.variants.size()
            << " variants x " << spec.methods.size() << " methods x " << spec.seeds << " seeds = " << total
            << " runs on " << spec.jobs << " threads\n";
  const auto t0 = std::chrono::steady_clock::now();
  const bool tty = isatty(STDERR_FILENO) != 0;
  int last_pct = -1;
  std::vector<RunRow> rows;
  try {
    rows = run_experiment(spec, [&](int done, int all) {
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const int pct = 100 * done / all;
      if (!tty && pct / 10 == last_pct / 10 && done != all) return;  // a line per 10 % in logs
      last_pct = pct;
      const int width = 30, fill = width * done / all;
      const double eta = done ? el * (all - done) / done : 0;
      std::cerr << (tty ? "\r" : "") << "[" << std::string(static_cast<std::size_t>(fill), '#')
                << std::string(static_cast<std::size_t>(width - fill), '.') << "] " << done << "/" << all
                << " runs, " << static_cast<int>(el) << " s, ETA " << static_cast<int>(eta) << " s"
                << (tty ? "   " : "\n") << std::flush;
    });
  } catch (const roundup::ScenarioError& e) {
    std::cerr << "\nroundup-experiment: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "\nroundup-experiment: error: " << e.what() << "\n";
    return 3;
  }
  if (tty) std::cerr << "\n";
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
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string table = markdown_table(rows);
  const std::string paired = paired_table(rows);  // empty with one variant
  {
    std::ofstream md(fs::path(out) / "results.md");
    md << "# roundup-experiment results\n\n";
    md << "Command: `roundup-experiment";
    for (int i = 1; i < argc; ++i) md << ' ' << argv[i];
    md << "`\n\n" << total << " runs, seeds " << spec.first_seed << ".." << spec.first_seed + spec.seeds - 1
       << ", " << spec.jobs << " threads, " << static_cast<int>(wall) << " s wall. Success: mission succeeded "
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
