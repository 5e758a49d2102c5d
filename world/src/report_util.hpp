// Small helpers the output writers share (summary.cpp, outputs.cpp, the
// figures) and the world's events. Not installed.
#pragma once

#include <cmath>

#include "roundup/common/messages.hpp"

namespace roundup::world::detail {

/// Rounded so that JSON shows 12.3, not 12.300000000000001.
inline double r6(double v) { return std::round(v * 1e6) / 1e6; }

inline const char* role_name(Role r) { return r == Role::Mission ? "mission" : "target"; }

}  // namespace roundup::world::detail
