# roundup_world_core: placement, physics, sensors, referee, oracle, run
# record, outputs and the tick loop's decisions (pure, no DDS).
# roundup_world_node: the DDS process. roundup-world: main.
add_library(roundup_world_core STATIC
  src/world.cpp
  src/placement.cpp
  src/sensors.cpp
  src/referee.cpp
  src/oracle.cpp
  src/claims.cpp
  src/run_record.cpp
  src/summary.cpp
  src/outputs.cpp
  src/svg_draw.cpp
  src/figures.cpp
  src/tick_loop.cpp)
target_include_directories(roundup_world_core PUBLIC include)
target_link_libraries(roundup_world_core PUBLIC roundup_common PRIVATE roundup_allocator nlohmann_json::nlohmann_json)
roundup_warnings(roundup_world_core)

add_library(roundup_world_node STATIC src/world_node.cpp)
target_link_libraries(roundup_world_node PUBLIC roundup_world_core roundup_dds
  PRIVATE nlohmann_json::nlohmann_json)
roundup_warnings(roundup_world_node)

add_executable(roundup-world src/world_main.cpp)
target_link_libraries(roundup-world PRIVATE roundup_world_node CLI11::CLI11)
roundup_warnings(roundup-world)
