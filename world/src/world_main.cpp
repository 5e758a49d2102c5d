// roundup-world: the world simulator of one run. All logic is in
// roundup_world_node.
#include "roundup/dds/cli.hpp"
#include "roundup/world/world_node.hpp"

int main(int argc, char** argv) {
  roundup::world::WorldOptions opt;
  std::string level = "info";
  CLI::App app{"roundup-world: physics, sensors, clock and referee of one roundup run"};
  app.add_option("scenario", opt.scenario_path, "scenario YAML file")->required();
  app.add_option("--set", opt.overrides, "override a parameter: KEY=VALUE (dotted YAML path), repeatable");
  app.add_option("--out", opt.out_dir, "output folder (summary.json, trajectories.csv, ...)");
  roundup::add_process_options(app, opt.domain, opt.startup_timeout, level);
  if (const int rc = roundup::parse_process_options(app, argc, argv); rc >= 0) return rc;
  return roundup::run_app<roundup::world::WorldApp>("world", level,
                                                    [&] { return std::make_unique<roundup::world::WorldApp>(opt); });
}
