// The inputs of the benchmarks, shared with the unit tests that check the
// same inputs against a brute force or an independent min-cost flow
// (tests/unit/test_assignment.cpp), so the figures in docs/benchmarks.md are
// figures of correct answers.
#pragma once

#include <Eigen/Core>

#include "roundup/common/rng.hpp"

namespace roundup::bench {

/// Dense rows x cols costs, uniform in [0, 100) m, drawn from `seed`.
inline Eigen::MatrixXd benchmark_matrix(Eigen::Index rows, Eigen::Index cols, uint64_t seed = 42) {
  Rng rng(seed);
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index j = 0; j < cols; ++j) {
    for (Eigen::Index i = 0; i < rows; ++i) m(i, j) = rng.uniform(0.0, 100.0);
  }
  return m;
}

}  // namespace roundup::bench
