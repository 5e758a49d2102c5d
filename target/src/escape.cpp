// Target escape behaviour (docs/design.md "Targets"; main paper
// section 3.2 for the three escape modes). Every term is a desired velocity
// in m/s; the sum is clipped to the target's v_max and converted with the
// mission UAVs' unicycle law (agent::to_unicycle) using the target's own
// v_max and R_min.
#include "roundup/target/escape.hpp"

#include <algorithm>
#include <cmath>

#include "roundup/agent/control.hpp"
#include "roundup/common/rng.hpp"

namespace roundup::target {
namespace {

/// Distances are floored here before dividing, m.
constexpr double kMinDistance = 1e-3;

/// Repulsion of the (7)-like form gain * (1/d - 1/range) / d along `away`
/// (a unit vector), zero at or beyond `range`. Strong close in, fading to
/// zero at the edge of the range.
Vec2 inverse_repulsion(const Vec2& away, double d, double gain, double range) {
  d = std::max(d, kMinDistance);
  if (d >= range) return Vec2::Zero();
  return away * (gain * (1.0 / d - 1.0 / range) / d);
}

/// 1 at or beyond `slide` m from a wall, 0 at or below `keep`, linear
/// between (a step at `keep` when slide <= keep).
double wall_fade(double d, double keep, double slide) {
  if (slide <= keep) return d > keep ? 1.0 : 0.0;
  return std::clamp((d - keep) / (slide - keep), 0.0, 1.0);
}

}  // namespace

Vec2 slide_along_walls(const Vec2& v, const Vec2& x, double heading, const ArenaParams& arena, double keep,
                       double slide) {
  // Ours (the paper's targets have only the wall repulsion, and ours got
  // pinned: the flee and escape terms pressed them into a wall or corner,
  // where a unicycle with its nose in the wall cannot turn away and the
  // safety layer froze it; no pursuer fits behind such a target, so the
  // run timed out). Per axis, the component of v that points INTO a wall
  // closer than `slide` is scaled by wall_fade (gone at `keep`), and the
  // speed given up goes to the component along the wall, so the target
  // turns and runs along the wall at the speed it asked for (the turn
  // starts `slide - keep` m early, several turn radii R_min). In a corner,
  // with both axes blocked, nothing is restored: the target stays `keep`
  // from both walls, which leaves room for a pursuer to pass behind it.
  const double speed = v.norm();
  if (slide <= 0.0 || speed < 1e-9) return v;
  const double dist_lo[2] = {x.x(), x.y()};
  const double dist_hi[2] = {arena.width - x.x(), arena.height - x.y()};
  double c[2] = {v.x(), v.y()};
  bool blocked[2] = {false, false};
  for (int a = 0; a < 2; ++a) {
    const double d = c[a] < 0.0 ? dist_lo[a] : dist_hi[a];
    if (c[a] != 0.0 && d < slide) {
      blocked[a] = true;
      c[a] *= wall_fade(d, keep, slide);
    }
  }
  if (blocked[0] != blocked[1]) {
    const int a = blocked[0] ? 0 : 1;  // blocked axis
    const int b = 1 - a;               // along the wall
    const double along = std::sqrt(std::max(0.0, speed * speed - c[a] * c[a]));
    // Side: that of v's own along-wall part; when v points (nearly) straight
    // into the wall, the side the target is already heading to (no reversal
    // of its turn), else towards the farther wall.
    double side = c[b];
    if (std::abs(side) < 0.05 * speed) {
      side = b == 0 ? std::cos(heading) : std::sin(heading);
      if (std::abs(side) < 1e-6) side = dist_hi[b] - dist_lo[b];
    }
    c[b] = side >= 0.0 ? along : -along;
  }
  return Vec2(c[0], c[1]);
}

std::vector<int> group_of_targets(const TargetParams& tp) {
  const int n = std::max(tp.count, 0);
  std::vector<int> g(static_cast<std::size_t>(n), 0);
  switch (tp.escape) {
    case EscapeMode::Dispersed:
      for (int i = 0; i < n; ++i) g[static_cast<std::size_t>(i)] = i;
      break;
    case EscapeMode::Formation:
      break;  // one group
    case EscapeMode::Group: {
      // Sizes in id order; default {count-1, 1}. Non-positive sizes are
      // skipped; targets beyond the listed sizes form one extra last group;
      // sizes beyond count are truncated. A single target is one group.
      std::vector<int> sizes = tp.groups;
      if (sizes.empty()) sizes = n > 1 ? std::vector<int>{n - 1, 1} : std::vector<int>{n};
      int i = 0;
      int group = 0;
      for (int s : sizes) {
        if (s <= 0) continue;
        for (int k = 0; k < s && i < n; ++k) g[static_cast<std::size_t>(i++)] = group;
        ++group;
        if (i >= n) break;
      }
      for (; i < n; ++i) g[static_cast<std::size_t>(i)] = group;
      break;
    }
  }
  return g;
}

double escape_heading(const Params& p, int index) {
  if (p.target.escape == EscapeMode::Dispersed) {
    // Dispersed: each target its own heading, from its own stream.
    Rng rng(p.seed, 2000 + static_cast<uint64_t>(std::max(index, 0)));
    return wrap_angle(rng.uniform(0.0, 2.0 * kPi));
  }
  const std::vector<int> groups = group_of_targets(p.target);
  const int group =
      (index >= 0 && index < static_cast<int>(groups.size())) ? groups[static_cast<std::size_t>(index)] : 0;
  const int num_groups = groups.empty() ? 1 : *std::max_element(groups.begin(), groups.end()) + 1;
  if (p.target.heading_deg >= -360.0 && p.target.heading_deg <= 360.0) {
    // Given heading: group 0 flees along it, the other sub-groups are spread
    // evenly around the circle (heading + 2 pi g / num_groups), so groups
    // split apart (formation mode has one group: the heading itself).
    return wrap_angle(deg2rad(p.target.heading_deg) + 2.0 * kPi * group / num_groups);
  }
  // Drawn per group, from a stream shared by the group's members.
  Rng rng(p.seed, 1000 + static_cast<uint64_t>(group));
  return wrap_angle(rng.uniform(0.0, 2.0 * kPi));
}

namespace {

Vec2 away_from(const Vec2& rel, double d) { return d > 0.0 ? Vec2(rel / d) : Vec2(1.0, 0.0); }

// Flee from every sensed pursuer, (7)-like: k_flee (1/d - 1/R_s) / d along
// unit(x - x_p), R_s = target sensing range. Strong close in, zero at the
// sensing range (k_flee 60, R_s 40: 2.1 m/s at 5 m, 0.45 at 10 m).
Vec2 flee_term(const SensorFrame& frame, const TargetParams& tp) {
  Vec2 flee(0, 0);
  for (const auto& u : frame.uavs) {
    const Vec2 rel = frame.position - u.position;
    const double d = rel.norm();
    flee += inverse_repulsion(away_from(rel, d), d, tp.k_flee, tp.sensing_range);
  }
  return flee;
}

// Separation from every other sensed target within 2 R_form (same form as
// the flee term, gain k_separation) so dispersed targets spread beyond the
// clustering threshold R_form.
Vec2 separation_term(const SensorFrame& frame, const Params& p) {
  const TargetParams& tp = p.target;
  const double range = 2.0 * p.allocation.r_form;
  Vec2 separation(0, 0);
  for (const auto& o : frame.targets) {
    const Vec2 rel = frame.position - o.position;
    const double d = rel.norm();
    separation += inverse_repulsion(away_from(rel, d), d, tp.k_separation, range);
  }
  return separation;
}

// Cohesion with the sensed mates of the same (sub-)group. The formation
// slot is the mean, over mates m, of the point at formation_spacing s from
// m on the line to it: slot = mean_m (x_m - s unit(x_m - x)), and cohesion
// = k_cohesion (slot - x) = k_cohesion mean_m (|d_m| - s) unit(d_m): a mate
// closer than s repels, one farther than s attracts, so neighbours settle
// s apart around their centroid.
Vec2 cohesion_term(const SensorFrame& frame, int index, const TargetParams& tp) {
  const std::vector<int> groups = group_of_targets(tp);
  auto group_of = [&](int j) {
    return (j >= 0 && j < static_cast<int>(groups.size())) ? groups[static_cast<std::size_t>(j)] : -1;
  };
  const int own = group_of(index);
  Vec2 sum = Vec2::Zero();
  int mates = 0;
  for (const auto& o : frame.targets) {
    const int j = target_index(o.uav_id);
    if (j == index || group_of(j) != own) continue;
    const Vec2 d = o.position - frame.position;
    const double r = d.norm();
    ++mates;
    if (r > 0.0) sum += (r - tp.formation_spacing) * (d / r);
  }
  return mates > 0 ? Vec2(tp.k_cohesion * sum / static_cast<double>(mates)) : Vec2(0, 0);
}

// (14) obstacle repulsion with the target's beta and D_max = R_s / 2.
Vec2 obstacle_term(const SensorFrame& frame, const TargetParams& tp) {
  Vec2 obstacle(0, 0);
  for (const auto& o : frame.obstacles) {
    agent::ObstacleView ov;
    ov.position = o.position;
    ov.velocity = o.velocity;
    ov.radius = o.radius;
    obstacle += agent::obstacle_repulsion(frame.position, ov, tp.beta, tp.sensing_range / 2.0);
  }
  return obstacle;
}

// Ours: the escape heading is reflected off a wall it approaches. Within
// wall_slide of a wall, its component into the wall is multiplied by
// 2 fade - 1 (1 at wall_slide, 0 midway, -1 at wall_keep): the target turns
// along the wall, then away from it, instead of being driven into it or
// into a corner by its fixed heading (the paper's targets keep their
// heading; ours pinned themselves in corners and runs timed out; sliding
// alone, without the reflection, captured fewer).
void reflect_off_walls(Vec2& escape, const Vec2& x, const ArenaParams& arena, const TargetParams& tp) {
  const double lo[2] = {x.x(), x.y()};
  const double hi[2] = {arena.width - x.x(), arena.height - x.y()};
  for (int a = 0; a < 2; ++a) {
    double& c = a == 0 ? escape.x() : escape.y();
    const double d = c < 0.0 ? lo[a] : hi[a];
    if (tp.wall_slide > 0.0 && c != 0.0 && d < tp.wall_slide)
      c *= 2.0 * wall_fade(d, tp.wall_keep, tp.wall_slide) - 1.0;
  }
}

}  // namespace

EscapeTerms escape_terms(const SensorFrame& frame, int index, const Params& p) {
  const TargetParams& tp = p.target;
  EscapeTerms t;
  const Vec2& x = frame.position;
  t.flee = flee_term(frame, tp);
  // The mode's escape heading, k_escape m/s along it.
  const double h = escape_heading(p, index);
  t.escape = tp.k_escape * Vec2(std::cos(h), std::sin(h));
  if (tp.escape == EscapeMode::Dispersed) {
    t.separation = separation_term(frame, p);
  } else {
    t.cohesion = cohesion_term(frame, index, tp);
  }
  t.obstacle = obstacle_term(frame, tp);
  // Virtual walls (Cao), the same form as (14).
  t.wall = agent::wall_repulsion(x, p.arena, tp.k_wall, tp.wall_range);
  reflect_off_walls(t.escape, x, p.arena, tp);
  // Ours: the law's velocity may not press the target into a wall it is
  // close to; it slides along it instead (slide_along_walls). The wall
  // repulsion itself is added afterwards, unchanged.
  const Vec2 law = t.flee + t.escape + t.cohesion + t.separation + t.obstacle;
  const Vec2 slid = slide_along_walls(law, x, frame.heading, p.arena, tp.wall_keep, tp.wall_slide);
  t.wall_slide = slid - law;
  t.total = clip_norm(slid + t.wall, tp.v_max);
  return t;
}

Command escape_command(const SensorFrame& frame, int index, const Params& p) {
  const EscapeTerms t = escape_terms(frame, index, p);
  UavParams own;
  own.v_max = p.target.v_max;
  own.r_min = p.target.r_min;
  own.radius = p.target.radius;
  own.sensing_range = p.target.sensing_range;
  own.d_max = p.target.sensing_range / 2.0;
  // The same unicycle law as the mission UAVs (k_heading and the rest of
  // the control section), with the target's own v_max, R_min and turning
  // speed.
  ControlParams cp = p.control;
  cp.v_turn_min = p.target.v_turn_min;
  const agent::UnicycleCommand nominal = agent::to_unicycle(t.total, frame.heading, p.target.v_max, own, cp);
  // Targets are UAVs too: the same safety layer keeps them from ramming a
  // pursuer, another target or an obstacle (a target-pursuer collision would
  // fail the mission through no fault of the pursuers).
  agent::ControlInput in;
  in.position = frame.position;
  in.heading = frame.heading;
  in.speed = frame.speed;
  in.step_dt = p.time.dt;  // one tick, for the safety layer's one-step rule
  in.obstacle_motion = agent::obstacle_motion(p, frame.tick);
  for (const auto& d : frame.uavs) in.uavs.push_back(agent::NeighbourView{d.uav_id, d.position, d.velocity});
  for (const auto& d : frame.targets) in.uavs.push_back(agent::NeighbourView{d.uav_id, d.position, d.velocity});
  for (const auto& o : frame.obstacles) in.obstacles.push_back(agent::ObstacleView{o.position, o.velocity, o.radius});
  const agent::UnicycleCommand c = agent::safety_filter(in, nominal, t.total, cp, own, p.arena);
  return Command{frame.uav_id, frame.tick, c.v, c.omega};
}

}  // namespace roundup::target
