// solve_assignment on random dense matrices (uniform costs in [0, 100) m),
// square 9..1000 and rectangular 9x30, 100x300. The matrix is drawn once per
// size, outside the timed loop.
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <string>

#include "bench_inputs.hpp"
#include "roundup/agent/decision.hpp"
#include "roundup/allocator/allocation.hpp"
#include "roundup/allocator/auction.hpp"
#include "roundup/common/rng.hpp"

namespace {

void bm_solve_assignment(benchmark::State& state) {
  const auto rows = static_cast<Eigen::Index>(state.range(0));
  const auto cols = static_cast<Eigen::Index>(state.range(1));
  const Eigen::MatrixXd cost = roundup::bench::benchmark_matrix(rows, cols);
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

// One full allocation period of one mission UAV: AgentCore::step with the
// perceptions and claims of n-1 peers (each sees every one of m targets), so
// fusion + clustering + capacities + slots + assignment (+ its control).
// A fresh core per iteration would time its construction; instead the same
// core steps through ticks 1, 2, ... (allocation every tick).
void bm_allocation_period(benchmark::State& state) {
  using namespace roundup;
  const int n = static_cast<int>(state.range(0));
  const int m = static_cast<int>(state.range(1));
  Params p;
  p.uav.count = n;
  p.target.count = m;
  Rng rng(7);
  std::vector<Vec2> pursuers, targets;
  for (int i = 0; i < n; ++i) pursuers.emplace_back(rng.uniform(0, 200), rng.uniform(0, 200));
  for (int j = 0; j < m; ++j) targets.emplace_back(rng.uniform(20, 180), rng.uniform(20, 180));
  agent::AgentCore core(1, p);
  agent::DecisionInput in;
  for (int i = 0; i < n; ++i) in.live_ids.push_back(mission_id(i));
  for (int j = 0; j < m; ++j) in.live_ids.push_back(target_id(j));
  in.frame.uav_id = 1;
  in.frame.position = pursuers[0];
  for (int j = 0; j < m; ++j)
    in.frame.targets.push_back(Detection{target_id(j), targets[static_cast<std::size_t>(j)], Vec2(1, 0)});
  int64_t tick = 1;
  for (auto _ : state) {
    in.frame.tick = tick;
    in.peer_perceptions.clear();
    for (int i = 1; i < n; ++i) {
      Perception pe;
      pe.uav_id = mission_id(i);
      pe.tick = tick - 1;
      pe.position = pursuers[static_cast<std::size_t>(i)];
      for (int j = 0; j < m; ++j)
        pe.targets.push_back(
            TargetObservation{target_id(j), tick - 1, targets[static_cast<std::size_t>(j)], Vec2(1, 0)});
      in.peer_perceptions.push_back(std::move(pe));
    }
    auto out = core.step(in);
    benchmark::DoNotOptimize(out.claim.allocation_digest);
    ++tick;
  }
  state.SetLabel(std::to_string(n) + " vs " + std::to_string(m));
}

BENCHMARK(bm_allocation_period)->Args({9, 3})->Args({30, 10})->Args({100, 30})->Unit(benchmark::kMicrosecond);

// Method auction in memory: n bidders on the slot problem of n vs m, rounds
// until quiescence (what takes that many ticks over DDS, one round per tick).
void bm_auction_to_quiescence(benchmark::State& state) {
  using namespace roundup;
  const int n = static_cast<int>(state.range(0));
  const int m = static_cast<int>(state.range(1));
  Rng rng(7);
  std::vector<allocator::PursuerState> ps;
  std::vector<allocator::TargetTrack> ts;
  for (int i = 0; i < n; ++i)
    ps.push_back(allocator::PursuerState{i + 1, Vec2(rng.uniform(0, 200), rng.uniform(0, 200)), -1});
  for (int j = 0; j < m; ++j) {
    allocator::TargetTrack t;
    t.id = target_id(j);
    t.position = Vec2(rng.uniform(20, 180), rng.uniform(20, 180));
    ts.push_back(t);
  }
  const AllocationParams ap;
  const auto problem = allocator::build_slot_problem(ps, ts, 0, 0.1, ap, ArenaParams{});
  allocator::AuctionRun run;
  for (auto _ : state) {
    run = allocator::run_auction(problem, allocator::AuctionParams{}, 100000);
    benchmark::DoNotOptimize(run.rounds);
  }
  state.counters["rounds"] = run.rounds;
  state.counters["messages"] = static_cast<double>(run.messages);
  const auto col = allocator::solve_assignment(problem.cost);
  double opt = 0;
  for (std::size_t i = 0; i < col.size(); ++i) opt += problem.cost(static_cast<Eigen::Index>(i), col[i]);
  state.counters["gap_pct"] = opt > 0 ? 100.0 * (run.allocation.total_cost - opt) / opt : 0.0;
  state.SetLabel(std::to_string(n) + " vs " + std::to_string(m));
}

BENCHMARK(bm_auction_to_quiescence)->Args({9, 3})->Args({30, 10})->Args({100, 30})->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
