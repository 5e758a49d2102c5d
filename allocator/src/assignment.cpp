// Exact rectangular linear assignment (23)-(26): Jonker-Volgenant (1987)
// shortest augmenting paths with dual potentials, O(rows^2 * cols). A brute
// force for the tests.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "roundup/allocator/allocation.hpp"

namespace roundup::allocator {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

using Index = std::size_t;

/// Working state of one solve: rows <= cols, costs row-major. Dual
/// potentials are kept for the columns only (v); the potential of an
/// assigned row is implicit, u_i = c(i, col4row_i) - v(col4row_i), and the
/// invariant is that every assigned row sits on a column of minimum reduced
/// cost c(i, j) - v(j) (so every reduced cost c - u - v is >= 0 and 0 on the
/// matching).
struct Lap {
  const double* c;
  Index rows;
  Index cols;
  std::vector<double> v;
  std::vector<int> col4row;
  std::vector<int> row4col;

  Lap(const std::vector<double>& cost, Index r, Index k)
      : c(cost.data()), rows(r), cols(k), v(k, 0.0), col4row(r, -1), row4col(k, -1) {}
  const double* row(Index i) const { return c + i * cols; }
};

/// Column reduction (JV 1987): v_j = min_i c(i, j) (first row on ties),
/// computed row by row for the cache; then each column goes to its argmin
/// row if that row is still free, scanning columns backwards as JV do.
/// Returns how many columns each row was the argmin of.
std::vector<int> column_reduction(Lap& s) {
  const Index n = s.rows;
  std::vector<int> matches(n, 0);
  std::vector<Index> argmin(n, 0);
  std::copy(s.c, s.c + n, s.v.begin());
  for (Index i = 1; i < n; ++i) {
    const double* ci = s.row(i);
    for (Index j = 0; j < n; ++j) {
      if (ci[j] < s.v[j]) {
        s.v[j] = ci[j];
        argmin[j] = i;
      }
    }
  }
  for (Index jj = n; jj-- > 0;) {
    const double m = s.v[jj];
    const Index imin = argmin[jj];
    if (++matches[imin] == 1) {
      s.col4row[imin] = static_cast<int>(jj);
      s.row4col[jj] = static_cast<int>(imin);
    } else if (m < s.v[static_cast<Index>(s.col4row[imin])]) {
      const auto j1 = static_cast<Index>(s.col4row[imin]);
      s.col4row[imin] = static_cast<int>(jj);
      s.row4col[jj] = static_cast<int>(imin);
      s.row4col[j1] = -1;
    } else {
      s.row4col[jj] = -1;
    }
  }
  return matches;
}

/// Reduction transfer: a row matched once passes its slack to its column.
/// Returns the rows left free.
std::vector<int> reduction_transfer(Lap& s, const std::vector<int>& matches) {
  const Index n = s.rows;
  std::vector<int> free_rows;
  for (Index i = 0; i < n; ++i) {
    if (matches[i] == 0) {
      free_rows.push_back(static_cast<int>(i));
    } else if (matches[i] == 1) {
      const auto j1 = static_cast<Index>(s.col4row[i]);
      double m = kInf;
      const double* ci = s.row(i);
      for (Index j = 0; j < n; ++j) {
        if (j != j1) m = std::min(m, ci[j] - s.v[j]);
      }
      if (n > 1) s.v[j1] -= m;
    }
  }
  return free_rows;
}

/// One pass of augmenting row reduction over the free rows `todo`, at most
/// `budget` steps; returns the rows still free for the next pass.
std::vector<int> augmenting_row_reduction(Lap& s, std::vector<int> todo, std::size_t& budget) {
  const Index n = s.rows;
  std::vector<int> free_rows;
  Index k = 0;
  while (k < todo.size()) {
    const auto i = static_cast<Index>(todo[k++]);
    if (budget == 0) {
      free_rows.push_back(static_cast<int>(i));
      continue;
    }
    --budget;
    const double* ci = s.row(i);
    double umin = ci[0] - s.v[0];
    double usubmin = kInf;
    Index j1 = 0;
    Index j2 = 0;
    for (Index j = 1; j < n; ++j) {
      const double h = ci[j] - s.v[j];
      if (h < usubmin) {
        if (h >= umin) {
          usubmin = h;
          j2 = j;
        } else {
          usubmin = umin;
          umin = h;
          j2 = j1;
          j1 = j;
        }
      }
    }
    int i0 = s.row4col[j1];
    // Lower v(j1) so that j1 and j2 tie for row i (only if that is a real,
    // representable decrease).
    const double lowered = usubmin < kInf ? s.v[j1] - (usubmin - umin) : s.v[j1];
    const bool strict = umin < usubmin && lowered < s.v[j1];
    if (strict) {
      s.v[j1] = lowered;
    } else if (i0 >= 0) {
      j1 = j2;  // tie: take the second column instead of displacing
      i0 = s.row4col[j1];
    }
    if (s.col4row[i] >= 0) s.row4col[static_cast<Index>(s.col4row[i])] = -1;
    s.col4row[i] = static_cast<int>(j1);
    s.row4col[j1] = static_cast<int>(i);
    if (i0 >= 0) {
      s.col4row[static_cast<Index>(i0)] = -1;
      if (strict) {
        todo[--k] = i0;  // reconsider at once
      } else {
        free_rows.push_back(i0);  // next pass
      }
    }
  }
  return free_rows;
}

/// Square, all entries finite: the initialisation of Jonker & Volgenant
/// (1987) - column reduction, reduction transfer and two passes of
/// augmenting row reduction. It leaves only a few free rows for the
/// expensive shortest-path phase. Returns the free rows.
std::vector<int> jv_initialise(Lap& s) {
  std::vector<int> free_rows = reduction_transfer(s, column_reduction(s));
  // Augmenting row reduction, two passes. Each step costs a full row scan,
  // so the steps are budgeted: on random dense 1000x1000 about 4n steps
  // leave ~2% of the rows free and minimise the total time (more steps cost
  // more than the shortest paths they save). The budget also guards against
  // the floating-point case where price decreases stop making progress. Rows
  // left over simply go to the shortest-path phase, which is exact anyway.
  std::size_t budget = 4 * s.rows + 64;
  for (int pass = 0; pass < 2; ++pass) free_rows = augmenting_row_reduction(s, std::move(free_rows), budget);
  return free_rows;
}

/// Greedy start for every other case (rectangular or with +inf entries):
/// v = 0, each row takes its cheapest column if still free. Free columns keep
/// v = 0 throughout, as the rectangular optimum requires.
std::vector<int> greedy_initialise(Lap& s) {
  std::vector<int> free_rows;
  for (Index i = 0; i < s.rows; ++i) {
    const double* ci = s.row(i);
    double m = kInf;
    Index arg = 0;
    for (Index j = 0; j < s.cols; ++j) {
      if (ci[j] < m) {
        m = ci[j];
        arg = j;
      }
    }
    if (m < kInf && s.row4col[arg] < 0) {
      s.col4row[i] = static_cast<int>(arg);
      s.row4col[arg] = static_cast<int>(i);
    } else {
      free_rows.push_back(static_cast<int>(i));
    }
  }
  return free_rows;
}

/// Shortest augmenting path (Dijkstra on reduced costs) from one free row,
/// then the dual update and the augmentation. Columns at the current minimum
/// distance are scanned as a batch (JV's "todo" list).
///
/// +inf entries keep an infinite reduced cost (v stays finite: every update
/// is a finite path length), so an infeasible pair is never used and no
/// big-M constant changes the optimum. When no free column is reachable at a
/// finite distance, the free row and the rows matched so far cannot all be
/// matched over finite entries (no augmenting path, Berge), so no feasible
/// complete assignment exists.
void augment(Lap& s, Index free_row, std::vector<double>& d, std::vector<int>& pred, std::vector<Index>& collist) {
  const Index n = s.cols;
  const double* cf = s.row(free_row);
  for (Index j = 0; j < n; ++j) {
    d[j] = cf[j] - s.v[j];
    pred[j] = static_cast<int>(free_row);
    collist[j] = j;
  }
  Index low = 0;  // collist[0, low): scanned; [low, up): at distance `mind`
  Index up = 0;
  Index last = 0;
  double mind = 0;
  Index end_of_path = 0;
  bool found = false;
  while (!found) {
    if (up == low) {
      last = low;
      mind = d[collist[up++]];
      for (Index k = up; k < n; ++k) {
        const Index j = collist[k];
        const double h = d[j];
        if (h <= mind) {
          if (h < mind) {
            up = low;
            mind = h;
          }
          collist[k] = collist[up];
          collist[up++] = j;
        }
      }
      if (!(mind < kInf)) {
        throw std::runtime_error("no feasible assignment (no complete matching over finite cost entries)");
      }
      for (Index k = low; k < up; ++k) {
        if (s.row4col[collist[k]] < 0) {
          end_of_path = collist[k];
          found = true;
          break;
        }
      }
    }
    if (found) break;
    const Index j1 = collist[low++];
    const auto i = static_cast<Index>(s.row4col[j1]);
    const double* ci = s.row(i);
    const double h = ci[j1] - s.v[j1] - mind;
    for (Index k = up; k < n; ++k) {
      const Index j = collist[k];
      const double v2 = ci[j] - s.v[j] - h;
      if (v2 < d[j]) {
        pred[j] = static_cast<int>(i);
        if (v2 == mind) {
          if (s.row4col[j] < 0) {
            end_of_path = j;
            found = true;
            break;
          }
          collist[k] = collist[up];
          collist[up++] = j;
        }
        d[j] = v2;
      }
    }
  }
  // Dual update of the scanned columns (they are now closer by mind - d).
  for (Index k = 0; k < last; ++k) {
    const Index j = collist[k];
    s.v[j] += d[j] - mind;
  }
  // Flip the alternating path.
  for (;;) {
    const auto i = static_cast<Index>(pred[end_of_path]);
    s.row4col[end_of_path] = static_cast<int>(i);
    const int next = s.col4row[i];
    s.col4row[i] = static_cast<int>(end_of_path);
    if (i == free_row) break;
    end_of_path = static_cast<Index>(next);
  }
}

/// Solves a rows x cols problem (rows <= cols, rows > 0) given row-major.
std::vector<int> solve_row_major(const std::vector<double>& c, int rows, int cols, bool all_finite) {
  Lap s(c, static_cast<Index>(rows), static_cast<Index>(cols));
  const std::vector<int> free_rows = (rows == cols && all_finite) ? jv_initialise(s) : greedy_initialise(s);
  std::vector<double> d(s.cols);
  std::vector<int> pred(s.cols);
  std::vector<Index> collist(s.cols);
  for (int f : free_rows) augment(s, static_cast<Index>(f), d, pred, collist);
  return s.col4row;
}

void check_entry(double x) {
  if (std::isnan(x)) throw std::invalid_argument("solve_assignment: NaN cost entry");
  if (x == -kInf) throw std::invalid_argument("solve_assignment: -infinity cost entry");
}

double brute_rec(const Eigen::MatrixXd& c, int row, std::vector<char>& used, double acc) {
  if (row == c.rows()) return acc;
  double best = kInf;
  for (int j = 0; j < c.cols(); ++j) {
    if (used[static_cast<std::size_t>(j)] || !(c(row, j) < kInf)) continue;
    used[static_cast<std::size_t>(j)] = 1;
    best = std::min(best, brute_rec(c, row + 1, used, acc + c(row, j)));
    used[static_cast<std::size_t>(j)] = 0;
  }
  return best;
}

}  // namespace

std::vector<int> solve_assignment(const Eigen::MatrixXd& cost) {
  const auto rows = static_cast<int>(cost.rows());
  const auto cols = static_cast<int>(cost.cols());
  const double* data = cost.data();
  const std::size_t size = static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols);
  bool all_finite = true;
  for (std::size_t e = 0; e < size; ++e) {
    check_entry(data[e]);
    all_finite = all_finite && data[e] < kInf;
  }
  if (rows == 0) return {};
  if (cols == 0) return std::vector<int>(static_cast<std::size_t>(rows), -1);

  if (rows <= cols) {
    // Eigen is column-major: copy into a row-major array for the inner loop.
    std::vector<double> c(size);
    for (int i = 0; i < rows; ++i) {
      for (int j = 0; j < cols; ++j) {
        c[static_cast<std::size_t>(i) * static_cast<std::size_t>(cols) + static_cast<std::size_t>(j)] = cost(i, j);
      }
    }
    return solve_row_major(c, rows, cols, all_finite);
  }
  // rows > cols: solve the transpose (every column gets a row). The
  // column-major storage of `cost` is exactly the row-major transpose.
  std::vector<double> t(data, data + size);
  const std::vector<int> row4col = solve_row_major(t, cols, rows, all_finite);
  std::vector<int> result(static_cast<std::size_t>(rows), -1);
  for (int j = 0; j < cols; ++j) result[static_cast<std::size_t>(row4col[static_cast<std::size_t>(j)])] = j;
  return result;
}

double brute_force_min_cost(const Eigen::MatrixXd& cost) {
  if (cost.rows() > 10 || cost.cols() > 10) {
    throw std::invalid_argument("brute_force_min_cost: at most 10 rows and 10 columns");
  }
  for (Eigen::Index e = 0; e < cost.size(); ++e) check_entry(cost.data()[e]);
  // rows > cols: every column gets a distinct row, i.e. the transpose.
  const Eigen::MatrixXd c = cost.rows() <= cost.cols() ? cost : Eigen::MatrixXd(cost.transpose());
  std::vector<char> used(static_cast<std::size_t>(c.cols()), 0);
  return brute_rec(c, 0, used, 0.0);  // +infinity when infeasible
}

}  // namespace roundup::allocator
