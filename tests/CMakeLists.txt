find_package(GTest REQUIRED)
include(GoogleTest)

# roundup_unit_test(NAME SOURCES... LIBS ...): one gtest executable, its
# tests discovered into CTest with the label `unit`.
function(roundup_gtest name label)
  cmake_parse_arguments(A "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${A_SOURCES})
  target_link_libraries(${name} PRIVATE ${A_LIBS} GTest::gtest GTest::gtest_main)
  roundup_warnings(${name})
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} TIMEOUT 120 DISCOVERY_TIMEOUT 60)
endfunction()

include(unit/allocator.cmake)
include(unit/control.cmake)
include(unit/world.cmake)
include(unit/scenario.cmake)
include(unit/validate.cmake)
include(component/component.cmake)
include(system/system.cmake)
include(system/faults.cmake)
if(ROUNDUP_BUILD_BENCHMARKS)
  include(bench/bench.cmake)
endif()
