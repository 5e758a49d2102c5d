# Allocator unit tests: exact assignment vs brute force and min-cost flow,
# clustering / escape modes, capacities, ring slots, hysteresis, greedy
# baseline, perception fusion.
roundup_gtest(test_allocator unit
  SOURCES unit/test_assignment.cpp unit/test_allocation.cpp unit/test_fusion.cpp
    unit/test_auction.cpp
  LIBS roundup_allocator)
