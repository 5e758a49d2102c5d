// roundup-world: the world simulator of one run. All logic is in
// roundup_world_node.
#include <CLI/CLI.hpp>

#include "roundup/common/process.hpp"
#include "roundup/world/world_node.hpp"

int main(int argc, char** argv) {
  roundup::world::WorldOptions opt;
  std::string level = "info";
  CLI::App app{"roundup-world: physics, sensors, clock and referee of one roundup run"};
  app.add_option("scenario", opt.scenario_path, "scenario YAML file")->required();
  app.add_option("--set", opt.overrides, "override a parameter: KEY=VALUE (dotted YAML path), repeatable");
  app.add_option("--domain", opt.domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--out", opt.out_dir, "output folder (summary.json, trajectories.csv, ...)");
  app.add_option("--startup-timeout", opt.startup_timeout, "seconds to wait for every process")
      ->check(CLI::PositiveNumber);
  app.add_option("--log-level", level, "debug, info, warn or error");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : roundup::kExitBadInput;
  }
  return roundup::run_app<roundup::world::WorldApp>(
      "world", level, [&] { return std::make_unique<roundup::world::WorldApp>(opt); });
}
