// roundup-experiment's parts: the Wilson interval against published values,
// the table on a hand-made matrix of runs, and a tiny real experiment (two
// scenarios x two methods x three seeds) whose rows do not depend on the
// number of threads.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "experiment.hpp"
#include "roundup_test/files.hpp"

namespace roundup::launch {
namespace {

TEST(Wilson, MatchesReferenceValues) {
  // Reference values (z = 1.96): Newcombe (1998), and 0/100 -> [0, 3.70 %].
  Interval i = wilson(0, 100);
  EXPECT_NEAR(i.lo, 0.0, 1e-12);
  EXPECT_NEAR(i.hi, 0.0370, 5e-4);
  i = wilson(50, 100);
  EXPECT_NEAR(i.lo, 0.4038, 5e-4);
  EXPECT_NEAR(i.hi, 0.5962, 5e-4);
  i = wilson(81, 263);  // Newcombe's example 1: 0.2553 .. 0.3662
  EXPECT_NEAR(i.lo, 0.2553, 5e-4);
  EXPECT_NEAR(i.hi, 0.3662, 5e-4);
  i = wilson(100, 100);
  EXPECT_NEAR(i.lo, 0.9630, 5e-4);
  EXPECT_NEAR(i.hi, 1.0, 1e-12);
  i = wilson(0, 0);
  EXPECT_EQ(i.lo, 0.0);
  EXPECT_EQ(i.hi, 1.0);
}

RunRow row(const std::string& scenario, const std::string& method, bool ok, double t, int collisions) {
  RunRow r;
  r.scenario = scenario;
  r.variant = "default";
  r.method = method;
  r.success = ok;
  if (ok) r.time_to_roundup = t;
  r.collisions = collisions;
  r.switches = 4;
  r.path_length = 100;
  r.smoothness = 2;
  r.clearance_uav = t / 10;
  r.agreement = 1.0;
  r.oracle_gap = 0.01;
  return r;
}

TEST(ExperimentTable, OneRowPerCellWithRateIntervalAndTimes) {
  const std::vector<RunRow> rows{row("a", "hungarian", true, 10, 0), row("a", "hungarian", true, 20, 0),
                                 row("a", "hungarian", false, 0, 1), row("a", "greedy", false, 0, 0),
                                 row("b", "hungarian", true, 12, 0)};
  const std::string t = markdown_table(rows);
  // Header, separator and three cells, in first-seen order.
  EXPECT_EQ(std::count(t.begin(), t.end(), '\n'), 5);
  EXPECT_NE(t.find("| a | hungarian | 3 | 66.7 % | 20.8–93.9 % | 15.0 ± 7.1 | 1 |"), std::string::npos) << t;
  EXPECT_NE(t.find("| a | greedy | 1 | 0.0 % | 0.0–79.3 % | – | 0 |"), std::string::npos) << t;
  EXPECT_NE(t.find("| b | hungarian | 1 | 100.0 % |"), std::string::npos) << t;
  EXPECT_LT(t.find("| a | greedy"), t.find("| b | hungarian"));
  EXPECT_NE(t.find("1.00 %"), std::string::npos);   // the oracle gap column
  EXPECT_EQ(t.find("variant"), std::string::npos);  // only the default variant: no column
}

TEST(SignTest, MatchesTheBinomialByHand) {
  EXPECT_DOUBLE_EQ(sign_test_p(0, 0), 1.0);
  EXPECT_NEAR(sign_test_p(5, 0), 2.0 / 32.0, 1e-12);
  EXPECT_NEAR(sign_test_p(0, 6), 2.0 / 64.0, 1e-12);
  EXPECT_NEAR(sign_test_p(10, 2), 2.0 * (1 + 12 + 66) / 4096.0, 1e-12);
  EXPECT_DOUBLE_EQ(sign_test_p(3, 3), 1.0);
  // Large counts stay finite and symmetric: 1100 / 1000 -> about 0.03.
  const double p = sign_test_p(1100, 1000);
  EXPECT_GT(p, 0.01);
  EXPECT_LT(p, 0.05);
  EXPECT_DOUBLE_EQ(p, sign_test_p(1000, 1100));
}

TEST(PairedTable, CountsTheDiscordantSeedsOfEachVariantAgainstTheFirst) {
  std::vector<RunRow> rows;
  // Variant "a" succeeds on seeds 1 and 2, "b" on 1, 3, 4 and 5; "b" collides on seed 6.
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    RunRow ra = row("s1", "m", seed <= 2, 10, 0);
    ra.variant = "a";
    ra.seed = seed;
    RunRow rb = row("s1", "m", seed == 1 || (seed >= 3 && seed <= 5), 10, seed == 6 ? 1 : 0);
    rb.variant = "b";
    rb.seed = seed;
    rows.push_back(ra);
    rows.push_back(rb);
  }
  // A seed the first variant did not run is not paired.
  RunRow extra = row("s1", "m", true, 10, 0);
  extra.variant = "b";
  extra.seed = 99;
  rows.push_back(extra);
  const std::string t = paired_table(rows);
  // Only b: seeds 3, 4, 5; only a: seed 2; p = 2 * P(X <= 1 | n = 4) = 10/16.
  EXPECT_NE(t.find("| s1 | b | m | 6 | 3 | 1 | 0.625 | 1 | 0 | 1.000 |"), std::string::npos) << t;
  EXPECT_NE(t.find("| all | b | m | 6 | 3 | 1 | 0.625 | 1 | 0 | 1.000 |"), std::string::npos) << t;
  EXPECT_NE(t.find("only a succeeded"), std::string::npos) << t;
  EXPECT_EQ(t.find("| s1 | a |"), std::string::npos) << t;  // the first variant is the reference
  // One variant: nothing to pair.
  rows.erase(std::remove_if(rows.begin(), rows.end(), [](const RunRow& r) { return r.variant == "b"; }), rows.end());
  EXPECT_EQ(paired_table(rows), "");
}

TEST(ExperimentChart, OneBarPerCellAndMethodWithItsInterval) {
  const std::vector<RunRow> rows{row("a", "hungarian", true, 10, 0), row("a", "hungarian", false, 0, 0),
                                 row("a", "greedy", false, 0, 0), row("b", "hungarian", true, 12, 0),
                                 row("b", "greedy", true, 12, 0)};
  const std::string svg = success_chart_svg(rows, "t");
  const auto count = [&](const std::string& what) { return test::count_of(svg, what); };
  EXPECT_EQ(count("class=\"bar\""), 4);
  EXPECT_EQ(count("class=\"ci\""), 4);
  EXPECT_NE(svg.find("<title>a, hungarian: 1/2</title>"), std::string::npos) << svg;
  EXPECT_NE(svg.find("<title>b, greedy: 1/1</title>"), std::string::npos);
  // 0 % is a bar of height 0 at the axis, still with its interval.
  EXPECT_NE(svg.find("data-cell=\"a\" data-method=\"greedy\""), std::string::npos);
}

TEST(ExperimentTable, CsvRowsQuoteTheFailure) {
  RunRow r = row("a", "greedy", false, 0, 0);
  r.failure = "t_max reached: \"101\" free";
  const std::string line = csv_line(r);
  EXPECT_EQ(line.substr(0, 17), "a,default,greedy,");
  EXPECT_NE(line.find(",\"t_max reached: '101' free\""), std::string::npos) << line;
  const std::string header = csv_header();
  EXPECT_EQ(std::count(header.begin(), header.end(), ','), std::count(line.begin(), line.end(), ','));
}

TEST(Experiment, TinyMatrixIsTheSameOnOneAndTwoThreads) {
  ExperimentSpec spec;
  spec.scenarios = {test::scenario_file("smoke.yaml"), test::scenario_file("formation-free.yaml")};
  spec.methods = {"hungarian", "greedy"};
  spec.variants = {Variant{}, Variant{"slow-targets", {"target.v_max=5"}}};
  spec.seeds = 3;
  spec.jobs = 1;
  int calls = 0;
  const auto one = run_experiment(spec, [&](int done, int total) {
    ++calls;
    EXPECT_EQ(total, 24);
    EXPECT_EQ(done, calls);
  });
  spec.jobs = 2;
  const auto two = run_experiment(spec);
  ASSERT_EQ(one.size(), 24u);
  ASSERT_EQ(two.size(), 24u);
  EXPECT_EQ(calls, 24);
  for (std::size_t i = 0; i < one.size(); ++i) {
    RunRow a = one[i], b = two[i];
    a.wall_s = b.wall_s = 0;
    EXPECT_EQ(csv_line(a), csv_line(b)) << i;
  }
  EXPECT_EQ(one[0].scenario, "smoke");
  EXPECT_EQ(one[3].method, "greedy");
  EXPECT_EQ(one[6].variant, "slow-targets");
  EXPECT_EQ(one[0].seed, 1u);
  EXPECT_EQ(one[2].seed, 3u);
  const std::string t = markdown_table(one);
  EXPECT_NE(t.find("| smoke | slow-targets | greedy | 3 |"), std::string::npos) << t;
}

TEST(Experiment, ABadOverrideFailsBeforeAnyRun) {
  ExperimentSpec spec;
  spec.scenarios = {test::scenario_file("smoke.yaml")};
  spec.variants = {Variant{"bad", {"uav.v_mx=3"}}};
  spec.seeds = 2;
  int calls = 0;
  EXPECT_THROW(run_experiment(spec, [&](int, int) { ++calls; }), std::exception);
  EXPECT_EQ(calls, 0);
}

}  // namespace
}  // namespace roundup::launch
