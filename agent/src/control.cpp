// The control of one tick: the law, then the safety layer.
#include "roundup/agent/control.hpp"

namespace roundup::agent {

UnicycleCommand compute_command(const ControlInput& in, const ControlParams& cp, const UavParams& up,
                                const ArenaParams& arena) {
  const ControlTerms t = compute_terms(in, cp, up, arena);
  const UnicycleCommand nominal = to_unicycle(t.total, in.heading, t.speed_cap, up, cp);
  return safety_filter(in, nominal, t.total, cp, up, arena);
}

}  // namespace roundup::agent
