// Command-line options every roundup process shares (CLI11, header-only;
// the mains link CLI11::CLI11).
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include "roundup/common/process.hpp"

namespace roundup {

/// --domain, --startup-timeout and --log-level.
inline void add_process_options(CLI::App& app, int& domain, double& startup_timeout, std::string& level) {
  app.add_option("--domain", domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--startup-timeout", startup_timeout, "seconds to wait for the other processes of the run")
      ->check(CLI::PositiveNumber);
  app.add_option("--log-level", level, "debug, info, warn or error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
}

/// Parse; on --help prints it and returns 0, on a usage error prints it and
/// returns kExitBadInput; -1 when the process should go on.
inline int parse_process_options(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : kExitBadInput;
  }
  return -1;
}

}  // namespace roundup
