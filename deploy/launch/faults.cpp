#include "faults.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>

#include "roundup/common/rng.hpp"

namespace roundup::launch {

const char* to_string(Fault::Kind k) {
  switch (k) {
    case Fault::Kill:
      return "kill";
    case Fault::Term:
      return "term";
    case Fault::Restart:
      return "restart";
    case Fault::Stop:
      return "stop";
    case Fault::Cont:
      return "cont";
  }
  return "?";
}

std::string process_name(const Fault& f) {
  return f.role == "world" ? std::string("world") : f.role + " " + std::to_string(f.id);
}

namespace {

std::string flag(Fault::Kind k) { return std::string("--") + to_string(k); }

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

Fault parse_fault(Fault::Kind kind, const std::string& spec) {
  const std::string form = flag(kind) + " '" + spec + "': expected ROLE:ID@T (ROLE agent, target or world; " +
                           "ID the UAV id; T the simulated time in s), e.g. agent:3@10 or world@20";
  Fault f;
  f.kind = kind;
  const auto at = spec.find('@');
  if (at == std::string::npos) throw std::invalid_argument(form + " (no '@T')");
  const std::string who = spec.substr(0, at);
  const std::string when = spec.substr(at + 1);
  const auto colon = who.find(':');
  f.role = who.substr(0, colon);
  if (f.role != "agent" && f.role != "target" && f.role != "world")
    throw std::invalid_argument(form + " (unknown role '" + f.role + "')");
  if (colon == std::string::npos) {
    if (f.role != "world") throw std::invalid_argument(form + " (no ':ID')");
  } else {
    const std::string id = who.substr(colon + 1);
    std::size_t used = 0;
    long v = -1;
    try {
      v = std::stol(id, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (id.empty() || used != id.size() || v < 0 || v > 65535)
      throw std::invalid_argument(form + " (ID '" + id + "' is not a UAV id)");
    f.id = f.role == "world" ? -1 : static_cast<int>(v);
  }
  std::size_t used = 0;
  double t = -1;
  try {
    t = std::stod(when, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (when.empty() || used != when.size() || !std::isfinite(t))
    throw std::invalid_argument(form + " (T '" + when + "' is not a number)");
  f.at_s = t;
  return f;
}

std::vector<Fault> check_faults(std::vector<Fault> faults, const Params& p) {
  std::stable_sort(faults.begin(), faults.end(), [](const Fault& a, const Fault& b) { return a.at_s < b.at_s; });
  enum State { Up, Down, Stopped };
  std::map<std::string, State> state;  // process name -> at the fault's time (Up if not listed)
  for (const Fault& f : faults) {
    const std::string what =
        flag(f.kind) + " " + f.role + (f.role == "world" ? "" : ":" + std::to_string(f.id)) + "@" + num(f.at_s);
    if (f.at_s < 0 || f.at_s >= p.time.t_max)
      throw std::invalid_argument(what + ": T must be in [0, time.t_max = " + num(p.time.t_max) + ") s");
    if (f.role == "agent" && (f.id < mission_id(0) || f.id > mission_id(p.uav.count - 1)))
      throw std::invalid_argument(what + ": scenario '" + p.name + "' has mission UAVs " +
                                  std::to_string(mission_id(0)) + ".." + std::to_string(mission_id(p.uav.count - 1)));
    if (f.role == "target" && (p.target.count <= 0 || f.id < target_id(0) || f.id > target_id(p.target.count - 1)))
      throw std::invalid_argument(
          what + ": scenario '" + p.name + "' has targets " +
          (p.target.count > 0 ? std::to_string(target_id(0)) + ".." + std::to_string(target_id(p.target.count - 1))
                              : std::string("none")));
    if (f.role == "world" && f.kind == Fault::Restart)
      throw std::invalid_argument(what + ": the world cannot be restarted (it is the run's only integrator)");
    if (f.role == "world" && f.kind == Fault::Stop)
      throw std::invalid_argument(what +
                                  ": the world cannot be stopped (its clock would stop with it; "
                                  "stop an agent or a target)");
    State& s = state[process_name(f)];
    const std::string name = process_name(f);
    switch (f.kind) {
      case Fault::Restart:
        if (s != Down)
          throw std::invalid_argument(what + ": " + name +
                                      " is not down at that time (a restart needs an earlier --kill or --term)");
        s = Up;
        break;
      case Fault::Cont:
        if (s != Stopped)
          throw std::invalid_argument(what + ": " + name +
                                      " is not stopped at that time (a cont needs an "
                                      "earlier --stop)");
        s = Up;
        break;
      case Fault::Stop:
      case Fault::Term:
        if (s != Up)
          throw std::invalid_argument(what + ": " + name + " is already " + (s == Down ? "down" : "stopped") +
                                      " at that time" + (s == Stopped ? " (--cont it first, or --kill it)" : ""));
        s = f.kind == Fault::Stop ? Stopped : Down;
        break;
      case Fault::Kill:
        if (s == Down) throw std::invalid_argument(what + ": " + name + " is already down at that time");
        s = Down;
        break;
    }
  }
  return faults;
}

std::vector<Fault> chaos_faults(int n, uint64_t seed, const Params& p, double from_s, double to_s) {
  if (from_s < 0) from_s = 0.1 * p.time.t_max;
  if (to_s < 0) to_s = 0.25 * p.time.t_max;
  if (!(from_s <= to_s) || to_s >= p.time.t_max)
    throw std::invalid_argument("--chaos-window " + num(from_s) + ":" + num(to_s) +
                                ": expected FROM <= TO in [0, time.t_max = " + num(p.time.t_max) + ") s");
  if (n < 0 || n > p.uav.count)
    throw std::invalid_argument("--chaos " + std::to_string(n) +
                                ": must be in [0, uav.count = " + std::to_string(p.uav.count) + "]");
  Rng rng(seed, 0xC4A05);
  std::vector<int> ids;
  for (int i = 0; i < p.uav.count; ++i) ids.push_back(mission_id(i));
  std::vector<Fault> out;
  for (int k = 0; k < n; ++k) {
    // Partial Fisher-Yates: distinct ids.
    const auto j = k + static_cast<int>(rng.next() % static_cast<uint64_t>(ids.size() - k));
    std::swap(ids[k], ids[j]);
    Fault f;
    f.kind = Fault::Kill;
    f.role = "agent";
    f.id = ids[k];
    // Whole ticks, so that the plan prints and replays exactly.
    const double t = rng.uniform(from_s, to_s);
    f.at_s = std::round(t / p.time.dt) * p.time.dt;
    f.chaos = true;
    out.push_back(f);
  }
  return out;
}

}  // namespace roundup::launch
