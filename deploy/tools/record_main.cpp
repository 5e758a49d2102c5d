// roundup-record: record every topic of a run. All logic is in record.cpp.
#include "tool_main.hpp"
#include "tools.hpp"

int main(int argc, char** argv) {
  roundup::tools::RecordOptions opt;
  std::string level = "info";
  CLI::App app{
      "roundup-record: record the topics of a roundup DDS domain into DIR, one JSON-lines file per topic "
      "(reception timestamp, the sample as JSON, its CDR bytes) plus DIR/recording.json. Stops on Ctrl-C, "
      "after --duration, or with --until-finished when the run ends. roundup-replay plays it back.\n"
      "Exit code: 0 recorded, 1 nothing recorded, 2 bad usage."};
  app.add_option("dir", opt.dir, "recording folder (created)")->required();
  app.add_option("--topics", opt.topics, "only these topics (default: all)")->delimiter(',');
  app.add_option("--duration", opt.duration, "stop after this many seconds")->check(CLI::PositiveNumber);
  app.add_flag("--until-finished", opt.until_finished, "stop 1 s after the run's last clock tick or final status");
  roundup::tools::add_tool_options(app, opt.domain, level);
  if (const int rc = roundup::parse_process_options(app, argc, argv); rc >= 0) return rc;
  return roundup::tools::run_tool("record", level,
                                  [&](const auto& stop) { return roundup::tools::run_record(opt, stop); });
}
