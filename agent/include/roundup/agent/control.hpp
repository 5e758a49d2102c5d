// Mission-UAV control of one tick: the control law (control_law.hpp), slot
// tracking (slot_tracking.hpp), the safety layer (safety_layer.hpp,
// turn_commitment.hpp) and its obstacle model (obstacle_model.hpp). This
// header includes them all, for the decision step and the targets.
#pragma once

#include "roundup/agent/control_input.hpp"
#include "roundup/agent/control_law.hpp"
#include "roundup/agent/obstacle_model.hpp"
#include "roundup/agent/safety_layer.hpp"
#include "roundup/agent/slot_tracking.hpp"
#include "roundup/agent/turn_commitment.hpp"

namespace roundup::agent {

/// The law's command of one tick (compute_terms, to_unicycle), through the
/// safety layer.
UnicycleCommand compute_command(const ControlInput& in, const ControlParams& cp, const UavParams& up,
                                const ArenaParams& arena);

}  // namespace roundup::agent
