// Validation at the edge: every sample a process takes from a topic is
// checked before it reaches a core (world, agent, target). Pure functions of
// the sample and what the receiver knows (arena, roster, its current tick),
// so that tests and fuzzers call them without DDS. Who sent a sample (its
// DDS participant) is checked by the node (roundup/dds/node.hpp, check_source).
// What a process rejects is counted per topic and kind, and logged once per
// source (RejectLog).
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "roundup/common/messages.hpp"
#include "roundup/common/params.hpp"

namespace roundup {

/// Why a sample was rejected (Ok: it was not).
enum class Reject : uint8_t {
  Ok = 0,
  NotFinite,      ///< a NaN or infinite number
  OutOfArena,     ///< a position far outside the arena
  UnknownId,      ///< an id not in the roster (or not the receiver's own, for sensor frames)
  WrongRole,      ///< an id of the wrong role (a target's claim, a mission UAV as a target)
  DuplicateId,    ///< a second live process using an id that is already alive
  ForeignSource,  ///< from a participant that may not write it (a clock not from the world, ...)
  StaleTick,      ///< a tick too far behind the receiver's
  FutureTick,     ///< a tick ahead of the receiver's
  Oversized,      ///< more entries than the run can have
  OutOfRange,     ///< a value out of its allowed range (negative radius, bad slot, ...)
};
constexpr std::size_t kRejectKinds = 11;
/// "not_finite", "out_of_arena", ... (the keys of summary.json's rejected_samples).
const char* to_string(Reject r);

/// What a receiver checks a sample against.
struct Edge {
  double arena_width = 200;
  double arena_height = 200;
  /// Metres outside the arena still accepted (sensor noise around a UAV at a wall).
  double margin = 50;
  std::vector<RosterEntry> roster;  ///< sorted by id
  int obstacle_count = 0;
  int mission_count = 0;
  int target_count = 0;
  /// The receiver's current tick; -1 before the run starts (tick checks skipped).
  int64_t tick = -1;
  /// Ticks behind `tick` still accepted; `ahead` ticks ahead (a receiver
  /// whose clock lags, stalled for a moment, still takes its peers' samples).
  int64_t behind = 20;
  int64_t ahead = 20;

  /// From the run's parameters and roster.
  static Edge from(const Params& p, const std::vector<RosterEntry>& roster);
  /// The role of `id`, or false if it is not in the roster.
  bool role_of(int id, Role& role) const;
};

Reject validate(const Command& c, const Edge& e);
Reject validate(const Claim& c, const Edge& e);
Reject validate(const Perception& p, const Edge& e);
Reject validate(const Bid& b, const Edge& e);
/// A sensor frame for `own_id` (a frame for another id is UnknownId).
Reject validate(const SensorFrame& f, int own_id, const Edge& e);
/// A clock sample: tick >= 0, not behind e.tick by more than e.behind, live
/// ids in the roster, ascending and unique.
Reject validate_clock(int64_t tick, const std::vector<int>& live_ids, const Edge& e);

/// A process's last log line about its rejections starts with this, then
/// RejectLog::json(); roundup-launch collects it into summary.json.
constexpr const char* kRejectedSamplesMarker = "rejected samples (json): ";

/// Counts rejections per topic and kind; says which ones to log: the first
/// one of each source (so a misbehaving participant cannot flood the log).
class RejectLog {
 public:
  /// Count one rejection; true if it is the first from `source` on `topic`.
  bool add(const std::string& topic, Reject r, const std::string& source);
  uint64_t total() const { return total_; }
  /// {"command": {"not_finite": 3, ...}, ...} (only non-zero counts), as JSON text.
  std::string json() const;
  /// "command: not_finite 3, ...; claim: ..." for a log line ("" if none).
  std::string text() const;

 private:
  std::map<std::string, std::array<uint64_t, kRejectKinds>> counts_;
  std::set<std::pair<std::string, std::string>> logged_;
  uint64_t total_ = 0;
};

}  // namespace roundup
