// The run record and its outputs (docs/design.md "Outputs"): the
// World collects a RunRecord; these functions turn it into summary.json,
// trajectories.csv, obstacles.csv, events.ndjson and trajectories.svg.
// Pure, no DDS; tools can also call them on a record of their own.
#pragma once

#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "roundup/common/messages.hpp"
#include "roundup/common/params.hpp"
#include "roundup/world/world.hpp"

namespace roundup::world {

/// Per-UAV counters of one run (mission UAVs and targets).
struct UavStats {
  int id = 0;
  Role role = Role::Mission;
  double path_length = 0;          ///< m, distance actually flown
  double turning = 0;              ///< rad, sum of |omega| * dt (the "smoothness": lower is smoother)
  int64_t stale_commands = 0;      ///< ticks integrated with a held (absent or old) command
  int64_t saturated_commands = 0;  ///< commands clipped to v_max / v / r_min
  int64_t wall_contacts = 0;       ///< ticks on which the body was clamped into the arena
  int64_t switches = 0;            ///< allocation switches (mission UAVs)
};

/// A completed capture, for the figure and the summary.
struct CaptureMark {
  int target_id = 0;
  int64_t tick = 0;
  double time = 0;      ///< s
  Vec2 position{0, 0};  ///< target position at the capture
  std::vector<int> pursuers;
};

/// Collisions by kind, one per contact episode.
struct CollisionCounts {
  int64_t uav_uav = 0;
  int64_t uav_target = 0;
  int64_t uav_obstacle = 0;
  int64_t target_obstacle = 0;
  int64_t target_target = 0;
  int64_t total() const { return uav_uav + uav_target + uav_obstacle + target_obstacle + target_target; }
};

/// Claim agreement: a tick is checked when every mission UAV live at that
/// tick sent a claim for it; it agrees when all allocation digests are equal
/// and no (cluster, slot) is claimed twice.
struct ClaimAgreement {
  int64_t claims_received = 0;
  int64_t ticks_with_claims = 0;
  int64_t ticks_checked = 0;
  int64_t ticks_agreed = 0;
  int64_t digest_mismatch_ticks = 0;
  int64_t slot_conflict_ticks = 0;
  /// Ticks where two UAVs had the same input digest but different allocations.
  int64_t same_input_different_allocation = 0;
  int64_t conflicts_detected = 0;  ///< (tick, slot) pairs claimed by two or more UAVs
  int64_t conflicts_resolved = 0;  ///< of those, gone at the next tick with claims
  int64_t agreed_at_end = 0;       ///< checked ticks at the end of the run that all agreed, in a row
  /// A change the allocation must follow (a UAV lost or removed, the true
  /// clusters of the targets changed), and how many allocation periods it
  /// took until all live UAVs held one conflict-free allocation in the true
  /// escape mode again (-1: not within the run).
  struct Change {
    int64_t tick = 0;
    std::string kind;  ///< "uav_lost", "clusters_changed"
    int64_t periods = -1;
  };
  std::vector<Change> changes;
  /// Range-limited radio (uav.comm_range > 0) only: agreement within each
  /// connected component of the true radio graph, which the whole-swarm
  /// measure above cannot reach once the graph splits.
  struct PerComponent {
    int64_t ticks_checked = 0;  ///< complete ticks with a radio graph
    int64_t ticks_agreed = 0;   ///< every component one digest and no slot claimed twice within it
    int64_t components_sum = 0;
    int components_max = 0;
    int64_t graph_changes = 0;      ///< checked ticks whose components differ from the previous one's
    int64_t not_reagreed = 0;       ///< changes after which no checked tick agreed before the run ended
    int64_t reagree_ticks_sum = 0;  ///< over the changes that agreed again
    int64_t reagree_ticks_max = 0;
  };
  PerComponent per_component;
};

/// The oracle (docs/design.md "Oracle"): each period the world solves the
/// allocation on ground truth and scores the UAVs' claimed slots on it.
struct OracleRecord {
  int64_t periods = 0;  ///< ticks with a complete set of claims and targets
  int64_t scored = 0;   ///< of those, the claims were a complete, feasible slot assignment
  int64_t optimal = 0;  ///< scored and within 1e-6 of the optimum
  double gap_sum = 0;   ///< sum over scored periods of (cost - optimum) / optimum
  double gap_max = 0;
  std::map<std::string, int64_t> unscored;  ///< reason -> periods
};

struct RunRecord {
  static constexpr double kNone = std::numeric_limits<double>::infinity();

  Params params;
  int64_t ticks = 0;
  double sim_time = 0;  ///< s
  MissionState state = MissionState::Running;
  std::string reason;                                 ///< "all targets captured", "collision", "timeout", ...
  std::string failure_detail;                         ///< one line naming what failed, empty on success
  std::optional<double> time_to_roundup;              ///< s
  std::map<int, std::optional<double>> capture_time;  ///< target id -> first capture, s
  CollisionCounts collisions;
  double min_clearance_uav_uav = kNone;       ///< m, surface to surface
  double min_clearance_uav_target = kNone;    ///< m
  double min_clearance_uav_obstacle = kNone;  ///< m
  std::vector<UavStats> uavs;                 ///< ascending id
  ClaimAgreement agreement;
  OracleRecord oracle;
  uint64_t auction_bids = 0;  ///< method auction: bids placed by all UAVs
  std::vector<int> uavs_lost;
  std::vector<int> uavs_removed;
  std::vector<Body> bodies;                          ///< final state
  std::vector<Obstacle> obstacles;                   ///< final state
  std::map<int, std::vector<Vec2>> obstacle_tracks;  ///< dynamic obstacle id -> position per tick
  std::vector<TrajectoryRow> rows;
  std::vector<Event> events;
  std::vector<CaptureMark> captures;
  std::map<std::string, std::string> extra;  ///< key -> JSON text, merged into summary.json
};

/// summary.json's content (pretty-printed JSON object).
std::string summary_json(const RunRecord& r);
/// trajectories.csv: `tick,time,id,role,x,y,heading,v,assigned_target`.
std::string trajectories_csv(const RunRecord& r);
/// obstacles.csv: `tick,time,id,kind,x,y,radius` (static at tick 0, dynamic every tick).
std::string obstacles_csv(const RunRecord& r);
/// events.ndjson: one object per line (tick, time, kind, uav_id + detail fields).
std::string events_ndjson(const RunRecord& r);
/// The figure in the main paper's style: (a) the roundup process, (b) its
/// Bezier-smoothed paths, side by side.
std::string trajectories_svg(const RunRecord& r);
/// The paper's snapshot series (Figures 12-13): one panel per time (s), each
/// the run as it stood then (paths so far, poses, obstacles, captures).
std::string snapshots_svg(const RunRecord& r, const std::vector<double>& times);
/// 6, 12, 18, 24, 30 s, or fifths of a shorter run.
std::vector<double> snapshot_times(const RunRecord& r);
/// Writes the files above into `dir` (created if needed); throws
/// std::runtime_error naming the file that could not be written.
void write_run_outputs(const RunRecord& r, const std::string& dir);

}  // namespace roundup::world
