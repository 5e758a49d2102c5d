// Command-line options every roundup process shares (CLI11, header-only;
// the mains link CLI11::CLI11).
#pragma once

#include <cstdlib>
#include <string>

#include <CLI/CLI.hpp>

#include "roundup/dds/process.hpp"

namespace roundup {

/// --profile FILE: a Fast DDS XML profile file (deploy/qos/), exported as
/// FASTRTPS_DEFAULT_PROFILES_FILE so that the participant (dds/src/node.cpp,
/// participant_qos) and any process this one spawns load it.
inline void add_profile_option(CLI::App& app) {
  app.add_option_function<std::string>(
         "--profile", [](const std::string& file) { setenv("FASTRTPS_DEFAULT_PROFILES_FILE", file.c_str(), 1); },
         "Fast DDS XML profile file (deploy/qos/*.xml; default: $FASTRTPS_DEFAULT_PROFILES_FILE)")
      ->check(CLI::ExistingFile);
}

/// --domain, --profile, --startup-timeout and --log-level.
inline void add_process_options(CLI::App& app, int& domain, double& startup_timeout, std::string& level) {
  app.add_option("--domain", domain, "DDS domain id")->check(CLI::Range(0, 232));
  add_profile_option(app);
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
