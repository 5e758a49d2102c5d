// solve_assignment against a brute force (small), an independent min-cost
// flow (60x60) and random permutations / 2-swap optimality (300x300).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include "../bench/bench_inputs.hpp"
#include "roundup/allocator/allocation.hpp"
#include "roundup/common/rng.hpp"

namespace roundup::allocator {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Checks that `a` is a valid assignment of `c` (distinct columns, every row
/// assigned when rows <= cols, every column assigned otherwise, no infinite
/// entry used) and returns its cost.
double checked_cost(const Eigen::MatrixXd& c, const std::vector<int>& a) {
  EXPECT_EQ(static_cast<Eigen::Index>(a.size()), c.rows());
  std::vector<int> used(static_cast<std::size_t>(c.cols()), 0);
  double total = 0;
  int assigned = 0;
  for (Eigen::Index i = 0; i < c.rows(); ++i) {
    const int j = a[static_cast<std::size_t>(i)];
    if (j < 0) {
      EXPECT_GT(c.rows(), c.cols()) << "row " << i << " unassigned although rows <= cols";
      continue;
    }
    EXPECT_LT(j, c.cols());
    if (j >= c.cols()) continue;
    EXPECT_EQ(used[static_cast<std::size_t>(j)]++, 0) << "column " << j << " used twice";
    EXPECT_TRUE(std::isfinite(c(i, j))) << "infeasible pair used";
    total += c(i, j);
    ++assigned;
  }
  EXPECT_EQ(assigned, static_cast<int>(std::min(c.rows(), c.cols())));
  return total;
}

Eigen::MatrixXd random_matrix(Rng& rng, int rows, int cols, double p_inf, bool integer) {
  Eigen::MatrixXd c(rows, cols);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      // Integer costs make ties (several optima) common.
      c(i, j) = integer ? std::floor(rng.uniform(0.0, 6.0)) : rng.uniform(-50.0, 100.0);
      if (rng.uniform() < p_inf) c(i, j) = kInf;
    }
  }
  return c;
}

/// Independent method: successive shortest paths with Bellman-Ford on the
/// flow network source -> rows -> cols -> sink (unit capacities, +inf entries
/// are missing edges). Returns +inf when min(rows, cols) units cannot flow.
double min_cost_flow(const Eigen::MatrixXd& c) {
  const int r = static_cast<int>(c.rows());
  const int k = static_cast<int>(c.cols());
  const int n = r + k + 2;
  const int src = r + k;
  const int snk = r + k + 1;
  struct Edge {
    int to;
    int cap;
    double cost;
  };
  std::vector<Edge> edges;
  std::vector<std::vector<int>> adj(static_cast<std::size_t>(n));
  auto add = [&](int a, int b, double w) {
    adj[static_cast<std::size_t>(a)].push_back(static_cast<int>(edges.size()));
    edges.push_back({b, 1, w});
    adj[static_cast<std::size_t>(b)].push_back(static_cast<int>(edges.size()));
    edges.push_back({a, 0, -w});
  };
  for (int i = 0; i < r; ++i) add(src, i, 0.0);
  for (int j = 0; j < k; ++j) add(r + j, snk, 0.0);
  for (int i = 0; i < r; ++i) {
    for (int j = 0; j < k; ++j) {
      if (std::isfinite(c(i, j))) add(i, r + j, c(i, j));
    }
  }
  double total = 0;
  for (int f = 0; f < std::min(r, k); ++f) {
    std::vector<double> d(static_cast<std::size_t>(n), kInf);
    std::vector<int> via(static_cast<std::size_t>(n), -1);
    d[static_cast<std::size_t>(src)] = 0;
    for (int round = 0; round < n; ++round) {
      bool changed = false;
      for (int u = 0; u < n; ++u) {
        if (!std::isfinite(d[static_cast<std::size_t>(u)])) continue;
        for (int e : adj[static_cast<std::size_t>(u)]) {
          const Edge& ed = edges[static_cast<std::size_t>(e)];
          const double nd = d[static_cast<std::size_t>(u)] + ed.cost;
          if (ed.cap > 0 && nd < d[static_cast<std::size_t>(ed.to)] - 1e-12) {
            d[static_cast<std::size_t>(ed.to)] = nd;
            via[static_cast<std::size_t>(ed.to)] = e;
            changed = true;
          }
        }
      }
      if (!changed) break;
    }
    if (!std::isfinite(d[static_cast<std::size_t>(snk)])) return kInf;
    for (int v = snk; v != src;) {
      const int e = via[static_cast<std::size_t>(v)];
      edges[static_cast<std::size_t>(e)].cap -= 1;
      edges[static_cast<std::size_t>(e ^ 1)].cap += 1;
      v = edges[static_cast<std::size_t>(e ^ 1)].to;
    }
    total += d[static_cast<std::size_t>(snk)];
  }
  return total;
}

TEST(Assignment, KnownSquareInstance) {
  Eigen::MatrixXd c(3, 3);
  c << 4, 1, 3,  //
      2, 0, 5,   //
      3, 2, 2;
  const auto a = solve_assignment(c);
  EXPECT_EQ(a, (std::vector<int>{1, 0, 2}));
  EXPECT_DOUBLE_EQ(checked_cost(c, a), 5.0);
  EXPECT_DOUBLE_EQ(brute_force_min_cost(c), 5.0);
}

TEST(Assignment, MatchesBruteForceOnRandomInstances) {
  Rng rng(2024, 7);
  int feasible = 0;
  int infeasible = 0;
  int wide = 0;
  int tall = 0;
  for (int trial = 0; trial < 600; ++trial) {
    const int rows = 1 + static_cast<int>(rng.uniform() * 7);
    const int cols = 1 + static_cast<int>(rng.uniform() * 7);
    const double p_inf = (trial % 3 == 0) ? 0.0 : (trial % 3 == 1 ? 0.25 : 0.6);
    const Eigen::MatrixXd c = random_matrix(rng, rows, cols, p_inf, trial % 2 == 0);
    wide += rows < cols;
    tall += rows > cols;
    const double best = brute_force_min_cost(c);
    if (std::isfinite(best)) {
      ++feasible;
      const auto a = solve_assignment(c);
      EXPECT_NEAR(checked_cost(c, a), best, 1e-9) << "trial " << trial << " " << rows << "x" << cols;
    } else {
      ++infeasible;
      EXPECT_THROW(solve_assignment(c), std::runtime_error) << "trial " << trial;
    }
  }
  // The generator must exercise every case.
  EXPECT_GE(feasible, 200);
  EXPECT_GE(infeasible, 30);
  EXPECT_GE(wide, 100);
  EXPECT_GE(tall, 100);
}

TEST(Assignment, SquareFiniteWithManyTiesMatchesBruteForce) {
  // Square and finite is the path with the Jonker-Volgenant initialisation
  // (column reduction, reduction transfer, augmenting row reduction), whose
  // tie handling is the delicate part: costs from {0, 1, 2} tie constantly.
  Rng rng(8, 8);
  for (int trial = 0; trial < 400; ++trial) {
    const int n = 1 + trial % 8;
    Eigen::MatrixXd c(n, n);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        c(i, j) = trial % 2 == 0 ? std::floor(rng.uniform(0.0, 3.0)) : rng.uniform(0.0, 1.0);
      }
    }
    EXPECT_NEAR(checked_cost(c, solve_assignment(c)), brute_force_min_cost(c), 1e-9) << "trial " << trial;
  }
  // Degenerate: every entry equal, and rows that are all identical.
  const Eigen::MatrixXd same = Eigen::MatrixXd::Constant(40, 40, 3.5);
  EXPECT_DOUBLE_EQ(checked_cost(same, solve_assignment(same)), 140.0);
  Eigen::MatrixXd rows_alike(30, 30);
  for (int i = 0; i < 30; ++i) {
    for (int j = 0; j < 30; ++j) rows_alike(i, j) = j;
  }
  EXPECT_DOUBLE_EQ(checked_cost(rows_alike, solve_assignment(rows_alike)), 435.0);
}

TEST(Assignment, InfeasibleMessageNamesTheProblem) {
  Eigen::MatrixXd c(2, 2);
  c << 1, kInf,  //
      2, kInf;   // column 1 is unusable, rows 0 and 1 both need column 0
  try {
    solve_assignment(c);
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no feasible assignment"), std::string::npos);
  }
  // Tall: only column 0 needs a row, so the problem is feasible.
  Eigen::MatrixXd t(3, 1);
  t << kInf, 4, kInf;
  EXPECT_EQ(solve_assignment(t), (std::vector<int>{-1, 0, -1}));
}

TEST(Assignment, InfinityIsNotABigM) {
  // With a big-M of 1e6 in place of inf a solver may trade a forced
  // infinite entry for a cheaper total; here the optimum avoids inf anyway
  // and must be exact despite huge finite neighbours.
  Eigen::MatrixXd c(3, 3);
  c << 1e15, kInf, 1,  //
      kInf, 1, 1e15,   //
      2, 1e15, kInf;
  const auto a = solve_assignment(c);
  EXPECT_EQ(a, (std::vector<int>{2, 1, 0}));
  EXPECT_DOUBLE_EQ(checked_cost(c, a), 4.0);
}

TEST(Assignment, NanAndMinusInfinityThrow) {
  Eigen::MatrixXd c = Eigen::MatrixXd::Ones(3, 4);
  c(1, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(solve_assignment(c), std::invalid_argument);
  EXPECT_THROW(solve_assignment(Eigen::MatrixXd(c.transpose())), std::invalid_argument);
  EXPECT_THROW(brute_force_min_cost(c), std::invalid_argument);
  c(1, 2) = -kInf;
  EXPECT_THROW(solve_assignment(c), std::invalid_argument);
}

TEST(Assignment, EmptyShapes) {
  EXPECT_TRUE(solve_assignment(Eigen::MatrixXd(0, 0)).empty());
  EXPECT_TRUE(solve_assignment(Eigen::MatrixXd(0, 5)).empty());
  EXPECT_EQ(solve_assignment(Eigen::MatrixXd(3, 0)), (std::vector<int>{-1, -1, -1}));
  EXPECT_EQ(brute_force_min_cost(Eigen::MatrixXd(0, 0)), 0.0);
}

TEST(Assignment, MatchesMinCostFlowOn60x60) {
  Rng rng(99, 3);
  struct Shape {
    int rows;
    int cols;
    double p_inf;
    bool integer;  // costs in {0..5}: many ties
  };
  for (const Shape s :
       {Shape{60, 60, 0.0, false}, Shape{60, 60, 0.5, false}, Shape{40, 60, 0.0, false}, Shape{60, 40, 0.3, false},
        Shape{60, 60, 0.0, true}, Shape{80, 80, 0.0, true}, Shape{50, 70, 0.2, true}}) {
    const Eigen::MatrixXd c = random_matrix(rng, s.rows, s.cols, s.p_inf, s.integer);
    const double reference = min_cost_flow(c);
    ASSERT_TRUE(std::isfinite(reference));
    const auto a = solve_assignment(c);
    EXPECT_NEAR(checked_cost(c, a), reference, 1e-7) << s.rows << "x" << s.cols;
  }
  // Infeasible: three rows can only use two columns.
  Eigen::MatrixXd c = random_matrix(rng, 60, 60, 0.0, false);
  for (int i = 0; i < 3; ++i) {
    for (int j = 2; j < 60; ++j) c(i, j) = kInf;
  }
  EXPECT_FALSE(std::isfinite(min_cost_flow(c)));
  EXPECT_THROW(solve_assignment(c), std::runtime_error);
}

// The exact matrices of roundup-bench-assignment (tests/bench): 9x9 against
// the brute force, the others against the min-cost flow above. 1000x1000 is
// too big for the flow here (~20 s): it gets only the necessary 2-swap
// condition, not an independent optimum.
TEST(Assignment, BenchmarkInputsMatchBruteForceAndMinCostFlow) {
  {
    const Eigen::MatrixXd c = bench::benchmark_matrix(9, 9);
    EXPECT_NEAR(checked_cost(c, solve_assignment(c)), brute_force_min_cost(c), 1e-9);
  }
  for (const auto& [r, k] : std::vector<std::pair<int, int>>{{30, 30}, {100, 100}, {9, 30}, {100, 300}, {300, 300}}) {
    const Eigen::MatrixXd c = bench::benchmark_matrix(r, k);
    EXPECT_NEAR(checked_cost(c, solve_assignment(c)), min_cost_flow(c), 1e-7) << r << "x" << k;
  }
  const Eigen::MatrixXd c = bench::benchmark_matrix(1000, 1000);
  const auto a = solve_assignment(c);
  checked_cost(c, a);
  for (int i = 0; i < 1000; ++i)
    for (int k = i + 1; k < 1000; ++k) {
      const int ai = a[static_cast<std::size_t>(i)];
      const int ak = a[static_cast<std::size_t>(k)];
      ASSERT_LE(c(i, ai) + c(k, ak), c(i, ak) + c(k, ai) + 1e-9) << i << " " << k;
    }
}

TEST(Assignment, Large300BeatsRandomPermutationsAndIsTwoSwapOptimal) {
  Rng rng(5, 5);
  const int n = 300;
  const Eigen::MatrixXd c = random_matrix(rng, n, n, 0.0, false);
  const auto a = solve_assignment(c);
  const double best = checked_cost(c, a);
  std::vector<int> perm(n);
  std::iota(perm.begin(), perm.end(), 0);
  for (int trial = 0; trial < 1000; ++trial) {
    for (int i = n - 1; i > 0; --i) {  // Fisher-Yates with our own generator
      std::swap(perm[static_cast<std::size_t>(i)],
                perm[static_cast<std::size_t>(rng.next() % static_cast<uint64_t>(i + 1))]);
    }
    double cost = 0;
    for (int i = 0; i < n; ++i) cost += c(i, perm[static_cast<std::size_t>(i)]);
    ASSERT_LE(best, cost + 1e-9);
  }
  // Necessary optimality condition: no exchange of two rows' columns helps.
  for (int i = 0; i < n; ++i) {
    for (int k = i + 1; k < n; ++k) {
      const int ai = a[static_cast<std::size_t>(i)];
      const int ak = a[static_cast<std::size_t>(k)];
      ASSERT_LE(c(i, ai) + c(k, ak), c(i, ak) + c(k, ai) + 1e-9) << i << " " << k;
    }
  }
}

}  // namespace
}  // namespace roundup::allocator
