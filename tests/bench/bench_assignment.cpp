// solve_assignment on random dense matrices (uniform costs in [0, 100) m),
// square 9..1000 and rectangular 9x30, 100x300. The matrix is drawn once per
// size, outside the timed loop.
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <string>

#include "roundup/allocator/allocation.hpp"
#include "roundup/common/rng.hpp"

namespace {

Eigen::MatrixXd random_matrix(Eigen::Index rows, Eigen::Index cols, uint64_t seed) {
  roundup::Rng rng(seed);
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index j = 0; j < cols; ++j) {
    for (Eigen::Index i = 0; i < rows; ++i) m(i, j) = rng.uniform(0.0, 100.0);
  }
  return m;
}

void bm_solve_assignment(benchmark::State& state) {
  const auto rows = static_cast<Eigen::Index>(state.range(0));
  const auto cols = static_cast<Eigen::Index>(state.range(1));
  const Eigen::MatrixXd cost = random_matrix(rows, cols, 42);
  for (auto _ : state) {
    auto assignment = roundup::allocator::solve_assignment(cost);
    benchmark::DoNotOptimize(assignment.data());
    benchmark::ClobberMemory();
  }
  state.SetLabel(std::to_string(rows) + "x" + std::to_string(cols));
}

BENCHMARK(bm_solve_assignment)
    ->Args({9, 9})
    ->Args({30, 30})
    ->Args({100, 100})
    ->Args({300, 300})
    ->Args({1000, 1000})
    ->Args({9, 30})
    ->Args({100, 300})
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
