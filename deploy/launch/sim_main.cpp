// roundup-sim: one mission in one process (same cores, in-memory bus). It
// takes roundup-launch's arguments and writes the same output folder; the
// flags that only mean something for processes (--domain, --profile,
// --discovery-server, --bench) are accepted and ignored, so a command line
// can be switched between the two by its first word.
#include <filesystem>
#include <fstream>
#include <iostream>

#include <CLI/CLI.hpp>

#include "roundup/common/scenario.hpp"
#include "sim_runner.hpp"

int main(int argc, char** argv) {
  std::string scenario, out, method, clock, profile, discovery_server;
  unsigned long long seed = 0;
  int domain = 0;
  bool bench = false, quiet = false, no_out = false;
  std::vector<std::string> sets;
  CLI::App app{
      "roundup-sim: run one roundup mission in one process (the same cores as the DDS processes, "
      "lockstep over memory); prints summary.json and writes the output folder of roundup-launch"};
  app.add_option("scenario", scenario, "scenario YAML file")->required();
  auto* seed_opt = app.add_option("--seed", seed, "random seed");
  auto* method_opt = app.add_option("--method", method, "hungarian, auction or greedy")
                         ->check(CLI::IsMember({"hungarian", "greedy", "auction"}));
  app.add_option("--clock", clock, "lockstep only (one process has no wall clock to follow)");
  app.add_option("--out", out, "output folder (default runs/<scenario>-seed<N>-<method>, as roundup-launch)");
  app.add_flag("--no-out", no_out, "write no output folder (batch runs)");
  app.add_option("--set", sets, "override KEY=VALUE (repeatable)");
  app.add_flag("--quiet", quiet, "do not print summary.json");
  app.add_option("--domain", domain, "ignored (no DDS in one process)");
  app.add_option("--profile", profile, "ignored (no DDS in one process)");
  app.add_option("--discovery-server", discovery_server, "ignored (no DDS in one process)");
  app.add_flag("--bench", bench, "ignored (the wall time is in summary.json)");
  CLI11_PARSE(app, argc, argv);
  if (*seed_opt) sets.push_back("seed=" + std::to_string(seed));
  if (*method_opt) sets.push_back("method=" + method);
  if (!clock.empty() && clock != "lockstep") {
    std::cerr << "roundup-sim: error: --clock " << clock
              << ": one process runs lockstep only (use roundup-launch for realtime)\n";
    return 2;
  }
  try {
    const roundup::Params p = roundup::load_scenario(scenario, sets);
    if (p.clock != roundup::ClockMode::Lockstep) {
      std::cerr << "roundup-sim: error: clock = realtime: one process runs lockstep only (use roundup-launch)\n";
      return 2;
    }
    if (out.empty() && !no_out)
      out = "runs/" + p.name + "-seed" + std::to_string(p.seed) + "-" + roundup::to_string(p.method);
    if (no_out) out.clear();
    const auto r = roundup::launch::run_in_process(p, out);
    if (!out.empty()) {
      std::ofstream f(std::filesystem::path(out) / "scenario.yaml");
      f << "# The scenario of this run with every parameter resolved (roundup-sim).\n" << roundup::to_yaml(p);
    }
    if (!quiet) std::cout << r.summary_json << "\n";
    return r.success ? 0 : 1;
  } catch (const roundup::ScenarioError& e) {
    std::cerr << "roundup-sim: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "roundup-sim: error: " << e.what() << "\n";
    return 3;
  }
}
