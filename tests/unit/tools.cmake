# The observation tools' pure parts (deploy/tools): base64, sample JSON,
# topic names and QoS, CDR round trip.
roundup_gtest(test_tools unit SOURCES unit/test_tools.cpp LIBS roundup_tools_lib)

# deploy/results_md.py (docs/results.md from a study folder) on a synthetic
# study whose figures can be worked out by hand.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME unit.results_md COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_LIST_DIR}/test_results_md.py)
set_tests_properties(unit.results_md PROPERTIES LABELS unit TIMEOUT 120)
