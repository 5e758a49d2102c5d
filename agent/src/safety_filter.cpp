// The safety layer's dynamic window and its tiers (ours): which command of
// 5 speeds x 9 turn rates replaces an unsafe one.
#include "roundup/agent/safety_layer.hpp"

#include <array>
#include <cmath>

#include "forecast.hpp"
#include "safety_rollout.hpp"
#include "step_rule.hpp"

namespace roundup::agent {
namespace {

using detail::Forecasts;

// The one-step rule (step_slack) is a hard constraint on every command, the
// nominal one included; the roll-out margin ranks the others.
constexpr double kSlackTol = -1e-9;
constexpr double kDeadlockFloor = 0.9;  // of the safety margin, see step_floors
constexpr double kEscapeBelow = 0.75;   // of the safety margin, see step_floors
constexpr double kPinPenalty = 1.0;     // m of roll-out clearance, see Rater::window_clearance
constexpr double kPinSlack = 0.05;      // m, see Rater::pin_floor

// How one tick rates a command (v, w): by its roll-out's clearance, with
// the penalties for steps into poses that cannot turn round. Everything
// that depends on the tick only (the obstacles' forecasts, whether the
// squeeze is rated, the turning floors) is worked out once.
class Rater {
 public:
  Rater(const ControlInput& in, const ControlParams& cp, const UavParams& up, const ArenaParams& arena)
      : in_(in),
        cp_(cp),
        up_(up),
        arena_(arena),
        turn_floor_(0.25 * cp.safety_margin),
        turn_clear_now_(detail::turn_clearance(in, in.position, in.heading, up)),
        fc_(in, cp, detail::rollout_steps(cp)),
        squeeze_on_(detail::squeeze_rated(in, fc_, cp, up)),
        turnable_now_(turn_clear_now_ >= turn_floor_),
        pin_floor_(pin_floor()) {}

  double slack(double v, double floor = -1.0, double static_floor = -1.0) const {
    return detail::step_slack(in_, v, cp_, up_, arena_, floor, static_floor);
  }

  // The constant turn's clearance (`rolled`: its roll-out, when already
  // known). A step into a pose from which it could never turn round ranks
  // below every command of the first two tiers. Note: a turning command is
  // then rated by the best of its continuations (window_clearance), which
  // do not carry this penalty, so for those it only holds for the constant
  // turn; making it hold for the continuations too was no gain, and the
  // code is left as measured. The pin penalty holds for every continuation
  // and tier.
  double clearance(double v, double w, double rolled = NAN) {
    // Hovering (v = 0) stays put whatever omega is, so its clearance is
    // computed once per tick (it is asked for up to 11 times).
    if (v <= 0.0 && !std::isnan(hover_clear_)) return hover_clear_;
    double c = std::isnan(rolled) ? detail::rollout_clearance(in_, fc_, v, w, cp_, up_, arena_, squeeze_on_) : rolled;
    if (turnable_now_ && v > 0.0 && turn_clearance_after(v, w) < turn_floor_) c = std::min(c, turn_floor_ - 1e-3);
    if (v <= 0.0) hover_clear_ = c;
    return c;
  }

  // The command of this tick is (v, w) whatever follows; it is rated by its
  // best continuation (turning all along, or turning 0.5 s / 1 s then
  // straight), since the UAV re-plans every tick. A step that pins (ours;
  // pin_floor) costs kPinPenalty of clearance in every tier, whichever
  // continuation rates the command, and whether or not the UAV can turn
  // round now (the cap in `clearance` holds only for the constant turn of a
  // UAV that can). Before it, most collisions were pursuers pinned close to
  // a static obstacle, nose in, with no path out, until a moving obstacle
  // came; they stepped there in one command taken while fleeing a neighbour
  // or a moving obstacle (docs/design.md, "Safety layer").
  double window_clearance(double v, double w, int iw) {
    double clear;
    if (iw != 0 && v > 0.0) {
      const std::array<double, 3> r =
          detail::rollout_clearances<3>(in_, fc_, v, w, cp_, up_, arena_, {INFINITY, 0.5, 1.0}, squeeze_on_);
      clear = clearance(v, w, r[0]);
      for (std::size_t i = 1; i < 3; ++i) clear = std::max(clear, r[i]);
    } else {
      clear = clearance(v, w);
    }
    if (v > 0.0 && turn_clearance_after(v, w) < pin_floor_) clear -= kPinPenalty;
    return clear;
  }

 private:
  // The better turning circle's clearance after one step of (v, w).
  double turn_clearance_after(double v, double w) const {
    const Vec2 p1 = in_.position + v * in_.step_dt * Vec2(std::cos(in_.heading), std::sin(in_.heading));
    return detail::turn_clearance(in_, p1, in_.heading + w * in_.step_dt, up_);
  }

  // A step pins the UAV when, after it, the better turning circle keeps
  // less than this from the static obstacles: a quarter of the margin,
  // except for a UAV that cannot turn round now but glides: its better
  // circle keeps (to within kPinSlack) its current gap to the nearest static
  // obstacle, as when it flies along the obstacle's tangent 0.4 m away. It
  // may go on as long as it does not lose more than kPinSlack of that
  // circle's clearance. A UAV nose-in, whose circles cut deeper than its
  // gap, gets the strict floor.
  double pin_floor() const {
    if (turnable_now_) return turn_floor_;
    double static_gap_now = INFINITY;
    for (const auto& o : in_.obstacles)
      if (o.velocity.squaredNorm() <= 0)
        static_gap_now = std::min(static_gap_now, (in_.position - o.position).norm() - o.radius - up_.radius);
    if (turn_clear_now_ >= static_gap_now - kPinSlack) return turn_clear_now_ - kPinSlack;  // glides
    return turn_floor_;
  }

  const ControlInput& in_;
  const ControlParams& cp_;
  const UavParams& up_;
  const ArenaParams& arena_;
  const double turn_floor_;
  const double turn_clear_now_;
  const Forecasts fc_;
  const bool squeeze_on_;
  const bool turnable_now_;
  const double pin_floor_;
  double hover_clear_ = NAN;
};

// The gap floors of the one-step rule this tick (< 0: the strict rule).
struct StepFloors {
  double floor = -1.0;         // sensed UAVs and targets
  double static_floor = -1.0;  // static obstacles
};

// Whether some moving command obeys the one-step rule with these floors.
bool moving_obeys(const Rater& r, const UavParams& up, double uav_floor, double obstacle_floor) {
  for (int iv = 1; iv <= 4; ++iv)
    if (r.slack(up.v_max * iv / 4.0, uav_floor, obstacle_floor) >= kSlackTol) return true;
  return false;
}

// The relaxed one-step rules of control.unstick. Deadlock between hovering
// neighbours (step_rule.cpp): if the law wants to move and no moving
// command obeys the strict rule, relax it to a gap floor of kDeadlockFloor
// of the margin. Escape: hovering here is itself unsafe (a dynamic obstacle
// or a neighbour will come within kEscapeBelow of the margin over the
// horizon) and no moving command obeys the rule, typically a UAV stopped
// nose-first before a static obstacle with a moving one coming from
// behind, which used to wait there to be hit: the rule is then relaxed to
// gap floors of a quarter of the margin for static obstacles and half of
// it for neighbours, so it can creep away along the obstacle.
StepFloors step_floors(Rater& r, const Vec2& desired, const ControlParams& cp, const UavParams& up) {
  StepFloors f;
  if (cp.unstick && desired.norm() > cp.hover_below && !moving_obeys(r, up, -1.0, -1.0))
    f.floor = kDeadlockFloor * cp.safety_margin;
  if (cp.unstick && r.clearance(0.0, 0.0) < kEscapeBelow * cp.safety_margin && !moving_obeys(r, up, f.floor, -1.0)) {
    f.floor = 0.5 * cp.safety_margin;
    f.static_floor = 0.25 * cp.safety_margin;
  }
  return f;
}

// The dynamic window's candidates, one per tier. Two tiers: commands that
// keep the full margin; if there is none (the UAV is already inside it),
// commands that keep a quarter of it, so that it can creep out along the
// obstacle instead of freezing at v = 0, where a unicycle cannot turn; if
// there is none again, the one with the largest clearance.
struct Window {
  explicit Window(const UnicycleCommand& cmd)
      : best(cmd), relaxed(cmd), safest(cmd), relaxed_moving(cmd), committed(cmd) {}

  // A command that breaks the one-step rule by `slack` (< kSlackTol).
  void breaks_rule(double v, double slack) {
    if (slack > least_bad_slack) {
      least_bad_slack = slack;
      least_bad = {v, 0.0};
    }
  }

  // A command (v, w) that obeys it, its clearance and its distance to the
  // desired velocity.
  void consider(double v, double w, int iw, double clear, double cost, int turn_commit, double margin) {
    if (clear >= margin && v > 0.0) ++first_tier_moving;
    if (turn_commit != 0 && clear >= margin && v > 0.0 && iw * turn_commit > 0) {
      // The sharpest turn first (the turn rate decides how soon it points
      // where the law wants), then the fastest.
      const double rank = std::abs(w) * 100.0 + v;
      if (rank > committed_rank) {
        committed_rank = rank;
        committed = {v, w};
      }
    }
    if (clear >= margin && cost < best_cost) {
      best_cost = cost;
      best = {v, w};
    }
    // Inside the margin, trade closeness to the desired velocity against
    // the clearance given up (1 m of clearance weighs 4 m/s).
    const double relaxed_score = cost + 4.0 * (margin - clear);
    if (clear >= 0.25 * margin && relaxed_score < relaxed_cost) {
      relaxed_cost = relaxed_score;
      relaxed = {v, w};
    }
    if (v > 0.0 && clear >= 0.25 * margin && relaxed_score < relaxed_moving_cost) {
      relaxed_moving_cost = relaxed_score;
      relaxed_moving = {v, w};
    }
    if (clear > safest_clear) {
      safest_clear = clear;
      safest = {v, w};
    }
  }

  UnicycleCommand choose(const ControlInput& in, const Vec2& desired, const ControlParams& cp) const {
    if (in.turn_commit != 0 && std::isfinite(committed_rank)) return committed;
    // Hovering as the only command that keeps the full margin, while the
    // law wants to move: a unicycle that hovers cannot turn, so it would
    // stay there for good (a UAV stopped nose-first before an obstacle
    // whose only way out is a turn that passes inside the margin). Take the
    // best moving command that keeps a quarter of the margin instead.
    if (cp.unstick && std::isfinite(best_cost) && best.v <= 0.0 && first_tier_moving == 0 &&
        desired.norm() > cp.hover_below && std::isfinite(relaxed_moving_cost))
      return relaxed_moving;
    if (std::isfinite(best_cost)) return best;
    if (std::isfinite(relaxed_cost)) return relaxed;
    return std::isfinite(safest_clear) ? safest : least_bad;
  }

  UnicycleCommand best, relaxed, safest, least_bad{0.0, 0.0}, relaxed_moving;
  UnicycleCommand committed;  // the best safe moving one turning the committed way
  double committed_rank = -INFINITY;
  double best_cost = INFINITY, relaxed_cost = INFINITY, safest_clear = -INFINITY, relaxed_moving_cost = INFINITY;
  int first_tier_moving = 0;
  double least_bad_slack = -INFINITY;
};

// Rates every command of the window: 5 speeds up to v_max, 9 turn rates up
// to +-v / R_min.
Window scan_window(const ControlInput& in, const UnicycleCommand& cmd, const Vec2& desired, const ControlParams& cp,
                   const UavParams& up, Rater& r, const StepFloors& fl) {
  Window win(cmd);
  for (int iv = 0; iv <= 4; ++iv) {
    const double v = up.v_max * iv / 4.0;
    const double w_max = up.r_min > 0 ? v / up.r_min : 0.0;
    // The one-step rule depends on v only (the world moves along the
    // pre-step heading). Commands that break it are not candidates; if all
    // do, the one that breaks it least is used.
    const double slack = r.slack(v, fl.floor, fl.static_floor);
    if (slack < kSlackTol) {
      win.breaks_rule(v, slack);
      continue;
    }
    for (int iw = -4; iw <= 4; ++iw) {
      const double w = w_max * iw / 4.0;
      const double clear = r.window_clearance(v, w, iw);
      // Closest to what the law wanted: the velocity after a quarter of the
      // horizon against the desired one.
      const double th = in.heading + w * cp.safety_horizon * 0.25;
      const double cost = (v * Vec2(std::cos(th), std::sin(th)) - desired).norm();
      win.consider(v, w, iw, clear, cost, in.turn_commit, cp.safety_margin);
    }
  }
  return win;
}

}  // namespace

UnicycleCommand safety_filter(const ControlInput& in, const UnicycleCommand& cmd, const Vec2& desired,
                              const ControlParams& cp, const UavParams& up, const ArenaParams& arena, bool* changed) {
  if (changed) *changed = false;
  if (cp.safety_horizon <= 0.0) return cmd;
  Rater r(in, cp, up, arena);
  // Under a committed turn the law's command stands only if it turns that way.
  const bool turns_as_committed = in.turn_commit == 0 || cmd.omega * in.turn_commit > 0.0;
  if (turns_as_committed && r.slack(cmd.v) >= kSlackTol && r.clearance(cmd.v, cmd.omega) >= cp.safety_margin)
    return cmd;
  const StepFloors floors = step_floors(r, desired, cp, up);
  const Window win = scan_window(in, cmd, desired, cp, up, r, floors);
  if (changed) *changed = true;
  return win.choose(in, desired, cp);
}

}  // namespace roundup::agent
