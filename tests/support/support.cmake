# tests/support: the helpers the test programs share (header-only), under
# the include prefix "roundup_test/":
#  - expect.hpp: expect_vec, error_of<E>, and a table of cases (each_case)
#  - files.hpp: TempDir, slurp, write_file, count_of, scenario_file
#  - samples.hpp: sample and edge builders (no gtest: the fuzz targets use it too)
# ROUNDUP_SCENARIO_DIR is deploy/scenarios for every program that links it.
add_library(roundup_test_support INTERFACE)
target_include_directories(roundup_test_support INTERFACE ${CMAKE_CURRENT_LIST_DIR})
target_link_libraries(roundup_test_support INTERFACE roundup_common)
target_compile_definitions(roundup_test_support INTERFACE
  ROUNDUP_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/deploy/scenarios")
