// roundup-echo: list and watch the topics of a roundup domain. All logic is
// in echo.cpp.
#include "tool_main.hpp"
#include "tools.hpp"

int main(int argc, char** argv) {
  roundup::tools::EchoOptions opt;
  std::string level = "warn";
  CLI::App app{
      "roundup-echo: list the participants, topics, types and QoS of a roundup DDS domain (--list), print every "
      "sample of a topic as one JSON object per line (TOPIC), or measure rate and bandwidth per topic (--hz).\n"
      "Topics: scenario clock sensor command state perception claim event status (or roundup/NAME).\n"
      "Exit code: 0 ok, 1 --count not reached, 2 bad usage."};
  app.add_option("topic", opt.topic, "topic to print (with --hz: only this one)");
  app.add_flag("--list", opt.list, "list participants (role, id), topics, types and QoS discovered");
  app.add_flag("--hz", opt.hz, "rate and bandwidth per topic, every --window seconds");
  app.add_flag("--json", opt.json, "--list / --hz output as JSON");
  app.add_option("--id", opt.id, "only samples of this uav_id")->check(CLI::Range(0, 65535));
  app.add_option("--count", opt.count, "exit after this many samples")->check(CLI::PositiveNumber);
  app.add_option("--duration", opt.duration, "exit after this many seconds (--list: discovery time, default 2)")
      ->check(CLI::PositiveNumber);
  app.add_option("--window", opt.window, "--hz reporting period in seconds (default 1)")->check(CLI::PositiveNumber);
  roundup::tools::add_tool_options(app, opt.domain, level);
  if (const int rc = roundup::parse_process_options(app, argc, argv); rc >= 0) return rc;
  return roundup::tools::run_tool("echo", level, [&](const auto& stop) { return roundup::tools::run_echo(opt, stop); });
}
