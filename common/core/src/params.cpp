#include "roundup/common/params.hpp"

#include <algorithm>
#include <cmath>

namespace roundup {

const char* to_string(ClockMode m) { return m == ClockMode::Lockstep ? "lockstep" : "realtime"; }
const char* to_string(Method m) {
  switch (m) {
    case Method::Hungarian:
      return "hungarian";
    case Method::Greedy:
      return "greedy";
    case Method::Auction:
      return "auction";
  }
  return "?";
}
const char* to_string(OnCapture m) { return m == OnCapture::Hold ? "hold" : "land"; }
const char* to_string(EscapeMode m) {
  switch (m) {
    case EscapeMode::Dispersed:
      return "dispersed";
    case EscapeMode::Formation:
      return "formation";
    case EscapeMode::Group:
      return "group";
  }
  return "unknown";
}

int64_t redraw_period_ticks(const ObstacleParams& o, double dt) {
  if (!(o.redraw_period > 0) || !(dt > 0)) return 0;
  return std::max<int64_t>(1, std::llround(o.redraw_period / dt));
}

}  // namespace roundup
