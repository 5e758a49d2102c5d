// Scenario files. One table of fields (fields() below) drives everything:
// parsing, `--set` overrides, to_yaml, range validation and the messages.
// Cross-field constraints are a second, short table of rules.
#include "roundup/common/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <utility>

namespace roundup {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;

/// Shortest text that reads back to exactly the same double.
std::string format_double(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// ---- allowed ranges --------------------------------------------------------

struct Range {
  double lo = -kInf;
  double hi = kInf;
  bool lo_open = false;
  bool hi_open = false;

  bool contains(double v) const {
    if (!std::isfinite(v)) return false;
    const bool above = lo_open ? v > lo : v >= lo;
    const bool below = hi_open ? v < hi : v <= hi;
    return above && below;
  }
  /// "> 0", ">= 1", "in (0, 1]", "any finite number"
  std::string describe() const {
    if (lo == -kInf && hi == kInf) return "any finite number";
    if (hi == kInf) return std::string(lo_open ? "> " : ">= ") + format_double(lo);
    if (lo == -kInf) return std::string(hi_open ? "< " : "<= ") + format_double(hi);
    return std::string("in ") + (lo_open ? "(" : "[") + format_double(lo) + ", " +
           format_double(hi) + (hi_open ? ")" : "]");
  }
};

constexpr double kMaxSearchCells = 10000;  // coverage map cells (allocation.search_cell)

Range any_number() { return {}; }
Range positive() { return {0.0, kInf, true, false}; }
Range non_negative() { return {0.0, kInf, false, false}; }
Range at_least(double lo) { return {lo, kInf, false, false}; }
Range closed(double lo, double hi) { return {lo, hi, false, false}; }
Range open_closed(double lo, double hi) { return {lo, hi, true, false}; }

// ---- reading one YAML value ------------------------------------------------

/// Thrown by the codecs; the caller adds "source: path = value: ".
struct BadValue {
  std::string what;
  bool quote = true;  ///< quote the offending text (type errors) or not (numbers)
};

/// A plain (unquoted) scalar: `count: "9"` is a string, not an integer.
const std::string& plain_scalar(const YAML::Node& n, const char* expected) {
  if (!n.IsScalar() || n.Tag() == "!") throw BadValue{expected};
  return n.Scalar();
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

/// std::from_chars wants no leading '+'.
std::string_view strip_plus(std::string_view s) {
  if (s.size() > 1 && s[0] == '+' && s[1] != '-' && s[1] != '+') s.remove_prefix(1);
  return s;
}

enum class IntParse { Ok, NotInteger, OutOfRange };

template <class I>
IntParse parse_integer(std::string_view s, I& out) {
  s = strip_plus(s);
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  if (r.ec == std::errc::result_out_of_range) return IntParse::OutOfRange;
  if (r.ec != std::errc() || r.ptr != s.data() + s.size()) return IntParse::NotInteger;
  return IntParse::Ok;
}

template <class T, class = void>
struct Codec;

template <>
struct Codec<int> {
  static int read(const YAML::Node& n, const Range& range) {
    const std::string& s = plain_scalar(n, "expected an integer");
    long long v = 0;
    switch (parse_integer(s, v)) {
      case IntParse::NotInteger:
        throw BadValue{"expected an integer"};
      case IntParse::OutOfRange:
        throw BadValue{"must be " + range.describe(), false};
      case IntParse::Ok:
        break;
    }
    if (v < INT_MIN || v > INT_MAX) throw BadValue{"must be " + range.describe(), false};
    return static_cast<int>(v);
  }
  static std::string write(int v) { return std::to_string(v); }
  static std::optional<double> number(int v) { return v; }
  static std::string allowed(const Range& r) { return "integer " + r.describe(); }
};

template <>
struct Codec<uint64_t> {
  static uint64_t read(const YAML::Node& n, const Range&) {
    const std::string& s = plain_scalar(n, "expected an integer");
    if (!s.empty() && s[0] == '-') {
      long long neg = 0;
      if (parse_integer(s, neg) == IntParse::NotInteger) throw BadValue{"expected an integer"};
      throw BadValue{"must be >= 0", false};
    }
    uint64_t v = 0;
    switch (parse_integer(s, v)) {
      case IntParse::NotInteger:
        throw BadValue{"expected an integer"};
      case IntParse::OutOfRange:
        throw BadValue{"must be <= " + std::to_string(std::numeric_limits<uint64_t>::max()), false};
      case IntParse::Ok:
        break;
    }
    return v;
  }
  static std::string write(uint64_t v) { return std::to_string(v); }
  static std::optional<double> number(uint64_t) { return std::nullopt; }  // the type is the range
  static std::string allowed(const Range&) {
    return "integer in [0, " + std::to_string(std::numeric_limits<uint64_t>::max()) + "]";
  }
};

template <>
struct Codec<double> {
  static double read(const YAML::Node& n, const Range&) {
    const std::string& s = plain_scalar(n, "expected a number");
    // YAML spells them .nan / .inf / -.inf; from_chars also knows nan, inf.
    std::string word = lower(s);
    if (!word.empty() && (word[0] == '+' || word[0] == '-')) word.erase(0, 1);
    if (!word.empty() && word[0] == '.') word.erase(0, 1);
    if (word == "nan" || word == "inf" || word == "infinity") {
      throw BadValue{"must be a finite number"};
    }
    const std::string_view t = strip_plus(s);
    double v = 0.0;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    if (r.ec == std::errc::result_out_of_range) throw BadValue{"must be a finite number"};
    if (r.ec != std::errc() || r.ptr != t.data() + t.size()) throw BadValue{"expected a number"};
    if (!std::isfinite(v)) throw BadValue{"must be a finite number"};
    return v;
  }
  static std::string write(double v) { return format_double(v); }
  static std::optional<double> number(double v) { return v; }
  static std::string allowed(const Range& r) { return r.describe(); }
};

template <>
struct Codec<bool> {
  static bool read(const YAML::Node& n, const Range&) {
    const std::string& s = plain_scalar(n, "expected true or false");
    if (s == "true" || s == "True" || s == "TRUE") return true;
    if (s == "false" || s == "False" || s == "FALSE") return false;
    throw BadValue{"expected true or false"};
  }
  static std::string write(bool v) { return v ? "true" : "false"; }
  static std::optional<double> number(bool) { return std::nullopt; }
  static std::string allowed(const Range&) { return "true | false"; }
};

template <>
struct Codec<std::string> {
  static std::string read(const YAML::Node& n, const Range&) {
    if (!n.IsScalar()) throw BadValue{"expected a string"};
    return n.Scalar();
  }
  static std::string write(const std::string& v) {
    YAML::Emitter e;
    e << YAML::DoubleQuoted << v;
    return e.c_str();
  }
  static std::optional<double> number(const std::string&) { return std::nullopt; }
  static std::string allowed(const Range&) { return "string"; }
};

template <>
struct Codec<std::vector<int>> {
  static constexpr const char* kExpected = "expected a list of integers, e.g. [2, 1]";
  static std::vector<int> read(const YAML::Node& n, const Range&) {
    if (!n.IsSequence()) throw BadValue{kExpected};
    std::vector<int> out;
    for (const YAML::Node& item : n) {
      if (!item.IsScalar() || item.Tag() == "!") throw BadValue{kExpected};
      int v = 0;
      if (parse_integer(item.Scalar(), v) != IntParse::Ok) throw BadValue{kExpected};
      out.push_back(v);
    }
    return out;
  }
  static std::string write(const std::vector<int>& v) {
    std::string s = "[";
    for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
    return s + "]";
  }
  static std::optional<double> number(const std::vector<int>&) { return std::nullopt; }
  static std::string allowed(const Range&) { return "list of integers"; }
};

std::vector<ClockMode> enum_values(ClockMode) { return {ClockMode::Lockstep, ClockMode::Realtime}; }
std::vector<Method> enum_values(Method) { return {Method::Hungarian, Method::Greedy, Method::Auction}; }
std::vector<OnCapture> enum_values(OnCapture) { return {OnCapture::Hold, OnCapture::Land}; }
std::vector<ObstacleModel> enum_values(ObstacleModel) { return {ObstacleModel::Drift, ObstacleModel::Redraw}; }
std::vector<EscapeMode> enum_values(EscapeMode) {
  return {EscapeMode::Dispersed, EscapeMode::Formation, EscapeMode::Group};
}

template <class E>
struct Codec<E, std::enable_if_t<std::is_enum_v<E>>> {
  static std::string choices(const char* sep) {
    std::string s;
    for (E v : enum_values(E{})) s += (s.empty() ? "" : sep) + std::string(to_string(v));
    return s;
  }
  static E read(const YAML::Node& n, const Range&) {
    const std::string expected = "expected one of " + choices(", ");
    if (!n.IsScalar()) throw BadValue{expected};
    for (E v : enum_values(E{})) {
      if (n.Scalar() == to_string(v)) return v;
    }
    throw BadValue{expected};
  }
  static std::string write(E v) { return to_string(v); }
  static std::optional<double> number(E) { return std::nullopt; }
  static std::string allowed(const Range&) { return choices(" | "); }
};

// ---- the table of fields ---------------------------------------------------

struct Field {
  std::string path;  ///< "uav.v_max"
  std::string unit;  ///< "m/s", "" when dimensionless
  std::string meaning;
  Range range;          ///< numeric fields; checked by validate()
  std::string allowed;  ///< human-readable allowed values (range plus cross-field rules)
  std::function<void(Params&, const YAML::Node&, const Range&)> read;  ///< throws BadValue
  std::function<std::string(const Params&)> text;                      ///< YAML text
  std::function<std::optional<double>(const Params&)> number;          ///< for range checks
};

/// A YAML section: its name ("" = top level) and how to reach it in Params.
template <class Of>
struct Section {
  const char* name;
  Of of;
};
template <class Of>
Section(const char*, Of) -> Section<Of>;

template <class Of, class S, class T>
Field field(const Section<Of>& sec, const char* key, T S::*member, Range range, const char* unit,
            const char* meaning) {
  using C = Codec<T>;
  Field f;
  f.path = *sec.name ? std::string(sec.name) + "." + key : std::string(key);
  f.unit = unit;
  f.meaning = meaning;
  f.range = range;
  f.allowed = C::allowed(range);
  const Of of = sec.of;
  f.read = [of, member](Params& p, const YAML::Node& n, const Range& r) {
    of(p).*member = C::read(n, r);
  };
  f.text = [of, member](const Params& p) { return C::write(of(p).*member); };
  f.number = [of, member](const Params& p) { return C::number(of(p).*member); };
  return f;
}

/// Non-numeric fields (enums, bools, strings, lists) have no range.
template <class Of, class S, class T>
Field field(const Section<Of>& sec, const char* key, T S::*member, const char* unit,
            const char* meaning) {
  return field(sec, key, member, any_number(), unit, meaning);
}

/// A field whose allowed values a rule below checks (the text is for people).
Field allowing(Field f, std::string allowed) {
  f.allowed = std::move(allowed);
  return f;
}

/// lhs op rhs, both numeric fields: "control.r1 < control.r2".
struct Order {
  const char* lhs;
  const char* op;  ///< "<" or "<="
  const char* rhs;
};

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
      allowing(field(top, "name", &P::name, "",
                     "name of the scenario (file stem); names the run's output"),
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
      field(time, "t_hold", &TimeParams::t_hold, non_negative(), "s",
            "a capture must hold this long T_hold"),

      field(mission, "on_capture", &M::on_capture, "",
            "hold: keep every target enclosed until all are captured at once; land: a "
            "captured target leaves the arena and its pursuers are freed"),
      field(mission, "capture_radius", &M::capture_radius, positive(), "m",
            "R_capture: pursuers this close (target inside their hull) capture a target"),
      field(mission, "min_pursuers", &M::min_pursuers, at_least(1), "",
            "mission UAVs needed around a target for a capture"),

      field(start, "min", &StartParams::min, non_negative(), "m",
            "starts are uniform in [min, max]^2"),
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
      allowing(field(target, "groups", &T::groups, "",
                     "group escape: sub-group sizes in id order; [] = [count-1, 1]"),
               "when target.escape = group: [] or at least 2 sizes >= 1 summing to "
               "target.count"),
      field(target, "formation_spacing", &T::formation_spacing, positive(), "m",
            "distance between neighbours in a formation"),
      field(target, "heading_deg", &T::heading_deg, any_number(), "deg",
            "formation / group escape heading; outside [-360, 360] = drawn from the seed"),
      field(target, "k_flee", &T::k_flee, non_negative(), "",
            "gain of the repulsion from sensed pursuers"),
      field(target, "k_escape", &T::k_escape, non_negative(), "m/s",
            "magnitude of the escape heading term"),
      field(target, "k_cohesion", &T::k_cohesion, non_negative(), "1/s",
            "cohesion towards the formation slot"),
      field(target, "k_separation", &T::k_separation, non_negative(), "",
            "gain of the repulsion from other targets (dispersed)"),
      field(target, "beta", &T::beta, non_negative(), "",
            "obstacle repulsion gain (14) for targets"),
      field(target, "wall_range", &T::wall_range, non_negative(), "m",
            "wall repulsion starts this far from a wall"),
      field(target, "k_wall", &T::k_wall, non_negative(), "", "wall repulsion gain"),
      field(target, "wall_slide", &T::wall_slide, non_negative(), "m",
            "desired velocity into a wall turns along it, escape heading reflected, this close"),
      field(target, "wall_keep", &T::wall_keep, non_negative(), "m",
            "no desired velocity into a wall at or below this distance from it"),

      field(obstacles, "static_count", &O::static_count, closed(0, 1000), "", "static obstacles"),
      field(obstacles, "static_radius", &O::static_radius, positive(), "m",
            "radius of a static obstacle"),
      field(obstacles, "dynamic_count", &O::dynamic_count, closed(0, 1000), "",
            "dynamic obstacles (bounce at the walls)"),
      field(obstacles, "dynamic_radius", &O::dynamic_radius, positive(), "m",
            "radius of a dynamic obstacle"),
      field(obstacles, "dynamic_v_lo", &O::dynamic_v_lo, any_number(), "m/s",
            "velocity components are drawn from U(lo, hi)"),
      field(obstacles, "dynamic_v_hi", &O::dynamic_v_hi, any_number(), "m/s",
            "upper bound of the velocity components"),
      field(obstacles, "redraw_period", &O::redraw_period, positive(), "s",
            "a dynamic obstacle's velocity is redrawn this often"),

      field(noise, "heading_sigma_deg", &N::heading_sigma_deg, closed(0, 180), "deg",
            "heading perturbation theta_dis of (2), per tick"),
      field(noise, "position_sigma", &N::position_sigma, non_negative(), "m",
            "a UAV's own position error, shared by all detections of its frame"),
      field(noise, "relative_sigma", &N::relative_sigma, non_negative(), "m",
            "each detection's error relative to the sensing UAV"),
      field(noise, "velocity_sigma", &N::velocity_sigma, non_negative(), "m/s",
            "noise of sensed velocities"),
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
            "the rotational field scales with max(|f_desire|, k_rot_rep x the obstacle's repulsion (14)); 0: Chang's |f_desire| only"),
      field(control, "wall_range", &C::wall_range, non_negative(), "m",
            "wall repulsion starts this far from a wall"),
      field(control, "k_wall", &C::k_wall, non_negative(), "",
            "wall repulsion gain (form of (14))"),
      field(control, "brake_accel", &C::brake_accel, positive(), "m/s^2",
            "a of the safe-braking curve (Cao (35))"),
      field(control, "brake_gain", &C::brake_gain, positive(), "1/s",
            "p of the safe-braking curve"),
      field(control, "brake_margin", &C::brake_margin, non_negative(), "m",
            "clearance kept beyond the bodies' radii"),
      field(control, "k_heading", &C::k_heading, positive(), "1/s", "heading-error gain for omega"),
      field(control, "v_turn_min", &C::v_turn_min, non_negative(), "m/s",
            "speed kept while turning so omega is possible"),
      field(control, "hover_below", &C::hover_below, non_negative(), "m/s",
            "a smaller desired speed pointing behind the UAV makes it hover instead of looping"),
      field(control, "smoothing", &C::smoothing, "",
            "online Bezier smoothing of the reference heading"),
      field(control, "safety_horizon", &C::safety_horizon, closed(0, 10), "s",
            "the safety layer checks each command this far ahead (0 = off)"),
      field(control, "safety_margin", &C::safety_margin, non_negative(), "m",
            "clearance the safety layer keeps beyond the bodies' radii"),
      field(control, "hover_horizon", &C::hover_horizon, closed(0, 10), "s",
            "hovering must keep the margin to dynamic obstacles this long (<= safety_horizon: no extra check)"),
      field(control, "obstacle_model", &C::obstacle_model, "",
            "how the safety layer predicts a dynamic obstacle: drift = along its sensed velocity, off by up to "
            "obstacle_unsure per second; redraw = the sensed velocity (off by up to velocity_unsure per second) "
            "until the next redraw, then any velocity the redraw may draw"),
      field(control, "obstacle_unsure", &C::obstacle_unsure, non_negative(), "m/s",
            "obstacle_model drift: how far a dynamic obstacle may deviate from its sensed velocity within the roll-out"),
      field(control, "velocity_unsure", &C::velocity_unsure, non_negative(), "m/s",
            "obstacle_model redraw: how far a sensed obstacle velocity may be off until the next redraw"),
      field(control, "squeeze_width", &C::squeeze_width, closed(0, 50), "m",
            "between a static and a dynamic obstacle on opposite sides, a roll-out point counts half of (the two gaps - this) as its clearance (0 = off)"),
      field(control, "unstick", &C::unstick, "",
            "when only hovering keeps the full margin (or obeys the one-step rule) but the law wants to move, move within a quarter of the margin (or let a neighbour gap shrink to 0.9 of it); when hovering itself is unsafe, let gaps shrink to a quarter (static obstacles) / half (neighbours) of the margin to escape"),
      field(control, "turn_after", &C::turn_after, non_negative(), "s",
            "a UAV that has hovered this long while the law wants it to move, its desired direction more than 60 deg off its heading, commits to turning the long way round until it points within 60 deg of it (at most 8 s); 0 = off"),
      field(control, "track_range", &C::track_range, non_negative(), "m",
            "within this distance of its ring slot a pursuer takes the command whose roll-out ends nearest the slot's predicted position, moving with it, instead of converting the law's velocity; 0 = off"),
      // Bounded: the roll-out steps 0.1 s at a time, 9 x 11 x 3 times a tick.
      field(control, "track_horizon", &C::track_horizon, open_closed(0, 10), "s",
            "how far ahead the slot tracking rolls out each command"),
      field(control, "track_clearance", &C::track_clearance, non_negative(), "m",
            "slot tracking's roll-outs that come closer than this to an obstacle cost 4 per metre short of it; 0 = off"),

      field(allocation, "k", &A::k, at_least(1), "", "pursuers per target (25)"),
      field(allocation, "r_form", &A::r_form, positive(), "m",
            "clustering threshold R_form of (15)-(16)"),
      field(allocation, "r_enc", &A::r_enc, positive(), "m",
            "ring radius R_enc around a cluster (plus its spread)"),
      field(allocation, "period_ticks", &A::period_ticks, at_least(1), "ticks",
            "allocation period"),
      field(allocation, "hysteresis", &A::hysteresis, non_negative(), "m",
            "cost added for leaving the previous target"),
      field(allocation, "lookahead", &A::lookahead, non_negative(), "s",
            "targets are predicted this far ahead"),
      field(allocation, "slot_margin", &A::slot_margin, non_negative(), "m",
            "slots are kept this far inside the walls"),
      field(allocation, "track_timeout", &A::track_timeout, positive(), "s",
            "an unseen target's fused track is dropped after this"),
      field(allocation, "search_radius", &A::search_radius, non_negative(), "m",
            "with no target known (or a live target in nobody's picture: the pursuers held back for it) UAVs search: with `search_cell` 0 on a ring of this radius around the arena centre, else the coverage map; 0 = no search at all"),
      field(allocation, "search_rate", &A::search_rate, non_negative(), "rad/s",
            "angular speed of the search ring (only with `search_cell` 0)"),
      field(allocation, "search_cell", &A::search_cell, non_negative(), "m",
            "cell of the coverage map the searching pursuers explore (each flies to the cell seen least recently, age minus travel time, away from the other searchers' goals); 0 = the rotating ring of search_radius"),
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

// ---- did you mean ----------------------------------------------------------

size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string leaf_of(const std::string& path) {
  const auto dot = path.rfind('.');
  return dot == std::string::npos ? path : path.substr(dot + 1);
}

/// The nearest known key, or "" when nothing is close.
std::string suggest(const std::string& unknown) {
  std::vector<std::string> candidates = sections();
  for (const Field& f : fields()) candidates.push_back(f.path);
  const std::string u = lower(unknown);
  std::string best;
  size_t best_d = std::numeric_limits<size_t>::max();
  for (const std::string& c : candidates) {
    const size_t d = edit_distance(u, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  const size_t limit = std::max<size_t>(1, std::min<size_t>(3, unknown.size() / 3));
  if (best_d <= limit) return best;
  // The right key in the wrong section: `uav.escape` -> `target.escape`.
  const std::string leaf = lower(leaf_of(unknown));
  best.clear();
  best_d = std::numeric_limits<size_t>::max();
  for (const Field& f : fields()) {
    if (leaf_of(f.path) != leaf) continue;
    const size_t d = edit_distance(u, f.path);
    if (d < best_d) {
      best_d = d;
      best = f.path;
    }
  }
  return best;
}

[[noreturn]] void unknown_key(const std::string& source, const std::string& path) {
  std::string msg = source + ": unknown key '" + path + "'";
  const std::string s = suggest(path);
  if (!s.empty()) msg += " (did you mean '" + s + "'?)";
  throw ScenarioError(msg);
}

// ---- applying YAML to Params -----------------------------------------------

std::string shown(const YAML::Node& n, bool quote) {
  if (n.IsScalar()) return quote ? "'" + n.Scalar() + "'" : n.Scalar();
  if (!n.IsDefined() || n.IsNull()) return "''";
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

/// Which source (file or `--set ...`) set each key last, for messages.
class Provenance {
 public:
  explicit Provenance(std::string file) : file_(std::move(file)) {}
  void set(const std::string& path, const std::string& source) { by_path_[path] = {source, ++n_}; }
  /// The source that last set any of `paths` (the file when none was set).
  std::string of(const std::vector<std::string>& paths) const {
    const std::pair<std::string, int>* latest = nullptr;
    for (const std::string& p : paths) {
      const auto it = by_path_.find(p);
      if (it != by_path_.end() && (!latest || it->second.second > latest->second)) {
        latest = &it->second;
      }
    }
    return latest ? latest->first : file_;
  }

 private:
  std::string file_;
  std::map<std::string, std::pair<std::string, int>> by_path_;
  int n_ = 0;
};

class Applier {
 public:
  Applier(Params& p, Provenance& prov) : p_(p), prov_(prov) {}

  /// `path: value` from `source`; `seen` catches duplicate keys in one file.
  void apply(const std::string& path, const YAML::Node& value, const std::string& source,
             std::set<std::string>* seen) {
    if (const Field* f = find_field(path)) {
      if (seen && !seen->insert(path).second) {
        throw ScenarioError(source + ": duplicate key '" + path + "'");
      }
      try {
        f->read(p_, value, f->range);
      } catch (const BadValue& e) {
        throw ScenarioError(source + ": " + path + " = " + shown(value, e.quote) + ": " + e.what);
      }
      prov_.set(path, source);
      return;
    }
    if (is_section(path)) {
      if (value.IsNull()) return;  // `uav:` with nothing under it
      if (!value.IsMap()) {
        throw ScenarioError(source + ": " + path + " = " + shown(value, true) +
                            ": expected a section (keys under '" + path + ":')");
      }
      for (const auto& kv : value) apply_map_entry(path + ".", kv.first, kv.second, source, seen);
      return;
    }
    unknown_key(source, path);
  }

  void apply_root(const YAML::Node& root, const std::string& source) {
    if (root.IsNull()) return;  // empty file: every default
    if (!root.IsMap()) {
      throw ScenarioError(source +
                          ": expected keys and sections (a YAML mapping) at the top level");
    }
    std::set<std::string> seen;
    for (const auto& kv : root) apply_map_entry("", kv.first, kv.second, source, &seen);
  }

 private:
  void apply_map_entry(const std::string& prefix, const YAML::Node& key, const YAML::Node& value,
                       const std::string& source, std::set<std::string>* seen) {
    if (!key.IsScalar()) {
      throw ScenarioError(source + ": " + (prefix.empty() ? "top level" : prefix) + ": key " +
                          shown(key, true) + " is not a name");
    }
    apply(prefix + key.Scalar(), value, source, seen);
  }

  Params& p_;
  Provenance& prov_;
};

std::string syntax_error(const std::string& source, const YAML::ParserException& e) {
  return source + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
         ": YAML syntax error: " + e.msg;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

void apply_override(Applier& applier, const std::string& text) {
  const std::string source = "--set " + text;
  const auto eq = text.find('=');
  if (eq == std::string::npos) throw ScenarioError(source + ": expected key=value");
  const std::string path = trim(text.substr(0, eq));
  if (path.empty()) throw ScenarioError(source + ": expected key=value");
  YAML::Node value;
  try {
    value = YAML::Load(text.substr(eq + 1));
  } catch (const YAML::ParserException& e) {
    throw ScenarioError(source + ": YAML syntax error in the value at column " +
                        std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
  applier.apply(path, value, source, nullptr);
}

// ---- validation ------------------------------------------------------------

double number_at(const Params& p, const std::string& path) {
  return find_field(path)->number(p).value_or(0.0);
}

bool valid_name(const std::string& name) {
  if (name.empty() || name.size() > 100) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '+' ||
           c == '-';
  });
}

/// A cross-field rule: the keys it involves (for the source) and a check
/// returning "" or the message after "source: ".
struct Rule {
  std::vector<std::string> keys;
  std::function<std::string(const Params&)> check;
};

std::vector<Rule> make_rules() {
  for (const Order& o : orders()) {
    if (!find_field(o.lhs) || !find_field(o.rhs)) {
      throw std::logic_error(std::string("scenario: order rule on an unknown key: ") + o.lhs);
    }
  }
  std::vector<Rule> rules;
  rules.push_back({{"name"}, [](const Params& p) -> std::string {
                     if (valid_name(p.name)) return "";
                     return "name = " + Codec<std::string>::write(p.name) + ": must be " +
                            find_field("name")->allowed;
                   }});
  for (const Order& o : orders()) {
    rules.push_back({{o.lhs, o.rhs}, [o](const Params& p) -> std::string {
                       const double a = number_at(p, o.lhs);
                       const double b = number_at(p, o.rhs);
                       const bool ok = std::string(o.op) == "<" ? a < b : a <= b;
                       if (ok) return "";
                       return std::string(o.lhs) + " = " + format_double(a) + ": must be " + o.op +
                              " " + o.rhs + " (" + format_double(b) + ")";
                     }});
  }
  rules.push_back(
      {{"target.groups", "target.count", "target.escape"}, [](const Params& p) -> std::string {
         const TargetParams& t = p.target;
         if (t.escape != EscapeMode::Group) return "";
         if (t.count < 2) {
           return "target.escape = group: needs target.count >= 2 (is " + std::to_string(t.count) +
                  ")";
         }
         if (t.groups.empty()) return "";  // {count-1, 1}
         const std::string g = "target.groups = " + Codec<std::vector<int>>::write(t.groups);
         if (t.groups.size() < 2) return g + ": group escape needs at least 2 sub-groups";
         long sum = 0;
         for (int s : t.groups) {
           if (s < 1) return g + ": every sub-group size must be >= 1";
           sum += s;
         }
         if (sum != t.count) {
           return g + ": sizes sum to " + std::to_string(sum) + ", must sum to target.count (" +
                  std::to_string(t.count) + ")";
         }
         return "";
       }});
  // The coverage map has a cell per search_cell x search_cell of the arena,
  // and each searcher scans it every tick: bounded, so that a tiny cell
  // (or a huge arena) is an error, not a run that exhausts memory or time.
  rules.push_back({{"allocation.search_cell", "arena.width", "arena.height"}, [](const Params& p) -> std::string {
                     const double c = p.allocation.search_cell;
                     if (c <= 0) return "";
                     const double cells = std::ceil(p.arena.width / c) * std::ceil(p.arena.height / c);
                     if (cells <= kMaxSearchCells) return "";
                     std::ostringstream m;
                     m << "allocation.search_cell = " << format_double(c) << ": gives " << std::llround(cells)
                       << " cells over the " << format_double(p.arena.width) << " x "
                       << format_double(p.arena.height) << " m arena, at most "
                       << static_cast<long>(kMaxSearchCells) << " (use a larger cell)";
                     return m.str();
                   }});
  // A rough feasibility check: every body with its clearance must fit, with
  // room to spare, in the start square.
  rules.push_back(
      {{"uav.count", "target.count", "obstacles.static_count", "obstacles.dynamic_count",
        "start.clearance", "start.min", "start.max", "uav.radius", "target.radius",
        "obstacles.static_radius", "obstacles.dynamic_radius"},
       [](const Params& p) -> std::string {
         const double c = p.start.clearance;
         const auto disc = [c](double r) { return kPi * (c + r) * (c + r); };
         const double need = p.uav.count * disc(p.uav.radius) +
                             p.target.count * disc(p.target.radius) +
                             p.obstacles.static_count * disc(p.obstacles.static_radius) +
                             p.obstacles.dynamic_count * disc(p.obstacles.dynamic_radius);
         const double side = p.start.max - p.start.min;
         const double half = 0.5 * side * side;
         if (need <= half) return "";
         std::ostringstream m;
         m << "too crowded to place the starts: " << p.uav.count << " mission UAVs (uav.count) + "
           << p.target.count << " targets (target.count) + " << p.obstacles.static_count
           << " static (obstacles.static_count) + " << p.obstacles.dynamic_count
           << " dynamic obstacles (obstacles.dynamic_count) with start.clearance "
           << format_double(c) << " m need about " << std::lround(need)
           << " m^2, more than half of the start square [" << format_double(p.start.min) << ", "
           << format_double(p.start.max) << "]^2 (" << std::lround(half) << " m^2)";
         return m.str();
       }});
  return rules;
}

const std::vector<Rule>& rules() {
  static const std::vector<Rule> kRules = make_rules();
  return kRules;
}

void validate_with(const Params& p, const Provenance& prov) {
  for (const Field& f : fields()) {
    const std::optional<double> v = f.number(p);
    if (!v || f.range.contains(*v)) continue;
    const std::string what =
        std::isfinite(*v) ? "must be " + f.range.describe() : "must be a finite number";
    throw ScenarioError(prov.of({f.path}) + ": " + f.path + " = " + f.text(p) + ": " + what);
  }
  for (const Rule& r : rules()) {
    const std::string msg = r.check(p);
    if (!msg.empty()) throw ScenarioError(prov.of(r.keys) + ": " + msg);
  }
}

}  // namespace

Params parse_scenario(const std::string& yaml_text, const std::string& source_name,
                      const std::vector<std::string>& overrides) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw ScenarioError(syntax_error(source_name, e));
  }
  Params p;
  Provenance prov(source_name);
  Applier applier(p, prov);
  try {
    applier.apply_root(root, source_name);
    for (const std::string& o : overrides) apply_override(applier, o);
  } catch (const YAML::Exception& e) {  // not expected: we never call as<>()
    throw ScenarioError(source_name + ": " + e.what());
  }
  validate_with(p, prov);
  return p;
}

Params load_scenario(const std::string& path, const std::vector<std::string>& overrides) {
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (!file) {
    throw ScenarioError("cannot read scenario file '" + path + "': " + std::strerror(errno));
  }
  std::string text;
  char buf[4096];
  size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, file)) > 0) text.append(buf, n);
  const bool failed = std::ferror(file) != 0;
  const int err = errno;
  std::fclose(file);
  if (failed) {
    throw ScenarioError("cannot read scenario file '" + path + "': " + std::strerror(err));
  }
  return parse_scenario(text, path, overrides);
}

std::string to_yaml(const Params& p) {
  std::ostringstream out;
  out << "# roundup scenario: every parameter (see docs/parameters.md)\n";
  std::string section = "";
  for (const Field& f : fields()) {
    const std::string s = section_of(f.path);
    if (s != section) {
      out << s << ":\n";
      section = s;
    }
    std::string line = (s.empty() ? "" : "  ") + leaf_of(f.path) + ": " + f.text(p);
    line.resize(std::max<size_t>(line.size() + 1, 32), ' ');
    out << line << "# " << (f.unit.empty() ? "" : "[" + f.unit + "] ") << f.allowed << " -- "
        << f.meaning << "\n";
  }
  return out.str();
}

void validate(const Params& p, const std::string& source_name) {
  validate_with(p, Provenance(source_name));
}

}  // namespace roundup
