// The table of scenario keys: path, unit, meaning, allowed range and codec
// of every parameter (scenario_fields.hpp).
#include "scenario_fields.hpp"

#include <algorithm>

namespace roundup::scenario_detail {
namespace {

// ---- the table of fields ---------------------------------------------------

/// A YAML section: its name ("" = top level) and how to reach it in Params.
template <class Of>
struct Section {
  const char* name;
  Of of;
};
template <class Of>
Section(const char*, Of) -> Section<Of>;

template <class Of, class S, class T>
Field field(const Section<Of>& sec, const char* key, T S::*member, Range range, const char* unit, const char* meaning) {
  using C = Codec<T>;
  Field f;
  f.path = *sec.name ? std::string(sec.name) + "." + key : std::string(key);
  f.unit = unit;
  f.meaning = meaning;
  f.range = range;
  f.allowed = C::allowed(range);
  const Of of = sec.of;
  f.read = [of, member](Params& p, const YAML::Node& n, const Range& r) { of(p).*member = C::read(n, r); };
  f.text = [of, member](const Params& p) { return C::write(of(p).*member); };
  f.number = [of, member](const Params& p) { return C::number(of(p).*member); };
  return f;
}

/// Non-numeric fields (enums, bools, strings, lists) have no range.
template <class Of, class S, class T>
Field field(const Section<Of>& sec, const char* key, T S::*member, const char* unit, const char* meaning) {
  return field(sec, key, member, any_number(), unit, meaning);
}

/// A field whose allowed values a rule below checks (the text is for people).
Field allowing(Field f, std::string allowed) {
  f.allowed = std::move(allowed);
  return f;
}

/// Reaches a section of Params (const or not).
template <auto Member>
struct In {
  template <class P>
  auto& operator()(P& p) const {
    return p.*Member;
  }
};
/// The top level of Params.
struct Top {
  template <class P>
  P& operator()(P& p) const {
    return p;
  }
};

// lint: table (one row per scenario key, the order of docs/parameters.md)
std::vector<Field> make_fields() {
  const Section top{"", Top{}};
  const Section arena{"arena", In<&Params::arena>{}};
  const Section time{"time", In<&Params::time>{}};
  const Section mission{"mission", In<&Params::mission>{}};
  const Section start{"start", In<&Params::start>{}};
  const Section uav{"uav", In<&Params::uav>{}};
  const Section target{"target", In<&Params::target>{}};
  const Section obstacles{"obstacles", In<&Params::obstacles>{}};
  const Section noise{"noise", In<&Params::noise>{}};
  const Section control{"control", In<&Params::control>{}};
  const Section allocation{"allocation", In<&Params::allocation>{}};
  const Section runtime{"runtime", In<&Params::runtime>{}};

  using P = Params;
  using M = MissionParams;
  using U = UavParams;
  using T = TargetParams;
  using O = ObstacleParams;
  using N = NoiseParams;
  using C = ControlParams;
  using A = AllocationParams;
  using R = RuntimeParams;
  std::vector<Field> f = {
      allowing(field(top, "name", &P::name, "", "name of the scenario (file stem); names the run's output"),
               "1-100 characters: letters, digits, '.', '_', '+', '-'"),
      field(top, "seed", &P::seed, "", "seed of every random draw: same seed, same run"),
      field(top, "clock", &P::clock, "",
            "lockstep: the world waits for every command; realtime: fixed wall-clock rate"),
      field(top, "method", &P::method, "",
            "allocation: hungarian (min-cost matching on every UAV), auction (distributed "
            "auction over DDS) or greedy (the paper's traditional nearest-target method)"),

      field(arena, "width", &ArenaParams::width, positive(), "m", "arena size along x"),
      field(arena, "height", &ArenaParams::height, positive(), "m", "arena size along y"),

      field(time, "dt", &TimeParams::dt, open_closed(0, 1), "s", "one simulation tick"),
      field(time, "t_max", &TimeParams::t_max, positive(), "s", "mission deadline T_max"),
      field(time, "t_hold", &TimeParams::t_hold, non_negative(), "s", "a capture must hold this long T_hold"),

      field(mission, "on_capture", &M::on_capture, "",
            "hold: keep every target enclosed until all are captured at once; land: a "
            "captured target leaves the arena and its pursuers are freed"),
      field(mission, "capture_radius", &M::capture_radius, positive(), "m",
            "R_capture: pursuers this close (target inside their hull) capture a target"),
      field(mission, "min_pursuers", &M::min_pursuers, at_least(1), "",
            "mission UAVs needed around a target for a capture"),

      field(start, "min", &StartParams::min, non_negative(), "m", "starts are uniform in [min, max]^2"),
      field(start, "max", &StartParams::max, positive(), "m", "upper corner of the start square"),
      field(start, "clearance", &StartParams::clearance, non_negative(), "m",
            "free space around every start (bodies and obstacles)"),
      field(start, "dynamic_lead", &StartParams::dynamic_lead, closed(0, 60), "s",
            "starts keep start.clearance from each dynamic obstacle's path over this long"),

      field(uav, "count", &U::count, closed(1, 100), "", "mission UAVs (ids 1..count)"),
      field(uav, "v_max", &U::v_max, positive(), "m/s", "top speed of a mission UAV"),
      field(uav, "r_min", &U::r_min, positive(), "m", "minimum turn radius: |omega| <= v / r_min"),
      field(uav, "radius", &U::radius, positive(), "m", "body radius for collisions"),
      field(uav, "sensing_range", &U::sensing_range, positive(), "m",
            "range at which a mission UAV senses targets and UAVs"),
      field(uav, "d_max", &U::d_max, positive(), "m", "obstacle sensing limit D_max of (14)"),
      field(uav, "comm_range", &U::comm_range, non_negative(), "m",
            "peers farther than this are not heard (perception, claim, bid); 0 = unlimited"),
      field(uav, "comm_loss", &U::comm_loss, Range{0.0, 1.0, false, true}, "",
            "probability that one peer's message of one tick is lost on one link (hash of seed, ids, tick)"),
      field(uav, "relay_max_age", &U::relay_max_age, positive(), "s",
            "relayed pursuers and tracks older than this are dropped (comm_range or comm_loss > 0)"),

      field(target, "count", &T::count, closed(1, 100), "", "target UAVs (ids 101..100+count)"),
      field(target, "v_max", &T::v_max, positive(), "m/s", "top speed of a target"),
      field(target, "r_min", &T::r_min, positive(), "m", "minimum turn radius of a target"),
      field(target, "v_turn_min", &T::v_turn_min, non_negative(), "m/s",
            "speed a target keeps while turning so omega is possible (the mission UAVs': control.v_turn_min)"),
      field(target, "radius", &T::radius, positive(), "m", "body radius for collisions"),
      field(target, "sensing_range", &T::sensing_range, positive(), "m",
            "range at which a target senses pursuers, targets and obstacles"),
      allowing(field(target, "escape", &T::escape, "",
                     "escape mode: dispersed (each its own way), formation (one heading), "
                     "group (per sub-group)"),
               "dispersed | formation | group (group needs target.count >= 2)"),
      allowing(field(target, "groups", &T::groups, "", "group escape: sub-group sizes in id order; [] = [count-1, 1]"),
               "when target.escape = group: [] or at least 2 sizes >= 1 summing to "
               "target.count"),
      field(target, "formation_spacing", &T::formation_spacing, positive(), "m",
            "distance between neighbours in a formation"),
      field(target, "heading_deg", &T::heading_deg, any_number(), "deg",
            "formation / group escape heading; outside [-360, 360] = drawn from the seed"),
      field(target, "k_flee", &T::k_flee, non_negative(), "", "gain of the repulsion from sensed pursuers"),
      field(target, "k_escape", &T::k_escape, non_negative(), "m/s", "magnitude of the escape heading term"),
      field(target, "k_cohesion", &T::k_cohesion, non_negative(), "1/s", "cohesion towards the formation slot"),
      field(target, "k_separation", &T::k_separation, non_negative(), "",
            "gain of the repulsion from other targets (dispersed)"),
      field(target, "beta", &T::beta, non_negative(), "", "obstacle repulsion gain (14) for targets"),
      field(target, "wall_range", &T::wall_range, non_negative(), "m", "wall repulsion starts this far from a wall"),
      field(target, "k_wall", &T::k_wall, non_negative(), "", "wall repulsion gain"),
      field(target, "wall_slide", &T::wall_slide, non_negative(), "m",
            "desired velocity into a wall turns along it, escape heading reflected, this close"),
      field(target, "wall_keep", &T::wall_keep, non_negative(), "m",
            "no desired velocity into a wall at or below this distance from it"),

      field(obstacles, "static_count", &O::static_count, closed(0, 1000), "", "static obstacles"),
      field(obstacles, "static_radius", &O::static_radius, positive(), "m", "radius of a static obstacle"),
      field(obstacles, "dynamic_count", &O::dynamic_count, closed(0, 1000), "",
            "dynamic obstacles (bounce at the walls)"),
      field(obstacles, "dynamic_radius", &O::dynamic_radius, positive(), "m", "radius of a dynamic obstacle"),
      field(obstacles, "dynamic_v_lo", &O::dynamic_v_lo, any_number(), "m/s",
            "velocity components are drawn from U(lo, hi)"),
      field(obstacles, "dynamic_v_hi", &O::dynamic_v_hi, any_number(), "m/s", "upper bound of the velocity components"),
      field(obstacles, "redraw_period", &O::redraw_period, positive(), "s",
            "a dynamic obstacle's velocity is redrawn this often"),

      field(noise, "heading_sigma_deg", &N::heading_sigma_deg, closed(0, 180), "deg",
            "heading perturbation theta_dis of (2), per tick"),
      field(noise, "position_sigma", &N::position_sigma, non_negative(), "m",
            "a UAV's own position error, shared by all detections of its frame"),
      field(noise, "relative_sigma", &N::relative_sigma, non_negative(), "m",
            "each detection's error relative to the sensing UAV"),
      field(noise, "velocity_sigma", &N::velocity_sigma, non_negative(), "m/s", "noise of sensed velocities"),
      field(noise, "own_filter_gain", &N::own_filter_gain, open_closed(0, 1), "",
            "mission UAVs filter their own position fix with this gain (1 = raw fix)"),

      field(control, "k_att", &C::k_att, non_negative(), "1/s", "slot attraction (8)"),
      field(control, "mu1", &C::mu1, non_negative(), "", "nearest-neighbour gain (12)"),
      field(control, "mu2", &C::mu2, non_negative(), "", "farthest-neighbour gain (13)"),
      field(control, "r1", &C::r1, positive(), "m", "repulsion region boundary R1"),
      field(control, "r2", &C::r2, positive(), "m", "equilibrium region boundary R2"),
      field(control, "r3", &C::r3, positive(), "m", "attraction region boundary R3"),
      field(control, "beta", &C::beta, non_negative(), "", "obstacle repulsion gain (14)"),
      field(control, "w1", &C::w1, non_negative(), "", "swarm term weight w1 (18)"),
      field(control, "w2", &C::w2, non_negative(), "", "swarm term weight w2 (18)"),
      field(control, "w3", &C::w3, non_negative(), "", "swarm term weight w3 (18)"),
      field(control, "k_swarm", &C::k_swarm, non_negative(), "1/s", "scale of the swarm term (18)"),
      field(control, "k_rot", &C::k_rot, non_negative(), "",
            "rotational field gain around obstacles (Chang (28)-(29))"),
      field(control, "k_rot_rep", &C::k_rot_rep, non_negative(), "",
            "the rotational field scales with max(|f_desire|, k_rot_rep x the obstacle's repulsion (14)); 0: Chang's "
            "|f_desire| only"),
      field(control, "wall_range", &C::wall_range, non_negative(), "m", "wall repulsion starts this far from a wall"),
      field(control, "k_wall", &C::k_wall, non_negative(), "", "wall repulsion gain (form of (14))"),
      field(control, "brake_accel", &C::brake_accel, positive(), "m/s^2", "a of the safe-braking curve (Cao (35))"),
      field(control, "brake_gain", &C::brake_gain, positive(), "1/s", "p of the safe-braking curve"),
      field(control, "brake_margin", &C::brake_margin, non_negative(), "m", "clearance kept beyond the bodies' radii"),
      field(control, "k_heading", &C::k_heading, positive(), "1/s", "heading-error gain for omega"),
      field(control, "v_turn_min", &C::v_turn_min, non_negative(), "m/s",
            "speed kept while turning so omega is possible"),
      field(control, "hover_below", &C::hover_below, non_negative(), "m/s",
            "a smaller desired speed pointing behind the UAV makes it hover instead of looping"),
      field(control, "smoothing", &C::smoothing, "", "online Bezier smoothing of the reference heading"),
      field(control, "safety_horizon", &C::safety_horizon, closed(0, 10), "s",
            "the safety layer checks each command this far ahead (0 = off)"),
      field(control, "safety_margin", &C::safety_margin, non_negative(), "m",
            "clearance the safety layer keeps beyond the bodies' radii"),
      field(control, "velocity_unsure", &C::velocity_unsure, non_negative(), "m/s",
            "how far the safety layer lets a sensed obstacle velocity be off, per second until the next redraw"),
      field(control, "squeeze_width", &C::squeeze_width, closed(0, 50), "m",
            "between a static and a dynamic obstacle on opposite sides, a roll-out point counts half of (the two gaps "
            "- this) as its clearance (0 = off)"),
      field(control, "unstick", &C::unstick, "",
            "when only hovering keeps the full margin (or obeys the one-step rule) but the law wants to move, move "
            "within a quarter of the margin (or let a neighbour gap shrink to 0.9 of it); when hovering itself is "
            "unsafe, let gaps shrink to a quarter (static obstacles) / half (neighbours) of the margin to escape"),
      field(control, "turn_after", &C::turn_after, non_negative(), "s",
            "a UAV that has hovered this long while the law wants it to move, its desired direction more than 60 deg "
            "off its heading, commits to turning the long way round until it points within 60 deg of it (at most 8 s); "
            "0 = off"),
      field(control, "track_range", &C::track_range, non_negative(), "m",
            "within this distance of its ring slot a pursuer takes the command whose roll-out ends nearest the slot's "
            "predicted position, moving with it, instead of converting the law's velocity; 0 = off"),
      // Bounded: the roll-out steps 0.1 s at a time, 9 x 11 x 3 times a tick.
      field(control, "track_horizon", &C::track_horizon, open_closed(0, 10), "s",
            "how far ahead the slot tracking rolls out each command"),
      field(
          control, "track_clearance", &C::track_clearance, non_negative(), "m",
          "slot tracking's roll-outs that come closer than this to an obstacle cost 4 per metre short of it; 0 = off"),

      field(allocation, "k", &A::k, at_least(1), "", "pursuers per target (25)"),
      field(allocation, "r_form", &A::r_form, positive(), "m", "clustering threshold R_form of (15)-(16)"),
      field(allocation, "r_enc", &A::r_enc, positive(), "m", "ring radius R_enc around a cluster (plus its spread)"),
      field(allocation, "period_ticks", &A::period_ticks, at_least(1), "ticks",
            "the allocation is recomputed every this many ticks (1 = every tick, as in the paper; more saves "
            "computation with many UAVs, and the pursuers react to a changed picture that much later)"),
      field(allocation, "hysteresis", &A::hysteresis, non_negative(), "m",
            "cost added for leaving the previous target"),
      field(allocation, "lookahead", &A::lookahead, non_negative(), "s", "targets are predicted this far ahead"),
      field(allocation, "slot_margin", &A::slot_margin, non_negative(), "m",
            "slots are kept this far inside the walls"),
      field(allocation, "track_timeout", &A::track_timeout, positive(), "s",
            "an unseen target's fused track is dropped after this"),
      field(allocation, "search_cell", &A::search_cell, non_negative(), "m",
            "with no target known (or a live target in nobody's picture: the pursuers held back for it) UAVs search: "
            "each flies to the cell of this size of a coverage map seen least recently (age minus travel time), away "
            "from the other searchers' goals; 0 = no search at all (spare pursuers hold position)"),
      field(allocation, "search_age_cap", &A::search_age_cap, positive(), "s",
            "coverage search: a cell's age counts up to this; a cell never seen counts as this old"),
      field(allocation, "auction_epsilon", &A::auction_epsilon, positive(), "m",
            "method auction: minimum bid increment (result within n * epsilon of the optimum)"),
      field(allocation, "auction_max_rounds", &A::auction_max_rounds, at_least(1), "rounds",
            "method auction: rounds without quiescence before epsilon doubles"),
      field(allocation, "auction_release", &A::auction_release, non_negative(), "m",
            "method auction: a holder leaves its slot only for one better by more than this"),

      field(runtime, "tick_deadline", &R::tick_deadline, positive(), "s (wall)",
            "lockstep: a UAV silent this long is declared lost"),
      field(runtime, "peer_wait", &R::peer_wait, non_negative(), "s (wall)",
            "lockstep: longest wait for a peer's previous-tick messages"),
      field(runtime, "startup_timeout", &R::startup_timeout, positive(), "s (wall)",
            "longest wait for every process to discover its peers"),
      field(runtime, "lost_remove_after", &R::lost_remove_after, non_negative(), "s",
            "a lost UAV hovers this long (sim time), then is removed"),
      field(runtime, "time_scale", &R::time_scale, closed(0.01, 100), "",
            "realtime clock: simulated seconds per wall-clock second (1 = real time)"),
  };
  // Each ordering rule shows on both of its fields.
  for (Field& x : f) {
    for (const Order& o : orders()) {
      const bool strict = std::string(o.op) == "<";
      if (x.path == o.lhs) x.allowed += std::string(", ") + o.op + " " + o.rhs;
      if (x.path == o.rhs) x.allowed += std::string(", ") + (strict ? ">" : ">=") + " " + o.lhs;
    }
  }
  return f;
}

}  // namespace

const std::vector<Order>& orders() {
  static const std::vector<Order> kOrders = {
      {"time.dt", "<=", "time.t_max"},
      {"time.t_hold", "<", "time.t_max"},
      {"mission.min_pursuers", "<=", "uav.count"},
      {"allocation.r_enc", "<", "mission.capture_radius"},
      {"start.min", "<", "start.max"},
      {"start.max", "<=", "arena.width"},
      {"start.max", "<=", "arena.height"},
      {"obstacles.dynamic_v_lo", "<=", "obstacles.dynamic_v_hi"},
      {"control.r1", "<", "control.r2"},
      {"control.r2", "<", "control.r3"},
      {"control.v_turn_min", "<=", "uav.v_max"},
      {"target.v_turn_min", "<=", "target.v_max"},
      // Lockstep: an agent waits up to peer_wait for a peer's last messages
      // (a killed peer's never come) before it commands; a tick deadline no
      // longer than that would declare the waiting survivors lost.
      {"runtime.peer_wait", "<", "runtime.tick_deadline"},
  };
  return kOrders;
}

const std::vector<Field>& fields() {
  static const std::vector<Field> kFields = make_fields();
  return kFields;
}

const Field* find_field(const std::string& path) {
  for (const Field& f : fields()) {
    if (f.path == path) return &f;
  }
  return nullptr;
}

std::string section_of(const std::string& path) {
  const auto dot = path.find('.');
  return dot == std::string::npos ? std::string() : path.substr(0, dot);
}

/// Section names in table order.
std::vector<std::string> sections() {
  std::vector<std::string> out;
  for (const Field& f : fields()) {
    const std::string s = section_of(f.path);
    if (!s.empty() && std::find(out.begin(), out.end(), s) == out.end()) out.push_back(s);
  }
  return out;
}

bool is_section(const std::string& name) {
  const auto all = sections();
  return std::find(all.begin(), all.end(), name) != all.end();
}

}  // namespace roundup::scenario_detail
