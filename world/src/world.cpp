// The world core's state and its step: the single integrator of every UAV
// ((1)-(2) of the main paper), moving obstacles, lost and rejoining UAVs,
// and the events of the run. Placement (placement.cpp), the sensors
// (sensors.cpp), the referee (referee.cpp), the oracle (oracle.cpp), the
// claims (claims.cpp) and the run record (run_record.cpp) are the World's
// other parts; its private state is world_impl.hpp.
//
// Choices made here (see also report.hpp):
// - Random streams, all derived from Params::seed: 1 static obstacles,
//   2 dynamic obstacles (positions and initial velocities), 3 starts and
//   initial headings, 4 heading perturbation theta_dis, 5 sensor noise (one
//   generator per tick, so sense() may be called any number of times and the
//   trajectories do not depend on it), 6 dynamic-obstacle velocity redraws.
// - Integration: explicit Euler on the pre-step heading, see
//   integrate_unicycle().
// - Lost UAVs (process declared lost) hover in place, are still seen by the
//   others and still count for collisions and enclosure until they are
//   removed after runtime.lost_remove_after seconds.
// - Once the mission has ended, step() does nothing: the record ends there.
#include "roundup/world/world.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <utility>

#include "roundup/world/placement.hpp"
#include "world_impl.hpp"

namespace roundup::world {

using detail::kEps;
using detail::kInf;
using detail::r3;
using detail::role_name;
using nlohmann::json;

// --- kinematics (integrate_unicycle, clamp_into_arena: common/kinematics) ---

bool saturate_command(double& v, double& omega, double v_max, double r_min) {
  bool clipped = false;
  if (!std::isfinite(v)) {
    v = 0;
    clipped = true;
  }
  if (!std::isfinite(omega)) {
    omega = 0;
    clipped = true;
  }
  const double vmax = std::max(0.0, v_max);
  if (v < 0) {
    v = 0;
    clipped = true;
  } else if (v > vmax) {
    v = vmax;
    clipped = true;
  }
  const double w_max = r_min > 0 ? v / r_min : kInf;
  if (omega > w_max) {
    omega = w_max;
    clipped = true;
  } else if (omega < -w_max) {
    omega = -w_max;
    clipped = true;
  }
  return clipped;
}

// --- state ------------------------------------------------------------------

World::World(const Params& p) : p_(p), impl_(std::make_shared<Impl>(p)) {
  Impl& im = *impl_;
  Placement placed = place_world(p_);
  obstacles_ = std::move(placed.obstacles);
  bodies_ = std::move(placed.bodies);
  for (std::size_t k = 0; k < bodies_.size(); ++k) {
    const Body& b = bodies_[k];
    if (b.role == Role::Target) im.targets[b.id] = Impl::TargetRef{};
    roster_.push_back(RosterEntry{b.id, b.role});
    im.index[b.id] = k;
    UavStats st;
    st.id = b.id;
    st.role = b.role;
    im.stats[b.id] = st;
  }
  im.redraw_ticks = redraw_period_ticks(p_.obstacles, p_.time.dt);
  track_clearances();
  record_tick();
}

World::World(const World& other)
    : p_(other.p_),
      tick_(other.tick_),
      state_(other.state_),
      roster_(other.roster_),
      bodies_(other.bodies_),
      obstacles_(other.obstacles_),
      rows_(other.rows_),
      events_(other.events_),
      events_taken_(other.events_taken_),
      extra_(other.extra_),
      impl_(other.impl_ ? std::make_shared<Impl>(*other.impl_) : nullptr) {}

World& World::operator=(const World& other) {
  if (this != &other) {
    World copy(other);
    *this = std::move(copy);
  }
  return *this;
}

World::~World() = default;

int64_t World::sim_time_ns() const { return std::llround(static_cast<double>(tick_) * p_.time.dt * 1e9); }

std::vector<int> World::live_ids() const {
  std::vector<int> out;
  for (const Body& b : bodies_)
    if (b.alive && !b.lost) out.push_back(b.id);
  return out;
}

const Body& World::body(int id) const {
  const auto it = impl_->index.find(id);
  if (it == impl_->index.end()) throw std::out_of_range("no UAV with id " + std::to_string(id));
  return bodies_[it->second];
}

Body& World::body_ref(int id) { return const_cast<Body&>(static_cast<const World*>(this)->body(id)); }

void World::set_pose(int id, const Vec2& position, double heading) {
  Body& b = body_ref(id);
  b.position = position;
  b.heading = wrap_angle(heading);
  if (tick_ == 0) {
    // Still the initial state: the start and the first record move too.
    b.start = position;
    for (TrajectoryRow& r : rows_)
      if (r.tick == 0 && r.id == id) {
        r.position = position;
        r.heading = b.heading;
      }
    impl_->min_uav_uav = impl_->min_uav_target = impl_->min_uav_obstacle = kInf;
    track_clearances();
  }
}

// --- one tick ---------------------------------------------------------------

void World::step(const std::map<int, Command>& cmds) {
  if (finished()) return;
  score_allocation();
  const int64_t now = tick_ + 1;
  for (Body& b : bodies_) {
    if (!b.alive) continue;
    if (b.lost)
      hover_lost(b, now);
    else
      fly(b, command_for(b, cmds));
  }
  move_obstacles();
  referee(now);
  tick_ = now;
  record_tick();
}

void World::hover_lost(Body& b, int64_t now) {
  Impl& im = *impl_;
  b.speed = 0;
  b.omega = 0;
  const double lost_for = static_cast<double>(now - im.lost_tick[b.id]) * p_.time.dt;
  if (lost_for >= p_.runtime.lost_remove_after - kEps) {
    b.alive = false;
    im.removed_ids.push_back(b.id);
    emit(now, "uav_removed", b.id, json{{"role", role_name(b.role)}, {"lost_for_s", r3(lost_for)}}.dump());
  }
}

Command World::command_for(const Body& b, const std::map<int, Command>& cmds) {
  Impl& im = *impl_;
  UavStats& st = im.stats[b.id];
  Command c{b.id, tick_, 0.0, 0.0};
  const auto it = cmds.find(b.id);
  if (it != cmds.end()) {
    c = it->second;
    // Applied, but a command stamped for an earlier tick is stale too.
    if (c.tick >= 0 && c.tick < tick_) ++st.stale_commands;
    im.held[b.id] = c;
  } else {
    ++st.stale_commands;  // zero-order hold
    const auto h = im.held.find(b.id);
    if (h != im.held.end()) c = h->second;
  }
  return c;
}

void World::fly(Body& b, const Command& c) {
  Impl& im = *impl_;
  UavStats& st = im.stats[b.id];
  const double dt = p_.time.dt;
  const double sigma = deg2rad(p_.noise.heading_sigma_deg);
  double v = c.v;
  double w = c.omega;
  const bool mission = b.role == Role::Mission;
  if (saturate_command(v, w, mission ? p_.uav.v_max : p_.target.v_max, mission ? p_.uav.r_min : p_.target.r_min))
    ++st.saturated_commands;
  const double theta_dis = im.process.normal(0.0, sigma);
  const Vec2 before = b.position;
  integrate_unicycle(b.position, b.heading, v, w, theta_dis, dt);
  if (clamp_into_arena(b.position, b.radius, p_.arena)) ++st.wall_contacts;
  b.speed = v;
  b.omega = w;
  st.path_length += (b.position - before).norm();
  st.turning += std::abs(w) * dt;
}

void World::move_obstacles() {
  Impl& im = *impl_;
  const double dt = p_.time.dt;
  const bool redraw = im.redraw_ticks > 0 && tick_ > 0 && tick_ % im.redraw_ticks == 0;
  for (Obstacle& o : obstacles_) {
    if (!o.dynamic) continue;
    if (redraw) {
      const double vx = im.redraw.uniform(p_.obstacles.dynamic_v_lo, p_.obstacles.dynamic_v_hi);
      const double vy = im.redraw.uniform(p_.obstacles.dynamic_v_lo, p_.obstacles.dynamic_v_hi);
      o.velocity = Vec2(vx, vy);
    }
    o.position += o.velocity * dt;
    const double hi[2] = {p_.arena.width - o.radius, p_.arena.height - o.radius};
    for (int k = 0; k < 2; ++k) {
      if (o.position[k] < o.radius)
        o.velocity[k] = std::abs(o.velocity[k]);
      else if (o.position[k] > hi[k])
        o.velocity[k] = -std::abs(o.velocity[k]);
      o.position[k] = reflect_axis(o.position[k], o.radius, hi[k]);
    }
  }
}

void World::record_tick() {
  const double t = time();
  for (const Body& b : bodies_)
    if (b.alive)
      rows_.push_back(TrajectoryRow{tick_, t, b.id, b.role, b.position, b.heading, b.speed, b.assigned_target});
  for (const Obstacle& o : obstacles_)
    if (o.dynamic) impl_->obstacle_tracks[o.id].push_back(o.position);
}

void World::emit(int64_t tick, const std::string& kind, int uav_id, const std::string& detail) {
  Event e;
  e.tick = tick;
  e.sim_time_ns = std::llround(static_cast<double>(tick) * p_.time.dt * 1e9);
  e.kind = kind;
  e.uav_id = uav_id;
  e.detail = detail;
  events_.push_back(std::move(e));
}

// --- inputs besides commands --------------------------------------------------

bool World::rejoin(int id, const std::string& reason) {
  Impl& im = *impl_;
  const auto it = im.index.find(id);
  if (it == im.index.end() || finished()) return false;
  Body& b = bodies_[it->second];
  if (!b.lost || b.landed) return false;
  const bool was_removed = !b.alive;
  b.lost = false;
  b.alive = true;
  b.speed = 0;
  b.omega = 0;
  im.held.erase(id);  // no old command is held for it
  im.lost_tick.erase(id);
  im.removed_ids.erase(std::remove(im.removed_ids.begin(), im.removed_ids.end(), id), im.removed_ids.end());
  emit(tick_, "uav_rejoined", id,
       json{{"role", role_name(b.role)},
            {"reason", reason},
            {"was_removed", was_removed},
            {"x", r3(b.position.x())},
            {"y", r3(b.position.y())}}
           .dump());
  return true;
}

void World::mark_lost(int id, const std::string& reason) {
  Impl& im = *impl_;
  const auto it = im.index.find(id);
  if (it == im.index.end()) return;
  Body& b = bodies_[it->second];
  if (!b.alive || b.lost) return;
  b.lost = true;
  b.speed = 0;
  b.omega = 0;
  im.lost_tick[id] = tick_;
  im.lost_ids.push_back(id);
  emit(tick_, "uav_lost", id, json{{"role", role_name(b.role)}, {"reason", reason}}.dump());
  if (finished() || b.role != Role::Mission) return;
  for (const Body& o : bodies_)
    if (o.role == Role::Mission && o.alive && !o.lost) return;
  end_mission(tick_, MissionState::Failed, "no mission UAVs left",
              "every mission UAV was lost (last: uav " + std::to_string(id) + ", " + reason + ")");
}

// --- outputs ----------------------------------------------------------------

Status World::status() const {
  Status s;
  s.tick = tick_;
  s.state = state_;
  s.reason = impl_->reason;
  for (const Body& b : bodies_) {
    if (b.role != Role::Target) continue;
    const Impl::TargetRef& tr = impl_->targets.at(b.id);
    TargetStatus ts;
    ts.target_id = b.id;
    ts.captured = tr.captured;
    ts.landed = b.landed;
    ts.captured_tick = tr.captured_tick;
    s.targets.push_back(ts);
  }
  return s;
}

std::vector<Event> World::take_new_events() {
  std::vector<Event> out(events_.begin() + static_cast<std::ptrdiff_t>(events_taken_), events_.end());
  events_taken_ = events_.size();
  return out;
}

void World::set_extra(const std::string& key, const std::string& json_value) { extra_[key] = json_value; }

}  // namespace roundup::world
