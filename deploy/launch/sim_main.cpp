// roundup-sim: one mission in one process (same cores, in-memory bus).
#include <iostream>

#include <CLI/CLI.hpp>

#include "roundup/common/scenario.hpp"
#include "sim_runner.hpp"

int main(int argc, char** argv) {
  std::string scenario, out, method, clock;
  unsigned long long seed = 0;
  std::vector<std::string> sets;
  CLI::App app{"roundup-sim: run one roundup mission in one process (the same cores as the DDS processes)"};
  app.add_option("scenario", scenario, "scenario YAML file")->required();
  auto* seed_opt = app.add_option("--seed", seed, "random seed");
  auto* method_opt = app.add_option("--method", method, "hungarian, auction or greedy")->check(CLI::IsMember({"hungarian", "greedy", "auction"}));
  app.add_option("--out", out, "output folder");
  app.add_option("--set", sets, "override KEY=VALUE (repeatable)");
  CLI11_PARSE(app, argc, argv);
  if (*seed_opt) sets.push_back("seed=" + std::to_string(seed));
  if (*method_opt) sets.push_back("method=" + method);
  try {
    const roundup::Params p = roundup::load_scenario(scenario, sets);
    const auto r = roundup::launch::run_in_process(p, out);
    std::cout << r.summary_json << "\n";
    return r.success ? 0 : 1;
  } catch (const roundup::ScenarioError& e) {
    std::cerr << "roundup-sim: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "roundup-sim: error: " << e.what() << "\n";
    return 3;
  }
}
