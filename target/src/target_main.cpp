// roundup-target: one target UAV. All logic is in roundup_target_node.
#include "roundup/dds/cli.hpp"
#include "roundup/target/target_node.hpp"

int main(int argc, char** argv) {
  roundup::target::TargetOptions opt;
  std::string level = "info";
  CLI::App app{"roundup-target: one target UAV of a roundup run (gets the scenario over DDS)"};
  app.add_option("--id", opt.id, "target id (101..100+m)")->required()->check(CLI::Range(101, 1100));
  roundup::add_process_options(app, opt.domain, opt.startup_timeout, level);
  app.add_option("--world-lost-exit", opt.world_lost_exit,
                 "seconds to wait after the world process is lost before exiting with code 4")
      ->check(CLI::NonNegativeNumber);
  if (const int rc = roundup::parse_process_options(app, argc, argv); rc >= 0) return rc;
  return roundup::run_app<roundup::target::TargetApp>(
      "target " + std::to_string(opt.id), level, [&] { return std::make_unique<roundup::target::TargetApp>(opt); });
}
