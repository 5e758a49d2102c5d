# roundup-launch's pure parts (deploy/launch): the run plan from the options,
# the exit code from the children's ends, the summary text, the bench record.
roundup_gtest(test_launch unit SOURCES unit/test_launch.cpp LIBS roundup_launch_lib nlohmann_json::nlohmann_json)
target_compile_definitions(test_launch PRIVATE ROUNDUP_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/deploy/scenarios")
