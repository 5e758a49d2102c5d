# Google Benchmark programs (ROUNDUP_BUILD_BENCHMARKS).
find_package(benchmark REQUIRED)

# solve_assignment on random dense square and rectangular matrices.
add_executable(roundup-bench-assignment bench/bench_assignment.cpp)
target_link_libraries(roundup-bench-assignment PRIVATE benchmark::benchmark roundup_allocator roundup_agent_core)
roundup_warnings(roundup-bench-assignment)

# Messages per tick and CDR bytes per message of one roundup-sim run (relay
# size at 9 v 3 and 30 v 10: docs/benchmarks.md).
add_executable(roundup-bench-messages bench/bench_messages.cpp)
target_link_libraries(roundup-bench-messages PRIVATE roundup_sim_lib roundup_dds)
roundup_warnings(roundup-bench-messages)
