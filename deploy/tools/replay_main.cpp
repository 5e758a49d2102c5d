// roundup-replay: play a recording back onto a domain. All logic is in
// replay.cpp.
#include "tool_main.hpp"
#include "tools.hpp"

int main(int argc, char** argv) {
  roundup::tools::ReplayOptions opt;
  std::string level = "info";
  CLI::App app{
      "roundup-replay: write the samples of a roundup-record recording back onto a DDS domain, at their "
      "recorded pace scaled by --rate, with each topic's QoS; or (--render OUT) draw the run's "
      "trajectories.csv and trajectories.svg again from it.\n"
      "Exit code: 0 replayed, 1 nothing (or not everything) replayed, 2 bad usage or recording."};
  app.add_option("dir", opt.dir, "recording folder (roundup-record)")->required()->check(CLI::ExistingDirectory);
  app.add_option("--rate", opt.rate, "speed factor: 1 recorded pace, 2 twice as fast, 0 as fast as possible")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--delay", opt.delay, "seconds to wait for discovery before the first sample (default 1)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--topics", opt.topics, "only these topics (default: every recorded one)")->delimiter(',');
  app.add_option("--render", opt.render, "write trajectories.csv/.svg of the recording into this folder (no DDS)");
  roundup::tools::add_tool_options(app, opt.domain, level);
  if (const int rc = roundup::parse_process_options(app, argc, argv); rc >= 0) return rc;
  return roundup::tools::run_tool("replay", level,
                                  [&](const auto& stop) { return roundup::tools::run_replay(opt, stop); });
}
