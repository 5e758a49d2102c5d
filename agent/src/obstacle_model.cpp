// The safety layer's obstacle model (ours): when the sensed dynamic
// obstacles will next be redrawn, and the gap it assumes to one of them.
#include "roundup/agent/obstacle_model.hpp"

#include <algorithm>
#include <limits>

#include "forecast.hpp"

namespace roundup::agent {

ObstacleMotion obstacle_motion(const Params& p, int64_t tick) {
  ObstacleMotion m;
  m.v_lo = p.obstacles.dynamic_v_lo;
  m.v_hi = p.obstacles.dynamic_v_hi;
  m.width = p.arena.width;
  m.height = p.arena.height;
  // The world's period in ticks; its step from tick k draws new velocities
  // when k is a positive multiple of it, so at tick 0 the first redraw is a
  // whole period away.
  const int64_t period = redraw_period_ticks(p.obstacles, p.time.dt);
  if (period <= 0) {
    m.redraw_in = std::numeric_limits<double>::infinity();
    return m;
  }
  const int64_t k = std::max<int64_t>(0, tick);
  const int64_t ticks_to_redraw = k == 0 ? period : (period - k % period) % period;
  m.redraw_in = static_cast<double>(ticks_to_redraw) * p.time.dt;
  return m;
}

double assumed_obstacle_gap(const ControlInput& in, const Vec2& x, const ObstacleView& o, double t,
                            const ControlParams& cp, const UavParams& up) {
  return detail::forecast_gap(detail::forecast(in, o, t, cp), x, up.radius);
}

}  // namespace roundup::agent
