#include "roundup/common/bezier.hpp"

#include <algorithm>

namespace roundup {

Vec2 bezier_point(const std::vector<Vec2>& ctrl, double t) {
  if (ctrl.empty()) return Vec2(0, 0);
  std::vector<Vec2> p = ctrl;
  for (std::size_t r = p.size() - 1; r > 0; --r)
    for (std::size_t i = 0; i < r; ++i) p[i] = (1.0 - t) * p[i] + t * p[i + 1];
  return p[0];
}

std::vector<Vec2> bezier_smooth(const std::vector<Vec2>& path, int window, int samples) {
  if (path.size() < 3 || window < 2 || samples < 2) return path;
  std::vector<Vec2> out;
  out.push_back(path.front());
  std::size_t start = 0;
  const std::size_t step = static_cast<std::size_t>(window - 1);
  while (start + 1 < path.size()) {
    const std::size_t end = std::min(start + step, path.size() - 1);
    std::vector<Vec2> ctrl(path.begin() + static_cast<long>(start), path.begin() + static_cast<long>(end) + 1);
    for (int s = 1; s <= samples; ++s) out.push_back(bezier_point(ctrl, double(s) / samples));
    start = end;
  }
  return out;
}

}  // namespace roundup
