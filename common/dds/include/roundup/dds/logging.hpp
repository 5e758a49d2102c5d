// One logging set-up for every process: "[12:00:01.234] [agent 3] info: ..."
// on stderr. Messages are written for a person who has not read the code.
#pragma once

#include <string>

#include <spdlog/spdlog.h>

namespace roundup {

/// Name the process in every line ("world", "agent 3", "target 101") and set
/// the level ("debug", "info", "warn", "error").
void setup_logging(const std::string& process, const std::string& level = "info");

}  // namespace roundup
