#include "roundup/dds/logging.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>

namespace roundup {

void setup_logging(const std::string& process, const std::string& level) {
  auto logger = spdlog::stderr_color_mt(process);
  logger->set_pattern("[%H:%M:%S.%e] [" + process + "] %^%l%$: %v");
  logger->set_level(spdlog::level::from_str(level));
  spdlog::set_default_logger(logger);
}

}  // namespace roundup
