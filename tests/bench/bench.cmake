# Google Benchmark programs (ROUNDUP_BUILD_BENCHMARKS).
find_package(benchmark REQUIRED)

# solve_assignment on random dense square and rectangular matrices.
add_executable(roundup-bench-assignment bench/bench_assignment.cpp)
target_link_libraries(roundup-bench-assignment PRIVATE benchmark::benchmark roundup_allocator roundup_agent_core)
roundup_warnings(roundup-bench-assignment)
