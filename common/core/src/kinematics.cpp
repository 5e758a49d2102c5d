#include "roundup/common/kinematics.hpp"

#include <algorithm>
#include <cmath>

namespace roundup {

void integrate_unicycle(Vec2& position, double& heading, double v, double omega, double theta_dis, double dt) {
  // (2) explicit Euler on the pre-step heading: the body moves along the
  // perturbed heading theta + theta_dis of this tick, then (1) turns the
  // (unperturbed) heading state by omega * dt.
  const double th = heading + theta_dis;
  position += (v * dt) * Vec2(std::cos(th), std::sin(th));
  heading = wrap_angle(heading + omega * dt);
}

bool clamp_into_arena(Vec2& pos, double r, const ArenaParams& a) {
  bool hit = false;
  const double hi[2] = {a.width - r, a.height - r};
  for (int k = 0; k < 2; ++k) {
    if (pos[k] < r) {
      pos[k] = r;
      hit = true;
    } else if (pos[k] > hi[k]) {
      pos[k] = hi[k];
      hit = true;
    }
  }
  return hit;
}

double reflect_axis(double c, double lo, double hi) {
  if (c < lo)
    c = 2.0 * lo - c;
  else if (c > hi)
    c = 2.0 * hi - c;
  return std::clamp(c, lo, std::max(lo, hi));
}

}  // namespace roundup
