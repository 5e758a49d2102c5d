// roundup-target: one target UAV. All logic is in roundup_target_node.
#include <CLI/CLI.hpp>

#include "roundup/target/target_node.hpp"
#include "roundup/common/process.hpp"

int main(int argc, char** argv) {
  roundup::target::TargetOptions opt;
  std::string level = "info";
  CLI::App app{"roundup-target: one target UAV of a roundup run (gets the scenario over DDS)"};
  app.add_option("--id", opt.id, "target id (101..100+m)")->required()->check(CLI::Range(101, 1100));
  app.add_option("--domain", opt.domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--startup-timeout", opt.startup_timeout, "seconds to wait for the world and peers")
      ->check(CLI::PositiveNumber);
  app.add_option("--log-level", level, "debug, info, warn or error");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : roundup::kExitBadInput;
  }
  return roundup::run_app<roundup::target::TargetApp>(
      "target " + std::to_string(opt.id), level, [&] { return std::make_unique<roundup::target::TargetApp>(opt); });
}
