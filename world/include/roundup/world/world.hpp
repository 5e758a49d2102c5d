// The world core: single integrator of every UAV (unicycle (1)-(2) with the
// heading perturbation), obstacles, simulated sensors, referee and the run
// record. Pure C++, no DDS: the DDS node (world_node.hpp) and the tests
// drive it. Deterministic for a given Params (seed included).
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "roundup/common/kinematics.hpp"
#include "roundup/common/messages.hpp"
#include "roundup/common/params.hpp"

namespace roundup::world {

struct Body {
  int id = 0;
  Role role = Role::Mission;
  Vec2 position{0, 0};
  double heading = 0;  ///< rad
  double speed = 0;    ///< m/s, last applied v
  double omega = 0;    ///< rad/s, last applied omega
  double radius = 1;
  bool alive = true;         ///< false once lost (removed) or landed
  bool lost = false;         ///< its process was declared lost
  bool landed = false;       ///< target taken out after capture (on_capture: land)
  int assigned_target = -1;  ///< from its latest claim (mission UAVs)
  Vec2 start{0, 0};
};

struct Obstacle {
  int id = 0;
  Vec2 position{0, 0};
  Vec2 velocity{0, 0};
  double radius = 0;
  bool dynamic = false;
};

struct RunRecord;  // report.hpp

/// One row of trajectories.csv.
struct TrajectoryRow {
  int64_t tick;
  double time;
  int id;
  Role role;
  Vec2 position;
  double heading;
  double speed;
  int assigned_target;
};

// integrate_unicycle and clamp_into_arena: roundup/common/kinematics.hpp.
/// Saturate a command to the UAV's limits; returns true if it had to.
bool saturate_command(double& v, double& omega, double v_max, double r_min);

class World {
 public:
  /// Places starts and obstacles from the seed (uniform in
  /// [start.min, start.max]^2 with clearance). Throws std::runtime_error
  /// naming what does not fit if placement fails.
  explicit World(const Params& p);
  /// Copies are independent (the implementation state is deep-copied).
  World(const World& other);
  World& operator=(const World& other);
  World(World&&) = default;
  World& operator=(World&&) = default;
  ~World();

  const Params& params() const { return p_; }
  int64_t tick() const { return tick_; }
  double time() const { return static_cast<double>(tick_) * p_.time.dt; }
  int64_t sim_time_ns() const;
  const std::vector<RosterEntry>& roster() const { return roster_; }
  const std::vector<Body>& bodies() const { return bodies_; }
  const std::vector<Obstacle>& obstacles() const { return obstacles_; }
  /// Ids the world still integrates and expects commands from (ascending).
  std::vector<int> live_ids() const;

  /// Sensor frames of every live UAV for the current tick (own noisy pose,
  /// targets / UAVs within sensing range, obstacles within range), ascending id.
  std::vector<SensorFrame> sense();

  /// Apply one tick: each live UAV uses its command in `cmds`, or holds its
  /// previous one (zero-order hold; counted as stale) when absent; lost UAVs
  /// hover. Integrates, moves obstacles, referees, records, advances tick.
  void step(const std::map<int, Command>& cmds);

  /// Record a mission UAV's claim of this tick (assignment, agreement).
  void record_claim(const Claim& c);
  /// Declare a UAV's process lost (it hovers, removed after
  /// runtime.lost_remove_after seconds).
  void mark_lost(int id, const std::string& reason);
  /// A lost UAV's process is back (a restart): it is live again from the
  /// next tick, where it hovers (or, if it was removed already, where it
  /// was removed). Returns false (and does nothing) if `id` is not lost or
  /// the mission has ended.
  bool rejoin(int id, const std::string& reason);

  bool finished() const { return state_ == MissionState::Succeeded || state_ == MissionState::Failed; }
  MissionState state() const { return state_; }
  Status status() const;
  /// Events since the last call (also kept for events.ndjson).
  std::vector<Event> take_new_events();
  const std::vector<TrajectoryRow>& trajectory() const { return rows_; }

  /// Extra fields for summary.json (wall time, DDS counters, ...), merged in
  /// by write_outputs.
  void set_extra(const std::string& key, const std::string& json_value);
  /// Writes summary.json, trajectories.csv, events.ndjson, trajectories.svg
  /// (raw and Bezier-smoothed panels) into `dir` (created if needed).
  void write_outputs(const std::string& dir) const;
  /// summary.json's content.
  std::string summary_json() const;
  /// Everything the outputs are made of (report.hpp), for tools and tests.
  RunRecord run_record() const;

  /// The body with this id; throws std::out_of_range if there is none.
  const Body& body(int id) const;
  /// For tests and tools: put a body at `position` with `heading` (rad), as
  /// if it had been there all along (no path length, no events).
  void set_pose(int id, const Vec2& position, double heading);

 private:
  /// The oracle for the claims of this tick, and the true clusters (the
  /// start of step(), on the state the claims were decided on; oracle.cpp).
  void score_allocation();
  // The implementation's state; see world_impl.hpp.
  Params p_;
  int64_t tick_ = 0;
  MissionState state_ = MissionState::Running;
  std::vector<RosterEntry> roster_;
  std::vector<Body> bodies_;
  std::vector<Obstacle> obstacles_;
  std::vector<TrajectoryRow> rows_;
  std::vector<Event> events_;
  std::size_t events_taken_ = 0;
  std::map<std::string, std::string> extra_;

  Body& body_ref(int id);
  void emit(int64_t tick, const std::string& kind, int uav_id, const std::string& detail);
  /// The referee (referee.cpp): collisions, captures, the end of the mission.
  void referee(int64_t now);
  /// New contacts of this tick as collision events; returns the first one
  /// involving a mission UAV ("" if none), which fails the mission.
  std::string referee_collisions(int64_t now);
  /// Enclosures held for t_hold become captures; broken ones are lost again.
  void referee_captures(int64_t now);
  /// Success (every remaining target captured), no targets left, or timeout.
  void referee_mission_end(int64_t now);
  void end_mission(int64_t now, MissionState state, const std::string& reason, const std::string& detail);
  void track_clearances();
  void record_tick();
  /// step() of one body: a lost one hovers (and is removed in time), a live
  /// one flies its command of this tick, or holds its previous one.
  void hover_lost(Body& b, int64_t now);
  Command command_for(const Body& b, const std::map<int, Command>& cmds);
  void fly(Body& b, const Command& c);
  /// Dynamic obstacles: velocity redrawn every redraw_period, reflected at the walls.
  void move_obstacles();

  struct Impl;
  std::shared_ptr<Impl> impl_;
};

}  // namespace roundup::world
