#include "roundup/target/target_node.hpp"

#include <algorithm>
#include <chrono>
#include <optional>

#include <spdlog/spdlog.h>

#include "roundup.h"
#include "roundup/common/dds_convert.hpp"
#include "roundup/common/process.hpp"
#include "roundup/common/session.hpp"
#include "roundup/common/validate.hpp"
#include "roundup/target/escape.hpp"

namespace roundup::target {

using dds::TopicKind;
using steady = std::chrono::steady_clock;

TargetApp::TargetApp(const TargetOptions& opt)
    : NodeApp(opt.domain, dds::participant_name("target", opt.id)), opt_(opt) {}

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
  const Params& p = joined.info->params;
  const int index = target_index(opt_.id);

  std::vector<msg::Clock> clock_in;
  std::vector<msg::SensorFrame> sensor_in;
  bool world_lost = false;             // the world left the domain ...
  // ... at this time (a flag and a time: gcc 12 warns on optional<time_point>)
  steady::time_point world_lost_at{};
  // Validation at the edge (validate.hpp): only the world's clock and
  // well-formed frames of this target reach the escape behaviour.
  dds::StillHere still_here(opt_.id);
  Edge edge = Edge::from(p, joined.info->roster);
  RejectLog rejects;
  std::vector<dds::fdds::InstanceHandle_t> from;
  const std::string world_name = dds::participant_name("world");
  bool finished = false;
  dds::StallWatch stall(node.options().lease_s);
  while (!stop_.load()) {
    if (stall.past_lease(steady::now()) && !finished) return kRunAgain;
    clock_in.clear();
    sensor_in.clear();
    from.clear();
    dds::take_all(clock_r, clock_in, from);
    for (std::size_t i = 0; i < clock_in.size(); ++i) {
      const auto& c = clock_in[i];
      const std::vector<int> live(c.live_ids().begin(), c.live_ids().end());
      if (!dds::accept_sample(node, rejects, "clock", validate_clock(c.tick(), live, edge), -1, from[i], world_name))
        continue;
      edge.tick = std::max(edge.tick, c.tick());
      finished = finished || c.finished();
      if (!c.finished()) still_here.on_clock(c.tick(), live, command_w);
    }
    if (finished) {
      spdlog::info("the world ended the run");
      break;
    }
    from.clear();
    dds::take_all(sensor_r, sensor_in, from);
    std::optional<SensorFrame> newest;
    for (std::size_t i = 0; i < sensor_in.size(); ++i) {
      SensorFrame f = dds::from_msg(sensor_in[i]);
      // A frame written before the world declared it lost is stale (dds::StillHere).
      if (dds::accept_sample(node, rejects, "sensor", validate(f, opt_.id, edge), f.uav_id, from[i], world_name) &&
          f.tick > still_here.stale_through() && (!newest || f.tick >= newest->tick))
        newest = std::move(f);
    }
    // Targets have no peers to wait for: act on the newest frame.
    if (newest) {
      msg::Command cmd = dds::to_msg(escape_command(*newest, index, p));
      command_w->write(&cmd);
    }
    for (const auto& ev : node.take_peer_events()) {
      if (ev.name != dds::participant_name("world")) continue;
      if (ev.kind != dds::PeerEvent::Discovered) {
        spdlog::warn("the world process left the domain; stopping commands");
        world_lost = true;
        world_lost_at = steady::now();
      } else if (world_lost) {  // it stalled past its lease and came back
        spdlog::warn("the world process is back after {:.1f} s; going on",
                     std::chrono::duration<double>(steady::now() - world_lost_at).count());
        world_lost = false;
      }
    }
    if (world_lost &&
        std::chrono::duration<double>(steady::now() - world_lost_at).count() > opt_.world_lost_exit) {
      spdlog::error("no world for {:.1f} s: exiting (exit code {}, peer lost)", opt_.world_lost_exit,
                    static_cast<int>(kExitPeerLost));
      return kExitPeerLost;
    }
    if (sensor_in.empty()) node.wait(std::chrono::milliseconds(100));
  }
  if (rejects.total() > 0) {
    spdlog::warn("rejected {} samples at the edge: {}", rejects.total(), rejects.text());
    // For roundup-launch, which adds it to summary.json (rejected_samples_by_process).
    spdlog::info("{}{}", kRejectedSamplesMarker, rejects.json());
  }
  return kExitSuccess;
}

}  // namespace roundup::target
