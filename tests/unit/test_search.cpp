// The coverage map of the searching pursuers (agent/search.hpp): which cells
// a sensing disc marks, how old cells are, and where the searchers go.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "roundup/agent/search.hpp"

namespace roundup::agent {
namespace {

constexpr double kDt = 0.1;

ArenaParams arena200() { return ArenaParams{}; }

TEST(CoverageMap, ADiscMarksExactlyTheCellsWhoseCentreItCovers) {
  CoverageMap m(arena200(), 10.0, 30.0);
  ASSERT_EQ(m.columns(), 20);
  ASSERT_EQ(m.rows(), 20);
  const Vec2 p(100, 100);
  m.observe(p, 50);
  int seen = 0;
  for (int cy = 0; cy < m.rows(); ++cy)
    for (int cx = 0; cx < m.columns(); ++cx) {
      const bool inside = (m.centre(cx, cy) - p).norm() <= 30.0;
      const double age = m.age(cx, cy, 60, kDt, 30.0);
      if (inside) {
        EXPECT_DOUBLE_EQ(age, 1.0) << cx << "," << cy;  // seen at tick 50, now tick 60
        ++seen;
      } else {
        EXPECT_DOUBLE_EQ(age, 30.0) << cx << "," << cy << ": never seen counts as the cap";
      }
    }
  // Cell centres are at +-5, +-15, +-25 m from a grid corner: of the 6 x 6
  // around it all but the 4 at (+-25, +-25) (35.4 m) are within 30 m.
  EXPECT_EQ(seen, 32);
}

TEST(CoverageMap, AgeIsCappedAndALaterSightingWins) {
  CoverageMap m(arena200(), 10.0, 20.0);
  m.observe(Vec2(15, 15), 100);
  m.observe(Vec2(15, 15), 40);  // an older sample arriving late does not make it older
  EXPECT_DOUBLE_EQ(m.age(1, 1, 150, kDt, 30.0), 5.0);
  EXPECT_DOUBLE_EQ(m.age(1, 1, 1000, kDt, 30.0), 30.0);
}

TEST(CoverageMap, APositionThatIsNotFiniteMarksNothing) {
  CoverageMap m(arena200(), 10.0, 60.0);
  m.observe(Vec2(std::numeric_limits<double>::quiet_NaN(), 50), 10);
  m.observe(Vec2(50, std::numeric_limits<double>::infinity()), 10);
  for (int cy = 0; cy < m.rows(); ++cy)
    for (int cx = 0; cx < m.columns(); ++cx) EXPECT_DOUBLE_EQ(m.age(cx, cy, 10, kDt, 30.0), 30.0);
}

// Everything but the south-east corner has just been seen: the searcher
// heads for that corner, not for the nearest cell.
TEST(CoverageMap, ASearcherHeadsForTheCellsNobodyHasSeen) {
  CoverageMap m(arena200(), 10.0, 60.0);
  for (double x = 10; x <= 190; x += 20)
    for (double y = 10; y <= 190; y += 20)
      if (!(x > 130 && y < 70)) m.observe(Vec2(x, y), 100);
  // Unseen now: cells farther than 60 m from every point observed from.
  const auto goals = m.goals({Vec2(40, 150)}, 100, kDt, 10.0, 30.0);
  ASSERT_EQ(goals.size(), 1u);
  EXPECT_GT(goals[0].x(), 150.0) << goals[0].transpose();
  EXPECT_LT(goals[0].y(), 50.0) << goals[0].transpose();
}

// Nothing seen yet: the age is the same everywhere, so each searcher takes
// the nearest cell; a second searcher next to the first does not take a cell
// the first one's goal already covers.
TEST(CoverageMap, SearchersSplitTheArena) {
  CoverageMap m(arena200(), 10.0, 60.0);
  const auto goals = m.goals({Vec2(100, 100), Vec2(102, 100), Vec2(30, 30)}, 0, kDt, 10.0, 30.0);
  ASSERT_EQ(goals.size(), 3u);
  EXPECT_LT((goals[0] - Vec2(100, 100)).norm(), 10.0);
  EXPECT_GT((goals[1] - goals[0]).norm(), 60.0);
  EXPECT_GT((goals[2] - goals[0]).norm(), 60.0);
  EXPECT_GT((goals[2] - goals[1]).norm(), 60.0);
  EXPECT_LT((goals[2] - Vec2(30, 30)).norm(), 10.0);
  // Same map, same searchers: same goals.
  const auto again = m.goals({Vec2(100, 100), Vec2(102, 100), Vec2(30, 30)}, 0, kDt, 10.0, 30.0);
  for (std::size_t i = 0; i < goals.size(); ++i) EXPECT_EQ(goals[i], again[i]);
}

// Age against travel time: one row of cells, each its own sensing disc, all
// seen 10 s ago but cell 15, 100 m (10 s at 10 m/s) from the searcher at
// cell 5. Cell 15 is worth the trip when it is more than 10 s older.
TEST(CoverageMap, AgeIsWeighedAgainstTravelTime) {
  for (const auto& [older_by, far_wins] : {std::pair{20.0, true}, std::pair{5.0, false}}) {
    ArenaParams row;
    row.width = 200.0;
    row.height = 10.0;
    CoverageMap m(row, 10.0, 5.0);
    ASSERT_EQ(m.rows(), 1);
    const int64_t now = 1000;
    for (int cx = 0; cx < m.columns(); ++cx)
      if (cx != 15) m.observe(m.centre(cx, 0), now - 100);
    m.observe(m.centre(15, 0), now - 100 - static_cast<int64_t>(older_by / kDt));
    const auto g = m.goals({m.centre(5, 0)}, now, kDt, 10.0, 60.0);
    ASSERT_EQ(g.size(), 1u);
    EXPECT_EQ(g[0], m.centre(far_wins ? 15 : 5, 0)) << "cell 15 older by " << older_by << " s";
  }
}

}  // namespace
}  // namespace roundup::agent
