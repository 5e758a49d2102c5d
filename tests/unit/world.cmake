# World core: kinematics, referee geometry, placement, sensors, referee,
# run record and outputs (pure, no DDS).
roundup_gtest(test_world unit SOURCES unit/test_world.cpp unit/test_referee.cpp
  LIBS roundup_world_core nlohmann_json::nlohmann_json)
