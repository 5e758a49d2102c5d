// roundup-agent: one mission UAV. All logic is in roundup_agent_node.
#include "roundup/agent/agent_node.hpp"
#include "roundup/dds/cli.hpp"

int main(int argc, char** argv) {
  roundup::agent::AgentOptions opt;
  std::string level = "info";
  CLI::App app{"roundup-agent: one mission UAV of a roundup run (gets the scenario over DDS)"};
  app.add_option("--id", opt.id, "mission UAV id (1..n)")->required()->check(CLI::Range(1, 100));
  roundup::add_process_options(app, opt.domain, opt.startup_timeout, level);
  app.add_option("--world-lost-exit", opt.world_lost_exit,
                 "seconds to wait after the world process is lost before exiting with code 4")
      ->check(CLI::NonNegativeNumber);
  if (const int rc = roundup::parse_process_options(app, argc, argv); rc >= 0) return rc;
  return roundup::run_app<roundup::agent::AgentApp>("agent " + std::to_string(opt.id), level,
                                                    [&] { return std::make_unique<roundup::agent::AgentApp>(opt); });
}
