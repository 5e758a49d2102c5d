// Private to the safety layer: the roll-outs that rate a command (how close
// it comes to the sensed obstacles, UAVs and targets over the horizon) and
// whether a pose can still turn round.
#pragma once

#include <array>
#include <cstddef>

#include "forecast.hpp"
#include "roundup/agent/control_input.hpp"
#include "roundup/common/params.hpp"

namespace roundup::agent::detail {

/// Whether the roll-outs of this tick rate the squeeze
/// (control.squeeze_width): on, unless the UAV's own position is already
/// squeezed below the margin. It depends on the position and the obstacles
/// only, so the safety layer works it out once for all of its roll-outs.
bool squeeze_rated(const ControlInput& in, const Forecasts& fc, const ControlParams& cp, const UavParams& up);

/// Smallest clearance (m, beyond the bodies' radii) along a (v, omega)
/// roll-out over the horizon, the sensed moving things continuing at their
/// sensed velocities, for each of `turn_times`: the turn is held this long,
/// then the UAV flies straight. Defined for N = 1 and N = 3.
template <std::size_t N>
std::array<double, N> rollout_clearances(const ControlInput& in, const Forecasts& fc, double v, double omega,
                                         const ControlParams& cp, const UavParams& up, const ArenaParams& arena,
                                         const std::array<double, N>& turn_times, bool squeeze_on);
extern template std::array<double, 1> rollout_clearances<1>(const ControlInput&, const Forecasts&, double, double,
                                                            const ControlParams&, const UavParams&, const ArenaParams&,
                                                            const std::array<double, 1>&, bool);
extern template std::array<double, 3> rollout_clearances<3>(const ControlInput&, const Forecasts&, double, double,
                                                            const ControlParams&, const UavParams&, const ArenaParams&,
                                                            const std::array<double, 3>&, bool);

/// The constant turn's roll-out (rollout_clearances with one turn time,
/// held throughout).
double rollout_clearance(const ControlInput& in, const Forecasts& fc, double v, double omega, const ControlParams& cp,
                         const UavParams& up, const ArenaParams& arena, bool squeeze_on);

/// Whether a unicycle at (p, th) can still turn round: how far the better
/// of its two full turning circles keeps from every static obstacle (m;
/// +inf without static obstacles or with r_min = 0).
double turn_clearance(const ControlInput& in, const Vec2& p, double th, const UavParams& up);

}  // namespace roundup::agent::detail
