// roundup-agent: one mission UAV. All logic is in roundup_agent_node.
#include <CLI/CLI.hpp>

#include "roundup/agent/agent_node.hpp"
#include "roundup/common/process.hpp"

int main(int argc, char** argv) {
  roundup::agent::AgentOptions opt;
  std::string level = "info";
  CLI::App app{"roundup-agent: one mission UAV of a roundup run (gets the scenario over DDS)"};
  app.add_option("--id", opt.id, "mission UAV id (1..n)")->required()->check(CLI::Range(1, 100));
  app.add_option("--domain", opt.domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--startup-timeout", opt.startup_timeout, "seconds to wait for the world and peers")
      ->check(CLI::PositiveNumber);
  app.add_option("--log-level", level, "debug, info, warn or error");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : roundup::kExitBadInput;
  }
  return roundup::run_app<roundup::agent::AgentApp>(
      "agent " + std::to_string(opt.id), level, [&] { return std::make_unique<roundup::agent::AgentApp>(opt); });
}
