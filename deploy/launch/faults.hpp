// Failure injection of roundup-launch: the faults a run is asked for
// (--kill/--term/--restart/--stop/--cont ROLE:ID@T, --chaos N --chaos-seed S), parsed and
// checked against the scenario before anything is spawned, and the plan the
// launcher executes when the run's clock passes each time T.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "roundup/common/params.hpp"

namespace roundup::launch {

struct Fault {
  /// Stop is SIGSTOP (a process that stalls: alive, silent), Cont its SIGCONT.
  enum Kind { Kill, Term, Restart, Stop, Cont } kind = Kill;
  std::string role;    ///< "agent", "target" or "world"
  int id = -1;         ///< UAV id; -1 for the world
  double at_s = 0;     ///< simulated time at which it is injected
  bool chaos = false;  ///< drawn by --chaos
};

/// "kill", "term", "restart", "stop", "cont".
const char* to_string(Fault::Kind k);
/// The process name the launcher uses: "agent 3", "target 101", "world".
std::string process_name(const Fault& f);

/// Parse "ROLE:ID@T" (or "world@T") for fault kind `kind`. Throws
/// std::invalid_argument with a message naming the flag and the allowed form.
Fault parse_fault(Fault::Kind kind, const std::string& spec);

/// Check the faults against the scenario: ids in the roster with the role,
/// 0 <= T < time.t_max, a restart only after a kill/term of that process and
/// no kill/term of a process already down; a stop only of a running agent or
/// target, a cont only of a stopped one, and no term or restart while it is
/// stopped (a kill is fine). Throws std::invalid_argument.
/// Returns the faults sorted by time (stable: same-time faults keep their order).
std::vector<Fault> check_faults(std::vector<Fault> faults, const Params& p);

/// `n` kills of distinct mission agents at times uniform in [from_s, to_s]
/// (rounded to whole ticks; from_s/to_s < 0: 0.1 and 0.25 * time.t_max),
/// reproducible from `seed` (roundup::Rng). Throws std::invalid_argument if
/// n exceeds the number of mission UAVs or the window is not in [0, t_max).
std::vector<Fault> chaos_faults(int n, uint64_t seed, const Params& p, double from_s = -1, double to_s = -1);

}  // namespace roundup::launch
