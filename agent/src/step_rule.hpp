// Private to the safety layer: the one-step reciprocal rule (ours; the
// paper has no such rule), a hard constraint on every command.
#pragma once

#include "roundup/agent/control_input.hpp"
#include "roundup/common/params.hpp"

namespace roundup::agent::detail {

constexpr double kHeadingGuard = 2.0;  ///< sigmas of theta_dis, see step_rule.cpp

/// The worst slack of the one-step rule for a step of speed v along the
/// heading, m (>= 0: the command obeys it). `floor >= 0` relaxes it for
/// sensed UAVs and targets, `static_floor >= 0` for static obstacles: the
/// gap may shrink, but not below the floor (step_rule.cpp).
double step_slack(const ControlInput& in, double v, const ControlParams& cp, const UavParams& up,
                  const ArenaParams& arena, double floor = -1.0, double static_floor = -1.0);

}  // namespace roundup::agent::detail
