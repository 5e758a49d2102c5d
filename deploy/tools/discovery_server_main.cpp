// roundup-discovery-server: the discovery server of a roundup run. All
// logic is in discovery_server.cpp.
#include "tool_main.hpp"
#include "tools.hpp"

int main(int argc, char** argv) {
  roundup::tools::DiscoveryServerOptions opt;
  std::string level = "info";
  CLI::App app{
      "roundup-discovery-server: a Fast DDS discovery server for roundup processes (clients through "
      "ROS_DISCOVERY_SERVER=IP:PORT or deploy/qos/discovery-server.xml). Runs until Ctrl-C / SIGTERM.\n"
      "Use it instead of fast-discovery-server, which crashes on the roundup types (Fast DDS 2.9.1)."};
  app.add_option("--ip", opt.ip, "IPv4 address to listen on (default 127.0.0.1)");
  app.add_option("--port", opt.port, "UDP port (default 11811)")->check(CLI::Range(1, 65535));
  app.add_option("--server-id", opt.server_id, "server id: its place in ROS_DISCOVERY_SERVER (default 0)")
      ->check(CLI::Range(0, 255));
  app.add_option("--log-level", level, "debug, info, warn or error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
  if (const int rc = roundup::parse_process_options(app, argc, argv); rc >= 0) return rc;
  return roundup::tools::run_tool("discovery-server", level,
                                  [&](const auto& stop) { return roundup::tools::run_discovery_server(opt, stop); });
}
