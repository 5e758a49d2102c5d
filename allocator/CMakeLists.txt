# roundup_allocator: escape-mode recognition, capacities, slots, exact
# assignment, fusion. Pure C++ (Eigen), no DDS include.
add_library(roundup_allocator STATIC
  src/assignment.cpp
  src/allocation.cpp
  src/clustering.cpp
  src/slot_problem.cpp
  src/hungarian.cpp
  src/greedy.cpp
  src/auction.cpp
  src/fusion.cpp)
target_include_directories(roundup_allocator PUBLIC include)
target_link_libraries(roundup_allocator PUBLIC roundup_common)
roundup_warnings(roundup_allocator)
