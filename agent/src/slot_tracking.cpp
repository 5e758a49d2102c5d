// Slot tracking (ours): the unicycle command whose roll-out ends nearest
// where the ring slot will be, moving with it.
//
// Why: the law's velocity, converted by to_unicycle, makes a unicycle of
// R_min 5 m loop round a slot that moves: a few metres ahead of it, the
// desired velocity points behind the UAV and the turn takes a circle 10 m
// across. Choosing the command by where it leads the UAV over T, against
// where the slot will be, waits for the slot or turns the way that ends
// beside it instead (docs/design.md, "Control law").
#include "roundup/agent/slot_tracking.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "forecast.hpp"

namespace roundup::agent {
namespace {

constexpr double kTrackDt = 0.1;  // s, the roll-outs' step

// Where one command's roll-out ends and how it then moves (the heading's
// unit vector), and its smallest clearance to the obstacles `near`.
struct TrackEnd {
  Vec2 x;
  Vec2 dir;
  double closest;
};

// (v, w) turned for `turn_for` s, then straight, over `steps` steps.
TrackEnd roll_out(const ControlInput& in, double v, double w, double turn_for, int steps,
                  const std::vector<ObstacleView>& near, const UavParams& up) {
  const double dt = kTrackDt;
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
    for (const auto& o : near) closest = std::min(closest, detail::predicted_gap(x, o, s * dt, up.radius));
  }
  return {x, dir, closest};
}

// Near the slot the law's obstacle repulsion (14) no longer shapes the
// command: a roll-out that comes within cp.track_clearance of an obstacle
// (a dynamic one at its sensed velocity) costs kTrackClearanceWeight per
// metre short. Without it tracking led pursuers along obstacles and into
// the gap between a static and a moving one. Only obstacles the roll-outs
// can come that close to are checked.
std::vector<ObstacleView> obstacles_within_reach(const ControlInput& in, double T, const UavParams& up,
                                                 const ControlParams& cp) {
  const double C = cp.track_clearance;
  std::vector<ObstacleView> near;
  if (C > 0.0)
    for (const auto& o : in.obstacles)
      if ((o.position - in.position).norm() - o.radius - up.radius < C + (up.v_max + o.velocity.norm()) * T)
        near.push_back(o);
  return near;
}

}  // namespace

bool tracks_slot(const ControlInput& in, const ControlParams& cp) {
  return cp.track_range > 0.0 && in.has_goal && in.goal_is_slot && (in.goal - in.position).norm() < cp.track_range;
}

SlotTrack track_slot(const ControlInput& in, double v_cap, const UavParams& up, const ControlParams& cp) {
  const double T = cp.track_horizon;
  const int steps = std::max(1, static_cast<int>(std::lround(T / kTrackDt)));
  const Vec2 slot_T = in.goal + in.goal_velocity * T;
  SlotTrack best;
  best.cost = INFINITY;
  const double C = cp.track_clearance;
  const std::vector<ObstacleView> near = obstacles_within_reach(in, T, up, cp);
  for (int iv = 0; iv <= 10; ++iv) {
    const double v = std::min(up.v_max * iv / 10.0, v_cap);
    // Speeds above the cap repeat the capped one (same paths, same costs).
    if (iv > 0 && v <= std::min(up.v_max * (iv - 1) / 10.0, v_cap)) break;
    const double w_max = up.r_min > 0.0 ? v / up.r_min : 0.0;  // (1)-(2)
    for (int iw = -4; iw <= 4 && (v > 0.0 || iw == -4); ++iw) {
      const double w = v > 0.0 ? w_max * iw / 4.0 : 0.0;
      for (const double turn_for : {T, 0.5, 1.0}) {
        if ((iw == 0 || v <= 0.0) && turn_for != T) continue;  // the same path
        const TrackEnd end = roll_out(in, v, w, turn_for, steps, near, up);
        double J = (end.x - slot_T).norm() + kTrackVelocityWeight * (v * end.dir - in.goal_velocity).norm();
        if (end.closest < C) J += kTrackClearanceWeight * (C - end.closest);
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

}  // namespace roundup::agent
