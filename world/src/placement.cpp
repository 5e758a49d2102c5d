// Placement from the seed: obstacles (streams 1 and 2), then the starts and
// initial headings (stream 3) by rejection sampling in the start box.
#include "roundup/world/placement.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "roundup/common/rng.hpp"
#include "world_impl.hpp"

namespace roundup::world {

using detail::kEps;
using detail::num;
using detail::surface_gap;

namespace {

constexpr int kDrawsPerItem = 2000;          ///< rejection-sampling draws per placed item
constexpr int kSetAttempts = 30;             ///< restarts of a whole placement
constexpr double kTargetMinFromUavs = 30.0;  ///< m, so that no target is captured at t = 0

std::string box_text(const StartParams& s) { return "[" + num(s.min) + "," + num(s.max) + "]^2"; }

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
/// R_min 5 m sweeps 5 m forward).
bool start_clear_of(const Vec2& c, double r, const std::vector<Obstacle>& obstacles, double clearance, double lead) {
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
  const bool any_dynamic = std::any_of(obstacles.begin(), obstacles.end(), [](const Obstacle& o) { return o.dynamic; });
  if (!any_dynamic || p.start.dynamic_lead <= 0.0) return "";
  return ", each start also clear of the dynamic obstacles' next " + num(p.start.dynamic_lead) +
         " s (start.dynamic_lead)";
}

/// Non-overlapping obstacles with centres uniform in the start box.
std::vector<Obstacle> place_obstacles(Rng& rng, const Params& p, int count, double radius, bool dynamic,
                                      const std::vector<Obstacle>& existing, int first_id) {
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
                     " obstacles of radius " + num(radius) + " m without overlap in " + box_text(p.start);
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
  throw std::runtime_error("cannot place " + std::to_string(p.uav.count) + " mission UAVs with clearance " + num(clr) +
                           " m in " + box_text(p.start) + " among " + std::to_string(obstacles.size()) + " obstacles" +
                           lead_text(p, obstacles));
}

/// Target starts for the escape mode; empty if they did not fit around
/// these mission starts (the caller re-places the mission UAVs).
std::vector<Vec2> place_targets(Rng& rng, const Params& p, const std::vector<Obstacle>& obstacles,
                                const std::vector<Vec2>& mission) {
  const std::vector<int> groups = target_groups(p.target);
  const double r = p.target.radius;
  const double from_uavs = std::max(kTargetMinFromUavs, p.mission.capture_radius + p.start.clearance);
  const double r_form = p.allocation.r_form;
  int max_size = 1;
  for (int s : groups) max_size = std::max(max_size, s);
  // Members of different sub-groups are far enough apart that single-linkage
  // clustering at r_form keeps them apart; group centres also leave room.
  const double member_sep = 1.5 * r_form;
  const double centre_sep =
      p.target.escape == EscapeMode::Group ? 2.0 * r_form + max_size * p.target.formation_spacing : 0.0;
  auto member_ok = [&](const Vec2& c, const std::vector<Vec2>& placed) {
    if (!in_box(c, p.start) || !start_clear_of(c, r, obstacles, p.start.clearance, p.start.dynamic_lead)) return false;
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

/// Bodies at their starts: mission UAVs, then targets, each heading drawn
/// from `rng` in that order.
std::vector<Body> bodies_at(Rng& rng, const Params& p, const std::vector<Vec2>& mission,
                            const std::vector<Vec2>& targets) {
  std::vector<Body> bodies;
  const auto add = [&](int id, Role role, const Vec2& start, double radius) {
    Body b;
    b.id = id;
    b.role = role;
    b.position = b.start = start;
    b.heading = rng.uniform(-kPi, kPi);
    b.radius = radius;
    bodies.push_back(b);
  };
  for (int i = 0; i < p.uav.count; ++i)
    add(mission_id(i), Role::Mission, mission[static_cast<std::size_t>(i)], p.uav.radius);
  for (int j = 0; j < p.target.count; ++j)
    add(target_id(j), Role::Target, targets[static_cast<std::size_t>(j)], p.target.radius);
  return bodies;
}

}  // namespace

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
  std::sort(lattice.begin(), lattice.end(), [&](const Vec2& a, const Vec2& b) { return key(a) < key(b); });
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

Placement place_world(const Params& p) {
  Placement out;
  // Obstacles: static, then dynamic (ids 1..s, s+1..s+d).
  {
    Rng rs(p.seed, detail::kStaticStream);
    out.obstacles = place_obstacles(rs, p, p.obstacles.static_count, p.obstacles.static_radius, false, {}, 1);
    Rng rd(p.seed, detail::kDynamicStream);
    const auto dyn = place_obstacles(rd, p, p.obstacles.dynamic_count, p.obstacles.dynamic_radius, true, out.obstacles,
                                     p.obstacles.static_count + 1);
    out.obstacles.insert(out.obstacles.end(), dyn.begin(), dyn.end());
  }
  const std::vector<Obstacle>& obstacles = out.obstacles;
  // Starts: mission UAVs, then the targets around them (re-placing the
  // mission UAVs when the targets do not fit).
  Rng rng(p.seed, detail::kStartStream);
  std::vector<Vec2> mission;
  std::vector<Vec2> targets;
  for (int attempt = 0; attempt < kSetAttempts && (targets.empty() && p.target.count > 0); ++attempt) {
    mission = place_mission(rng, p, obstacles);
    targets = place_targets(rng, p, obstacles, mission);
  }
  if (p.target.count <= 0) mission = place_mission(rng, p, obstacles);
  if (p.target.count > 0 && targets.empty())
    throw std::runtime_error("cannot place " + std::to_string(p.target.count) + " targets (" +
                             to_string(p.target.escape) + " escape, " + num(1.5 * p.allocation.r_form) +
                             " m between sub-groups, " +
                             num(std::max(kTargetMinFromUavs, p.mission.capture_radius + p.start.clearance)) +
                             " m from every mission UAV, clearance " + num(p.start.clearance) + " m) in " +
                             box_text(p.start) + " among " + std::to_string(obstacles.size()) + " obstacles and " +
                             std::to_string(p.uav.count) + " mission UAVs" + lead_text(p, obstacles));
  out.bodies = bodies_at(rng, p, mission, targets);
  return out;
}

}  // namespace roundup::world
