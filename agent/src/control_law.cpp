// Mission-UAV control law: main paper (Li 2024) (8), (12)-(14), (17)-(18);
// Chang 2016 rotational vectors (25)-(30); Cao 2025 virtual walls and the
// maximum safe braking function (35) (Vasarhelyi et al. 2018).
//
// Every "force" here is a desired velocity in m/s, as in the paper's
// simulations; the sum is capped by the safe-braking speed and turned into a
// unicycle command (1) with |omega| <= v / R_min.
#include "roundup/agent/control_law.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

namespace roundup::agent {
namespace {

/// Cap of a single repulsion term (14) / wall term, m/s. (14) grows like
/// 1/d near the surface; the cap keeps it finite (the speed cap and the
/// unicycle conversion bound the command anyway).
constexpr double kMaxRepulsion = 1e3;
/// Distances are floored here so that (14) never divides by zero, m.
constexpr double kMinDistance = 1e-3;
/// Below this norm a desired velocity has no direction, m/s.
constexpr double kTiny = 1e-9;

/// (14) magnitude beta * (D_max - d)^2 / d^3 for a surface distance d
/// (floored), zero at or beyond D_max, capped at kMaxRepulsion.
double repulsion_magnitude(double d, double gain, double range) {
  d = std::max(d, kMinDistance);
  if (d >= range) return 0.0;
  const double m = gain * (range - d) * (range - d) / (d * d * d);
  return std::min(m, kMaxRepulsion);
}

}  // namespace

Vec2 slot_attraction(const Vec2& x, const Vec2& goal, double k_att) {
  // (8) F_att = -k_att (x - x_g)
  return -k_att * (x - goal);
}

Vec2 swarm_term(const SwarmView& s, const ControlParams& cp) {
  if (!s.valid) return Vec2::Zero();
  // (17) x_s is computed by the caller (centroid of the cluster's pursuers).
  const Vec2 d_sf_vec = s.target - s.centroid;
  const double d_sf = d_sf_vec.norm();
  if (d_sf < 1e-6) return Vec2::Zero();
  // (18) d_sf/|d_sf| * [w1 (d_sf - D_min) + w2 (D_max - d_sf) + w3 d_sf],
  // scaled by k_swarm (1/s) so that it is a velocity.
  const double mag = cp.w1 * (d_sf - s.d_min) + cp.w2 * (s.d_max - d_sf) + cp.w3 * d_sf;
  return (d_sf_vec / d_sf) * (cp.k_swarm * mag);
}

Vec2 neighbour_force(const Vec2& x, const Vec2& xn, double mu, double r1, double r2, double r3) {
  // Interpretation of (12)/(13): the paper's signs are inconsistent, so we
  // take d = x_n - x (vector TO the neighbour) and use the same expression
  // mu * d * (r - R) / r in both active regions:
  //   r <= R1      : R = R1, coefficient (r - R1) <= 0 -> pushes away (R1)
  //   R1 < r <= R2 : zero, equilibrium region (R2)
  //   R2 < r <= R3 : R = R2, coefficient > 0 -> pulls together (R3)
  //   r > R3       : zero
  // Both active pieces vanish at their inner boundary; r == 0 has no
  // direction and gives zero.
  const Vec2 d = xn - x;
  const double r = d.norm();
  if (r <= 0.0) return Vec2::Zero();
  if (r <= r1) return mu * d * ((r - r1) / r);  // (12) repulsion region R1
  if (r <= r2) return Vec2::Zero();             // (12) equilibrium region R2
  if (r <= r3) return mu * d * ((r - r2) / r);  // (12) attraction region R3
  return Vec2::Zero();
}

Vec2 obstacle_repulsion(const Vec2& x, const ObstacleView& o, double beta, double d_max) {
  const Vec2 rel = x - o.position;
  const double dist_c = rel.norm();
  // d: distance to the obstacle surface, floored at 1e-3 (inside counts as
  // touching); u: unit vector from the centre to the UAV. A UAV exactly at
  // the centre has no direction; +x is used so the result stays defined.
  const double d = std::max(dist_c - o.radius, kMinDistance);
  if (d >= d_max) return Vec2::Zero();
  const Vec2 u = dist_c > kTiny ? Vec2(rel / dist_c) : Vec2(1.0, 0.0);
  // (14) obstacle repulsion beta (D_max - d)^2 / d^3 * d_vec/|d_vec|, capped
  return repulsion_magnitude(d, beta, d_max) * u;
}

Vec2 rotational_field(const Vec2& x, const Vec2& desired, const ObstacleView& o, double k_rot, double d_max) {
  // 2-D, dimensionless form of Chang's rotational vectors (27)-(30): the
  // ellipsoid gains v1 = v2 = 1 (circular obstacle), the x-y plane only, and
  // the field is scaled by |f_desire| as in (27). Chang's fade
  // (1/r_o - 1/r_v) is replaced by the linear (D_max - d) / D_max, which is
  // likewise 1 at the surface and 0 at the edge of the range, but bounded.
  const Vec2 los = o.position - x;  // line of sight to the centre
  const double dist_c = los.norm();
  const double speed = desired.norm();
  if (dist_c < kTiny || speed < kTiny) return Vec2::Zero();
  const double d = std::max(dist_c - o.radius, kMinDistance);
  if (d >= d_max) return Vec2::Zero();
  // Only while the goal-seeking velocity points towards the obstacle: that
  // is where attraction and (14) can cancel into a local minimum.
  if (desired.dot(los) <= 0.0) return Vec2::Zero();
  // (30) direction choice: rotate on the side of `desired`. If `desired` is
  // to the left of the line of sight (cross >= 0, ties included) the vector
  // is the line of sight rotated +90 deg, i.e. the UAV veers
  // counterclockwise (left) and passes the obstacle on the goal's side;
  // otherwise -90 deg (clockwise, right). Note: seen from the obstacle's
  // centre, veering left means circling it clockwise (Chang's (28)); our
  // naming refers to the UAV's turn.
  const Vec2 left(-los.y() / dist_c, los.x() / dist_c);
  const Vec2 t = cross2(los, desired) >= 0.0 ? left : Vec2(-left);
  // (28)/(29) magnitude k_o |f_desire| with the fade of (27)
  return t * (k_rot * speed * (d_max - d) / d_max);
}

Vec2 wall_repulsion(const Vec2& x, const ArenaParams& arena, double k_wall, double range) {
  // Cao's virtual walls at x = 0, x = width, y = 0, y = height, each with a
  // repulsion of the form (14) (distance floored at 1e-3, so a UAV outside
  // the arena gets the capped push back in), pointing inward.
  Vec2 f = Vec2::Zero();
  f.x() += repulsion_magnitude(x.x(), k_wall, range);                 // west wall, push +x
  f.x() -= repulsion_magnitude(arena.width - x.x(), k_wall, range);   // east wall, push -x
  f.y() += repulsion_magnitude(x.y(), k_wall, range);                 // south wall, push +y
  f.y() -= repulsion_magnitude(arena.height - x.y(), k_wall, range);  // north wall, push -y
  return f;
}

double safe_braking_speed(double r, double a, double p) {
  // Cao (35), Vasarhelyi's D(r, a, p): zero for r <= 0, linear r p while
  // r p < a / p (r < a / p^2), then the constant-deceleration curve
  // sqrt(2 a r - a^2 / p^2); both pieces equal a / p at r = a / p^2.
  // A non-positive a or p disables the curve (no limit).
  if (a <= 0.0 || p <= 0.0) return std::numeric_limits<double>::infinity();
  if (r <= 0.0) return 0.0;
  if (r * p < a / p) return r * p;
  return std::sqrt(2.0 * a * r - a * a / (p * p));
}

UnicycleCommand to_unicycle(const Vec2& desired, double heading, double v_cap, const UavParams& up,
                            const ControlParams& cp) {
  const double norm = desired.norm();
  const double v_des = std::min({norm, v_cap, up.v_max});
  if (norm < kTiny || !(v_des > 0.0)) return {0.0, 0.0};
  // Heading error to the desired direction.
  const double e = wrap_angle(std::atan2(desired.y(), desired.x()) - heading);
  // A small request behind the UAV: hover instead (ours). Turning round
  // takes a loop of radius R_min whatever the speed, which moves the UAV
  // much farther than the correction asked for; near its slot the sensing
  // noise makes such requests every tick, and the UAV would circle.
  if (v_des < cp.hover_below && std::abs(e) > kPi / 2) return {0.0, 0.0};
  // Slow down when pointing the wrong way, but keep min(v_des, v_turn_min)
  // so that the turn itself stays possible (|omega| <= v / R_min).
  const double v = std::max(v_des * std::max(0.0, std::cos(e)), std::min(v_des, cp.v_turn_min));
  double omega = cp.k_heading * e;
  // (1)-(2) turn constraint |omega| <= v / R_min
  if (up.r_min > 0.0) {
    const double w_max = v / up.r_min;
    omega = std::clamp(omega, -w_max, w_max);
  }
  return {v, omega};
}

namespace {

// (10)-(11) distances to the sensed UAVs; (12) for the nearest with mu1,
// (13) for the farthest (a different UAV) with mu2. One neighbour: it is
// the nearest, and there is no farthest term.
void neighbour_terms(const ControlInput& in, const ControlParams& cp, ControlTerms& t) {
  const Vec2& x = in.position;
  if (in.uavs.empty()) return;
  std::size_t i_near = 0;
  for (std::size_t i = 1; i < in.uavs.size(); ++i) {
    if ((in.uavs[i].position - x).norm() < (in.uavs[i_near].position - x).norm()) i_near = i;
  }
  t.nearest = neighbour_force(x, in.uavs[i_near].position, cp.mu1, cp.r1, cp.r2, cp.r3);
  std::size_t i_far = in.uavs.size();
  for (std::size_t i = 0; i < in.uavs.size(); ++i) {
    if (i == i_near) continue;
    if (i_far == in.uavs.size() || (in.uavs[i].position - x).norm() > (in.uavs[i_far].position - x).norm()) {
      i_far = i;
    }
  }
  if (i_far < in.uavs.size()) {
    t.farthest = neighbour_force(x, in.uavs[i_far].position, cp.mu2, cp.r1, cp.r2, cp.r3);
  }
}

// (14) over every sensed obstacle, and the rotational field that turns the
// goal-seeking part (attraction + swarm) around them (Chang (27)-(30)).
void obstacle_terms(const ControlInput& in, const ControlParams& cp, const UavParams& up, ControlTerms& t) {
  const Vec2& x = in.position;
  const Vec2 goal_seeking = t.attraction + t.swarm;
  for (const auto& o : in.obstacles) {
    const Vec2 rep = obstacle_repulsion(x, o, cp.beta, up.d_max);
    t.obstacle += rep;
    // (27) scales the rotational vector by |f_desire|. Ours: by at least
    // k_rot_rep times this obstacle's repulsion. Close to an obstacle
    // between a UAV and its slot, (14) is ten times the attraction, so
    // Chang's field alone was too weak to turn the UAV round it and it
    // hovered in the local minimum for the rest of the run.
    const double gs = goal_seeking.norm();
    const Vec2 desire = (gs > kTiny && cp.k_rot_rep * rep.norm() > gs)
                            ? Vec2(goal_seeking * (cp.k_rot_rep * rep.norm() / gs))
                            : goal_seeking;
    t.rotation += rotational_field(x, desire, o, cp.k_rot, up.d_max);
  }
}

// Clearance from sensed targets: the R1 piece of (12) with mu1 (a mission
// UAV must never run into a target).
Vec2 target_clearance(const ControlInput& in, const ControlParams& cp) {
  Vec2 f = Vec2::Zero();
  for (const auto& tg : in.targets) {
    const Vec2 d = tg.position - in.position;
    const double r = d.norm();
    if (r > 0.0 && r < cp.r1) f += cp.mu1 * d * ((r - cp.r1) / r);
  }
  return f;
}

// Safe-braking speed limit, Cao (35)-(36), of the desired velocity `total`.
// For each obstacle and wall, r is the free distance (surface distance -
// body radius - brake margin) and only the part of the desired velocity
// that CLOSES on it is limited: with u = total/|total| and n the unit
// vector towards it, |v| cos(u, n) <= D(r) -> |v| <= D(r) / cos. Moving
// tangentially or away is never limited, so a UAV next to an obstacle can
// always leave at full speed and never gets stuck at zero; it can only be
// stopped when its desired velocity points into something it is already
// touching. Obstacle velocities are not used (kept simple).
double braking_cap(const ControlInput& in, const Vec2& total, const ControlParams& cp, const UavParams& up,
                   const ArenaParams& arena) {
  const Vec2& x = in.position;
  double cap = up.v_max;
  const double n_total = total.norm();
  if (n_total > kTiny) {
    const Vec2 u = total / n_total;
    auto limit = [&](double r, double cos_closing) {
      if (cos_closing <= 0.0) return;
      const double d = safe_braking_speed(r, cp.brake_accel, cp.brake_gain);
      cap = std::min(cap, d / cos_closing);
    };
    const double keep = up.radius + cp.brake_margin;
    for (const auto& o : in.obstacles) {
      const Vec2 los = o.position - x;
      const double dist_c = los.norm();
      if (dist_c < kTiny) continue;
      limit(dist_c - o.radius - keep, u.dot(los / dist_c));
    }
    // Mission UAVs and targets nearby, as small obstacles (Cao applies the
    // braking curve between neighbouring UAVs too). Here the closing
    // direction is the UAV's heading: a unicycle moves along it, and two
    // UAVs nose to nose must slow down while they turn away.
    const Vec2 h(std::cos(in.heading), std::sin(in.heading));
    const auto neighbour_limit = [&](const NeighbourView& nb) {
      const Vec2 los = nb.position - x;
      const double dist_c = los.norm();
      if (dist_c < kTiny) return;
      const double r = dist_c - 2.0 * up.radius - cp.brake_margin;
      const double cos_h = h.dot(los / dist_c);
      if (cos_h <= 1e-6) return;  // abeam or behind: not closing along the heading
      cap = std::min(cap, std::max(safe_braking_speed(r, cp.brake_accel, cp.brake_gain) / cos_h, 0.0));
    };
    for (const auto& nb : in.uavs) neighbour_limit(nb);
    for (const auto& nb : in.targets) neighbour_limit(nb);
    limit(x.x() - keep, -u.x());                // west wall
    limit(arena.width - x.x() - keep, u.x());   // east wall
    limit(x.y() - keep, -u.y());                // south wall
    limit(arena.height - x.y() - keep, u.y());  // north wall
  }
  return std::max(cap, 0.0);
}

}  // namespace

ControlTerms compute_terms(const ControlInput& in, const ControlParams& cp, const UavParams& up,
                           const ArenaParams& arena) {
  ControlTerms t;
  // (8), plus the slot's own velocity fed forward (ours): without it a UAV
  // tracking a slot that moves at v lags v / k_att behind it.
  if (in.has_goal) t.attraction = slot_attraction(in.position, in.goal, cp.k_att) + in.goal_velocity;
  t.swarm = swarm_term(in.swarm, cp);  // (18)
  neighbour_terms(in, cp, t);          // (12)-(13)
  obstacle_terms(in, cp, up, t);       // (14), Chang (27)-(30)
  t.wall = wall_repulsion(in.position, arena, cp.k_wall, cp.wall_range);
  t.target_clearance = target_clearance(in, cp);
  t.total = t.attraction + t.swarm + t.nearest + t.farthest + t.obstacle + t.rotation + t.wall + t.target_clearance;
  t.speed_cap = braking_cap(in, t.total, cp, up, arena);
  return t;
}

}  // namespace roundup::agent
