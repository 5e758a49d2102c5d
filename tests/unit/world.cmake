# World core: kinematics, referee geometry, placement, sensors, referee,
# run record and outputs (pure, no DDS).
roundup_gtest(test_world unit SOURCES unit/test_world.cpp unit/test_referee.cpp unit/test_placement.cpp
  LIBS roundup_world_core nlohmann_json::nlohmann_json)
# The claim-agreement measures are tested on the world's own records.
target_include_directories(test_world PRIVATE ${PROJECT_SOURCE_DIR}/world/src)
# The world process's tick-loop decisions (lockstep gate, lease grace, stall
# extensions, StillHere take-back), pure: no DDS.
roundup_gtest(test_lockstep_gate unit SOURCES unit/test_lockstep_gate.cpp LIBS roundup_world_core)
