// Mission-UAV control law: main paper (Li 2024) (8), (12)-(14), (17)-(18);
// Chang 2016 rotational vectors (25)-(30); Cao 2025 virtual walls and the
// maximum safe braking function (35) (Vasarhelyi et al. 2018).
//
// Every "force" here is a desired velocity in m/s, as in the paper's
// simulations; the sum is capped by the safe-braking speed and turned into a
// unicycle command (1) with |omega| <= v / R_min.
#include "roundup/agent/control.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <tuple>
#include <utility>
#include <vector>

#include "roundup/common/kinematics.hpp"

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
// m/s: how fast a moving thing's position may drift from its constant-
// velocity prediction in the safety roll-out.
constexpr double kUnsureSpeed = 1.0;

/// Surface-to-body gap at x to obstacle o moved t seconds along its
/// (sensed) velocity; body_radius is the UAV's. The roll-outs of the safety
/// layer, hovering and slot tracking all measure clearance this way (the
/// first two less the doubt of the motion model: assumed_obstacle_gap).
double predicted_gap(const Vec2& x, const ObstacleView& o, double t, double body_radius) {
  return (x - (o.position + o.velocity * t)).norm() - o.radius - body_radius;
}

// The fold (reflect_axis, the world's own) of the interval [a, b] (a <= b):
// an interval again, since the fold is continuous; its ends are those of the
// ends' folds, or the wall lines the interval crosses.
inline std::pair<double, double> fold_interval(double a, double b, double lo, double hi) {
  const double fa = reflect_axis(a, lo, hi), fb = reflect_axis(b, lo, hi);
  double first = std::min(fa, fb), last = std::max(fa, fb);
  if (a < lo && b > lo) first = lo;
  if (a < hi && b > hi) last = hi;
  return {first, last};
}

// Where the model lets a sensed obstacle's centre be t ahead: a box of
// centres (a point for a static one, or one whose motion is drifted), the
// centre it would have at its sensed velocity (the squeeze's direction),
// and the doubt taken off the gap.
struct Forecast {
  double x0, x1, y0, y1;  // the box
  Vec2 centre;            // position + velocity t
  double radius;
  double doubt;           // m
  bool moving;
};

inline Forecast forecast(const ControlInput& in, const ObstacleView& o, double t, const ControlParams& cp) {
  const ObstacleMotion& m = in.obstacle_motion;
  Forecast f;
  f.centre = o.position + o.velocity * t;
  f.radius = o.radius;
  f.moving = o.velocity.squaredNorm() > 0;
  if (!f.moving || m.redraw_in < 0) {
    // static, or the drift model: the sensed velocity, doubted by
    // obstacle_unsure per second for a moving one
    f.x0 = f.x1 = f.centre.x();
    f.y0 = f.y1 = f.centre.y();
    f.doubt = f.moving ? cp.obstacle_unsure * t : 0.0;
    return f;
  }
  // Redraw: the sensed velocity for t1, then tau of any velocity in the box
  // [v_lo, v_hi]^2 (after a second redraw within t too: the box is convex,
  // so tau1 * box + tau2 * box = (tau1 + tau2) * box). The positions it can
  // reach form the box c1 + tau * [v_lo, v_hi]^2, whose nearest point to x
  // is a clamp.
  const double t1 = std::min(t, m.redraw_in);
  const double tau = t - t1;
  const Vec2 c1 = o.position + o.velocity * t1;
  f.x0 = c1.x() + tau * m.v_lo;
  f.x1 = c1.x() + tau * m.v_hi;
  f.y0 = c1.y() + tau * m.v_lo;
  f.y1 = c1.y() + tau * m.v_hi;
  if (m.width > 0.0 && m.height > 0.0) {
    // Reflection at the walls (ours, 2026-12-19), as the world folds an
    // obstacle's centre into [r, W - r] x [r, H - r], one axis at a time:
    // the fold of the box is the box of the folded intervals. Before the
    // redraw the sensed centre c1 is folded (the interval of one point);
    // the positions after it are the fold of the box of positions from the
    // folded c1 (an obstacle that bounces and is then redrawn starts from
    // there; that folding the box once covers what bounces within it is
    // what the model's test checks against the world). Folding moves
    // points by no more than their distance, so the sensing doubt stays a
    // disc around the folded positions.
    const double lo = o.radius, hi_x = m.width - o.radius, hi_y = m.height - o.radius;
    if (std::min(c1.x(), f.x0) < lo || std::max(c1.x(), f.x1) > hi_x) {
      const double cx = reflect_axis(c1.x(), lo, hi_x) - c1.x();
      std::tie(f.x0, f.x1) = fold_interval(f.x0 + cx, f.x1 + cx, lo, hi_x);
    }
    if (std::min(c1.y(), f.y0) < lo || std::max(c1.y(), f.y1) > hi_y) {
      const double cy = reflect_axis(c1.y(), lo, hi_y) - c1.y();
      std::tie(f.y0, f.y1) = fold_interval(f.y0 + cy, f.y1 + cy, lo, hi_y);
    }
  }
  f.doubt = cp.velocity_unsure * t1;
  return f;
}

// The gap at x to a forecast obstacle: to the nearest centre it allows,
// less the radii and the doubt.
inline double forecast_gap(const Forecast& f, const Vec2& x, double body_radius) {
  const Vec2 nearest(std::clamp(x.x(), f.x0, f.x1), std::clamp(x.y(), f.y0, f.y1));
  return (x - nearest).norm() - f.radius - body_radius - f.doubt;
}

// The safety layer's roll-outs, hovering's look-ahead and the forecasts of
// the obstacles step in kRolloutDt: the forecast of step s is the one for
// the roll-outs' time s x kRolloutDt.
constexpr double kRolloutDt = 0.1;  // s
inline int rollout_steps(const ControlParams& cp) {
  return std::max(1, static_cast<int>(std::ceil(cp.safety_horizon / kRolloutDt)));
}
inline int hover_steps(const ControlParams& cp) {
  return std::max(1, static_cast<int>(std::ceil(cp.hover_horizon / kRolloutDt)));
}

// The forecasts of every sensed obstacle at the roll-outs' steps, t = s x
// kRolloutDt for s = 0..steps: the same for every command a tick rates, so
// safety_filter works them out once (its roll-outs ask for tens of
// thousands of obstacle gaps per UAV and tick).
class Forecasts {
 public:
  Forecasts(const ControlInput& in, const ControlParams& cp, int steps)
      : n_(in.obstacles.size()) {
    all_.reserve(n_ * (steps + 1));
    for (int s = 0; s <= steps; ++s)
      for (const auto& o : in.obstacles) all_.push_back(forecast(in, o, s * kRolloutDt, cp));
  }
  /// The forecasts at step s (0 <= s <= steps), one per obstacle.
  const Forecast* at(int s) const { return all_.data() + static_cast<std::size_t>(s) * n_; }
  std::size_t size() const { return n_; }

 private:
  std::size_t n_;
  std::vector<Forecast> all_;
};

}  // namespace

ObstacleMotion obstacle_motion(const Params& p, int64_t tick) {
  ObstacleMotion m;
  // The world's period in ticks; its step from tick k draws new velocities
  // when k is a positive multiple of it, so at tick 0 the first redraw is a
  // whole period away (until 2026-12-19 the model took it as now, which
  // rated hovering at the start by any velocity of the box from the first
  // step, and from tick 1 by the sensed one: start turns that changed
  // their mind after one tick).
  const int64_t period = redraw_period_ticks(p.obstacles, p.time.dt);
  if (p.control.obstacle_model != ObstacleModel::Redraw || period <= 0) return m;
  const int64_t k = std::max<int64_t>(0, tick);
  const int64_t ticks_to_redraw = k == 0 ? period : (period - k % period) % period;
  m.redraw_in = static_cast<double>(ticks_to_redraw) * p.time.dt;
  m.v_lo = p.obstacles.dynamic_v_lo;
  m.v_hi = p.obstacles.dynamic_v_hi;
  m.width = p.arena.width;
  m.height = p.arena.height;
  return m;
}

double assumed_obstacle_gap(const ControlInput& in, const Vec2& x, const ObstacleView& o, double t,
                            const ControlParams& cp, const UavParams& up) {
  return forecast_gap(forecast(in, o, t, cp), x, up.radius);
}

namespace {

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

Vec2 rotational_field(const Vec2& x, const Vec2& desired, const ObstacleView& o, double k_rot,
                      double d_max) {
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

UnicycleCommand to_unicycle(const Vec2& desired, double heading, double v_cap,
                            const UavParams& up, const ControlParams& cp) {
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

bool tracks_slot(const ControlInput& in, const ControlParams& cp) {
  return cp.track_range > 0.0 && in.has_goal && in.goal_is_slot &&
         (in.goal - in.position).norm() < cp.track_range;
}

SlotTrack track_slot(const ControlInput& in, double v_cap, const UavParams& up, const ControlParams& cp) {
  // Why (ours): the law's velocity, converted by to_unicycle, makes a
  // unicycle of R_min 5 m loop round a slot that moves: a few metres ahead
  // of it, the desired velocity points behind the UAV and the turn takes a
  // circle 10 m across. Choosing the command by where it leads the UAV
  // over T, against where the slot will be, waits for the slot or turns
  // the way that ends beside it instead. Paired on 13 scenarios x 400 seeds
  // (docs/design-notes.md, "Slot tracking").
  const double dt = 0.1;
  const double T = cp.track_horizon;
  const int steps = std::max(1, static_cast<int>(std::lround(T / dt)));
  const Vec2 slot_T = in.goal + in.goal_velocity * T;
  SlotTrack best;
  best.cost = INFINITY;
  // Near the slot the law's obstacle repulsion (14) no longer shapes the
  // command: a roll-out that comes within cp.track_clearance of an obstacle
  // (a dynamic one at its sensed velocity) costs kTrackClearanceWeight per
  // metre short. Without it tracking led pursuers along obstacles and into
  // the gap between a static and a moving one (group-mixed seed 20). 13
  // scenarios x seeds 1-400, track_clearance 0 (off) / 4 / 6 / 8 m:
  // collision runs 11 / 7 / 7 / 14, successes 5163 / 5165 / 5172 / 5154
  // (docs/design-notes.md, "Slot tracking"). Only obstacles the roll-outs
  // can come that close to are checked.
  const double C = cp.track_clearance;
  std::vector<ObstacleView> near;
  if (C > 0.0)
    for (const auto& o : in.obstacles)
      if ((o.position - in.position).norm() - o.radius - up.radius < C + (up.v_max + o.velocity.norm()) * T)
        near.push_back(o);
  for (int iv = 0; iv <= 10; ++iv) {
    const double v = std::min(up.v_max * iv / 10.0, v_cap);
    // Speeds above the cap repeat the capped one (same paths, same costs).
    if (iv > 0 && v <= std::min(up.v_max * (iv - 1) / 10.0, v_cap)) break;
    const double w_max = up.r_min > 0.0 ? v / up.r_min : 0.0;  // (1)-(2)
    for (int iw = -4; iw <= 4 && (v > 0.0 || iw == -4); ++iw) {
      const double w = v > 0.0 ? w_max * iw / 4.0 : 0.0;
      for (const double turn_for : {T, 0.5, 1.0}) {
        if ((iw == 0 || v <= 0.0) && turn_for != T) continue;  // the same path
        Vec2 x = in.position;
        double th = in.heading;
        Vec2 dir(std::cos(th), std::sin(th));
        double closest = INFINITY;  // the roll-out's smallest obstacle clearance
        for (int s = 1; s <= steps; ++s) {
          // Cosine and sine only while the heading turns (the straight part
          // keeps the last ones: the same values).
          if (s * dt <= turn_for + 1e-9 && w != 0.0) {
            th += w * dt;
            dir = Vec2(std::cos(th), std::sin(th));
          }
          x += v * dt * dir;
          for (const auto& o : near)
            closest = std::min(closest, predicted_gap(x, o, s * dt, up.radius));
        }
        double J = (x - slot_T).norm() + kTrackVelocityWeight * (v * dir - in.goal_velocity).norm();
        if (closest < C) J += kTrackClearanceWeight * (C - closest);
        if (J < best.cost) {
          best.cost = J;
          best.command = {v, w};
        }
      }
    }
  }
  best.desired = (slot_T - in.position) / T;
  return best;
}

ControlTerms compute_terms(const ControlInput& in, const ControlParams& cp, const UavParams& up,
                           const ArenaParams& arena) {
  ControlTerms t;
  const Vec2& x = in.position;

  // (8), plus the slot's own velocity fed forward (ours): without it a UAV
  // tracking a slot that moves at v lags v / k_att behind it.
  if (in.has_goal) t.attraction = slot_attraction(x, in.goal, cp.k_att) + in.goal_velocity;
  t.swarm = swarm_term(in.swarm, cp);                                       // (18)

  // (10)-(11) distances to the sensed UAVs; (12) for the nearest with mu1,
  // (13) for the farthest (a different UAV) with mu2. One neighbour: it is
  // the nearest, and there is no farthest term.
  if (!in.uavs.empty()) {
    std::size_t i_near = 0;
    for (std::size_t i = 1; i < in.uavs.size(); ++i) {
      if ((in.uavs[i].position - x).norm() < (in.uavs[i_near].position - x).norm()) i_near = i;
    }
    t.nearest = neighbour_force(x, in.uavs[i_near].position, cp.mu1, cp.r1, cp.r2, cp.r3);
    std::size_t i_far = in.uavs.size();
    for (std::size_t i = 0; i < in.uavs.size(); ++i) {
      if (i == i_near) continue;
      if (i_far == in.uavs.size() ||
          (in.uavs[i].position - x).norm() > (in.uavs[i_far].position - x).norm()) {
        i_far = i;
      }
    }
    if (i_far < in.uavs.size()) {
      t.farthest = neighbour_force(x, in.uavs[i_far].position, cp.mu2, cp.r1, cp.r2, cp.r3);
    }
  }

  // (14) over every sensed obstacle, and the rotational field that turns the
  // goal-seeking part (attraction + swarm) around them (Chang (27)-(30)).
  const Vec2 goal_seeking = t.attraction + t.swarm;
  for (const auto& o : in.obstacles) {
    const Vec2 rep = obstacle_repulsion(x, o, cp.beta, up.d_max);
    t.obstacle += rep;
    // (27) scales the rotational vector by |f_desire|. Ours: by at least
    // k_rot_rep times this obstacle's repulsion. Close to an obstacle between
    // a UAV and its slot, (14) is ten times the attraction, so Chang's field
    // was too weak to turn the UAV round it and it hovered in the local
    // minimum for the rest of the run (seen in 15 of 19 failed dispersed
    // runs). 12 scenarios x 100 seeds, k_rot_rep 0 / 0.5 / 1 / 1.25 / 1.5 /
    // 1.75 / 2.5: 1059 / 1057 / 1064 / 1073 / 1074 / 1056 / 1060 successes,
    // 20 / 25 / 18 / 16 / 14 / 20 / 20 runs with a collision; on seeds
    // 1001-1100, 0 vs 1.5: 1085 vs 1082 successes, 21 vs 17 collision runs.
    const double gs = goal_seeking.norm();
    const Vec2 desire = (gs > kTiny && cp.k_rot_rep * rep.norm() > gs)
                            ? Vec2(goal_seeking * (cp.k_rot_rep * rep.norm() / gs))
                            : goal_seeking;
    t.rotation += rotational_field(x, desire, o, cp.k_rot, up.d_max);
  }

  t.wall = wall_repulsion(x, arena, cp.k_wall, cp.wall_range);

  // Clearance from sensed targets: the R1 piece of (12) with mu1 (a mission
  // UAV must never run into a target).
  for (const auto& tg : in.targets) {
    const Vec2 d = tg.position - x;
    const double r = d.norm();
    if (r > 0.0 && r < cp.r1) t.target_clearance += cp.mu1 * d * ((r - cp.r1) / r);
  }

  t.total = t.attraction + t.swarm + t.nearest + t.farthest + t.obstacle + t.rotation + t.wall +
            t.target_clearance;

  // Safe-braking speed limit, Cao (35)-(36). For each obstacle and wall, r
  // is the free distance (surface distance - body radius - brake margin)
  // and only the part of the desired velocity that CLOSES on it is limited:
  // with u = total/|total| and n the unit vector towards it,
  // |v| cos(u, n) <= D(r) -> |v| <= D(r) / cos. Moving tangentially or away
  // is never limited, so a UAV next to an obstacle can always leave at full
  // speed and never gets stuck at zero; it can only be stopped when its
  // desired velocity points into something it is already touching.
  // Obstacle velocities are not used (kept simple).
  t.speed_cap = up.v_max;
  const double n_total = t.total.norm();
  if (n_total > kTiny) {
    const Vec2 u = t.total / n_total;
    auto limit = [&](double r, double cos_closing) {
      if (cos_closing <= 0.0) return;
      const double d = safe_braking_speed(r, cp.brake_accel, cp.brake_gain);
      t.speed_cap = std::min(t.speed_cap, d / cos_closing);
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
      t.speed_cap = std::min(t.speed_cap, std::max(safe_braking_speed(r, cp.brake_accel, cp.brake_gain) / cos_h,
                                                   0.0));
    };
    for (const auto& nb : in.uavs) neighbour_limit(nb);
    for (const auto& nb : in.targets) neighbour_limit(nb);
    limit(x.x() - keep, -u.x());                 // west wall
    limit(arena.width - x.x() - keep, u.x());    // east wall
    limit(x.y() - keep, -u.y());                 // south wall
    limit(arena.height - x.y() - keep, u.y());   // north wall
  }
  t.speed_cap = std::max(t.speed_cap, 0.0);
  return t;
}

namespace {

// The squeeze (ours, control.squeeze_width W): a point with the nearest
// static and the nearest moving obstacle on opposite sides (directions to
// their centres more than 90 degrees apart) counts half of (static gap +
// moving gap - W) as its clearance, so a passage between them needs W
// more than two margins of free width. It keeps a UAV from entering such
// a passage; one already in it (its own position squeezed below the
// margin) is left to the other rules, which lead it out (rated by the
// squeeze, it would take the quickest way out even into a pin). Without
// it a pursuer flew into a 6 m passage, fled the moving obstacle into the
// static one's margin and hovered there pinned until it was hit
// (dispersed-mixed seed 371). docs/design-notes.md, "Fresh seeds".
//
// Moving things may change course within the horizon (dynamic obstacles
// redraw their velocity, targets dodge): their clearance shrinks by a
// bound that grows with the look-ahead time.
// Returns (the smallest obstacle gap at x, t ahead; the squeeze rating
// there, +inf when not squeezed or `with_squeeze` is false).
inline std::pair<double, double> obstacle_gaps(const Forecasts& fc, int step, const Vec2& x, bool with_squeeze,
                                               const ControlParams& cp, const UavParams& up) {
  double worst = INFINITY, gs = INFINITY, gd = INFINITY;
  Vec2 us{0, 0}, ud{0, 0};
  const Forecast* f = fc.at(step);
  for (std::size_t i = 0; i < fc.size(); ++i) {
    const double g = forecast_gap(f[i], x, up.radius);
    worst = std::min(worst, g);
    if (with_squeeze && f[i].moving && g < gd) {
      gd = g;
      ud = f[i].centre - x;
    } else if (with_squeeze && !f[i].moving && g < gs) {
      gs = g;
      us = f[i].centre - x;
    }
  }
  const bool squeezed = std::isfinite(gs) && std::isfinite(gd) && us.dot(ud) < 0;
  return std::make_pair(worst, squeezed ? 0.5 * (gs + gd - cp.squeeze_width) : INFINITY);
}

// Whether the roll-outs of this tick rate the squeeze: on, unless the UAV's
// own position is already squeezed below the margin (see obstacle_gaps).
// It depends on the position and the obstacles only, so safety_filter
// works it out once for all of its roll-outs.
bool squeeze_rated(const ControlInput& in, const Forecasts& fc, const ControlParams& cp, const UavParams& up) {
  return cp.squeeze_width > 0 && obstacle_gaps(fc, 0, in.position, true, cp, up).second >= cp.safety_margin;
}

// Smallest clearance (m, beyond the bodies' radii) along a constant
// (v, omega) roll-out over the horizon, the sensed moving things continuing
// at their sensed velocities.
// `turn_times`: the turn is held this long, then the UAV flies straight (a
// constant turn of 1.5 s at full speed is most of a loop of radius R_min and
// comes back to where it started, so a UAV boxed in by a moving obstacle saw
// no way out and stayed until it was hit; ours).
// Several turn times at once (the continuations of one command): their
// paths are the same until the first turn time, and a step whose position
// equals an earlier branch's (bit for bit) takes that branch's distances, so
// the result is, for each, exactly the plain roll-out's.
// `squeeze_on`: rate the squeeze (squeeze_rated).
template <std::size_t N>
std::array<double, N> rollout_clearances(const ControlInput& in, const Forecasts& fc, double v, double omega,
                                         const ControlParams& cp, const UavParams& up, const ArenaParams& arena,
                                         const std::array<double, N>& turn_times, bool squeeze_on) {
  const double dt = kRolloutDt;
  const int steps = rollout_steps(cp);
  struct Branch {
    Vec2 x;
    double th;
    double th_done = NAN;  // the heading `dir` was computed for
    Vec2 dir{0, 0};
    double worst = INFINITY;
  };
  std::array<Branch, N> br;
  for (auto& b : br) {
    b.x = in.position;
    b.th = in.heading;
  }
  const auto nearest = [&](const Vec2& x, int s, double t) {
    const auto [obstacles, squeeze] = obstacle_gaps(fc, s, x, squeeze_on, cp, up);
    double worst = std::min(obstacles, squeeze);
    for (const auto& n : in.uavs)
      worst = std::min(worst, (x - (n.position + n.velocity * t)).norm() - 2.0 * up.radius - kUnsureSpeed * t);
    for (const auto& n : in.targets)
      worst = std::min(worst, (x - (n.position + n.velocity * t)).norm() - 2.0 * up.radius - kUnsureSpeed * t);
    return worst;
  };
  // The arena walls are virtual (the world keeps every UAV inside and only
  // counts the contact): they are no collision, so they are not ranked here
  // (doing so froze UAVs in corners); the law's wall term and braking cap
  // keep UAVs off them.
  std::array<double, N> step_min{};
  for (int s = 1; s <= steps; ++s) {
    const double t = s * dt;
    for (std::size_t i = 0; i < N; ++i) {
      Branch& b = br[i];
      if (t <= turn_times[i] + 1e-9) b.th += omega * dt;
      // The safety filter rolls out ~110 commands a tick (this is the
      // agents' hottest code): cosine and sine again only when the heading
      // changed, which gives the values of computing them every step (and
      // from an earlier branch with the same heading).
      if (!(b.th == b.th_done)) {
        std::size_t j = 0;
        while (j < i && !(br[j].th_done == b.th)) ++j;
        b.dir = j < i ? br[j].dir : Vec2(std::cos(b.th), std::sin(b.th));
        b.th_done = b.th;
      }
      b.x += v * dt * b.dir;
      // The world keeps every UAV inside the arena: one pressing into a wall
      // slides along it, and the roll-out must predict that slide.
      b.x = Vec2(std::clamp(b.x.x(), up.radius, arena.width - up.radius),
                 std::clamp(b.x.y(), up.radius, arena.height - up.radius));
      std::size_t same = i;
      for (std::size_t j = 0; j < i && same == i; ++j)
        if (br[j].x.x() == b.x.x() && br[j].x.y() == b.x.y()) same = j;
      step_min[i] = same < i ? step_min[same] : nearest(b.x, s, t);
      b.worst = std::min(b.worst, step_min[i]);
    }
  }
  std::array<double, N> out{};
  for (std::size_t i = 0; i < N; ++i) out[i] = br[i].worst;
  return out;
}

double rollout_clearance(const ControlInput& in, const Forecasts& fc, double v, double omega, const ControlParams& cp,
                         const UavParams& up, const ArenaParams& arena, bool squeeze_on) {
  return rollout_clearances<1>(in, fc, v, omega, cp, up, arena, {INFINITY}, squeeze_on)[0];
}

// A hovering unicycle cannot turn (|omega| <= v / r_min): once a moving
// obstacle comes so close that both of its turning circles cross the
// obstacle's path, it can only wait to be hit. So hovering must stay clear of
// the dynamic obstacles for longer than the roll-out: `hover_horizon`.
double hover_clearance(const ControlInput& in, const Forecasts& fc, const ControlParams& cp, const UavParams& up) {
  const int steps = hover_steps(cp);
  double worst = INFINITY;
  for (int s = 1; s <= steps; ++s) {
    const Forecast* f = fc.at(s);
    for (std::size_t i = 0; i < fc.size(); ++i)  // static ones: hovering keeps its distance
      if (f[i].moving) worst = std::min(worst, forecast_gap(f[i], in.position, up.radius));
  }
  return worst;
}

// Whether a unicycle at (p, th) can still turn round: how far the better of
// its two full turning circles (radius r_min, left or right) keeps from
// every static obstacle (the smallest surface gap, m; +inf without static
// obstacles or with r_min = 0). A UAV that stops nose-first in front of an
// obstacle with neither circle free can never move again (it cannot turn in
// place); the filter does not let a command lead into such a pose. Walls
// are virtual (the world keeps UAVs inside), so they do not count.
double turn_clearance(const ControlInput& in, const Vec2& p, double th, const UavParams& up) {
  if (up.r_min <= 0) return INFINITY;
  double best = -INFINITY;
  for (double side : {1.0, -1.0}) {
    const Vec2 centre = p + side * up.r_min * Vec2(-std::sin(th), std::cos(th));
    double worst = INFINITY;
    for (const auto& o : in.obstacles) {
      if (o.velocity.squaredNorm() > 0) continue;  // dynamic ones move on; the roll-out handles them
      worst = std::min(worst, (centre - o.position).norm() - up.r_min - o.radius - up.radius);
    }
    best = std::max(best, worst);
  }
  return best;
}

// One-step reciprocal rule (ours; the paper has no such rule). The world
// applies every command of a tick at once, and every UAV (targets too) runs
// this same filter, each predicting the others from their sensed velocity of
// the previous tick: two UAVs that both see the other standing still may both
// start towards each other in the same tick (this is how the pinned-at-a-wall
// pairs of the baseline collided). A unicycle can always stop at once
// (v = 0 is allowed), so we add a rule that holds whatever the other does as
// long as it follows the same rule: once the gap to a sensed UAV / target is
// below `keep`, the position after one tick must not be closer to its
// CURRENT sensed position than the UAV is now. Both obeying it, a pair can
// only lose the second-order s^2 / r of two tangential steps of length s.
// Static obstacles get the same rule with keep = safety_margin (they do not
// move, so standing still always obeys it), so a UAV already inside the
// margin never closes in further. Returns the worst slack, m (>= 0: the
// command obeys the rule).
//
// `floor >= 0` relaxes the rule for sensed UAVs and targets: the gap may
// shrink, but not below `floor`. The filter uses it only when the strict
// rule leaves no moving command at all (`floor` = 0.9 of the margin, while
// the law asks for more than hover_below): two hovering unicycles a couple
// of metres apart, each with its nose slightly towards the other, can
// otherwise never move again (neither can turn without a step that closes
// in a little; seen as pairs hovering for the rest of the run, 40 m from
// their slots). With every UAV obeying the relaxed rule against the others'
// current positions, a gap below `floor` can shrink by at most one step of
// the other per tick and then only grow. `static_floor >= 0` relaxes the
// rule for static obstacles the same way (the escape rule of safety_filter).
constexpr double kDeadlockFloor = 0.9;  // of the safety margin, see safety_filter
constexpr double kEscapeBelow = 0.75;   // of the safety margin, see safety_filter
constexpr double kHeadingGuard = 2.0;   // sigmas of theta_dis, see step_slack
constexpr double kPinPenalty = 1.0;     // m of roll-out clearance, see safety_filter
constexpr double kPinSlack = 0.05;      // m, see safety_filter

double step_slack(const ControlInput& in, double v, const ControlParams& cp, const UavParams& up,
                  const ArenaParams& arena, double floor = -1.0, double static_floor = -1.0) {
  const double dt = in.step_dt;
  const Vec2 step = v * dt * Vec2(std::cos(in.heading), std::sin(in.heading));
  // The own position is known to ~1 m only, so near a wall we cannot tell
  // whether the world will clamp the step (a slide along the wall) or not:
  // the rule must hold for each. Near a corner it may clamp either component
  // alone, or both. A component is taken as possibly clamped when the wall
  // it goes into is closer than kWallSlop.
  //
  // 4 m, 4 sigma of the own-position error, and both single-component
  // slides in a corner (ours, 2026-12-17): with 3 m and the two-walls slide
  // only, pursuers pressed into the arena's corner by a formation escape
  // collided: the sensed position put one 3.1 m from the wall it was on (a
  // 3-sigma error, which a UAV hovering there for seconds meets), so its
  // slide towards the other was not checked (formation-dynamic seed 1192),
  // or only the slide along both walls, a standstill, was (seed 94).
  // 12 scenarios x seeds 1-200 and 1001-1200, paired against the old rule:
  // 11 runs won, 10 lost; runs with a collision 20 -> 16 (6 corner
  // collisions gone, 2 others added far from any wall in runs that had
  // diverged); docs/design-notes.md "Safety layer".
  constexpr double kWallSlop = 4.0;  // m
  const bool clamp_x = (in.position.x() < kWallSlop && step.x() < 0) ||
                       (in.position.x() > arena.width - kWallSlop && step.x() > 0);
  const bool clamp_y = (in.position.y() < kWallSlop && step.y() < 0) ||
                       (in.position.y() > arena.height - kWallSlop && step.y() > 0);
  const Vec2 slide(clamp_x ? 0.0 : step.x(), clamp_y ? 0.0 : step.y());
  const Vec2 slide_x = clamp_x && clamp_y ? Vec2(0.0, step.y()) : slide;  // only x clamped
  const Vec2 slide_y = clamp_x && clamp_y ? Vec2(step.x(), 0.0) : slide;  // only y clamped
  // The world turns this step by theta_dis ~ N(0, heading_sigma) of (2):
  // near a static obstacle the rule holds for the step turned by
  // kHeadingGuard sigma either way too (ours). A UAV could otherwise keep a
  // perceived gap of centimetres step after step while the perturbation
  // walks it into the obstacle (dispersed-mixed seed 2: 3 s at 0.04 m, then
  // a hit). 12 scenarios x 100 seeds, successes and runs with a collision
  // (static-obstacle hits), seeds 1-100 / 1001-1100: without 1138 (9, 3) /
  // 1133 (3, 1); 2 sigma 1140 (7, 1) / 1136 (4, 1); 3 sigma 1134 (7) on
  // seeds 1-100. A small gain, kept because the rule should hold for the
  // motion the world will actually make.
  const double dth = kHeadingGuard * in.heading_sigma;
  const Vec2 turned_l = v * dt * Vec2(std::cos(in.heading + dth), std::sin(in.heading + dth));
  const Vec2 turned_r = v * dt * Vec2(std::cos(in.heading - dth), std::sin(in.heading - dth));
  const Vec2 xs[4] = {in.position + step, in.position + slide, in.position + slide_x, in.position + slide_y};
  const Vec2 xs_static[6] = {in.position + step,    in.position + slide,    in.position + turned_l,
                             in.position + turned_r, in.position + slide_x, in.position + slide_y};
  // keep: the safety margin plus one full-speed step (tried: two steps kept
  // pursuers too far apart, 106/144 vs 109/144 succeeded).
  const double keep = cp.safety_margin + up.v_max * dt;
  double worst = INFINITY;
  auto neighbour = [&](const NeighbourView& n) {
    const double gap0 = (in.position - n.position).norm() - 2.0 * up.radius;
    if (gap0 >= keep + up.v_max * dt) return;
    for (const Vec2& x : xs) {
      const double gap1 = (x - n.position).norm() - 2.0 * up.radius;
      const double need = std::min(gap0, keep);
      worst = std::min(worst, gap1 - (floor >= 0.0 ? std::min(need, floor) : need));
    }
  };
  for (const auto& n : in.uavs) neighbour(n);
  for (const auto& n : in.targets) neighbour(n);
  for (const auto& o : in.obstacles) {
    // Static obstacles only: against a moving one, standing still may break
    // the rule, and the roll-out handles those (tried: the rule on dynamic
    // obstacles too gave more obstacle hits, 10 runs vs 7 of 144).
    if (o.velocity.squaredNorm() > 0) continue;
    const double gap0 = (in.position - o.position).norm() - o.radius - up.radius;
    if (gap0 >= cp.safety_margin + up.v_max * dt) continue;
    for (const Vec2& x : xs_static) {
      const double gap1 = (x - o.position).norm() - o.radius - up.radius;
      const double need = std::min(gap0, cp.safety_margin);
      worst = std::min(worst, gap1 - (static_floor >= 0.0 ? std::min(need, static_floor) : need));
    }
  }
  return worst;
}

}  // namespace

UnicycleCommand safety_filter(const ControlInput& in, const UnicycleCommand& cmd, const Vec2& desired,
                              const ControlParams& cp, const UavParams& up, const ArenaParams& arena,
                              bool* changed) {
  if (changed) *changed = false;
  if (cp.safety_horizon <= 0.0) return cmd;
  // The one-step rule (step_slack) is a hard constraint on every command,
  // the nominal one included; the roll-out margin ranks the others.
  constexpr double kSlackTol = -1e-9;
  const double turn_floor = 0.25 * cp.safety_margin;
  const double turn_clear_now = turn_clearance(in, in.position, in.heading, up);
  const Forecasts fc(in, cp, std::max(rollout_steps(cp), hover_steps(cp)));
  const bool squeeze_on = squeeze_rated(in, fc, cp, up);
  const bool turnable_now = turn_clear_now >= turn_floor;
  // The pin test of the loop below: a step pins the UAV when, after it, the
  // better turning circle keeps less than pin_floor from the static
  // obstacles. pin_floor is a quarter of the margin, except for a UAV that
  // cannot turn round now but glides: its better circle keeps (to within
  // kPinSlack) its current gap to the nearest static obstacle, as when it
  // flies along the obstacle's tangent 0.4 m away. It may go on as long as
  // it does not lose more than kPinSlack of that circle's clearance. A UAV
  // nose-in, whose circles cut deeper than its gap, gets the strict floor.
  double pin_floor = turn_floor;
  if (!turnable_now) {
    double static_gap_now = INFINITY;
    for (const auto& o : in.obstacles)
      if (o.velocity.squaredNorm() <= 0)
        static_gap_now = std::min(static_gap_now, (in.position - o.position).norm() - o.radius - up.radius);
    if (turn_clear_now >= static_gap_now - kPinSlack) pin_floor = turn_clear_now - kPinSlack;  // glides
  }
  // The better circle's clearance after one step of (v, w).
  const auto turn_clearance_after = [&](double v, double w) {
    const Vec2 p1 = in.position + v * in.step_dt * Vec2(std::cos(in.heading), std::sin(in.heading));
    return turn_clearance(in, p1, in.heading + w * in.step_dt, up);
  };
  // Hovering (v = 0) stays put whatever omega is, so its clearance is
  // computed once per call (it is asked for up to 11 times).
  double hover_clear = NAN;
  // `rolled`: the constant-turn roll-out's clearance, when already known.
  const auto clearance = [&](double v, double w, double rolled = NAN) {
    if (v <= 0.0 && !std::isnan(hover_clear)) return hover_clear;
    double c = std::isnan(rolled) ? rollout_clearance(in, fc, v, w, cp, up, arena, squeeze_on) : rolled;
    if (v <= 0.0 && cp.hover_horizon > cp.safety_horizon) c = std::min(c, hover_clearance(in, fc, cp, up));
    // A step into a pose from which it could never turn round ranks below
    // every command of the first two tiers. Note: a turning command is then
    // rated by the best of its continuations (below), which do not carry
    // this penalty, so for those it only holds for the constant turn; making
    // it hold for the continuations too was no gain (design notes, "Open
    // problems", 2026-12-15), and the code is left as measured. The pin
    // penalty of the loop below holds for every continuation and tier.
    if (turnable_now && v > 0.0 && turn_clearance_after(v, w) < turn_floor) c = std::min(c, turn_floor - 1e-3);
    if (v <= 0.0) hover_clear = c;
    return c;
  };
  // Under a committed turn the law's command stands only if it turns that way.
  const bool turns_as_committed = in.turn_commit == 0 || cmd.omega * in.turn_commit > 0.0;
  if (turns_as_committed && step_slack(in, cmd.v, cp, up, arena) >= kSlackTol &&
      clearance(cmd.v, cmd.omega) >= cp.safety_margin)
    return cmd;
  // Two tiers: commands that keep the full margin; if there is none (the
  // UAV is already inside it), commands that keep a quarter of it, so that
  // it can creep out along the obstacle instead of freezing at v = 0, where a
  // unicycle cannot turn; if there is none again, the one with the largest
  // clearance.
  UnicycleCommand best = cmd, relaxed = cmd, safest = cmd, least_bad = {0.0, 0.0}, relaxed_moving = cmd;
  UnicycleCommand committed = cmd;  // the best safe moving one turning the committed way
  double committed_rank = -INFINITY;
  double best_cost = INFINITY, relaxed_cost = INFINITY, safest_clear = -INFINITY, relaxed_moving_cost = INFINITY;
  int first_tier_moving = 0;
  double least_bad_slack = -INFINITY;
  // Whether some moving command obeys the one-step rule with these floors.
  const auto moving_obeys = [&](double uav_floor, double obstacle_floor) {
    for (int iv = 1; iv <= 4; ++iv)
      if (step_slack(in, up.v_max * iv / 4.0, cp, up, arena, uav_floor, obstacle_floor) >= kSlackTol) return true;
    return false;
  };
  // Deadlock between hovering neighbours (see step_slack): if the law wants
  // to move and no moving command obeys the strict rule, relax it to a gap
  // floor of kDeadlockFloor of the margin.
  double floor = -1.0;
  if (cp.unstick && desired.norm() > cp.hover_below && !moving_obeys(-1.0, -1.0)) {
    // 0.9 of the margin: tried 0.5 / 0.75 / 0.9 / 1.0 on the 12 scenarios x
    // 100 seeds: 1057 / 1056 / 1059 / 1053 successes, smallest UAV-UAV gap
    // 0.06 / 0.44 / 0.88 / 0.77 m, a UAV-target collision with 0.5 and 0.75.
    floor = kDeadlockFloor * cp.safety_margin;
  }
  // Escape (ours): hovering here is itself unsafe (a dynamic obstacle will
  // come within kEscapeBelow of the margin over the hover horizon, or a
  // neighbour may) and no moving command obeys the one-step rule, typically
  // a UAV stopped nose-first before a static obstacle with a moving one
  // coming from behind: it used to wait there to be hit (most of the
  // collisions left). The rule is then relaxed to gap floors of a quarter
  // of the margin for static obstacles and half of it for neighbours, so it
  // can creep away along the obstacle. 12 scenarios x 100 seeds (seeds 1-100
  // / 1001-1100), successes and runs with a collision: without 1106 / 1104,
  // 16 / 16; below 0.25 of the margin 1117 / 1110, 6 / 3; 0.5: 1126 / 1123,
  // 8 / 6; 0.75: 1138 / 1133, 9 / 3; 1.0: 1141 / 1137, 9 / 8.
  double static_floor = -1.0;
  if (cp.unstick && clearance(0.0, 0.0) < kEscapeBelow * cp.safety_margin && !moving_obeys(floor, -1.0)) {
    floor = 0.5 * cp.safety_margin;
    static_floor = 0.25 * cp.safety_margin;
  }
  for (int iv = 0; iv <= 4; ++iv) {
    const double v = up.v_max * iv / 4.0;
    const double w_max = up.r_min > 0 ? v / up.r_min : 0.0;
    // The one-step rule depends on v only (the world moves along the
    // pre-step heading). Commands that break it are not candidates; if all
    // do, the one that breaks it least is used.
    const double slack = step_slack(in, v, cp, up, arena, floor, static_floor);
    if (slack < kSlackTol) {
      if (slack > least_bad_slack) {
        least_bad_slack = slack;
        least_bad = {v, 0.0};
      }
      continue;
    }
    for (int iw = -4; iw <= 4; ++iw) {
      const double w = w_max * iw / 4.0;
      // The command of this tick is (v, w) whatever follows; it is rated by
      // its best continuation (turning all along, or turning 0.5 s / 1 s
      // then straight), since the UAV re-plans every tick.
      double clear;
      if (iw != 0 && v > 0.0) {
        const std::array<double, 3> r =
            rollout_clearances<3>(in, fc, v, w, cp, up, arena, {INFINITY, 0.5, 1.0}, squeeze_on);
        clear = clearance(v, w, r[0]);
        for (std::size_t i = 1; i < 3; ++i) clear = std::max(clear, r[i]);
      } else {
        clear = clearance(v, w);
      }
      // A step that pins (ours; pin_floor above) costs kPinPenalty of
      // clearance in every tier, whichever continuation rates the command,
      // and whether or not the UAV can turn round now (the cap in
      // `clearance` holds only for the constant turn of a UAV that can).
      // 13 scenarios x seeds 1-400 and 1001-1400: runs with a collision
      // 17 -> 10 (7 gone, none new), successes 10342 -> 10334. Before it,
      // most collisions were pursuers pinned 0.04-0.52 m from a static
      // obstacle, nose in, with no path out, until a moving obstacle came;
      // they stepped there in one command taken while fleeing a neighbour
      // or a moving obstacle.
      // docs/design-notes.md, "Pinned at a static obstacle".
      if (v > 0.0 && turn_clearance_after(v, w) < pin_floor) clear -= kPinPenalty;
      // Closest to what the law wanted: the velocity after a quarter of the
      // horizon against the desired one.
      const double th = in.heading + w * cp.safety_horizon * 0.25;
      const double cost = (v * Vec2(std::cos(th), std::sin(th)) - desired).norm();
      if (clear >= cp.safety_margin && v > 0.0) ++first_tier_moving;
      if (in.turn_commit != 0 && clear >= cp.safety_margin && v > 0.0 && iw * in.turn_commit > 0) {
        // The sharpest turn first (the turn rate decides how soon it points
        // where the law wants), then the fastest.
        const double rank = std::abs(w) * 100.0 + v;
        if (rank > committed_rank) {
          committed_rank = rank;
          committed = {v, w};
        }
      }
      if (clear >= cp.safety_margin && cost < best_cost) {
        best_cost = cost;
        best = {v, w};
      }
      // Inside the margin, trade closeness to the desired velocity against
      // the clearance given up (1 m of clearance weighs 4 m/s).
      const double relaxed_score = cost + 4.0 * (cp.safety_margin - clear);
      if (clear >= 0.25 * cp.safety_margin && relaxed_score < relaxed_cost) {
        relaxed_cost = relaxed_score;
        relaxed = {v, w};
      }
      if (v > 0.0 && clear >= 0.25 * cp.safety_margin && relaxed_score < relaxed_moving_cost) {
        relaxed_moving_cost = relaxed_score;
        relaxed_moving = {v, w};
      }
      if (clear > safest_clear) {
        safest_clear = clear;
        safest = {v, w};
      }
    }
  }
  if (changed) *changed = true;
  if (in.turn_commit != 0 && std::isfinite(committed_rank)) return committed;
  // Hovering as the only command that keeps the full margin, while the law
  // wants to move: a unicycle that hovers cannot turn, so it would stay
  // there for good (a UAV stopped nose-first before an obstacle whose only
  // way out is a turn that passes inside the margin). Take the best moving
  // command that keeps a quarter of the margin instead.
  if (cp.unstick && std::isfinite(best_cost) && best.v <= 0.0 && first_tier_moving == 0 &&
      desired.norm() > cp.hover_below && std::isfinite(relaxed_moving_cost))
    return relaxed_moving;
  if (std::isfinite(best_cost)) return best;
  if (std::isfinite(relaxed_cost)) return relaxed;
  return std::isfinite(safest_clear) ? safest : least_bad;
}

int TurnCommitment::before(double heading_error, double desired_speed, const ControlParams& cp,
                           double dt) {
  dt_ = dt;
  if (cp.turn_after <= 0.0) {
    side_ = 0;
    hovered_ = 0.0;
    return 0;
  }
  if (side_ != 0) {
    committed_ += dt;
    // 1e-9: the times are sums of ticks, compared with multiples of one
    if (std::abs(heading_error) < kAligned || committed_ >= kMaxTime - 1e-9 ||
        desired_speed <= cp.hover_below) {
      side_ = 0;
      committed_ = 0.0;
    }
  }
  if (side_ == 0 && hovered_ >= cp.turn_after - 1e-9 && std::abs(heading_error) > kAligned) {
    side_ = heading_error >= 0.0 ? -1 : 1;  // the long way round
    committed_ = 0.0;
    hovered_ = 0.0;
  }
  return side_;
}

void TurnCommitment::after(const UnicycleCommand& cmd, double desired_speed, const ControlParams& cp) {
  if (cp.turn_after <= 0.0) return;
  const bool hovering = cmd.v <= 0.0;
  // No safe command turned the committed way: the other way next tick.
  if (side_ != 0 && hovering) side_ = -side_;
  hovered_ = (hovering && desired_speed > cp.hover_below) ? hovered_ + dt_ : 0.0;
}

UnicycleCommand compute_command(const ControlInput& in, const ControlParams& cp,
                                const UavParams& up, const ArenaParams& arena) {
  const ControlTerms t = compute_terms(in, cp, up, arena);
  const UnicycleCommand nominal = to_unicycle(t.total, in.heading, t.speed_cap, up, cp);
  return safety_filter(in, nominal, t.total, cp, up, arena);
}

}  // namespace roundup::agent
