// The world core: placement from the seed, the single integrator of every
// UAV ((1)-(2) of the main paper), moving obstacles, simulated sensors, the
// referee (DESIGN.md "Roundup success") and the run record.
//
// Choices made here (see also report.hpp):
// - Random streams, all derived from Params::seed: 1 static obstacles,
//   2 dynamic obstacles (positions and initial velocities), 3 starts and
//   initial headings, 4 heading perturbation theta_dis, 5 sensor noise (one
//   generator per tick, so sense() may be called any number of times and the
//   trajectories do not depend on it), 6 dynamic-obstacle velocity redraws.
// - Integration: explicit Euler on the pre-step heading, see
//   integrate_unicycle().
// - Collisions are counted once per contact episode. A collision involving a
//   mission UAV fails the mission; target-obstacle and target-target contacts
//   are counted but do not (targets are not ours to fly).
// - Lost UAVs (process declared lost) hover in place, are still seen by the
//   others and still count for collisions and enclosure until they are
//   removed after runtime.lost_remove_after seconds.
// - Once the mission has ended, step() does nothing: the record ends there.
#include "roundup/world/world.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <utility>

#include "roundup/allocator/allocation.hpp"
#include "roundup/common/rng.hpp"
#include "roundup/world/referee.hpp"
#include "roundup/world/report.hpp"

namespace roundup::world {

using nlohmann::json;

namespace {

constexpr uint64_t kStaticStream = 1;
constexpr uint64_t kDynamicStream = 2;
constexpr uint64_t kStartStream = 3;
constexpr uint64_t kProcessStream = 4;
constexpr uint64_t kSensorStream = 5;
constexpr uint64_t kRedrawStream = 6;

constexpr double kSenseHeadingSigmaDeg = 1.0;  ///< noise on the sensed own heading
constexpr int kDrawsPerItem = 2000;            ///< rejection-sampling draws per placed item
constexpr int kSetAttempts = 30;               ///< restarts of a whole placement
constexpr double kTargetMinFromUavs = 30.0;    ///< m, so that no target is captured at t = 0
constexpr double kEps = 1e-9;
constexpr double kInf = std::numeric_limits<double>::infinity();

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

/// Event details in millimetres / milliseconds are plenty.
double r3(double v) { return std::round(v * 1e3) / 1e3; }

std::string box_text(const StartParams& s) { return "[" + num(s.min) + "," + num(s.max) + "]^2"; }

double surface_gap(const Vec2& a, double ra, const Vec2& b, double rb) {
  return (a - b).norm() - ra - rb;
}

Vec2 draw_in_box(Rng& rng, const StartParams& s) {
  const double x = rng.uniform(s.min, s.max);
  const double y = rng.uniform(s.min, s.max);
  return Vec2(x, y);
}

bool in_box(const Vec2& c, const StartParams& s) {
  return c.x() >= s.min && c.x() <= s.max && c.y() >= s.min && c.y() <= s.max;
}

bool clear_of(const Vec2& c, double r, const std::vector<Obstacle>& obstacles, double clearance) {
  for (const Obstacle& o : obstacles)
    if (surface_gap(c, r, o.position, o.radius) < clearance) return false;
  return true;
}

/// A start keeps `clearance` from every obstacle and, for a dynamic one,
/// from where its drawn velocity takes it within `lead` seconds (ours,
/// `start.dynamic_lead`). A UAV starts hovering, and a unicycle cannot turn
/// in place: one drawn 5 m in front of a dynamic obstacle that comes at it,
/// its nose towards it, is hit before it can turn away (a turn of radius
/// R_min 5 m sweeps 5 m forward). Those starts were 3 of the 13 collision
/// runs of 13 scenarios x 400 seeds, all within the first second.
bool start_clear_of(const Vec2& c, double r, const std::vector<Obstacle>& obstacles, double clearance,
                    double lead) {
  if (!clear_of(c, r, obstacles, clearance)) return false;
  constexpr double kStep = 0.1;  // s
  for (const Obstacle& o : obstacles) {
    if (!o.dynamic) continue;
    for (int s = 1; s * kStep <= lead + 1e-9; ++s)
      if (surface_gap(c, r, o.position + o.velocity * (s * kStep), o.radius) < clearance) return false;
  }
  return true;
}

/// For the placement errors: what start_clear_of asks of dynamic obstacles.
std::string lead_text(const Params& p, const std::vector<Obstacle>& obstacles) {
  const bool any_dynamic =
      std::any_of(obstacles.begin(), obstacles.end(), [](const Obstacle& o) { return o.dynamic; });
  if (!any_dynamic || p.start.dynamic_lead <= 0.0) return "";
  return ", each start also clear of the dynamic obstacles' next " + num(p.start.dynamic_lead) +
         " s (start.dynamic_lead)";
}

/// Non-overlapping obstacles with centres uniform in the start box.
std::vector<Obstacle> place_obstacles(Rng& rng, const Params& p, int count, double radius,
                                      bool dynamic, const std::vector<Obstacle>& existing,
                                      int first_id) {
  for (int attempt = 0; attempt < kSetAttempts; ++attempt) {
    std::vector<Obstacle> out;
    bool ok = true;
    for (int i = 0; i < count && ok; ++i) {
      ok = false;
      for (int d = 0; d < kDrawsPerItem && !ok; ++d) {
        const Vec2 c = draw_in_box(rng, p.start);
        if (!clear_of(c, radius, existing, 0.0) || !clear_of(c, radius, out, 0.0)) continue;
        Obstacle o;
        o.id = first_id + i;
        o.position = c;
        o.radius = radius;
        o.dynamic = dynamic;
        if (dynamic) {
          const double vx = rng.uniform(p.obstacles.dynamic_v_lo, p.obstacles.dynamic_v_hi);
          const double vy = rng.uniform(p.obstacles.dynamic_v_lo, p.obstacles.dynamic_v_hi);
          o.velocity = Vec2(vx, vy);
        }
        out.push_back(o);
        ok = true;
      }
    }
    if (ok) return out;
  }
  std::string what = "cannot place " + std::to_string(count) + (dynamic ? " dynamic" : " static") +
                     " obstacles of radius " + num(radius) + " m without overlap in " +
                     box_text(p.start);
  if (!existing.empty()) what += " among " + std::to_string(existing.size()) + " obstacles";
  throw std::runtime_error(what);
}

/// Mission UAV starts: in the start box, start.clearance from every obstacle
/// surface and from the other starts (surface to surface).
std::vector<Vec2> place_mission(Rng& rng, const Params& p, const std::vector<Obstacle>& obstacles) {
  const double r = p.uav.radius;
  const double clr = p.start.clearance;
  for (int attempt = 0; attempt < kSetAttempts; ++attempt) {
    std::vector<Vec2> out;
    bool ok = true;
    for (int i = 0; i < p.uav.count && ok; ++i) {
      ok = false;
      for (int d = 0; d < kDrawsPerItem && !ok; ++d) {
        const Vec2 c = draw_in_box(rng, p.start);
        if (!start_clear_of(c, r, obstacles, clr, p.start.dynamic_lead)) continue;
        bool free = true;
        for (const Vec2& q : out) free = free && surface_gap(c, r, q, r) >= clr;
        if (!free) continue;
        out.push_back(c);
        ok = true;
      }
    }
    if (ok) return out;
  }
  throw std::runtime_error(
      "cannot place " + std::to_string(p.uav.count) + " mission UAVs with clearance " + num(clr) +
      " m in " + box_text(p.start) + " among " + std::to_string(obstacles.size()) + " obstacles" +
      lead_text(p, obstacles));
}

/// Offsets of a compact formation with `spacing` between neighbours: the
/// first n points of a hexagonal lattice spiral (1 point, 2 a line, 3 a
/// triangle, 7 a hexagon), centred on their centroid.
std::vector<Vec2> formation_offsets(int n, double spacing) {
  std::vector<Vec2> lattice;
  const int rings = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n)))) + 1;
  for (int i = -rings; i <= rings; ++i)
    for (int j = -rings; j <= rings; ++j)
      lattice.emplace_back(spacing * (i + 0.5 * j), spacing * (std::sqrt(3.0) / 2.0) * j);
  auto key = [](const Vec2& v) {
    double a = std::atan2(v.y(), v.x());
    if (a < -kEps) a += 2.0 * kPi;
    return std::make_pair(std::round(v.norm() * 1e6), std::round(a * 1e6));
  };
  std::sort(lattice.begin(), lattice.end(),
            [&](const Vec2& a, const Vec2& b) { return key(a) < key(b); });
  std::vector<Vec2> out(lattice.begin(), lattice.begin() + n);
  Vec2 centroid(0, 0);
  for (const Vec2& v : out) centroid += v;
  centroid /= std::max(n, 1);
  for (Vec2& v : out) v -= centroid;
  return out;
}

/// Sub-group sizes of the targets in id order for the escape mode.
std::vector<int> target_groups(const TargetParams& tp) {
  const int m = tp.count;
  if (m <= 0) return {};
  switch (tp.escape) {
    case EscapeMode::Dispersed:
      return std::vector<int>(static_cast<std::size_t>(m), 1);
    case EscapeMode::Formation:
      return {m};
    case EscapeMode::Group:
      break;
  }
  std::vector<int> g = tp.groups;
  if (g.empty()) g = m > 1 ? std::vector<int>{m - 1, 1} : std::vector<int>{1};
  int sum = 0;
  for (int s : g) {
    if (s <= 0) throw std::runtime_error("target.groups: every sub-group needs at least 1 target");
    sum += s;
  }
  if (sum != m)
    throw std::runtime_error("target.groups sums to " + std::to_string(sum) +
                             ", not target.count = " + std::to_string(m));
  return g;
}

/// Target starts for the escape mode; empty if they did not fit around
/// these mission starts (the caller re-places the mission UAVs).
std::vector<Vec2> place_targets(Rng& rng, const Params& p, const std::vector<Obstacle>& obstacles,
                                const std::vector<Vec2>& mission) {
  const std::vector<int> groups = target_groups(p.target);
  const double r = p.target.radius;
  const double from_uavs =
      std::max(kTargetMinFromUavs, p.mission.capture_radius + p.start.clearance);
  const double r_form = p.allocation.r_form;
  int max_size = 1;
  for (int s : groups) max_size = std::max(max_size, s);
  // Members of different sub-groups are far enough apart that single-linkage
  // clustering at r_form keeps them apart; group centres also leave room.
  const double member_sep = 1.5 * r_form;
  const double centre_sep = p.target.escape == EscapeMode::Group
                                ? 2.0 * r_form + max_size * p.target.formation_spacing
                                : 0.0;
  auto member_ok = [&](const Vec2& c, const std::vector<Vec2>& placed) {
    if (!in_box(c, p.start) || !start_clear_of(c, r, obstacles, p.start.clearance, p.start.dynamic_lead))
      return false;
    for (const Vec2& q : mission)
      if ((c - q).norm() < from_uavs) return false;
    for (const Vec2& q : placed)
      if ((c - q).norm() < member_sep) return false;
    return true;
  };
  std::vector<Vec2> out;
  std::vector<Vec2> centres;
  for (int size : groups) {
    const std::vector<Vec2> shape = formation_offsets(size, p.target.formation_spacing);
    bool ok = false;
    for (int d = 0; d < kDrawsPerItem && !ok; ++d) {
      const Vec2 centre = draw_in_box(rng, p.start);
      const double rot = rng.uniform(-kPi, kPi);
      bool free = true;
      for (const Vec2& c : centres) free = free && (centre - c).norm() >= centre_sep;
      if (!free) continue;
      const Eigen::Rotation2Dd R(rot);
      std::vector<Vec2> members;
      for (const Vec2& s : shape) {
        const Vec2 c = centre + R * s;
        if (!member_ok(c, out)) {
          free = false;
          break;
        }
        members.push_back(c);
      }
      if (!free) continue;
      centres.push_back(centre);
      out.insert(out.end(), members.begin(), members.end());
      ok = true;
    }
    if (!ok) return {};
  }
  return out;
}

const char* role_name(Role r) { return r == Role::Mission ? "mission" : "target"; }

std::string body_name(const Body& b) {
  return (b.role == Role::Mission ? "uav " : "target ") + std::to_string(b.id);
}

}  // namespace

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

struct World::Impl {
  explicit Impl(const Params& p) : process(p.seed, kProcessStream), redraw(p.seed, kRedrawStream) {}

  struct TargetRef {
    int64_t enclosed_since = -1;  ///< first tick of the current enclosure
    bool captured = false;
    int64_t captured_tick = -1;  ///< tick of the current capture
    int64_t first_capture_tick = -1;
  };
  struct ClaimRec {
    uint64_t digest = 0;
    uint64_t input = 0;
    int target = -1;
    int cluster = -1;
    int slot = -1;
    int mode = 0;
    double cost = 0;
  };

  Rng process;
  Rng redraw;
  int64_t redraw_ticks = 0;
  std::map<int, std::size_t> index;  ///< body id -> index in bodies_
  std::map<int, UavStats> stats;     ///< body id -> counters
  std::map<int, Command> held;       ///< last command received per body
  std::map<int, int> last_target;    ///< last non-negative claimed target per mission UAV
  std::map<int, int64_t> last_claim_tick;
  std::map<int, int64_t> lost_tick;
  std::map<int, TargetRef> targets;
  std::set<std::pair<int, int>> contacts;  ///< (body, body) or (body, -obstacle id)
  CollisionCounts collisions;
  double min_uav_uav = kInf;
  double min_uav_target = kInf;
  double min_uav_obstacle = kInf;
  std::optional<int64_t> roundup_tick;
  std::string reason;
  std::string failure_detail;
  std::vector<int> lost_ids;
  std::vector<int> removed_ids;
  std::map<int64_t, std::map<int, ClaimRec>> claims;  ///< tick -> uav -> claim
  int64_t claims_received = 0;
  std::map<int, uint64_t> auction_bids;       ///< per UAV, its latest count
  // Ground truth per tick, for the oracle and the re-agreement metric.
  std::map<int64_t, uint64_t> truth_groups;   ///< tick -> digest of the true clusters
  std::map<int64_t, int> truth_mode;          ///< tick -> true escape mode
  std::map<int, int> oracle_previous;         ///< uav -> target of its previous scored claim
  OracleRecord oracle;
  std::vector<CaptureMark> captures;
  std::map<int, std::vector<Vec2>> obstacle_tracks;
};

World::World(const Params& p) : p_(p), impl_(std::make_shared<Impl>(p)) {
  Impl& im = *impl_;
  // Obstacles: static, then dynamic (ids 1..s, s+1..s+d).
  {
    Rng rs(p_.seed, kStaticStream);
    obstacles_ = place_obstacles(rs, p_, p_.obstacles.static_count, p_.obstacles.static_radius,
                                 false, {}, 1);
    Rng rd(p_.seed, kDynamicStream);
    const auto dyn =
        place_obstacles(rd, p_, p_.obstacles.dynamic_count, p_.obstacles.dynamic_radius, true,
                        obstacles_, p_.obstacles.static_count + 1);
    obstacles_.insert(obstacles_.end(), dyn.begin(), dyn.end());
  }
  // Starts: mission UAVs, then the targets around them (re-placing the
  // mission UAVs when the targets do not fit).
  Rng rng(p_.seed, kStartStream);
  std::vector<Vec2> mission;
  std::vector<Vec2> targets;
  for (int attempt = 0; attempt < kSetAttempts && (targets.empty() && p_.target.count > 0);
       ++attempt) {
    mission = place_mission(rng, p_, obstacles_);
    targets = place_targets(rng, p_, obstacles_, mission);
  }
  if (p_.target.count <= 0) mission = place_mission(rng, p_, obstacles_);
  if (p_.target.count > 0 && targets.empty())
    throw std::runtime_error(
        "cannot place " + std::to_string(p_.target.count) + " targets (" +
        to_string(p_.target.escape) + " escape, " + num(1.5 * p_.allocation.r_form) +
        " m between sub-groups, " +
        num(std::max(kTargetMinFromUavs, p_.mission.capture_radius + p_.start.clearance)) +
        " m from every mission UAV, clearance " + num(p_.start.clearance) + " m) in " +
        box_text(p_.start) + " among " + std::to_string(obstacles_.size()) + " obstacles and " +
        std::to_string(p_.uav.count) + " mission UAVs" + lead_text(p_, obstacles_));

  for (int i = 0; i < p_.uav.count; ++i) {
    Body b;
    b.id = mission_id(i);
    b.role = Role::Mission;
    b.position = b.start = mission[static_cast<std::size_t>(i)];
    b.heading = rng.uniform(-kPi, kPi);
    b.radius = p_.uav.radius;
    bodies_.push_back(b);
  }
  for (int j = 0; j < p_.target.count; ++j) {
    Body b;
    b.id = target_id(j);
    b.role = Role::Target;
    b.position = b.start = targets[static_cast<std::size_t>(j)];
    b.heading = rng.uniform(-kPi, kPi);
    b.radius = p_.target.radius;
    bodies_.push_back(b);
    im.targets[b.id] = Impl::TargetRef{};
  }
  for (std::size_t k = 0; k < bodies_.size(); ++k) {
    const Body& b = bodies_[k];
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

int64_t World::sim_time_ns() const {
  return std::llround(static_cast<double>(tick_) * p_.time.dt * 1e9);
}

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

Body& World::body_ref(int id) {
  return const_cast<Body&>(static_cast<const World*>(this)->body(id));
}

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

// --- sensors ----------------------------------------------------------------

std::vector<SensorFrame> World::sense() {
  // One generator per tick: the frames of a tick are the same however often
  // they are asked for.
  Rng rng(p_.seed, (static_cast<uint64_t>(tick_) << 8) | kSensorStream);
  const double ps = p_.noise.position_sigma;
  const double vs = p_.noise.velocity_sigma;
  auto noisy = [&](const Vec2& v, double sigma) {
    const double x = v.x() + rng.normal(0.0, sigma);
    const double y = v.y() + rng.normal(0.0, sigma);
    return Vec2(x, y);
  };
  std::vector<SensorFrame> frames;
  for (const Body& b : bodies_) {
    if (!b.alive || b.lost) continue;
    SensorFrame f;
    f.uav_id = b.id;
    f.tick = tick_;
    f.sim_time_ns = sim_time_ns();
    // Sensor model (ours, documented in docs/design-notes.md): the UAV's own
    // position error e ~ N(0, position_sigma) (GPS) is shared by every
    // detection of the frame, which adds only relative_sigma of its own
    // (onboard relative sensing), so each sensed position is off by about
    // position_sigma in the arena frame as DESIGN.md says, while distances
    // to nearby obstacles and UAVs are accurate to relative_sigma.
    const Vec2 own_error = noisy(Vec2(0, 0), ps);
    f.position = b.position + own_error;
    f.heading = wrap_angle(b.heading + rng.normal(0.0, deg2rad(kSenseHeadingSigmaDeg)));
    f.speed = b.speed;
    const double range = b.role == Role::Mission ? p_.uav.sensing_range : p_.target.sensing_range;
    for (const Body& o : bodies_) {
      if (o.id == b.id || !o.alive) continue;  // lost-but-hovering bodies are still there
      if ((o.position - b.position).norm() > range) continue;
      Detection d;
      d.uav_id = o.id;
      d.position = noisy(o.position + own_error, p_.noise.relative_sigma);
      d.velocity = noisy(o.speed * Vec2(std::cos(o.heading), std::sin(o.heading)), vs);
      (o.role == Role::Target ? f.targets : f.uavs).push_back(d);
    }
    for (const Obstacle& o : obstacles_) {
      if ((o.position - b.position).norm() - o.radius > range) continue;
      ObstacleDetection d;
      d.obstacle_id = o.id;
      d.position = noisy(o.position + own_error, p_.noise.relative_sigma);
      d.velocity = o.dynamic ? noisy(o.velocity, vs) : o.velocity;
      d.radius = o.radius;
      d.dynamic = o.dynamic;
      f.obstacles.push_back(d);
    }
    frames.push_back(std::move(f));
  }
  return frames;
}

// --- one tick ---------------------------------------------------------------

void World::score_allocation() {
  Impl& im = *impl_;
  // Ground truth of this tick: live mission UAVs and targets.
  std::vector<allocator::PursuerState> ps;
  std::vector<allocator::TargetTrack> ts;
  for (const Body& b : bodies_) {
    if (!b.alive || b.lost || b.landed) continue;
    if (b.role == Role::Mission) {
      const auto prev = im.oracle_previous.find(b.id);
      ps.push_back(allocator::PursuerState{b.id, b.position, prev == im.oracle_previous.end() ? -1 : prev->second});
    } else {
      allocator::TargetTrack t;
      t.id = b.id;
      t.position = b.position;
      t.velocity = b.speed * Vec2(std::cos(b.heading), std::sin(b.heading));
      t.stamp_tick = tick_;
      ts.push_back(t);
    }
  }
  {
    const auto groups = allocator::cluster_targets(ts, p_.allocation.r_form);
    Fnv1a h;
    for (const auto& g : groups) {
      h.add(static_cast<int32_t>(g.size()));
      for (int i : g) h.add(static_cast<int32_t>(ts[static_cast<std::size_t>(i)].id));
    }
    im.truth_groups[tick_] = h.value();
    im.truth_mode[tick_] = static_cast<int>(allocator::classify(groups));
  }
  const auto claims_it = im.claims.find(tick_);
  if (claims_it == im.claims.end() || ps.empty() || ts.empty()) return;
  const auto& by_uav = claims_it->second;
  for (const auto& p : ps)
    if (!by_uav.count(p.id)) return;  // incomplete: not a period we can score
  ++im.oracle.periods;
  const allocator::SlotProblem truth =
      allocator::build_slot_problem(ps, ts, tick_, p_.time.dt, p_.allocation, p_.arena);
  std::vector<allocator::Pin> claimed;
  for (const auto& p : ps) {
    const Impl::ClaimRec& c = by_uav.at(p.id);
    claimed.push_back(allocator::Pin{p.id, c.cluster, c.slot});
  }
  for (const auto& p : ps) {
    const int t = by_uav.at(p.id).target;
    if (t >= 0) im.oracle_previous[p.id] = t;
  }
  const allocator::Score sc = allocator::score_against(truth, claimed);
  if (!sc.feasible) {
    std::string kind = "slot not in the true layout";
    if (sc.reason.find("two UAVs") != std::string::npos) kind = "two UAVs on one slot";
    else if (sc.reason.find("without a slot") != std::string::npos) kind = "a UAV without a slot";
    ++im.oracle.unscored[kind];
    return;
  }
  double opt = 0;
  const std::vector<int> col = allocator::solve_assignment(truth.cost);
  for (std::size_t i = 0; i < col.size(); ++i)
    if (col[i] >= 0) opt += truth.cost(static_cast<Eigen::Index>(i), col[i]);
  const double gap = opt > 1e-9 ? std::max(0.0, sc.cost - opt) / opt : 0.0;
  ++im.oracle.scored;
  if (sc.cost <= opt + 1e-6) ++im.oracle.optimal;
  im.oracle.gap_sum += gap;
  im.oracle.gap_max = std::max(im.oracle.gap_max, gap);
}

void World::step(const std::map<int, Command>& cmds) {
  if (finished()) return;
  Impl& im = *impl_;
  score_allocation();
  const double dt = p_.time.dt;
  const int64_t now = tick_ + 1;
  const double sigma = deg2rad(p_.noise.heading_sigma_deg);

  for (Body& b : bodies_) {
    if (!b.alive) continue;
    UavStats& st = im.stats[b.id];
    if (b.lost) {
      b.speed = 0;
      b.omega = 0;
      const double lost_for = static_cast<double>(now - im.lost_tick[b.id]) * dt;
      if (lost_for >= p_.runtime.lost_remove_after - kEps) {
        b.alive = false;
        im.removed_ids.push_back(b.id);
        emit(now, "uav_removed", b.id,
             json{{"role", role_name(b.role)}, {"lost_for_s", r3(lost_for)}}.dump());
      }
      continue;
    }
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
    double v = c.v;
    double w = c.omega;
    const bool mission = b.role == Role::Mission;
    if (saturate_command(v, w, mission ? p_.uav.v_max : p_.target.v_max,
                         mission ? p_.uav.r_min : p_.target.r_min))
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

  // Dynamic obstacles: velocity redrawn every redraw_period, reflected at the walls.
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

  referee(now);
  tick_ = now;
  record_tick();
}

void World::record_tick() {
  const double t = time();
  for (const Body& b : bodies_)
    if (b.alive)
      rows_.push_back(
          TrajectoryRow{tick_, t, b.id, b.role, b.position, b.heading, b.speed, b.assigned_target});
  for (const Obstacle& o : obstacles_)
    if (o.dynamic) impl_->obstacle_tracks[o.id].push_back(o.position);
}

// --- referee ----------------------------------------------------------------

void World::track_clearances() {
  Impl& im = *impl_;
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    const Body& a = bodies_[i];
    if (!a.alive || a.role != Role::Mission) continue;
    for (std::size_t j = 0; j < bodies_.size(); ++j) {
      const Body& b = bodies_[j];
      if (j == i || !b.alive) continue;
      const double gap = surface_gap(a.position, a.radius, b.position, b.radius);
      if (b.role == Role::Mission) {
        if (j > i) im.min_uav_uav = std::min(im.min_uav_uav, gap);
      } else {
        im.min_uav_target = std::min(im.min_uav_target, gap);
      }
    }
    for (const Obstacle& o : obstacles_)
      im.min_uav_obstacle =
          std::min(im.min_uav_obstacle, surface_gap(a.position, a.radius, o.position, o.radius));
  }
}

void World::referee(int64_t now) {
  Impl& im = *impl_;
  const double t_now = static_cast<double>(now) * p_.time.dt;
  char where[64];
  std::snprintf(where, sizeof where, " at t=%.1f s", t_now);

  // Collisions, once per contact episode.
  std::set<std::pair<int, int>> contacts;
  std::string mission_collision;
  auto report = [&](const std::string& kind, int a, const json& detail, const std::string& text) {
    emit(now, "collision", a, detail.dump());
    if (kind == "uav_uav")
      ++im.collisions.uav_uav;
    else if (kind == "uav_target")
      ++im.collisions.uav_target;
    else if (kind == "uav_obstacle")
      ++im.collisions.uav_obstacle;
    else if (kind == "target_obstacle")
      ++im.collisions.target_obstacle;
    else
      ++im.collisions.target_target;
    if (kind.rfind("uav_", 0) == 0 && mission_collision.empty()) mission_collision = text + where;
  };
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    const Body& a = bodies_[i];
    if (!a.alive) continue;
    for (std::size_t j = i + 1; j < bodies_.size(); ++j) {
      const Body& b = bodies_[j];
      if (!b.alive) continue;
      const double gap = surface_gap(a.position, a.radius, b.position, b.radius);
      if (gap >= 0) continue;
      const auto key = std::make_pair(a.id, b.id);
      contacts.insert(key);
      if (im.contacts.count(key)) continue;
      const bool am = a.role == Role::Mission;
      const bool bm = b.role == Role::Mission;
      const std::string kind = am && bm ? "uav_uav" : (am || bm) ? "uav_target" : "target_target";
      report(kind, a.id, json{{"kind", kind}, {"other", b.id}, {"gap", r3(gap)}},
             body_name(a) + " and " + body_name(b) + " collided");
    }
    for (const Obstacle& o : obstacles_) {
      const double gap = surface_gap(a.position, a.radius, o.position, o.radius);
      if (gap >= 0) continue;
      const auto key = std::make_pair(a.id, -o.id);
      contacts.insert(key);
      if (im.contacts.count(key)) continue;
      const std::string kind = a.role == Role::Mission ? "uav_obstacle" : "target_obstacle";
      report(kind, a.id,
             json{{"kind", kind}, {"obstacle_id", o.id}, {"dynamic", o.dynamic}, {"gap", r3(gap)}},
             body_name(a) + " hit " + (o.dynamic ? "dynamic" : "static") + " obstacle " +
                 std::to_string(o.id));
    }
  }
  im.contacts = std::move(contacts);
  track_clearances();
  if (!mission_collision.empty()) {
    end_mission(now, MissionState::Failed, "collision", mission_collision);
    return;
  }

  // Captures: enclosure by the mission UAVs present (lost ones hover but are there).
  std::vector<Vec2> pursuers;
  std::vector<int> pursuer_ids;
  for (const Body& b : bodies_)
    if (b.alive && b.role == Role::Mission) {
      pursuers.push_back(b.position);
      pursuer_ids.push_back(b.id);
    }
  const double radius = p_.mission.capture_radius;
  for (Body& t : bodies_) {
    if (t.role != Role::Target || !t.alive) continue;
    Impl::TargetRef& tr = im.targets[t.id];
    // A lost target (its process is gone; it hovers until removed) is not
    // captured: the agents have dropped it, so an enclosure of it is chance.
    const bool lost = im.lost_tick.count(t.id) > 0;
    if (!lost && enclosed(t.position, pursuers, radius, p_.mission.min_pursuers)) {
      if (tr.enclosed_since < 0) tr.enclosed_since = now;
      const double held = static_cast<double>(now - tr.enclosed_since) * p_.time.dt;
      if (!tr.captured && held >= p_.time.t_hold - kEps) {
        tr.captured = true;
        tr.captured_tick = now;
        if (tr.first_capture_tick < 0) tr.first_capture_tick = now;
        CaptureMark cm;
        cm.target_id = t.id;
        cm.tick = now;
        cm.time = t_now;
        cm.position = t.position;
        for (std::size_t k = 0; k < pursuers.size(); ++k)
          if ((pursuers[k] - t.position).norm() <= radius) cm.pursuers.push_back(pursuer_ids[k]);
        im.captures.push_back(cm);
        emit(now, "capture", t.id,
             json{{"target", t.id},
                  {"pursuers", cm.pursuers},
                  {"hold_s", r3(held)},
                  {"x", r3(t.position.x())},
                  {"y", r3(t.position.y())}}
                 .dump());
        if (p_.mission.on_capture == OnCapture::Land) {
          t.alive = false;
          t.landed = true;
          t.speed = 0;
          t.omega = 0;
          emit(now, "target_landed", t.id, json{{"target", t.id}}.dump());
        }
      }
    } else {
      tr.enclosed_since = -1;
      if (tr.captured) {
        tr.captured = false;
        tr.captured_tick = -1;
        emit(now, "capture_lost", t.id, json{{"target", t.id}}.dump());
      }
    }
  }

  // Mission end. Targets removed after their process was lost do not count;
  // a scenario without targets runs until t_max (obstacle-only tools).
  int required = 0;
  int captured = 0;
  for (const Body& t : bodies_) {
    if (t.role != Role::Target || (!t.alive && !t.landed)) continue;
    ++required;
    if (im.targets[t.id].captured) ++captured;
  }
  if (p_.target.count > 0 && required == 0) {
    end_mission(now, MissionState::Failed, "no targets left",
                "every target was removed before its capture");
  } else if (p_.target.count > 0 && captured == required) {
    im.roundup_tick = now;
    end_mission(now, MissionState::Succeeded, "all targets captured", "");
  } else if (t_now >= p_.time.t_max - kEps) {
    end_mission(now, MissionState::Failed, "timeout",
                std::to_string(captured) + " of " + std::to_string(required) +
                    " targets captured at t_max = " + num(p_.time.t_max) + " s");
  }
}

void World::end_mission(int64_t now, MissionState state, const std::string& reason,
                        const std::string& detail) {
  Impl& im = *impl_;
  state_ = state;
  im.reason = reason;
  im.failure_detail = detail;
  json d{{"outcome", state == MissionState::Succeeded ? "succeeded" : "failed"},
         {"reason", reason}};
  if (!detail.empty()) d["failure_detail"] = detail;
  if (im.roundup_tick) d["time_to_roundup"] = static_cast<double>(*im.roundup_tick) * p_.time.dt;
  emit(now, "mission_end", -1, d.dump());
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
       json{{"role", role_name(b.role)}, {"reason", reason}, {"was_removed", was_removed},
            {"x", r3(b.position.x())}, {"y", r3(b.position.y())}}.dump());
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

void World::record_claim(const Claim& c) {
  Impl& im = *impl_;
  const auto it = im.index.find(c.uav_id);
  if (it == im.index.end()) return;
  Body& b = bodies_[it->second];
  if (b.role != Role::Mission) return;
  ++im.claims_received;
  im.claims[c.tick][c.uav_id] = Impl::ClaimRec{c.allocation_digest, c.input_digest, c.target_id, c.cluster,
                                                c.slot, c.escape_mode, c.cost};
  if (p_.method == Method::Auction) im.auction_bids[c.uav_id] = std::max(im.auction_bids[c.uav_id], c.auction_bids);

  const auto last_tick = im.last_claim_tick.find(c.uav_id);
  if (last_tick != im.last_claim_tick.end() && c.tick < last_tick->second) return;  // out of order
  im.last_claim_tick[c.uav_id] = c.tick;
  b.assigned_target = c.target_id;
  if (c.target_id < 0) return;
  const auto last = im.last_target.find(c.uav_id);
  if (last != im.last_target.end() && last->second != c.target_id) {
    ++im.stats[c.uav_id].switches;
    emit(std::max<int64_t>(c.tick, 0), "allocation_switch", c.uav_id,
         json{{"from", last->second}, {"to", c.target_id}}.dump());
  }
  im.last_target[c.uav_id] = c.target_id;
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
  std::vector<Event> out(events_.begin() + static_cast<std::ptrdiff_t>(events_taken_),
                         events_.end());
  events_taken_ = events_.size();
  return out;
}

void World::set_extra(const std::string& key, const std::string& json_value) {
  extra_[key] = json_value;
}

RunRecord World::run_record() const {
  const Impl& im = *impl_;
  RunRecord r;
  r.params = p_;
  r.ticks = tick_;
  r.sim_time = time();
  r.state = state_;
  r.reason = im.reason;
  r.failure_detail = im.failure_detail;
  if (im.roundup_tick) r.time_to_roundup = static_cast<double>(*im.roundup_tick) * p_.time.dt;
  for (const auto& [id, tr] : im.targets)
    r.capture_time[id] =
        tr.first_capture_tick >= 0
            ? std::optional<double>(static_cast<double>(tr.first_capture_tick) * p_.time.dt)
            : std::nullopt;
  r.collisions = im.collisions;
  r.min_clearance_uav_uav = im.min_uav_uav;
  r.min_clearance_uav_target = im.min_uav_target;
  r.min_clearance_uav_obstacle = im.min_uav_obstacle;
  for (const auto& [id, st] : im.stats) r.uavs.push_back(st);

  // Claim agreement: the mission UAVs expected at tick t are those not lost
  // before it (a UAV lost at tick L sends nothing for L).
  ClaimAgreement& ag = r.agreement;
  ag.claims_received = im.claims_received;
  std::map<int64_t, bool> agreed_at;                       // tick -> agreed, in the true mode
  std::map<int64_t, std::set<std::pair<int, int>>> contested;  // tick -> slots claimed twice or more
  for (const auto& [tick, by_uav] : im.claims) {
    ++ag.ticks_with_claims;
    std::vector<int> expected;
    for (const Body& b : bodies_) {
      if (b.role != Role::Mission) continue;
      const auto lt = im.lost_tick.find(b.id);
      if (lt == im.lost_tick.end() || lt->second > tick) expected.push_back(b.id);
    }
    if (expected.empty()) continue;
    bool complete = true;
    for (int id : expected) complete = complete && by_uav.count(id) > 0;
    if (!complete) continue;
    ++ag.ticks_checked;
    const uint64_t digest = by_uav.at(expected.front()).digest;
    bool same_digest = true;
    bool slot_conflict = false;
    bool input_violation = false;
    bool true_mode = true;
    std::set<std::pair<int, int>> slots;
    std::map<uint64_t, uint64_t> allocation_of_input;
    const auto tm = im.truth_mode.find(tick);
    for (int id : expected) {
      const Impl::ClaimRec& c = by_uav.at(id);
      same_digest = same_digest && c.digest == digest;
      if (c.cluster >= 0 && c.slot >= 0 && !slots.insert({c.cluster, c.slot}).second) {
        slot_conflict = true;
        contested[tick].insert({c.cluster, c.slot});
      }
      const auto [it, fresh] = allocation_of_input.emplace(c.input, c.digest);
      if (!fresh && it->second != c.digest) input_violation = true;
      if (tm != im.truth_mode.end() && c.mode != tm->second) true_mode = false;
    }
    if (!same_digest) ++ag.digest_mismatch_ticks;
    if (slot_conflict) ++ag.slot_conflict_ticks;
    if (input_violation) ++ag.same_input_different_allocation;
    if (same_digest && !slot_conflict) ++ag.ticks_agreed;
    ag.agreed_at_end = (same_digest && !slot_conflict) ? ag.agreed_at_end + 1 : 0;
    agreed_at[tick] = same_digest && !slot_conflict && true_mode;
  }
  // Conflicts: each contested (tick, slot); resolved when that slot is not
  // contested at the next tick that has claims.
  for (auto it = contested.begin(); it != contested.end(); ++it) {
    ag.conflicts_detected += static_cast<int64_t>(it->second.size());
    const auto next_claims = im.claims.upper_bound(it->first);
    if (next_claims == im.claims.end()) continue;
    const auto next = contested.find(next_claims->first);
    for (const auto& slot : it->second)
      if (next == contested.end() || !next->second.count(slot)) ++ag.conflicts_resolved;
  }
  // Changes the allocation must follow, and the periods until it agreed again.
  {
    std::vector<std::pair<int64_t, std::string>> changes;
    for (const auto& [id, t] : im.lost_tick) changes.emplace_back(t, "uav_lost");
    uint64_t prev = 0;
    bool first = true;
    for (const auto& [tick, g] : im.truth_groups) {
      if (!first && g != prev) changes.emplace_back(tick, "clusters_changed");
      prev = g;
      first = false;
    }
    std::sort(changes.begin(), changes.end());
    const int64_t period = std::max(1, p_.allocation.period_ticks);
    for (const auto& [t0, kind] : changes) {
      ClaimAgreement::Change ch;
      ch.tick = t0;
      ch.kind = kind;
      for (auto it = agreed_at.lower_bound(t0); it != agreed_at.end(); ++it)
        if (it->second) {
          ch.periods = (it->first - t0) / period;
          break;
        }
      ag.changes.push_back(ch);
    }
  }
  r.oracle = im.oracle;
  for (const auto& [id, n] : im.auction_bids) r.auction_bids += n;

  r.uavs_lost = im.lost_ids;
  r.uavs_removed = im.removed_ids;
  r.bodies = bodies_;
  r.obstacles = obstacles_;
  r.obstacle_tracks = im.obstacle_tracks;
  r.rows = rows_;
  r.events = events_;
  r.captures = im.captures;
  r.extra = extra_;
  return r;
}

std::string World::summary_json() const { return ::roundup::world::summary_json(run_record()); }

void World::write_outputs(const std::string& dir) const { write_run_outputs(run_record(), dir); }

}  // namespace roundup::world
