// Start-up steps every process of a run shares: getting the scenario (a
// late joiner gets it too: reliable + transient-local), waiting with a
// deadline for discovery, and the roster.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "roundup/common/messages.hpp"
#include "roundup/common/params.hpp"
#include "roundup/common/validate.hpp"
#include "roundup/dds/node.hpp"

namespace roundup::msg {
class Scenario;
}

namespace roundup::dds {

struct ScenarioInfo {
  Params params;
  std::vector<RosterEntry> roster;
  std::string yaml;
};

/// The scenario sample the world publishes.
msg::Scenario to_msg(const ScenarioInfo& s);

/// Wait (WaitSet, no polling) for the scenario on `reader`; nullopt on
/// timeout or stop. Throws ScenarioError if its text does not validate.
std::optional<ScenarioInfo> wait_for_scenario(Node& node, fdds::DataReader* reader, double timeout_s,
                                              const std::atomic<bool>& stop);

/// Wait until `ready()` holds, `stop` is set or `timeout_s` passes (node
/// events wake it). Returns ready().
bool wait_until(Node& node, const std::function<bool()>& ready, double timeout_s, const std::atomic<bool>& stop);

/// What a UAV process needs to join a run, and the outcome of joining.
struct JoinSpec {
  int uav_id = 0;
  Role role = Role::Mission;
  int domain = 0;
  double timeout_s = 30.0;  ///< for the scenario and the discovery together
  /// true once every endpoint this process needs has matched
  std::function<bool(const ScenarioInfo&)> discovered;
  /// what is still missing, for the error message
  std::function<std::string(const ScenarioInfo&)> missing;
  /// true once the run has started (the first clock sample is there). Until
  /// then the hello is written again every 0.25 s: the matched counts above
  /// include any observer's readers (roundup-echo, roundup-record, other DDS
  /// tools), so the first hello may go out before the world's own command
  /// reader matched, and a volatile sample never reaches a reader matched
  /// later. Empty: the hello is written once.
  std::function<bool()> started;
};

struct Joined {
  std::optional<ScenarioInfo> info;  ///< set when the process may start
  int exit_code = 0;                 ///< otherwise: what run() returns (process.hpp)
};

/// Join a run as UAV `uav_id`: wait for the scenario, check the id is in its
/// roster with `role`, wait until `discovered`, then say hello (a command
/// with tick -1) so that the world can start. Each failure is logged for a
/// person (no world on the domain, id not in the roster, a peer missing).
Joined join_run(Node& node, fdds::DataReader* scenario_r, fdds::DataWriter* command_w, const JoinSpec& spec,
                const std::atomic<bool>& stop);

/// A running UAV process that the world declared lost: it had only stalled
/// (a loaded machine, SIGSTOP) past its lease or runtime.tick_deadline. It
/// sees the clock's live ids leave it out; it then writes a "still here"
/// command (tick kStillHereTick) at once and every `every_s` of wall time
/// until a clock has it live again, and the world takes it back from its
/// next tick. Its pending sensor frames are stale then (the world senses no
/// lost UAV), hence stale_through(). Only absence after the process has been
/// live counts: a restarted process joins with its hello instead.
class StillHere {
 public:
  using clock = std::chrono::steady_clock;
  explicit StillHere(int self, double every_s = 0.5) : self_(self), every_s_(every_s) {}
  /// One clock of the run (tick, sorted live ids) taken at `now`. True: write
  /// a still-here now. Logs for a person when it starts and stops asking.
  bool on_clock(int64_t tick, const std::vector<int>& live, clock::time_point now);
  /// on_clock(), and the still-here written on `command_w` when it is due.
  void on_clock(int64_t tick, const std::vector<int>& live, fdds::DataWriter* command_w);
  /// True while the world leaves this UAV out (it asks to be taken back).
  bool asking() const { return asking_; }
  /// The newest tick whose clock left this UAV out after it had been live
  /// (-1: none). A frame of that tick or before is stale: written before
  /// the world declared it lost.
  int64_t stale_through() const { return stale_through_; }

 private:
  int self_;
  double every_s_;
  bool was_live_ = false;
  bool asking_ = false;
  int64_t newest_ = -1;
  int64_t stale_through_ = -1;
  clock::time_point last_sent_{};
};

/// A process stalled longer than its participant lease (SIGSTOP, a starved
/// machine) has been dropped by every other process. When it runs again,
/// Fast DDS 2.9.1 rediscovers its participant but, in most of our runs,
/// never matches its endpoints again, so it would not even get the clock
/// that tells it it is lost (docs/design.md "Start-up, loss and rejoin").
/// The main loop, which wakes at least every 0.1 s, calls past_lease() once
/// per pass; when the time since the previous pass reached the lease, the
/// process logs it and starts again with a new participant (kRunAgain,
/// process.hpp). A shorter stall is StillHere's.
class StallWatch {
 public:
  using clock = std::chrono::steady_clock;
  explicit StallWatch(double lease_s) : lease_s_(lease_s) {}
  /// One pass of the main loop at `now`. True (and a warning logged) when
  /// the previous pass was at least the lease ago.
  bool past_lease(clock::time_point now);
  /// s of wall time between the last two passes.
  double gap_s() const { return gap_s_; }

 private:
  double lease_s_;
  bool started_ = false;
  clock::time_point last_{};
  double gap_s_ = 0.0;
};

/// The edge check of one sample: `content` is what validate() said about
/// it; its writer must belong to the participant named `expected` (the
/// world, "roundup-agent-N", ...). A rejection is counted in `log` and
/// logged once per topic and source. Returns true if the sample is accepted.
bool accept_sample(const Node& node, RejectLog& log, const char* topic, Reject content, int uav_id,
                   const fdds::InstanceHandle_t& from, const std::string& expected);

/// The participant a UAV's samples must come from: "roundup-agent-N" or
/// "roundup-target-N".
std::string uav_participant(int uav_id);

/// One sample after the content check at the edge: the value the node goes
/// on with, validate()'s verdict, the UAV it speaks for (-1 for none) and
/// the participant that may write it.
template <class T>
struct Checked {
  T value;
  Reject content;
  int uav_id;
  std::string writer;
};

/// Takes every sample waiting on `reader`; `check(sample)` turns each into
/// a Checked, accept_sample() checks content and writer, and the accepted
/// ones go to `use(value, writer handle)` in the order they were taken.
/// Every node reads its topics through this one function. Returns the
/// number of samples taken, accepted or not.
template <class Msg, class Check, class Use>
std::size_t take_checked(fdds::DataReader* reader, const Node& node, RejectLog& log, const char* topic, Check&& check,
                         Use&& use) {
  std::size_t n = 0;
  Msg sample;
  fdds::SampleInfo info;
  while (reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data) continue;
    ++n;
    auto c = check(static_cast<const Msg&>(sample));
    if (accept_sample(node, log, topic, c.content, c.uav_id, info.publication_handle, c.writer))
      use(std::move(c.value), info.publication_handle);
  }
  return n;
}

}  // namespace roundup::dds
