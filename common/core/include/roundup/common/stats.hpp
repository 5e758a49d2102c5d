// Small statistics helpers for the figures a run reports.
#pragma once

#include <algorithm>
#include <vector>

namespace roundup {

/// The q-quantile (0 <= q <= 1) of `v` by rank (no interpolation); 0 if empty.
inline double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

}  // namespace roundup
