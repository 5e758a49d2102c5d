// roundup-launch's own DDS participant: it reads the status for progress
// and, when faults are planned, the clock (to inject them at their sim time,
// and to see when the world declares a UAV lost) and the claims (to see when
// the allocation agrees again).
#pragma once

#include <chrono>
#include <memory>
#include <vector>

#include "roundup.h"
#include "roundup/dds/node.hpp"

namespace roundup::launch {

class RunObserver {
 public:
  /// Joins `domain`; `faults`: also reads the clock and the claims. Throws
  /// if the participant or a reader cannot be created.
  RunObserver(int domain, bool faults);

  /// Block until the status or the clock has news, or `timeout` passes.
  void wait(std::chrono::milliseconds timeout) { node_->wait(timeout); }
  /// Whether it reads the clock and the claims.
  bool watches_faults() const { return clock_r_ != nullptr; }
  void take_status(std::vector<msg::Status>& out) { dds::take_all(status_r_, out); }
  void take_clock(std::vector<msg::Clock>& out) { dds::take_all(clock_r_, out); }
  void take_claims(std::vector<msg::Claim>& out) { dds::take_all(claim_r_, out); }
  /// Leave the domain.
  void close() { node_.reset(); }

 private:
  std::unique_ptr<dds::Node> node_;
  dds::fdds::DataReader* status_r_ = nullptr;
  dds::fdds::DataReader* clock_r_ = nullptr;
  dds::fdds::DataReader* claim_r_ = nullptr;
};

}  // namespace roundup::launch
