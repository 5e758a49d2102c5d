#include "roundup/target/target_node.hpp"

#include <algorithm>
#include <chrono>
#include <optional>

#include <spdlog/spdlog.h>

#include "roundup.h"
#include "roundup/common/validate.hpp"
#include "roundup/dds/convert.hpp"
#include "roundup/dds/process.hpp"
#include "roundup/dds/session.hpp"
#include "roundup/target/escape.hpp"

namespace roundup::target {

using dds::TopicKind;
using steady = std::chrono::steady_clock;

TargetApp::TargetApp(const TargetOptions& opt)
    : NodeApp(opt.domain, dds::participant_name("target", opt.id)), opt_(opt) {}

namespace {

std::vector<int> live_ids(const msg::Clock& c) { return std::vector<int>(c.live_ids().begin(), c.live_ids().end()); }

/// The run loop of one target after it joined: the clock, its newest
/// frame, its escape command (targets have no peers to wait for).
class TargetLoop {
 public:
  TargetLoop(dds::Node& node, const TargetOptions& opt, const dds::ScenarioInfo& info, dds::fdds::DataReader* clock_r,
             dds::fdds::DataReader* sensor_r, dds::fdds::DataWriter* command_w)
      : node_(node),
        opt_(opt),
        p_(info.params),
        index_(target_index(opt.id)),
        clock_r_(clock_r),
        sensor_r_(sensor_r),
        command_w_(command_w),
        still_here_(opt.id),
        edge_(Edge::from(p_, info.roster)),
        world_name_(dds::participant_name("world")),
        stall_(node.options().lease_s) {}

  int run(const std::atomic<bool>& stop) {
    while (!stop.load()) {
      if (stall_.past_lease(steady::now()) && !finished_) return kRunAgain;
      take_clocks();
      if (finished_) {
        spdlog::info("the world ended the run");
        break;
      }
      std::optional<SensorFrame> newest;
      const std::size_t sensors_taken = take_newest_frame(newest);
      // Targets have no peers to wait for: act on the newest frame.
      if (newest) {
        msg::Command cmd = dds::to_msg(escape_command(*newest, index_, p_));
        command_w_->write(&cmd);
      }
      watch_world();
      if (world_lost_ && seconds_since(world_lost_at_) > opt_.world_lost_exit) {
        spdlog::error("no world for {:.1f} s: exiting (exit code {}, peer lost)", opt_.world_lost_exit,
                      static_cast<int>(kExitPeerLost));
        return kExitPeerLost;
      }
      if (sensors_taken == 0) node_.wait(std::chrono::milliseconds(100));
    }
    if (rejects_.total() > 0) {
      spdlog::warn("rejected {} samples at the edge: {}", rejects_.total(), rejects_.text());
      // For roundup-launch, which adds it to summary.json (rejected_samples_by_process).
      spdlog::info("{}{}", kRejectedSamplesMarker, rejects_.json());
    }
    return kExitSuccess;
  }

 private:
  static double seconds_since(steady::time_point t) { return std::chrono::duration<double>(steady::now() - t).count(); }

  // Validation at the edge (validate.hpp): only the world's clock and
  // well-formed frames of this target reach the escape behaviour.
  void take_clocks() {
    const auto check = [&](const msg::Clock& c) {
      return dds::Checked<msg::Clock>{c, validate_clock(c.tick(), live_ids(c), edge_), -1, world_name_};
    };
    dds::take_checked<msg::Clock>(clock_r_, node_, rejects_, "clock", check, [&](msg::Clock c, const auto&) {
      edge_.tick = std::max(edge_.tick, c.tick());
      finished_ = finished_ || c.finished();
      if (!c.finished()) still_here_.on_clock(c.tick(), live_ids(c), command_w_);
    });
  }

  /// Takes the frames waiting; the newest fresh one goes to `newest`.
  /// Returns the number taken.
  std::size_t take_newest_frame(std::optional<SensorFrame>& newest) {
    const auto check = [&](const msg::SensorFrame& m) {
      SensorFrame f = dds::from_msg(m);
      const Reject r = validate(f, opt_.id, edge_);
      const int id = f.uav_id;
      return dds::Checked<SensorFrame>{std::move(f), r, id, world_name_};
    };
    return dds::take_checked<msg::SensorFrame>(
        sensor_r_, node_, rejects_, "sensor", check, [&](SensorFrame f, const auto&) {
          // A frame written before the world declared it
          // lost is stale (dds::StillHere).
          if (f.tick > still_here_.stale_through() && (!newest || f.tick >= newest->tick)) newest = std::move(f);
        });
  }

  void watch_world() {
    for (const auto& ev : node_.take_peer_events()) {
      if (ev.name != world_name_) continue;
      if (ev.kind != dds::PeerEvent::Discovered) {
        spdlog::warn("the world process left the domain; stopping commands");
        world_lost_ = true;
        world_lost_at_ = steady::now();
      } else if (world_lost_) {  // it stalled past its lease and came back
        spdlog::warn("the world process is back after {:.1f} s; going on", seconds_since(world_lost_at_));
        world_lost_ = false;
      }
    }
  }

  dds::Node& node_;
  const TargetOptions& opt_;
  const Params& p_;
  const int index_;
  dds::fdds::DataReader* clock_r_;
  dds::fdds::DataReader* sensor_r_;
  dds::fdds::DataWriter* command_w_;
  dds::StillHere still_here_;
  Edge edge_;
  RejectLog rejects_;
  const std::string world_name_;
  bool finished_ = false;
  bool world_lost_ = false;  // the world left the domain ...
  // ... at this time (a flag and a time: gcc 12 warns on optional<time_point>)
  steady::time_point world_lost_at_{};
  dds::StallWatch stall_;
};

}  // namespace

int TargetApp::run() {
  dds::Node& node = *node_;
  auto* scenario_r = node.reader(TopicKind::Scenario);
  auto* clock_r = node.reader(TopicKind::Clock);
  auto* sensor_r = node.reader(TopicKind::Sensor, opt_.id);
  auto* command_w = node.writer(TopicKind::Command);

  dds::JoinSpec spec;
  spec.uav_id = opt_.id;
  spec.role = Role::Target;
  spec.domain = opt_.domain;
  spec.timeout_s = opt_.startup_timeout;
  spec.discovered = [&](const dds::ScenarioInfo&) {
    return dds::matched(sensor_r) >= 1 && dds::matched(clock_r) >= 1 && dds::matched(command_w) >= 1;
  };
  spec.missing = [&](const dds::ScenarioInfo&) {
    return fmt::format("world sensor writer {}, clock {}, command reader {}", dds::matched(sensor_r),
                       dds::matched(clock_r), dds::matched(command_w));
  };
  spec.started = [&] { return clock_r->get_unread_count() > 0; };
  const dds::Joined joined = dds::join_run(node, scenario_r, command_w, spec, stop_);
  if (!joined.info) return joined.exit_code;
  TargetLoop loop(node, opt_, *joined.info, clock_r, sensor_r, command_w);
  return loop.run(stop_);
}

}  // namespace roundup::target
