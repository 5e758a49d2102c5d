// Bezier smoothing of paths (the main paper smooths its jittery paths with
// Bezier curves, section 4.2).
#pragma once

#include <vector>

#include "roundup/common/geometry.hpp"

namespace roundup {

/// Smooth a polyline: the path is cut into consecutive windows of `window`
/// points; each window is replaced by samples of the Bezier curve whose
/// control points are that window's points (end points kept, windows share
/// end points, so the result is continuous). `samples` points per window.
std::vector<Vec2> bezier_smooth(const std::vector<Vec2>& path, int window = 8, int samples = 8);

/// Point of the Bezier curve with control points `ctrl` at t in [0, 1]
/// (de Casteljau).
Vec2 bezier_point(const std::vector<Vec2>& ctrl, double t);

}  // namespace roundup
