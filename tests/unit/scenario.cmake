# Scenario files: parsing, overrides, round trip, validation messages, and
# every shipped scenario under deploy/scenarios/.
roundup_gtest(test_scenario unit SOURCES unit/test_scenario.cpp LIBS roundup_common roundup_test_support)
target_compile_definitions(test_scenario PRIVATE
  ROUNDUP_PARAMETERS_DOC="${PROJECT_SOURCE_DIR}/docs/parameters.md")
