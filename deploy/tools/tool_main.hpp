// What the three tool mains share: the process shape of every roundup
// process (process.hpp run_app: signals on a thread of their own, one
// try/catch), Fast DDS's own log on stderr so that stdout carries only the
// tool's output (JSON lines can be piped), and the shared flags.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <string>

#include <fastdds/dds/log/Log.hpp>
#include <fastdds/dds/log/StdoutErrConsumer.hpp>

#include "roundup/dds/cli.hpp"
#include "roundup/dds/process.hpp"

namespace roundup::tools {

struct ToolApp {
  explicit ToolApp(std::function<int(const std::atomic<bool>&)> f) : run_(std::move(f)) {}
  int run() { return run_(stop_); }
  void stop() { stop_.store(true); }

 private:
  std::function<int(const std::atomic<bool>&)> run_;
  std::atomic<bool> stop_{false};
};

/// --domain, --profile, --log-level.
inline void add_tool_options(CLI::App& app, int& domain, std::string& level) {
  app.add_option("--domain", domain, "DDS domain id (default 0)")->check(CLI::Range(0, 232));
  add_profile_option(app);
  app.add_option("--log-level", level, "debug, info, warn or error (default warn)")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
}

inline int run_tool(const std::string& name, const std::string& level, std::function<int(const std::atomic<bool>&)> f) {
  namespace flog = eprosima::fastdds::dds;
  flog::Log::ClearConsumers();
  flog::Log::RegisterConsumer(std::make_unique<flog::StdoutErrConsumer>());
  return run_app<ToolApp>(name, level, [&] { return std::make_unique<ToolApp>(f); });
}

}  // namespace roundup::tools
